#include "quad_bringup/rviz_markers.h"

#include <Eigen/Geometry>
#include <cmath>

#include "quad_grasp_planner/ros_conversions.h"

namespace quad_bringup {
namespace {

using quad_grasp_planner::toPointMsg;

visualization_msgs::Marker marker(const std::string& frame, const std::string& ns, int id, int type, float r,
                                  float g, float b, float a = 1.0f) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = a;
  return m;
}

}  // namespace

visualization_msgs::MarkerArray planMarkers(const quad_grasp_msgs::PlanGrasp::Response& plan, int grasp,
                                            double gripper_radius) {
  using visualization_msgs::Marker;
  const auto line = [&](int id, const std::string& ns, float r, float g, float b, double width) {
    Marker m = marker("world", ns, 10 * grasp + id, Marker::LINE_STRIP, r, g, b);
    m.scale.x = width;
    return m;
  };
  Marker path = line(0, "planned_path", 0.1, 0.4, 1.0, 0.03);
  Marker arc = line(1, "closure_arc", 1.0, 0.5, 0.0, 0.05);
  Marker target_path = line(2, "target_path", 0.8, 0.1, 0.1, 0.02);
  bool have_meeting = false;
  geometry_msgs::Point meeting;
  for (const auto& p : plan.trajectory.points) {
    path.points.push_back(p.position);
    target_path.points.push_back(p.target_position);
    if (p.phase == quad_grasp_msgs::TrajectoryPoint::PHASE_GRASP) {
      arc.points.push_back(p.gripper_position);
      if (!have_meeting) meeting = p.target_position;
      have_meeting = true;
    }
  }
  // The circle the body describes about the target (thesis 6.1 / 6.2), at t_g.
  Marker circle = line(3, "closure_circle", 0.2, 0.9, 0.2, 0.015);
  const auto& c = plan.closure;
  const double rho = gripper_radius;
  for (int k = 0; k <= 72; ++k) {
    const double a = 2.0 * M_PI * k / 72.0;
    Eigen::Vector3d r;
    if (c.closure_class == "horizontal") {
      r = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(rho * std::sin(c.xi), 0.0, rho * std::cos(c.xi));
    } else {
      r = Eigen::AngleAxisd(c.zeta, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(rho * std::sin(a), 0.0, rho * std::cos(a));
    }
    circle.points.push_back(toPointMsg(Eigen::Vector3d(meeting.x, meeting.y, meeting.z) + r));
  }
  Marker sphere = marker("world", "meeting_point", 10 * grasp + 4, Marker::SPHERE, 1.0, 0.0, 0.0, 0.8);
  sphere.pose.position = meeting;
  sphere.scale.x = sphere.scale.y = sphere.scale.z = 0.15;
  visualization_msgs::MarkerArray out;
  out.markers = {path, arc, target_path, circle, sphere};
  return out;
}

visualization_msgs::MarkerArray vehicleMarkers(const quad_grasp_planner::VehicleParams& vehicle,
                                               const std::string& body_frame, const std::string& target_frame) {
  using visualization_msgs::Marker;
  visualization_msgs::MarkerArray out;
  const double l = vehicle.arm_length;
  const auto add = [&](Marker m) {
    m.frame_locked = true;
    out.markers.push_back(m);
  };
  Marker body = marker(body_frame, "vehicle", 0, Marker::CUBE, 0.25, 0.25, 0.3);
  body.scale.x = body.scale.y = 0.12;
  body.scale.z = 0.05;
  add(body);
  Marker arms = marker(body_frame, "vehicle", 1, Marker::LINE_LIST, 0.15, 0.15, 0.15);
  arms.scale.x = 0.025;
  for (const Eigen::Vector3d& tip : {Eigen::Vector3d(l, 0, 0), Eigen::Vector3d(0, l, 0)}) {
    arms.points.push_back(toPointMsg(tip));
    arms.points.push_back(toPointMsg(-tip));
  }
  add(arms);
  // Rotor i at +x, +y, -x, -y (DESIGN.md section 2); rotor 1 (front) in red.
  const Eigen::Vector3d rotors[4] = {{l, 0, 0.02}, {0, l, 0.02}, {-l, 0, 0.02}, {0, -l, 0.02}};
  for (int i = 0; i < 4; ++i) {
    Marker disc = marker(body_frame, "vehicle", 2 + i, Marker::CYLINDER, i == 0 ? 0.9 : 0.6, i == 0 ? 0.2 : 0.6,
                         i == 0 ? 0.2 : 0.65, 0.6);
    disc.pose.position = toPointMsg(rotors[i]);
    disc.scale.x = disc.scale.y = 0.22;
    disc.scale.z = 0.01;
    add(disc);
  }
  // The rigid gripper arm from the body origin to the gripper centre B r_G, and the gripper itself.
  const Eigen::Vector3d r_g = vehicle.gripperOffsetBody();
  Marker arm = marker(body_frame, "gripper", 0, Marker::LINE_LIST, 0.85, 0.75, 0.2);
  arm.scale.x = 0.02;
  arm.points = {toPointMsg(Eigen::Vector3d::Zero()), toPointMsg(r_g)};
  add(arm);
  Marker claw = marker(body_frame, "gripper", 1, Marker::SPHERE, 0.95, 0.8, 0.1);
  claw.pose.position = toPointMsg(r_g);
  claw.scale.x = claw.scale.y = claw.scale.z = 0.07;
  add(claw);
  Marker object = marker(target_frame, "target", 0, Marker::CUBE, 0.9, 0.3, 0.1);
  object.scale.x = object.scale.y = object.scale.z = 0.08;
  add(object);
  return out;
}

nav_msgs::Path pathMsg(const std::vector<TimedPoint>& samples, double spacing, const std::string& frame) {
  nav_msgs::Path path;
  path.header.frame_id = frame;
  double last = -1e300;
  for (size_t k = 0; k < samples.size(); ++k) {
    if (samples[k].t - last < spacing && k + 1 != samples.size()) continue;
    last = samples[k].t;
    geometry_msgs::PoseStamped pose;
    pose.header.frame_id = frame;
    pose.header.stamp.fromSec(samples[k].t);
    pose.pose.position = toPointMsg(samples[k].value);
    pose.pose.orientation.w = 1.0;
    path.poses.push_back(pose);
  }
  if (!samples.empty()) path.header.stamp.fromSec(samples.back().t);
  return path;
}

}  // namespace quad_bringup
