// onboard_attitude: the vehicle's attitude loop (thesis ch. 9). On every IMU sample: K_omega e_omega,
// gyroscopic cancellation and feed-forward on top of the last base-station command, allocation with
// saturation, RotorCommand stamped like the IMU sample. When commands stop for ~command_timeout it
// levels the vehicle and descends gently, and says so in its log and on `onboard/status`. A command
// with deliver_at set (the radio link emulator in lockstep) is held until the IMU clock reaches it.
#include <quad_grasp_msgs/AttitudeCommand.h>
#include <quad_grasp_msgs/OnboardStatus.h>
#include <quad_grasp_msgs/RotorCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>

#include "quad_grasp_planner/nodes/lockstep_client.h"
#include "quad_grasp_planner/nodes/node_context.h"
#include "quad_grasp_planner/nodes/publish_shared.h"
#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_se3_controller/ros_conversions.h"

namespace qgp = quad_grasp_planner;
namespace qsc = quad_se3_controller;

namespace quad_se3_controller {

int runOnboardAttitude(quad_grasp_planner::NodeContext& ctx) {
  ros::NodeHandle &nh = ctx.nh, &pnh = ctx.pnh;
  qgp::VehicleParams vehicle;
  qsc::ControllerGains gains;
  qsc::OnboardParams params;
  std::string why;
  if (!qgp::loadVehicleParams(nh, &vehicle, &why) || !qsc::loadGains(pnh, &gains, &why) ||
      !qsc::loadOnboardParams(pnh, &params, &why)) {
    ROS_FATAL("onboard_attitude: %s", why.c_str());
    return 1;
  }
  qsc::warnUnknownControllerKeys(pnh, "onboard_attitude");
  qsc::OnboardController controller(vehicle, gains, params);
  ros::Publisher rotor_pub = nh.advertise<quad_grasp_msgs::RotorCommand>("rotor_cmd", 10);
  ros::Publisher status_pub = nh.advertise<quad_grasp_msgs::OnboardStatus>("onboard/status", 10, true);
  quad_grasp_msgs::OnboardStatus status;
  qsc::OnboardInbox inbox(&controller);
  quad_grasp_planner::LockstepClient lockstep(nh, ctx.name);
  ros::Subscriber cmd_sub = nh.subscribe<quad_grasp_msgs::AttitudeCommand>(
      "onboard/attitude_cmd", 10,
      [&](const quad_grasp_msgs::AttitudeCommand::ConstPtr& m) {
        const std::string warning = inbox.received(*m);
        if (!warning.empty()) ROS_WARN_THROTTLE(1.0, "onboard_attitude: %s", warning.c_str());
        lockstep.handled("quad/onboard/attitude_cmd", m->sequence);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  lockstep.consumes("quad/onboard/attitude_cmd", [&] { return cmd_sub.getNumPublishers() > 0; });

  qsc::OnboardMode last_mode = qsc::OnboardMode::kWaiting;
  bool last_landed = false;
  double last_status = -1.0;
  ros::Subscriber imu_sub = nh.subscribe<sensor_msgs::Imu>(
      "imu", 10,
      [&](const sensor_msgs::Imu::ConstPtr& imu) {
        const double now = imu->header.stamp.toSec();
        std::string warning;
        const qsc::OnboardOutput out =
            inbox.imu(now, qgp::toEigen(imu->angular_velocity), qgp::toEigen(imu->linear_acceleration), &warning);
        if (!warning.empty()) ROS_WARN_THROTTLE(1.0, "onboard_attitude: %s", warning.c_str());
        quad_grasp_msgs::RotorCommand cmd;
        cmd.header.stamp = imu->header.stamp;
        cmd.header.frame_id = "quad/base_link";
        for (int i = 0; i < 4; ++i) cmd.forces[i] = out.forces(i);
        qgp::publishShared(rotor_pub, std::move(cmd));
        if (out.landed && !last_landed) ROS_WARN("onboard_attitude: FAILSAFE landed: rotors at their minimum until commands resume");
        if (out.mode != last_mode) {
          if (out.mode == qsc::OnboardMode::kFailsafe) {
            ROS_WARN("onboard_attitude: no command for %.3f s: FAILSAFE, levelling and descending", out.command_age);
          } else {
            ROS_INFO("onboard_attitude: mode %s", qsc::toString(out.mode));
          }
        }
        if (out.mode != last_mode || out.landed != last_landed || now - last_status >= 0.1) {
          status.header.stamp = imu->header.stamp;
          status.mode = static_cast<uint8_t>(out.mode);
          status.command_age = out.command_age;
          status.saturated = out.saturated;
          status.landed = out.landed;
          status.commands = inbox.commands();
          status.commands_lost = inbox.lost();
          qgp::publishShared(status_pub, status);
          last_status = now;
        }
        last_mode = out.mode;
        last_landed = out.landed;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ROS_INFO("onboard_attitude: command timeout %.0f ms, motor lag compensation %.0f ms -> %.0f ms",
           1e3 * params.command_timeout, 1e3 * params.motor_time_constant, 1e3 * params.motor_lead_filter);
  ctx.spin();
  return 0;
}

}  // namespace quad_se3_controller
