#include "quad_grasp_planner/nodes/lockstep_client.h"

#include <quad_grasp_msgs/LockstepAck.h>
#include <rosgraph_msgs/Clock.h>

#include "quad_grasp_planner/nodes/publish_shared.h"

namespace quad_grasp_planner {

LockstepClient::LockstepClient(ros::NodeHandle& nh, const std::string& node)
    : node_(node.empty() ? ros::this_node::getName() : node) {
  ros::param::param("/lockstep", enabled_, false);
  if (!enabled_) return;
  pub_ = nh.advertise<quad_grasp_msgs::LockstepAck>("/lockstep/ack", 100);
  // The simulator publishes the instants nodes asked for on /lockstep/clock (with TCP_NODELAY, unlike
  // roscpp's own /clock connection).
  clock_sub_ = nh.subscribe<rosgraph_msgs::Clock>(
      "/lockstep/clock", 100, [this](const rosgraph_msgs::Clock::ConstPtr& m) { clockReceived(m->clock.toSec()); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
}

void LockstepClient::consumes(const std::string& stream, std::function<bool()> connected) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  consumes_[stream] = std::move(connected);
}

void LockstepClient::produces(const std::string& stream) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  produced_.emplace(stream, -1e300);  // nothing published yet
}

void LockstepClient::consumed(const std::string& stream, double mark) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto m = consumed_.emplace(stream, mark).first;
  m->second = std::max(m->second, mark);
}

void LockstepClient::handled(const std::string& stream, double mark) {
  consumed(stream, mark);
  report();
}

void LockstepClient::produced(const std::string& stream, double mark) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto m = produced_.emplace(stream, mark).first;
  m->second = std::max(m->second, mark);
}

void LockstepClient::onClock(std::function<double(double)> callback) {
  std::lock_guard<std::mutex> lock(mutex_);
  on_clock_ = std::move(callback);
}

void LockstepClient::setNext(double t) {
  std::lock_guard<std::mutex> lock(mutex_);
  next_ = t;
}

double LockstepClient::now() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return now_;
}

void LockstepClient::report() {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  publishLocked();
}

void LockstepClient::clockReceived(double t) {
  std::function<double(double)> callback;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (t < now_) return;
    now_ = t;
    callback = on_clock_;
  }
  clock_advanced_.notify_all();
  if (!callback) {
    // Before its first step the simulator publishes t = 0 until every expected node has reported: answered.
    // Later instants are other nodes' (this one has no periodic work), and an answer would tell the
    // simulator nothing new: what it consumed it reports as it handles it, its own instant with waitUntil.
    if (t > 0.0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    publishLocked();
    return;
  }
  const double next = callback(t);
  std::lock_guard<std::mutex> lock(mutex_);
  stamp_ = t;
  next_ = next;
  // Every instant is answered, also one this node had nothing to do at: an answer the simulator missed
  // would otherwise hold it until it declares this node dead.
  publishLocked();
}

void LockstepClient::publishLocked() {
  quad_grasp_msgs::LockstepAck ack;
  ack.node = node_;
  ack.stamp = ros::Time(std::max(0.0, stamp_));
  ack.next = ros::Time(std::max(0.0, next_));
  for (const auto& [stream, connected] : consumes_) {
    if (!connected()) continue;
    ack.consumes.push_back(stream);
    const auto m = consumed_.find(stream);
    ack.consumed.push_back(m == consumed_.end() ? -1e300 : m->second);  // nothing handled yet
  }
  for (const auto& [stream, mark] : produced_) {
    ack.produces.push_back(stream);
    ack.produced.push_back(mark);
  }
  publishShared(pub_, std::move(ack));
}

bool LockstepClient::waitUntil(double t) {
  if (!enabled_) return ros::ok();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stamp_ = now_;  // done with the instant held so far
    next_ = t;
    publishLocked();
  }
  // The simulator publishes /clock at every instant a node asked for.
  std::unique_lock<std::mutex> lock(mutex_);
  while (ros::ok()) {
    if (now_ >= t - 1e-9) return true;
    clock_advanced_.wait_for(lock, std::chrono::milliseconds(20));  // and check ros::ok() now and then
  }
  return false;
}

void LockstepClient::release() {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  stamp_ = now_;
  next_ = 0.0;
  consumes_.clear();  // nor for what it consumed
  publishLocked();
}

}  // namespace quad_grasp_planner
