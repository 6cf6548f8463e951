// One grasp of the mission as flown, ROS-free: when to plan (the scenario's start time, or
// first_plan_at), from what (the target estimate for a free meeting, never the scenario's numbers;
// the carrier places the target for a fixed one), when to plan again (a free-meeting plan that arrived
// after its start), what to send, and the re-planning loop in flight (Replanner: its checks, the fixed
// then local re-optimisation (Replanner::ask), splices) until the grasp is measured. What it needs of the world (sim time,
// waiting for it, the planner, the carrier, the base station) is a MissionWorld: the mission node's is
// ROS (services, topics, lockstep: mission_ros.h), the in-process pipeline's is the cores themselves
// (in_process.h). Both therefore fly a scenario by the same decisions.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <utility>

#include "quad_bringup/mission.h"
#include "quad_bringup/replanner.h"

namespace quad_bringup {

class MissionWorld {
 public:
  virtual ~MissionWorld() = default;
  // Sim time [s].
  virtual double now() const = 0;
  // Waits until sim time t; where sim time is held for the mission (lockstep, in process) an instant
  // already reached keeps the one held now. False when the flight must stop (shutdown, a timeout).
  virtual bool waitUntil(double t, const char* what) = 0;
  // Lets sim time run on, up to t at most (in real time: a short while). False when the flight must stop.
  virtual bool advance(double t) = 0;
  // Waits until `condition` holds, sim time running on in small steps. False on a timeout or shutdown.
  virtual bool waitFor(const std::function<bool()>& condition, const char* what) = 0;
  // The planner's answer to `request`: "" and *plan, or why there is none. The world keeps the last two
  // answers (RecentAnswers: a re-plan asked in both modes may fly the first), numbered in plan->answer.
  virtual std::string plan(const quad_grasp_planner::PlanRequest& request, FlownPlan* plan) = 0;
  // The thesis' fixed meeting: the carrier places the target at `position` at time `stamp`, moving at
  // `velocity` from then on.
  virtual void placeTarget(double stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) = 0;
  // Sends the trajectory of `plan` (one of the last two answers) to the base station, to start at `start`
  // [s]: the first plan of grasp `grasp` (0-based), or a splice of the flown one.
  virtual void send(const FlownPlan& plan, double start, bool splice, size_t grasp) = 0;
  virtual void warn(const std::string& message) = 0;
};

// A world's last two planner answers (its service responses), by the number plan() gives each.
template <typename Answer>
class RecentAnswers {
 public:
  int add(const Answer& answer) {
    slots_[next_ % 2] = {next_, answer};
    return next_++;
  }
  // The answer numbered `number`, or null when it is older than the last two.
  const Answer* find(int number) const {
    for (const auto& slot : slots_) {
      if (number >= 0 && slot.first == number) return &slot.second;
    }
    return nullptr;
  }

 private:
  std::pair<int, Answer> slots_[2] = {{-1, Answer()}, {-1, Answer()}};
  int next_ = 0;
};

struct MissionFlightParams {
  MissionParams mission;
  bool replan = true;  // re-plan free-meeting picks in flight (ReplanParams::enabled)
};

class MissionFlight {
 public:
  MissionFlight(MissionWorld& world, Mission& mission, Replanner& replanner, const MissionFlightParams& params)
      : world_(world), mission_(mission), replanner_(replanner), params_(params) {}
  // Flies the current grasp; false when the world stopped the flight (the outcome is then unset).
  bool fly(GraspOutcome* outcome);

 private:
  // One re-planning check, and the re-plan and splice when it asks for one.
  void replan();

  MissionWorld& world_;
  Mission& mission_;
  Replanner& replanner_;
  MissionFlightParams params_;
};

}  // namespace quad_bringup
