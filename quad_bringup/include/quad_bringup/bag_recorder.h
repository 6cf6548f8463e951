// The mission's bag recorder. Records what it subscribes to with each publisher's own connection
// header (as `rosbag record` does), so a latched publisher (/tf_static, /quad/trajectory) is recorded as
// latched, and writes the mission's own messages (plan, markers, result) under a latched header of this
// node. `rosbag play` then re-latches them: an RViz or a tool started after the replay reached them
// still receives them.
//
// The writes happen on a thread of the recorder's own, in batches (every few milliseconds, wall): a
// subscription callback only queues the message it holds. rosbag flushes, seeks and reads the file for
// every message it writes; done in the callbacks, in lockstep those system calls were on the path the
// simulator waits on (the mission answers for what it consumed), and they cost the pipeline about a third
// of its real-time factor (README, "Nodelets"). A topic recorded for the bag alone is delivered to a
// callback queue of the recorder's own, which the writer thread empties with each batch, so no thread
// wakes up for each such message either; every message is recorded at its receipt time (the instant it
// reached the subscription, not the later one its callback ran at).
#pragma once

#include <ros/callback_queue.h>
#include <ros/message_traits.h>
#include <ros/ros.h>
#include <rosbag/bag.h>

#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace quad_bringup {

// The connection header a latched publisher of M in node `callerid` would send.
template <class M>
boost::shared_ptr<ros::M_string> latchedConnectionHeader(const std::string& callerid) {
  auto header = boost::make_shared<ros::M_string>();
  (*header)["callerid"] = callerid;
  (*header)["latching"] = "1";
  (*header)["type"] = ros::message_traits::datatype<M>();
  (*header)["md5sum"] = ros::message_traits::md5sum<M>();
  (*header)["message_definition"] = ros::message_traits::definition<M>();
  return header;
}

class BagRecorder {
 public:
  // An empty path records nothing: record() then subscribes only where `also` needs the messages (a
  // topic recorded for the bag alone costs a delivery per message: the IMU's 500 Hz, tf, mocap).
  // node: the recording node's name, the latched messages' publisher (a nodelet's, not its manager's).
  BagRecorder(const std::string& path, const std::string& node);
  ~BagRecorder() { close(); }
  BagRecorder(const BagRecorder&) = delete;
  BagRecorder& operator=(const BagRecorder&) = delete;

  // Subscribes to `topic` and records every message at its receipt (sim) time with its publisher's
  // connection header; `also` (optional) sees each message too. Returns the subscription.
  template <class M>
  ros::Subscriber record(ros::NodeHandle& nh, const std::string& topic, std::function<void(const M&)> also = nullptr) {
    if (!open_ && !also) return ros::Subscriber();
    ros::SubscribeOptions options;
    options.template initByFullCallbackType<const ros::MessageEvent<M const>&>(
        topic, 2000, [this, topic, also](const ros::MessageEvent<M const>& event) {
          write(topic, event.getReceiptTime(), event.getConstMessage(), event.getConnectionHeaderPtr());
          if (also) also(*event.getConstMessage());
        });
    options.transport_hints = ros::TransportHints().tcpNoDelay();
    if (!also) options.callback_queue = &bag_only_;  // the writer thread takes them with its batches
    subscribers_.push_back(nh.subscribe(options));
    return subscribers_.back();
  }

  // Records a message this node publishes latched (a replay re-latches it).
  template <class M>
  void writeLatched(const std::string& topic, const ros::Time& stamp, const M& msg) {
    write(topic, stamp, boost::make_shared<const M>(msg), latchedConnectionHeader<M>(node_));
  }

  // The recorded topics no publisher is connected to yet (messages published before they are connected
  // are not in the bag: in lockstep the mission holds the simulator until there are none).
  std::vector<std::string> unconnected() const {
    std::vector<std::string> topics;
    for (const ros::Subscriber& s : subscribers_) {
      if (s.getNumPublishers() == 0) topics.push_back(s.getTopic());
    }
    return topics;
  }

  // Stops the subscriptions (waiting for callbacks in flight), writes what is queued and closes the bag;
  // idempotent.
  void close();

 private:
  // Queues the message for the writer thread.
  template <class M>
  void write(const std::string& topic, const ros::Time& stamp, const boost::shared_ptr<const M>& msg,
             const boost::shared_ptr<ros::M_string>& header) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!open_ || closing_) return;
    queued_.push_back([this, topic, stamp, msg, header] {
      try {
        bag_.write(topic, stamp.isZero() ? ros::TIME_MIN : stamp, *msg, header);
      } catch (const rosbag::BagException& e) {
        ROS_ERROR_THROTTLE(1.0, "mission: bag write on %s failed: %s", topic.c_str(), e.what());
      }
    });
  }
  // The writer thread: every few milliseconds, what was queued since; until close().
  void writeQueued();

  rosbag::Bag bag_;  // the writer thread's, and close()'s once that has ended
  std::string node_;
  bool open_ = false, closing_ = false;
  std::mutex mutex_;  // open_, closing_, queued_
  std::condition_variable closed_;
  std::vector<std::function<void()>> queued_;
  std::thread writer_;
  ros::CallbackQueue bag_only_;  // the topics recorded for the bag alone
  std::vector<ros::Subscriber> subscribers_;
};

}  // namespace quad_bringup
