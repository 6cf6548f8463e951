// Quadrotor physics, written from first principles (Newton-Euler, thesis ch. 2) and independent of the
// planner and controller: the thrust of each rotor acts along z_B at the rotor's hub, each rotor adds a
// reaction torque +-k_M/k_F F_i about z_B, motors follow their commands with a first-order lag and
// saturate to [F_min, F_max], optional linear drag, a ground plane, and a payload that, once held,
// rides at the gripper centre and shifts the mass, the centre of mass and the inertia.
// Integrated with boost::numeric::odeint (fixed-step RK4).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

namespace quad_sim_ode {

struct SimParams {
  double mass = 0.74906;  // vehicle alone [kg]
  Eigen::Matrix3d inertia = (Eigen::Matrix3d() << 1.008e-2, -1.679e-4, -2.443e-10,  //
                             -1.679e-4, 1.027e-2, -4.740e-6,                       //
                             -2.443e-10, -4.740e-6, 1.946e-2)
                                .finished();  // about the vehicle's CoM = body origin, body axes [kg m^2]
  double arm_length = 0.25;        // hub distance from the body origin [m]
  double drag_to_thrust = 0.0035;  // k_M / k_F [m]
  double min_rotor_force = 0.0;    // [N]
  double max_rotor_force = 10.0;   // [N]
  double motor_time_constant = 0.02;  // first-order motor lag [s]; 0 = instantaneous
  double linear_drag = 0.0;        // translational drag coefficient, F = -c v [N s/m]
  double gravity = 9.81;           // [m/s^2]
  double ground_height = 0.0;      // z of the ground plane [m]; the body origin rests on it
  Eigen::Vector3d gripper_offset = Eigen::Vector3d(0.5, 0.5, -0.7071067811865476);  // B r_G [m]

  std::string validate() const;  // "" when usable, else what is wrong
};

// State integrated by odeint: position and velocity of the body origin (world) [m, m/s], attitude
// q_W_B (w, x, y, z), body rates [rad/s], the four rotor forces [N].
struct SimState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();
  Eigen::Vector4d rotor_forces = Eigen::Vector4d::Zero();
  bool on_ground = false;
};

class QuadrotorSim {
 public:
  using OdeState = std::array<double, 17>;

  explicit QuadrotorSim(const SimParams& params);

  // Places the vehicle at rest (or in the given state).
  void reset(const SimState& state);
  // A hover at position with yaw: level, at rest, every rotor at the force that holds the weight.
  void resetHover(const Eigen::Vector3d& position, double yaw);

  // Commanded rotor forces [N], held until the next call (saturated by the motors).
  void setRotorCommand(const Eigen::Vector4d& forces);
  // Advances the physics by dt [s] with one RK4 step (the node calls it at 1 kHz).
  void step(double dt);

  // Payload: from now on a point mass rides at the gripper centre (or stops doing so).
  void attachPayload(double mass);
  void detachPayload();
  double payloadMass() const { return payload_mass_; }

  const SimState& state() const { return state_; }
  double time() const { return time_; }
  // Acceleration of the body origin in the current state [m/s^2] (from the equations of motion).
  Eigen::Vector3d acceleration() const;
  Eigen::Vector3d gripperPosition() const;
  Eigen::Vector3d gripperVelocity() const;
  // Touchdowns so far, and the downward speed of the contact point at the last one [m/s].
  int touchdowns() const { return touchdowns_; }
  double lastTouchdownSpeed() const { return last_touchdown_speed_; }
  // Thrust [N] and body torque about the body origin [N m] from the current rotor forces.
  void wrench(double* thrust, Eigen::Vector3d* torque_B) const;
  double totalMass() const { return params_.mass + payload_mass_; }
  const SimParams& params() const { return params_; }

  // The ODE right-hand side (public for tests): d/dt of the packed state.
  void derivative(const OdeState& x, OdeState& dxdt, double t) const;

 private:
  // Thrust and torque about O_B of the given rotor forces, from the hub geometry and spin directions.
  void wrenchOf(const double* forces, double* thrust, Eigen::Vector3d* torque_B) const;
  OdeState pack() const;
  void unpack(const OdeState& x);
  void updateMassProperties();

  SimParams params_;
  SimState state_;
  double time_ = 0.0;
  Eigen::Vector4d command_ = Eigen::Vector4d::Zero();
  double payload_mass_ = 0.0;
  int touchdowns_ = 0;
  double last_touchdown_speed_ = 0.0;
  // Composite body, body frame: CoM offset from the origin and inertia about that CoM.
  Eigen::Vector3d com_B_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_com_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d inertia_com_inverse_ = Eigen::Matrix3d::Identity();
};

}  // namespace quad_sim_ode
