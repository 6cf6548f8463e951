// Lockstep for the whole pipeline, the simulator's side (ROS-free; README, "Lockstep"). Every node that
// closes the loop reports which sim instant it has processed, the next instant it must run at, and how
// far it has consumed and produced each stream of the loop (quad_grasp_msgs/LockstepAck). The simulator
// takes its next physics step only when nothing is owed:
//   - a reporter whose next instant has been reached has processed it (its report's stamp reached it);
//   - every consumer of a stream has handled the stream's last message (its mark reached the producer's).
// A chain of nodes is held this way without the simulator knowing the chain: the base station reports
// a command produced with its tick, the radio link consumes it and forwards it, the onboard loop
// consumes that. A reporter that owes something for longer than `dead_after` wall seconds is declared
// dead (a killed base station must not stop the world) and counts again once it reports.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

namespace quad_sim_ode {

struct LockstepReport {
  std::string node;
  double stamp = 0.0;  // sim time processed [s]
  double next = 0.0;   // next instant it must run at [s]; <= 0: none
  std::map<std::string, double> consumed, produced;  // stream -> mark of its last message handled / published
};

class LockstepBarrier {
 public:
  explicit LockstepBarrier(double dead_after = 5.0, double slack = 0.004) : dead_after_(dead_after), slack_(slack) {}

  // A node's report (the latest replaces the previous one).
  void report(const LockstepReport& report);
  // What the simulator itself published on `stream` (a sensor stream, with the capture stamp as mark).
  void produced(const std::string& stream, double mark);
  // The simulator's time, when reports and productions arrive [s] (a production is timed from it).
  void setTime(double t) { time_ = t; }

  // Whom the simulator, at sim time t, waits for before its next step to `t_next`: "" when nobody, else
  // who owes what (for the log). `wall` is now [s]: a reporter owing something since more than
  // dead_after is declared dead (see newlyDead()) and no longer waited for.
  std::string blocking(double t, double t_next, double wall);

  // Has sim time t reached an instant a reporter must run at and has not processed yet? (The simulator
  // then publishes /clock at t whatever its clock rate: that reporter runs on it.)
  bool instantReached(double t) const;
  bool known(const std::string& node) const { return nodes_.count(node) > 0; }
  // Of `expected`, those that have not reported yet, comma-separated ("" when all have).
  std::string missing(const std::vector<std::string>& expected) const;
  // Reporters declared dead since the last call (each once), for the log.
  std::vector<std::string> newlyDead();

 private:
  struct Node {
    LockstepReport last;
    std::map<std::string, double> baseline;  // a stream's production when this node first consumed it
    bool dead = false;
    double owing_since = -1.0;  // wall time since it owes something; < 0: it owes nothing
  };
  struct Production {
    double mark = -1e300;  // the latest mark any producer reported
    double time = 0.0;  // sim time it was learnt [s]
  };
  // What `node` owes at sim time t before a step to t_next (`instant`: it reaches a reporter's next
  // instant), "" when nothing.
  std::string owes(const Node& node, double t, bool instant) const;

  double dead_after_, slack_;
  double time_ = 0.0;
  std::map<std::string, Node> nodes_;
  std::map<std::string, Production> produced_;
  std::vector<std::string> newly_dead_;
};

}  // namespace quad_sim_ode
