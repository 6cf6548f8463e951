// quad_sim (the node, or the nodelet quad_sim_ode/Sim): the physical truth of the lab (DESIGN.md section 3), a thin adapter of SimRunner (sim_runner.h:
// stepping, what each step publishes, lockstep bookkeeping, pacing). Publishes /clock and every sensor and
// ground-truth topic, takes rotor and gripper commands, offers ~set_target. Parameters (README, "Parameters";
// unknown ones are warned about): the vehicle map (vehicle.yaml), SimRunnerParams and SimWorldParams.
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/RotorCommand.h>
#include <quad_grasp_msgs/SetTarget.h>
#include <ros/ros.h>

#include <optional>
#include <vector>

#include "quad_grasp_planner/nodes/node_context.h"
#include "quad_sim_ode/lockstep_barrier.h"
#include "quad_sim_ode/ros_conversions.h"
#include "quad_sim_ode/sim_runner.h"
#include "sim_lockstep_link.h"
#include "sim_topics.h"

namespace quad_sim_ode {

int runSim(quad_grasp_planner::NodeContext& ctx) {
  namespace qs = quad_sim_ode;
  ros::NodeHandle &nh = ctx.nh, &pnh = ctx.pnh;
  qs::warnUnknownSimKeys(pnh);
  qs::SimWorldParams world_params;
  qs::SimRunnerParams params;
  std::string why;
  if (!qs::loadSimWorldParams(nh, pnh, &world_params, &why) || !qs::loadSimRunnerParams(nh, pnh, &params, &why)) {
    ROS_FATAL("quad_sim: %s", why.c_str());
    return 1;
  }
  qs::SimRunner sim(world_params, params);
  qs::SimWorld& world = sim.world();
  qs::SimTopics topics(nh, qs::loadSimFrames(pnh), world_params);
  // Lockstep of the whole pipeline: the nodes that close the loop report on /lockstep/ack (lockstep_barrier.h).
  qs::LockstepBarrier barrier(params.lockstep_dead_after, params.lockstep_slack);
  long gripper_commands = 0;
  const auto report_own = [&] {
    qs::LockstepReport own;
    own.node = ctx.name;
    own.consumed["quad/gripper/command"] = static_cast<double>(gripper_commands);
    barrier.report(own);
  };
  report_own();
  std::optional<qs::SimLockstepLink> link;
  if (params.lockstep) link.emplace(nh, params, &barrier, ctx.queue, ctx.ok);
  ros::Subscriber rotor_sub = nh.subscribe<quad_grasp_msgs::RotorCommand>(
      "rotor_cmd", 10,
      [&](const quad_grasp_msgs::RotorCommand::ConstPtr& m) {
        sim.rotorCommand(m->header.stamp.toSec(), Eigen::Vector4d(m->forces[0], m->forces[1], m->forces[2], m->forces[3]));
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::Subscriber gripper_sub = nh.subscribe<quad_grasp_msgs::GripperCommand>(
      "gripper/command", 10, [&](const quad_grasp_msgs::GripperCommand::ConstPtr& m) {
        const bool close = m->command == quad_grasp_msgs::GripperCommand::CLOSE;
        sim.gripperCommand(close);
        ++gripper_commands;
        report_own();
        ROS_INFO("quad_sim: gripper %s at t = %.3f s (error to target %.4f m)", close ? "closing" : "open", world.time(),
                 (world.quad().gripperPosition() - world.targetPosition()).norm());
      });
  ros::ServiceServer target_srv = pnh.advertiseService<quad_grasp_msgs::SetTarget::Request,
                                                       quad_grasp_msgs::SetTarget::Response>(
      "set_target", [&](quad_grasp_msgs::SetTarget::Request& req, quad_grasp_msgs::SetTarget::Response& res) {
        const Eigen::Vector3d p(req.position.x, req.position.y, req.position.z), v(req.velocity.x, req.velocity.y, req.velocity.z);
        bool ok = false;
        res.message = sim.setTarget(req.stamp.toSec(), p, v, &ok);
        if ((res.success = ok)) {
          ROS_INFO("quad_sim: target at (%.3f, %.3f, %.3f) at t = %.3f s, velocity (%.3f, %.3f, %.3f)", p.x(), p.y(), p.z(),
                   req.stamp.toSec(), v.x(), v.y(), v.z());
        }
        return true;
      });

  ros::CallbackQueue* queue = ctx.queue;
  ROS_INFO("quad_sim: hovering at (%.2f, %.2f, %.2f), %.0f Hz physics, real-time factor %.2f%s, seed %u",
           params.initial_position.x(), params.initial_position.y(), params.initial_position.z(), params.physics_rate,
           params.real_time_factor, params.lockstep ? ", lockstep" : "", world_params.seed);
  ctx.setupDone();
  topics.publishClock(0.0);
  if (link) link->waitForParticipants([&] { return rotor_sub.getNumPublishers() > 0 && topics.imuSubscribers() > 0; });
  const ros::WallTime wall_start = ros::WallTime::now();
  const long report_every = static_cast<long>(10 * params.physics_rate);
  for (long k = 1; ctx.ok(); ++k) {
    queue->callAvailable();
    const qs::SimTick tick = sim.step();
    topics.publish(tick, world);
    barrier.setTime(tick.time);
    if (tick.sensors.touchdown_speed) ROS_INFO("quad_sim: touchdown at t = %.3f s, %.3f m/s", tick.time, *tick.sensors.touchdown_speed);
    if (tick.sensors.grasped) {
      ROS_INFO("quad_sim: grasp succeeded at t = %.3f s (max error while closing %.4f m)", tick.time,
               world.gripper().maxPositionErrorWhileClosing());
    }
    if (link) link->holdStep(tick, &sim, &topics);
    if (const std::optional<double> due = sim.wallDue(tick.time)) {
      const ros::WallDuration ahead = wall_start + ros::WallDuration(*due) - ros::WallTime::now();
      if (ahead > ros::WallDuration(0)) ahead.sleep();
    }
    if (tick.done) break;
    if (k % report_every == 0) {
      ROS_INFO("quad_sim: t = %.1f s, real-time factor %.2f, %ld rotor commands, %ld lockstep misses", tick.time,
               tick.time / (ros::WallTime::now() - wall_start).toSec(), sim.rotorCommands(), sim.lockstepMisses());
    }
  }
  const double wall = (ros::WallTime::now() - wall_start).toSec();
  ROS_INFO("quad_sim: stopped at t = %.3f s after %.3f s wall (real-time factor %.2f), %ld lockstep misses", world.time(),
           wall, world.time() / std::max(wall, 1e-9), sim.lockstepMisses());
  return 0;
}

}  // namespace quad_sim_ode
