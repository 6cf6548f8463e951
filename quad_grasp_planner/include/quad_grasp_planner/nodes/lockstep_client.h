// Lockstep for the whole pipeline, a node's side (README, "Lockstep"; the simulator's side is
// quad_sim_ode/lockstep_barrier.h). With the global parameter /lockstep true, a node that closes the loop
// reports on /lockstep/ack (quad_grasp_msgs/LockstepAck) the sim instant it has processed, the next
// instant it must run at, and how far it has consumed and produced each stream of the loop; the
// simulator steps only when nothing is owed. Its periodic work then runs on the instants the simulator
// holds for it (onClock, from /lockstep/clock), not on ros::Timer, whose callbacks fire whenever the
// timer thread wakes.
// With /lockstep false or unset every call is a no-op and enabled() is false: the node runs on its
// timers, as on a real vehicle.
#pragma once

#include <ros/ros.h>

#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <string>

namespace quad_grasp_planner {

class LockstepClient {
 public:
  // `node`: the name reported (the node's own by default).
  explicit LockstepClient(ros::NodeHandle& nh, const std::string& node = "");
  bool enabled() const { return enabled_; }

  // This node consumes `stream`; `connected` says whether its subscription has a publisher yet (the
  // stream is declared to the simulator from then on: earlier messages could never reach it).
  void consumes(const std::string& stream, std::function<bool()> connected);
  void produces(const std::string& stream);
  // The mark (stamp or sequence number) of the last message handled / published on `stream`.
  void consumed(const std::string& stream, double mark);
  void produced(const std::string& stream, double mark);
  // consumed(stream, mark), then report(): the end of a subscription callback.
  void handled(const std::string& stream, double mark);

  // Periodic work: `callback(now)` runs on every instant the simulator publishes (/lockstep/clock: each
  // instant some node asked for) and returns the next sim instant this node must run at (<= 0: none);
  // the report follows it. Lockstep only.
  void onClock(std::function<double(double now)> callback);
  // The next instant this node must run at, learnt outside onClock (e.g. from a message); sent with
  // the next report.
  void setNext(double t);
  // Sim time of the latest instant seen [s].
  double now() const;
  // Publishes the report now (call at the end of a callback that consumed or produced).
  void report();
  // For a node's main thread: release the instant held so far, hold the simulator at `t` instead and
  // return once the simulator got there (it then waits until the next call). False when ROS shuts down
  // first.
  bool waitUntil(double t);
  // Done with the instant held, and no next one: the simulator no longer waits for this node's instants.
  void release();

 private:
  void clockReceived(double t);
  void publishLocked();

  bool enabled_ = false;
  std::string node_;
  ros::Publisher pub_;
  ros::Subscriber clock_sub_;
  mutable std::mutex mutex_;
  std::condition_variable clock_advanced_;
  double now_ = 0.0, stamp_ = 0.0, next_ = 0.0;  // latest /clock, instant processed, instant to run at
  std::map<std::string, std::function<bool()>> consumes_;
  std::map<std::string, double> consumed_, produced_;
  std::function<double(double)> on_clock_;
};

}  // namespace quad_grasp_planner
