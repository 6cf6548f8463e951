// base_station: motion capture -> AttitudeCommand at ~rate (thesis ch. 9). Holds hover where it first
// sees the vehicle until a GraspTrajectory arrives on `trajectory`, tracks it from header.stamp (zero:
// on receipt), holds its final point afterwards, closes the gripper at the start of the GRASP phase
// (opens it instead when already holding: a place). Refuses trajectories with non-finite values or a
// start farther than ~max_start_distance from the vehicle. Publishes `reference` (TrackingReference).
#include <algorithm>
#include <geometry_msgs/PoseStamped.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/GripperState.h>
#include <quad_grasp_msgs/TrackingReference.h>
#include <quad_grasp_msgs/TrajectoryPoint.h>
#include <ros/ros.h>

#include <optional>

#include "quad_grasp_planner/ros_conversions.h"
#include "quad_se3_controller/ros_conversions.h"

namespace qgp = quad_grasp_planner;
namespace qsc = quad_se3_controller;

int main(int argc, char** argv) {
  ros::init(argc, argv, "base_station");
  ros::NodeHandle nh, pnh("~");
  qgp::VehicleParams vehicle;
  qsc::ControllerGains gains;
  std::string why;
  if (!qgp::loadVehicleParams(nh, &vehicle, &why) || !qsc::loadGains(pnh, &gains, &why)) {
    ROS_FATAL("base_station: %s", why.c_str());
    return 1;
  }
  double rate = 100.0, alpha = 0.3, beta = 0.03, max_start_distance = 0.5;
  double mocap_timeout = 0.1, reference_lead = 0.0;
  pnh.param("rate", rate, rate);
  pnh.param("velocity_filter_alpha", alpha, alpha);
  pnh.param("velocity_filter_beta", beta, beta);
  pnh.param("max_start_distance", max_start_distance, max_start_distance);
  pnh.param("mocap_timeout", mocap_timeout, mocap_timeout);
  pnh.param("reference_lead", reference_lead, reference_lead);
  double payload_mass = 0.0, closure_gain_scale = 1.0;
  pnh.param("payload_mass", payload_mass, payload_mass);
  pnh.param("closure_gain_scale", closure_gain_scale, closure_gain_scale);
  double closure_soft_lead = 0.0;
  pnh.param("closure_soft_lead", closure_soft_lead, closure_soft_lead);
  double snap_smoothing = 0.0;
  pnh.param("snap_smoothing", snap_smoothing, snap_smoothing);
  if (!(rate > 0) || !(alpha > 0 && alpha <= 1) || !(beta > 0 && beta < 2)) {
    ROS_FATAL("base_station: need ~rate > 0, ~velocity_filter_alpha in (0, 1], ~velocity_filter_beta in (0, 2)");
    return 1;
  }

  qsc::BaseStationController controller(vehicle, gains);
  // The state is predicted to the instant the command takes effect (now + the link's mean delay), the
  // same instant the reference is evaluated at. Pose stamps must be capture instants (the simulator's are).
  qsc::VelocityEstimator estimator(alpha, beta);
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  double last_mocap_arrival = -1.0;
  std::optional<qgp::FlatOutput> hold;
  qsc::ReferenceTrajectory trajectory;
  double trajectory_start = 0.0, grasp_time = 0.0, grasp_duration = 0.0;
  bool grasp_pending = false, holding = false;
  uint32_t sequence = 0;
  double last_thrust = vehicle.mass * vehicle.gravity;

  ros::Publisher cmd_pub = nh.advertise<quad_grasp_msgs::AttitudeCommand>("attitude_cmd", 10);
  ros::Publisher ref_pub = nh.advertise<quad_grasp_msgs::TrackingReference>("reference", 10);
  ros::Publisher gripper_pub = nh.advertise<quad_grasp_msgs::GripperCommand>("gripper/command", 10, true);

  ros::Subscriber mocap_sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "mocap/pose", 20,
      [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        const Eigen::Vector3d p(m->pose.position.x, m->pose.position.y, m->pose.position.z);
        const Eigen::Quaterniond q(m->pose.orientation.w, m->pose.orientation.x, m->pose.orientation.y,
                                   m->pose.orientation.z);
        if (!p.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5) return;
        // Known acceleration: the last commanded thrust along the measured z_B, minus gravity.
        const Eigen::Vector3d a = (last_thrust / vehicle.mass) * (q.normalized() * Eigen::Vector3d::UnitZ()) -
                                  vehicle.gravity * Eigen::Vector3d::UnitZ();
        estimator.update(m->header.stamp.toSec(), p, estimator.initialised() ? a : Eigen::Vector3d::Zero());
        attitude = q.normalized();
        last_mocap_arrival = ros::Time::now().toSec();
        if (!hold) {
          double yaw = 0.0;
          qgp::flatYawFromRotation(attitude.toRotationMatrix(), &yaw);
          hold = qsc::ReferenceTrajectory::hold(p, yaw);
          ROS_INFO("base_station: first mocap pose, holding (%.3f, %.3f, %.3f) yaw %.3f", p.x(), p.y(), p.z(), yaw);
        }
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::Subscriber gripper_sub = nh.subscribe<quad_grasp_msgs::GripperState>(
      "gripper/state", 10, [&](const quad_grasp_msgs::GripperState::ConstPtr& m) {
        if (m->holding != holding) {
          controller.setPayload(m->holding ? payload_mass : 0.0);
          ROS_INFO("base_station: gripper %s, payload model %.3f kg", m->holding ? "holding" : "released",
                   controller.payloadMass());
        }
        holding = m->holding;
      });

  const auto sendGripper = [&](uint8_t command) {
    quad_grasp_msgs::GripperCommand g;
    g.header.stamp = ros::Time::now();
    g.command = command;
    gripper_pub.publish(g);
  };
  ros::Timer grasp_timer;
  ros::Subscriber traj_sub = nh.subscribe<quad_grasp_msgs::GraspTrajectory>(
      "trajectory", 1, [&](const quad_grasp_msgs::GraspTrajectory::ConstPtr& m) {
        qsc::ReferenceTrajectory candidate;
        std::string problem = qsc::fromMsg(*m, &candidate);
        if (problem.empty() && estimator.initialised()) {
          const double distance = (candidate.front().flat.position - estimator.position()).norm();
          if (distance > max_start_distance) {
            problem = "it starts " + std::to_string(distance) + " m from the vehicle (limit " +
                      std::to_string(max_start_distance) + " m)";
          }
        } else if (problem.empty()) {
          problem = "no motion-capture pose yet";
        }
        if (!problem.empty()) {
          ROS_ERROR("base_station: refusing trajectory: %s", problem.c_str());
          return;
        }
        trajectory = candidate;
        trajectory_start = m->header.stamp.isZero() ? ros::Time::now().toSec() : m->header.stamp.toSec();
        grasp_time = m->grasp_time;
        grasp_duration = m->grasp_duration;
        grasp_pending = m->grasp_duration > 0.0;
        // The gripper command goes out at the grasp instant (sim time), not at the next control tick.
        const double delay = trajectory_start + grasp_time - ros::Time::now().toSec();
        grasp_timer = nh.createTimer(
            ros::Duration(std::max(1e-4, delay)),
            [&](const ros::TimerEvent&) {
              if (!grasp_pending) return;
              grasp_pending = false;
              sendGripper(holding ? quad_grasp_msgs::GripperCommand::OPEN : quad_grasp_msgs::GripperCommand::CLOSE);
              ROS_INFO("base_station: %s the gripper at t = %.3f s", holding ? "opening" : "closing",
                       ros::Time::now().toSec() - trajectory_start);
            },
            true);
        ROS_INFO("base_station: tracking a %.3f s trajectory (%zu points) from t = %.3f s, grasp at +%.3f s",
                 m->duration, m->points.size(), trajectory_start, grasp_time);
      });

  double last_update = -1.0;
  bool warned_stale = false;
  ros::Timer timer = nh.createTimer(ros::Duration(1.0 / rate), [&](const ros::TimerEvent&) {
    const double now = ros::Time::now().toSec();
    if (!estimator.initialised() || !hold) return;
    if (now - last_mocap_arrival > mocap_timeout) {
      // No fresh pose: stop commanding so that the onboard failsafe takes over.
      if (!warned_stale) ROS_WARN("base_station: no motion capture for %.3f s: not commanding", now - last_mocap_arrival);
      warned_stale = true;
      return;
    }
    warned_stale = false;
    bool active = false;
    int phase = 0;
    qgp::FlatOutput ref = *hold;
    double t_rel = 0.0;
    if (!trajectory.empty()) {
      t_rel = now - trajectory_start + reference_lead;
      ref = trajectory.atSmoothed(t_rel, snap_smoothing, &active, &phase);  // before its start: its first point, held
    }
    // Softer position loop around the closure (see BaseStationController::setPositionGainScale), reached
    // by a smooth ramp over closure_soft_lead before t_g: a step in the feedback would tilt the vehicle,
    // and swing the gripper, just as the closure starts.
    double gain_scale = 1.0;
    if (active && grasp_duration > 0.0 && t_rel <= grasp_time + grasp_duration) {
      const double s = closure_soft_lead > 0.0
                           ? std::clamp((t_rel - grasp_time + closure_soft_lead) / closure_soft_lead, 0.0, 1.0)
                           : (t_rel >= grasp_time ? 1.0 : 0.0);
      gain_scale = 1.0 + (closure_gain_scale - 1.0) * s * s * (3.0 - 2.0 * s);
    }
    controller.setPositionGainScale(gain_scale);
    qsc::MocapState state;
    state.position = estimator.positionAt(now + reference_lead);
    state.velocity = estimator.velocityAt(now + reference_lead);
    state.R_W_B = attitude.toRotationMatrix();
    qsc::TrackingErrors errors;
    const qsc::AttitudeCommand cmd =
        controller.update(state, ref, last_update > 0.0 ? now - last_update : 0.0, &errors);
    last_update = now;
    last_thrust = cmd.thrust;
    quad_grasp_msgs::AttitudeCommand msg = qsc::toMsg(cmd, attitude);
    msg.header.stamp = ros::Time(estimator.stamp());  // the motion-capture measurement it is computed from
    msg.header.frame_id = "quad/base_link";
    msg.sequence = sequence++;
    cmd_pub.publish(msg);

    quad_grasp_msgs::TrackingReference r;
    r.header.stamp = ros::Time(now);
    r.header.frame_id = "world";
    r.active = active;
    qgp::TrajectorySample sample;
    sample.time = t_rel;
    sample.flat = ref;
    sample.phase = static_cast<qgp::Phase>(phase);
    r.point = qgp::toMsg(sample);
    r.position_error = qgp::toVector3Msg(errors.position);
    r.velocity_error = qgp::toVector3Msg(errors.velocity);
    r.attitude_error = qgp::toVector3Msg(errors.attitude);
    ref_pub.publish(r);
  });
  ROS_INFO("base_station: %.0f Hz, state and reference predicted %.1f ms ahead of now, waiting for motion capture",
           rate, 1e3 * reference_lead);
  ros::spin();
  return 0;
}
