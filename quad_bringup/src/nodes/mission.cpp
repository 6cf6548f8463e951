// mission: flies a scenario end to end (DESIGN.md section 3). Loads the scenario, waits for the
// simulator, the planner and the controller, then for each grasp: calls /plan_grasp, places the target
// so that it reaches the meeting point at the planned grasp instant (the carrier agrees), sends the
// trajectory, waits for it to be flown, measures it on ground truth, publishes a MissionResult and prints
// one summary line. Records the bag itself (every topic of the contract plus the plans). Exits 0 only
// when every grasp succeeded. Parameters: ~scenario_file, ~bag ("" = none), ~start_delay [s],
// ~settle_time [s], ~wait_timeout [wall s].
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/AttitudeCommand.h>
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/GripperState.h>
#include <quad_grasp_msgs/MissionResult.h>
#include <quad_grasp_msgs/OnboardStatus.h>
#include <quad_grasp_msgs/PlanGrasp.h>
#include <quad_grasp_msgs/RotorCommand.h>
#include <quad_grasp_msgs/SetTarget.h>
#include <quad_grasp_msgs/TrackingReference.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdio>
#include <memory>
#include <mutex>

#include "quad_bringup/bag_recorder.h"
#include "quad_bringup/grasp_metrics.h"
#include "quad_bringup/rviz_markers.h"
#include "quad_grasp_planner/ros_conversions.h"
#include "quad_grasp_planner/scenario_io.h"
#include "quad_se3_controller/ros_conversions.h"

namespace qgp = quad_grasp_planner;
namespace qsc = quad_se3_controller;

namespace {

struct Truth {
  std::mutex mutex;
  std::vector<quad_bringup::TimedPoint> body;
  std::vector<Eigen::Quaterniond> attitude;
  std::vector<std::pair<double, bool>> rotor_at_limit;  // (stamp, a commanded force at F_min or F_max)
  bool holding = false;
  bool have_odom = false;
  bool controller_ready = false;
};

bool waitFor(const std::function<bool()>& condition, double wall_timeout, const char* what) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_timeout);
  while (ros::ok() && !condition()) {
    if (ros::WallTime::now() > give_up) {
      ROS_ERROR("mission: gave up waiting for %s after %.0f s", what, wall_timeout);
      return false;
    }
    ros::WallDuration(0.01).sleep();
  }
  return ros::ok();
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "mission");
  ros::NodeHandle nh, pnh("~");
  std::string scenario_file, bag_path, why;
  double start_delay = 0.5, settle_time = 2.0, wait_timeout = 60.0, payload_mass = 0.0;
  pnh.param("scenario_file", scenario_file, scenario_file);
  pnh.param("bag", bag_path, bag_path);
  pnh.param("start_delay", start_delay, start_delay);
  pnh.param("settle_time", settle_time, settle_time);
  pnh.param("wait_timeout", wait_timeout, wait_timeout);
  // The controller's payload model: picks are planned to depart with it, places to arrive with it.
  // ~payload_mass when set, else the base station's own parameter (one source: controller.yaml).
  std::string controller_ns = "/quad/base_station";
  pnh.param("controller_ns", controller_ns, controller_ns);
  if (!pnh.getParam("payload_mass", payload_mass)) nh.param(controller_ns + "/payload_mass", payload_mass, payload_mass);
  std::vector<qgp::ScenarioGrasp> grasps;
  qgp::VehicleParams vehicle;
  if (!qgp::loadScenarioYaml(scenario_file, &grasps, &why) || !qgp::loadVehicleParams(nh, &vehicle, &why)) {
    ROS_FATAL("mission: %s", why.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();

  quad_bringup::BagRecorder bag(bag_path);
  Truth truth;
  const Eigen::Vector3d r_g_b = vehicle.gripperOffsetBody();
  bag.record<nav_msgs::Odometry>(nh, "/quad/ground_truth/odom", [&](const nav_msgs::Odometry& m) {
    std::lock_guard<std::mutex> lock(truth.mutex);
    const auto& p = m.pose.pose.position;
    const auto& o = m.pose.pose.orientation;
    truth.body.push_back({m.header.stamp.toSec(), Eigen::Vector3d(p.x, p.y, p.z)});
    truth.attitude.push_back(Eigen::Quaterniond(o.w, o.x, o.y, o.z));
    truth.have_odom = true;
  });
  bag.record<nav_msgs::Odometry>(nh, "/target/odom");
  bag.record<quad_grasp_msgs::GripperState>(nh, "/quad/gripper/state", [&](const quad_grasp_msgs::GripperState& m) {
    std::lock_guard<std::mutex> lock(truth.mutex);
    truth.holding = m.holding;
  });
  bag.record<quad_grasp_msgs::TrackingReference>(nh, "/quad/reference", [&](const quad_grasp_msgs::TrackingReference&) {
    truth.controller_ready = true;
  });
  bag.record<geometry_msgs::PoseStamped>(nh, "/quad/mocap/pose");
  bag.record<sensor_msgs::Imu>(nh, "/quad/imu");
  bag.record<quad_grasp_msgs::AttitudeCommand>(nh, "/quad/attitude_cmd");
  bag.record<quad_grasp_msgs::AttitudeCommand>(nh, "/quad/onboard/attitude_cmd");
  bag.record<quad_grasp_msgs::RotorCommand>(nh, "/quad/rotor_cmd", [&](const quad_grasp_msgs::RotorCommand& m) {
    bool at_limit = false;
    for (double f : m.forces) {
      at_limit = at_limit || f <= vehicle.min_rotor_force + 1e-6 || f >= vehicle.max_rotor_force - 1e-6;
    }
    std::lock_guard<std::mutex> lock(truth.mutex);
    truth.rotor_at_limit.emplace_back(m.header.stamp.toSec(), at_limit);
  });
  bag.record<quad_grasp_msgs::GripperCommand>(nh, "/quad/gripper/command");
  bag.record<quad_grasp_msgs::OnboardStatus>(nh, "/quad/onboard/status");
  bag.record<quad_grasp_msgs::GraspTrajectory>(nh, "/quad/trajectory");
  bag.record<tf2_msgs::TFMessage>(nh, "/tf");
  bag.record<tf2_msgs::TFMessage>(nh, "/tf_static");

  ros::Publisher traj_pub = nh.advertise<quad_grasp_msgs::GraspTrajectory>("/quad/trajectory", 1, true);
  ros::Publisher result_pub = nh.advertise<quad_grasp_msgs::MissionResult>("/mission/result", 10, true);
  ros::Publisher marker_pub = nh.advertise<visualization_msgs::MarkerArray>("/mission/markers", 10, true);
  ros::Publisher flown_pub = nh.advertise<nav_msgs::Path>("/mission/flown_path", 1, true);
  ros::Publisher flown_gripper_pub = nh.advertise<nav_msgs::Path>("/mission/flown_gripper_path", 1, true);
  // RViz: the vehicle and target models (frame-locked to tf) and, below, every plan so far, in one
  // latched array (a latched topic keeps only its last message).
  visualization_msgs::MarkerArray markers = quad_bringup::vehicleMarkers(vehicle, "quad/base_link", "target");
  const auto publishMarkers = [&] {
    marker_pub.publish(markers);
    bag.writeLatched("/mission/markers", ros::Time::now(), markers);
  };
  // The flown paths of body and gripper (ground truth), 5 Hz of sim time, 20 Hz samples.
  ros::Timer flown_timer = nh.createTimer(ros::Duration(0.2), [&](const ros::TimerEvent&) {
    std::vector<quad_bringup::TimedPoint> body, gripper;
    {
      std::lock_guard<std::mutex> lock(truth.mutex);
      body = truth.body;
      for (size_t k = 0; k < truth.body.size(); ++k) {
        gripper.push_back({truth.body[k].t, truth.body[k].value + truth.attitude[k] * r_g_b});
      }
    }
    if (body.empty()) return;
    const nav_msgs::Path flown = quad_bringup::pathMsg(body, 0.05, "world");
    const nav_msgs::Path flown_gripper = quad_bringup::pathMsg(gripper, 0.05, "world");
    flown_pub.publish(flown);
    flown_gripper_pub.publish(flown_gripper);
    bag.writeLatched("/mission/flown_path", ros::Time::now(), flown);
    bag.writeLatched("/mission/flown_gripper_path", ros::Time::now(), flown_gripper);
  });
  ros::ServiceClient planner = nh.serviceClient<quad_grasp_msgs::PlanGrasp>("/plan_grasp");
  ros::ServiceClient set_target = nh.serviceClient<quad_grasp_msgs::SetTarget>("/quad/sim/set_target");

  if (!waitFor([] { return ros::Time::isValid() && !ros::Time::now().isZero(); }, wait_timeout, "/clock") ||
      !waitFor([&] { return planner.exists(); }, wait_timeout, "/plan_grasp") ||
      !waitFor([&] { return set_target.exists(); }, wait_timeout, "/quad/sim/set_target") ||
      !waitFor([&] { return truth.have_odom && truth.controller_ready; }, wait_timeout, "the simulator and controller")) {
    return 1;
  }
  ROS_INFO("mission: %zu grasp(s) from %s, payload %.3f kg%s%s", grasps.size(), scenario_file.c_str(), payload_mass,
           bag_path.empty() ? "" : ", recording ", bag_path.c_str());
  publishMarkers();

  bool all_ok = true;
  qgp::FlatBoundary previous_final;
  for (size_t i = 0; i < grasps.size() && ros::ok(); ++i) {
    qgp::ScenarioGrasp& g = grasps[i];
    qgp::setPayload(payload_mass, &g);
    quad_grasp_msgs::PlanGrasp srv;
    auto& req = srv.request;
    req.initial = qgp::toFlatStateMsg(g.chained ? previous_final : g.request.initial);
    req.final = qgp::toFlatStateMsg(g.request.final);
    req.target_position = qgp::toPointMsg(g.request.target_position);
    req.target_velocity = qgp::toVector3Msg(g.request.target_velocity);
    req.closure_class = g.request.closure_class;
    req.mode = g.request.mode;
    req.guess = qgp::toMsg(g.request.guess);
    req.min_grasp_duration = g.request.min_grasp_duration;
    req.sample_period = g.request.sample_period;
    req.approach_payload_mass = g.request.approach_payload_mass;
    req.depart_payload_mass = g.request.depart_payload_mass;
    quad_grasp_msgs::MissionResult result;
    result.grasp = i + 1;
    result.grasps = grasps.size();
    result.place = g.place;
    if (!planner.call(srv) || !srv.response.success) {
      result.message = "planning failed: " + (srv.response.message.empty() ? "service call failed" : srv.response.message);
      result.header.stamp = ros::Time::now();
      result_pub.publish(result);
      std::printf("grasp %zu/%zu [%s]: FAILED: %s\n", i + 1, grasps.size(), g.place ? "place" : "pick",
                  result.message.c_str());
      all_ok = false;
      break;
    }
    bag.writeLatched("/mission/plan", ros::Time::now(), srv.response);
    const auto plan_markers = quad_bringup::planMarkers(srv.response, static_cast<int>(i), vehicle.gripper_radius);
    markers.markers.insert(markers.markers.end(), plan_markers.markers.begin(), plan_markers.markers.end());
    publishMarkers();
    quad_grasp_msgs::GraspTrajectory traj = srv.response.trajectory;
    const double t0 = ros::Time::now().toSec() + start_delay;
    traj.header.stamp = ros::Time(t0);
    const double t_g = traj.grasp_time, t_end = t_g + traj.grasp_duration;
    if (!g.place) {
      quad_grasp_msgs::SetTarget st;
      st.request.stamp = ros::Time(t0 + t_g);
      st.request.position = req.target_position;
      st.request.velocity = req.target_velocity;
      if (!set_target.call(st) || !st.response.success) ROS_WARN("mission: could not place the target");
    }
    traj_pub.publish(traj);
    const double done_at = t0 + traj.duration + settle_time;
    if (!waitFor([&] { return ros::Time::now().toSec() >= done_at; }, wait_timeout + traj.duration, "the maneuver")) {
      return 1;
    }
    // Measure on ground truth.
    qsc::ReferenceTrajectory planned;
    qsc::fromMsg(traj, &planned);
    std::vector<quad_bringup::TimedPoint> gripper, body, target;
    // The meeting point moves as planned (the carrier agrees): compare with the planned target.
    for (const auto& p : traj.points) {
      target.push_back({t0 + p.time_from_start.toSec(), qgp::toEigen(p.target_position)});
    }
    {
      std::lock_guard<std::mutex> lock(truth.mutex);
      for (size_t k = 0; k < truth.body.size(); ++k) {
        gripper.push_back({truth.body[k].t, truth.body[k].value + truth.attitude[k] * r_g_b});
      }
      body = truth.body;
      result.holding = truth.holding;
      // Each command holds until the next one.
      const auto& r = truth.rotor_at_limit;
      for (size_t k = 0; k + 1 < r.size(); ++k) {
        if (r[k].second && r[k].first >= t0 && r[k].first <= t0 + traj.duration) {
          result.saturated_time += r[k + 1].first - r[k].first;
        }
      }
    }
    result.max_closure_error = quad_bringup::maxErrorInWindow(gripper, target, t0 + t_g, t0 + t_end);
    std::vector<Eigen::Vector3d> flown, reference;
    Eigen::Vector3d final_position = body.back().value;
    for (const auto& p : body) {
      if (p.t < t0 || p.t > t0 + traj.duration) continue;
      flown.push_back(p.value);
      reference.push_back(planned.at(p.t - t0).position);
    }
    result.rms_tracking_error = quad_bringup::rmsError(flown, reference);
    result.final_hover_error = (final_position - g.request.final.position).norm();
    result.total_time = traj.duration;
    result.planning_time = srv.response.planning_time;
    result.success = g.place ? !result.holding : result.holding;
    char line[512];
    std::snprintf(line, sizeof(line),
                  "grasp %zu/%zu [%s]: %s (%s), max closure error %.1f mm, RMS tracking %.1f mm, final hover error "
                  "%.1f mm, rotors at a limit %.3f s, total %.3f s (t_g %.3f s, %s closure), planning %.1f ms",
                  i + 1, grasps.size(), g.place ? "place" : "pick", result.success ? "SUCCESS" : "FAILED",
                  result.holding ? "holding" : "not holding", 1e3 * result.max_closure_error,
                  1e3 * result.rms_tracking_error, 1e3 * result.final_hover_error, result.saturated_time,
                  traj.duration, t_g,
                  srv.response.closure.closure_class.c_str(), 1e3 * result.planning_time);
    result.message = line;
    result.header.stamp = ros::Time::now();
    result_pub.publish(result);
    bag.writeLatched("/mission/result", ros::Time::now(), result);
    std::printf("%s\n", line);
    std::fflush(stdout);
    all_ok = all_ok && result.success;
    previous_final = g.request.final;
  }
  flown_timer.stop();
  bag.close();
  if (!bag_path.empty()) std::printf("mission: bag written to %s\n", bag_path.c_str());
  std::printf("mission: %s\n", all_ok ? "all grasps succeeded" : "FAILED");
  std::fflush(stdout);
  ros::Duration(0.2).sleep();  // let the latched result reach late subscribers
  ros::shutdown();
  return all_ok ? 0 : 1;
}
