// quad_sim: the physical truth of the lab (DESIGN.md section 3), a thin adapter of SimRunner (sim_runner.h:
// stepping, what each step publishes, lockstep bookkeeping, pacing). Publishes /clock and every sensor and
// ground-truth topic, takes rotor and gripper commands, offers ~set_target. Parameters (README, "Parameters";
// unknown ones are warned about): the vehicle map (vehicle.yaml), SimRunnerParams and SimWorldParams.
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/LockstepAck.h>
#include <quad_grasp_msgs/RotorCommand.h>
#include <quad_grasp_msgs/SetTarget.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <vector>

#include "quad_sim_ode/lockstep_barrier.h"
#include "quad_sim_ode/ros_conversions.h"
#include "quad_sim_ode/sim_runner.h"
#include "sim_topics.h"

namespace qs = quad_sim_ode;

int main(int argc, char** argv) {
  // The clock source is not a sim-time client of itself: with /use_sim_time set, roscpp would subscribe
  // this node to the /clock it publishes and wake a thread for every tick. Remapping the parameter's
  // name for this node alone keeps it on wall time (it stamps everything with the simulation's time).
  std::string own_clock = "/use_sim_time:=/quad_sim_clock_source_runs_on_wall_time";
  std::vector<char*> args(argv, argv + argc);
  args.push_back(own_clock.data());
  int args_count = static_cast<int>(args.size());
  ros::init(args_count, args.data(), "quad_sim");
  ros::NodeHandle nh, pnh("~");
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
    own.node = ros::this_node::getName();
    own.consumed["quad/gripper/command"] = static_cast<double>(gripper_commands);
    barrier.report(own);
  };
  report_own();
  ros::Subscriber ack_sub;
  // The instants the reporters asked for, on a topic of their own: /clock's connections are roscpp's
  // own, without TCP_NODELAY, and Nagle's algorithm holds such small messages for tens of milliseconds.
  ros::Publisher instant_pub;
  const auto publishInstant = [&](double t) {
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(t);
    instant_pub.publish(c);
  };
  if (params.lockstep) {
    instant_pub = nh.advertise<rosgraph_msgs::Clock>("/lockstep/clock", 10);
    ack_sub = nh.subscribe<quad_grasp_msgs::LockstepAck>(
        "/lockstep/ack", 2000,
        [&](const quad_grasp_msgs::LockstepAck::ConstPtr& m) {
          barrier.report(qs::fromMsg(*m));
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }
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

  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  ROS_INFO("quad_sim: hovering at (%.2f, %.2f, %.2f), %.0f Hz physics, real-time factor %.2f%s, seed %u",
           params.initial_position.x(), params.initial_position.y(), params.initial_position.z(), params.physics_rate,
           params.real_time_factor, params.lockstep ? ", lockstep" : "", world_params.seed);
  topics.publishClock(0.0);
  if (params.lockstep) {
    // Lockstep needs its partner: start stepping once a rotor-command publisher and an IMU subscriber
    // are connected, rather than spending a bounded wait on every IMU sample before they are.
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
    while (ros::ok() && (rotor_sub.getNumPublishers() == 0 || topics.imuSubscribers() == 0) &&
           ros::WallTime::now() < give_up) {
      queue->callAvailable(ros::WallDuration(0.01));
    }
    if (rotor_sub.getNumPublishers() == 0) ROS_WARN("quad_sim: lockstep: no rotor-command publisher after 30 s; stepping anyway");
    // ... and once every node expected to hold it has reported (the mission, for one, holds t = 0 until
    // it is ready, so that it plans at the same sim instants in every run).
    const auto missing = [&] { return barrier.missing(params.lockstep_participants); };
    while (ros::ok() && !missing().empty() && ros::WallTime::now() < give_up) {
      publishInstant(0.0);  // every node answers an instant
      queue->callAvailable(ros::WallDuration(0.01));
    }
    if (!missing().empty()) ROS_WARN("quad_sim: lockstep: no report from %s after 30 s; stepping without", missing().c_str());
  }
  const ros::WallTime wall_start = ros::WallTime::now();
  const long report_every = static_cast<long>(10 * params.physics_rate);
  for (long k = 1; ros::ok(); ++k) {
    queue->callAvailable();
    const qs::SimTick tick = sim.step();
    topics.publish(tick, world);
    barrier.setTime(tick.time);
    if (params.lockstep && barrier.instantReached(tick.time)) publishInstant(tick.time);
    if (params.lockstep) sim.reportProductions(tick, &barrier);
    if (tick.sensors.touchdown_speed) ROS_INFO("quad_sim: touchdown at t = %.3f s, %.3f m/s", tick.time, *tick.sensors.touchdown_speed);
    if (tick.sensors.grasped) {
      ROS_INFO("quad_sim: grasp succeeded at t = %.3f s (max error while closing %.4f m)", tick.time,
               world.gripper().maxPositionErrorWhileClosing());
    }
    // Lockstep: the rotor command that answers this step's IMU sample must arrive before going on.
    if (sim.awaitsAnswer(tick)) {
      const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(params.lockstep_timeout);
      while (!sim.answered(*tick.lockstep_wait_for) && ros::ok()) {
        if (ros::WallTime::now() > give_up) {
          sim.lockstepMissed();
          ROS_WARN("quad_sim: lockstep: no rotor command for the IMU sample at t = %.3f s within %.3f s wall: "
                   "stepping without until one comes", *tick.lockstep_wait_for, params.lockstep_timeout);
          break;
        }
        queue->callAvailable(ros::WallDuration(0.0002));
      }
    }
    // Lockstep: every node that closes the loop has done what this instant asks of it.
    if (params.lockstep) {
      ros::WallTime since = ros::WallTime::now(), clock_again = since;
      for (std::string who; !(who = barrier.blocking(tick.time, tick.time + sim.dt(), ros::WallTime::now().toSec())).empty() && ros::ok();) {
        queue->callAvailable(ros::WallDuration(0.0002));
        const ros::WallTime wall = ros::WallTime::now();
        if (wall - clock_again > ros::WallDuration(0.02)) {
          publishInstant(tick.time);  // for a node that joined after this instant was published
          topics.publishClock(tick.time);  // and for one that waits for ROS time to move
          clock_again = wall;
        }
        if (wall - since > ros::WallDuration(1.0)) {
          ROS_WARN("quad_sim: lockstep: t = %.3f s, waiting for %s", tick.time, who.c_str());
          since = wall;
        }
      }
      for (const std::string& name : barrier.newlyDead()) {
        ROS_WARN("quad_sim: lockstep: %s owed an answer for %.1f s wall: stepping without it until it reports again",
                 name.c_str(), params.lockstep_dead_after);
      }
    }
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
