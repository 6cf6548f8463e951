#include "quad_sim_ode/sim_world.h"

namespace quad_sim_ode {

SimWorld::SimWorld(const SimWorldParams& params)
    : params_(params),
      quad_(params.vehicle),
      mocap_(params.mocap, params.seed),
      imu_(params.imu, params.seed + 1),
      gripper_(params.gripper) {}

void SimWorld::resetHover(const Eigen::Vector3d& position, double yaw) { quad_.resetHover(position, yaw); }

void SimWorld::setTarget(double time, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  target_.set(time, position, velocity);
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
  quad_.step(dt);
  const double now = quad_.time();
  mocap_.update(now, quad_.state(), &out.mocap);
  const Eigen::Vector3d specific_force =
      quad_.state().attitude.inverse() * (quad_.acceleration() + params_.vehicle.gravity * Eigen::Vector3d::UnitZ());
  imu_.update(now, quad_.state().omega_B, specific_force, &out.imu);
  out.grasped = gripper_.update(now, quad_.gripperPosition(), quad_.gripperVelocity(), targetPosition(),
                                targetVelocity());
  if (out.grasped) quad_.attachPayload(params_.gripper.target_mass);
  return out;
}

}  // namespace quad_sim_ode
