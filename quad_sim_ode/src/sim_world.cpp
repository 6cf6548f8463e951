#include "quad_sim_ode/sim_world.h"

namespace quad_sim_ode {

SimWorld::SimWorld(const SimWorldParams& params)
    : params_(params),
      quad_(params.vehicle),
      mocap_(params.mocap, params.seed),
      target_mocap_(params.mocap, params.seed + 3),
      imu_(params.imu, params.seed + 1),
      gripper_(params.gripper),
      target_(params.target, params.seed + 2) {}

void SimWorld::resetHover(const Eigen::Vector3d& position, double yaw) {
  quad_.resetHover(position, yaw);
  velocity_change_.setZero();
  since_sample_ = 0.0;
}

void SimWorld::setTarget(double time, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  target_.set(time, position, velocity);
}

void SimWorld::setTargetMotion(const TargetMotionParams& motion) {
  params_.target = motion;
  target_ = TargetMotion(motion, params_.seed + 2);
  target_.advance(quad_.time());
}

void SimWorld::openGripper() {
  if (gripper_.holding()) {
    // The released target keeps the gripper's motion.
    target_.set(quad_.time(), quad_.gripperPosition(), quad_.gripperVelocity());
    quad_.detachPayload();
  }
  gripper_.open();
}

Eigen::Vector3d SimWorld::targetPosition() const {
  return gripper_.holding() ? quad_.gripperPosition() : target_.position(quad_.time());
}

Eigen::Vector3d SimWorld::targetVelocity() const {
  return gripper_.holding() ? quad_.gripperVelocity() : target_.velocity();
}

StepOutput SimWorld::step(double dt) {
  StepOutput out;
  const int touchdowns = quad_.touchdowns();
  const Eigen::Vector3d velocity_before = quad_.state().velocity;
  quad_.step(dt);
  velocity_change_ += quad_.state().velocity - velocity_before;
  since_sample_ += dt;
  if (quad_.touchdowns() != touchdowns) out.touchdown_speed = quad_.lastTouchdownSpeed();
  const double now = quad_.time();
  mocap_.update(now, quad_.state(), &out.mocap);
  if (!gripper_.holding()) target_.advance(now);
  SimState target_state;
  target_state.position = targetPosition();
  target_state.velocity = targetVelocity();
  target_mocap_.update(now, target_state, &out.target_mocap);
  const Eigen::Vector3d specific_force =
      quad_.state().attitude.inverse() * (velocity_change_ / since_sample_ + params_.vehicle.gravity * Eigen::Vector3d::UnitZ());
  const long samples = imu_.samplesTaken();
  imu_.update(now, quad_.state().omega_B, specific_force, &out.imu);
  if (imu_.samplesTaken() != samples) {
    velocity_change_.setZero();
    since_sample_ = 0.0;
  }
  out.grasped = gripper_.update(now, quad_.gripperPosition(), quad_.gripperVelocity(), targetPosition(),
                                targetVelocity());
  if (out.grasped) quad_.attachPayload(params_.gripper.target_mass);
  return out;
}

}  // namespace quad_sim_ode
