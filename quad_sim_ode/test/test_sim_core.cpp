// Simulator core: physics against closed-form solutions and conservation laws, sensors against their
// parameters, the grasp rule, the payload, the radio link.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numeric>

#include "quad_sim_ode/quadrotor_sim.h"
#include "quad_sim_ode/sensors.h"
#include "quad_sim_ode/sim_world.h"
#include "quad_sim_ode/target_motion.h"

namespace quad_sim_ode {
namespace {

SimParams instantMotors() {
  SimParams p;
  p.motor_time_constant = 0.0;
  return p;
}

TEST(QuadrotorSim, FreeFallMatchesHalfGTSquared) {
  QuadrotorSim sim(instantMotors());
  SimState s;
  s.position = Eigen::Vector3d(1, 2, 100);
  s.velocity = Eigen::Vector3d(0.5, 0, 0);
  sim.reset(s);
  sim.setRotorCommand(Eigen::Vector4d::Zero());
  for (int i = 0; i < 2000; ++i) sim.step(1e-3);
  const double t = 2.0, g = sim.params().gravity;
  EXPECT_NEAR(sim.state().position.z(), 100 - 0.5 * g * t * t, 1e-9);
  EXPECT_NEAR(sim.state().position.x(), 1 + 0.5 * t, 1e-9);
  EXPECT_NEAR(sim.state().velocity.z(), -g * t, 1e-9);
}

TEST(QuadrotorSim, EqualForcesOfAQuarterWeightHover) {
  QuadrotorSim sim(SimParams{});
  sim.resetHover(Eigen::Vector3d(0, 4, 3), -2.35619);
  const SimParams& p = sim.params();
  // The full inertia has no effect at rest; the reaction torques of the four rotors cancel.
  sim.setRotorCommand(Eigen::Vector4d::Constant(p.mass * p.gravity / 4));
  for (int i = 0; i < 10000; ++i) sim.step(1e-3);
  EXPECT_LT((sim.state().position - Eigen::Vector3d(0, 4, 3)).norm(), 1e-6);
  EXPECT_LT(sim.state().velocity.norm(), 1e-6);
  EXPECT_LT(sim.state().omega_B.norm(), 1e-6);
}

TEST(QuadrotorSim, TorqueFreeTumblingConservesEnergyAndAngularMomentum) {
  QuadrotorSim sim(instantMotors());
  SimState s;
  s.position.z() = 1e4;
  s.omega_B = Eigen::Vector3d(1.0, -2.0, 3.0);
  sim.reset(s);
  sim.setRotorCommand(Eigen::Vector4d::Zero());
  const Eigen::Matrix3d& J = sim.params().inertia;
  const auto energy = [&]() { return 0.5 * sim.state().omega_B.dot(J * sim.state().omega_B); };
  const auto momentum = [&]() { return Eigen::Vector3d(sim.state().attitude * (J * sim.state().omega_B)); };
  const double e0 = energy();
  const Eigen::Vector3d h0 = momentum();
  for (int i = 0; i < 10000; ++i) sim.step(1e-3);
  EXPECT_NEAR(energy(), e0, 1e-6 * e0);
  EXPECT_LT((momentum() - h0).norm(), 1e-6 * h0.norm());
  // The off-diagonal inertia makes the rates change (no principal-axis spin).
  EXPECT_GT((sim.state().omega_B - Eigen::Vector3d(1.0, -2.0, 3.0)).norm(), 0.1);
}

TEST(QuadrotorSim, MotorStepFollowsTheFirstOrderLag) {
  SimParams p;
  p.motor_time_constant = 0.05;
  QuadrotorSim sim(p);
  sim.resetHover(Eigen::Vector3d(0, 0, 50), 0.0);
  const double f0 = sim.state().rotor_forces(0), f1 = 4.0;
  sim.setRotorCommand(Eigen::Vector4d::Constant(f1));
  for (int i = 1; i <= 200; ++i) {
    sim.step(1e-3);
    const double expected = f1 + (f0 - f1) * std::exp(-i * 1e-3 / p.motor_time_constant);
    ASSERT_NEAR(sim.state().rotor_forces(0), expected, 1e-8) << "t = " << i * 1e-3;  // RK4 truncation
  }
  // Commands beyond the limits saturate.
  sim.setRotorCommand(Eigen::Vector4d::Constant(50.0));
  for (int i = 0; i < 1000; ++i) sim.step(1e-3);
  EXPECT_NEAR(sim.state().rotor_forces.maxCoeff(), p.max_rotor_force, 1e-6);  // e^(-20) of the step left
}

TEST(QuadrotorSim, GroundStopsAFallingVehicleOnItsLowestPoint) {
  const SimParams p = instantMotors();
  QuadrotorSim sim(p);
  sim.resetHover(Eigen::Vector3d(0, 0, 2), 0.3);
  sim.setRotorCommand(Eigen::Vector4d::Zero());
  for (int i = 0; i < 3000; ++i) sim.step(1e-3);
  // The gripper centre, 0.71 m below the body when level, touches first: free fall from its height.
  const double drop = 2.0 + p.gripper_offset.z();
  EXPECT_EQ(sim.touchdowns(), 1);
  EXPECT_NEAR(sim.lastTouchdownSpeed(), std::sqrt(2.0 * p.gravity * drop), 0.02) << "sqrt(2 g h) [m/s]";
  EXPECT_NEAR(sim.gripperPosition().z(), 0.0, 1e-12) << "standing on the gripper, not sunk into the ground";
  EXPECT_NEAR(sim.state().position.z(), -p.gripper_offset.z(), 1e-12);
  EXPECT_LT(sim.state().velocity.norm(), 1e-12);
  EXPECT_TRUE(sim.state().on_ground);
  // And full thrust lifts it again.
  sim.setRotorCommand(Eigen::Vector4d::Constant(5.0));
  for (int i = 0; i < 500; ++i) sim.step(1e-3);
  EXPECT_GT(sim.state().position.z(), 0.1);
}

TEST(QuadrotorSim, HeldPayloadChangesTheHoverForcesAsPhysicsSays) {
  QuadrotorSim sim(instantMotors());
  sim.resetHover(Eigen::Vector3d(0, 0, 5), 0.0);
  const SimParams& p = sim.params();
  const double payload = 0.1;
  sim.attachPayload(payload);
  // Hover about the composite centre of mass c = m_p r_G / M: thrust M g through O_B and a torque
  // about O_B that cancels the moment of the thrust about c: tau_O = c x (M g e3).
  const double M = p.mass + payload;
  const Eigen::Vector3d c = payload * p.gripper_offset / M;
  const Eigen::Vector3d tau = c.cross(M * p.gravity * Eigen::Vector3d::UnitZ());
  const double l = p.arm_length, k = p.drag_to_thrust;
  Eigen::Matrix4d A;
  A << 1, 1, 1, 1, 0, l, 0, -l, -l, 0, l, 0, k, -k, k, -k;
  const Eigen::Vector4d forces = A.inverse() * Eigen::Vector4d(M * p.gravity, tau.x(), tau.y(), tau.z());
  EXPECT_NEAR(forces.sum() - p.mass * p.gravity, payload * p.gravity, 1e-12);
  sim.setRotorCommand(forces);
  for (int i = 0; i < 2000; ++i) sim.step(1e-3);
  EXPECT_LT(sim.state().velocity.norm(), 1e-9);
  EXPECT_LT(sim.state().omega_B.norm(), 1e-9);
  // The old hover forces no longer hold it: it sinks and tips.
  sim.resetHover(Eigen::Vector3d(0, 0, 5), 0.0);
  sim.setRotorCommand(Eigen::Vector4d::Constant(p.mass * p.gravity / 4));
  for (int i = 0; i < 500; ++i) sim.step(1e-3);
  EXPECT_LT(sim.state().velocity.z(), -0.1);
  EXPECT_GT(sim.state().omega_B.norm(), 0.01);
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

TEST(Sensors, MocapNoiseAndLatencyMatchTheirParameters) {
  MocapParams params;
  MocapSensor mocap(params, 7);
  SimState truth;
  truth.position = Eigen::Vector3d(1, 2, 3);
  std::vector<double> ex, ey, angle, latency;
  std::vector<MocapSample> ready;
  for (int i = 0; ready.size() < 10000; ++i) {
    const double now = i * 1e-3;
    const size_t before = ready.size();
    mocap.update(now, truth, &ready);
    for (size_t k = before; k < ready.size(); ++k) latency.push_back(now - ready[k].stamp);
  }
  for (const MocapSample& s : ready) {
    ex.push_back(s.position.x() - 1);
    ey.push_back(s.position.y() - 2);
    angle.push_back(Eigen::AngleAxisd(s.attitude).angle());
  }
  const double n = ready.size();
  EXPECT_NEAR(mean(ex), 0.0, 4 * params.position_noise / std::sqrt(n));
  EXPECT_NEAR(stddev(ex), params.position_noise, 0.03 * params.position_noise);
  EXPECT_NEAR(stddev(ey), params.position_noise, 0.03 * params.position_noise);
  // The rotation-noise angle is Maxwell distributed: mean 2 sigma sqrt(2 / pi).
  EXPECT_NEAR(mean(angle), 2 * params.attitude_noise * std::sqrt(2 / M_PI), 0.03 * params.attitude_noise);
  EXPECT_NEAR(mean(latency), params.latency, 1e-3 + 1e-9);  // released on the first 1 kHz step after it
  EXPECT_GE(*std::min_element(latency.begin(), latency.end()), params.latency - 1e-9);
  // 200 Hz.
  EXPECT_NEAR(ready[1].stamp - ready[0].stamp, 1.0 / params.rate, 1e-12);
}

TEST(Sensors, ImuNoiseAndBiasWalkMatchTheirParameters) {
  ImuParams params;
  params.gyro_bias_walk = 0.0;
  params.accel_bias_walk = 0.0;
  ImuSensor imu(params, 11);
  std::vector<ImuSample> ready;
  const Eigen::Vector3d w(0.1, -0.2, 0.3), f(0, 0, 9.81);
  for (int i = 0; ready.size() < 10000; ++i) imu.update(i * 1e-3, w, f, &ready);
  std::vector<double> gx, az;
  for (const ImuSample& s : ready) {
    gx.push_back(s.angular_velocity.x() - w.x());
    az.push_back(s.linear_acceleration.z() - f.z());
  }
  EXPECT_NEAR(mean(gx), 0.0, 4 * params.gyro_noise / std::sqrt(gx.size()));
  EXPECT_NEAR(stddev(gx), params.gyro_noise, 0.03 * params.gyro_noise);
  EXPECT_NEAR(stddev(az), params.accel_noise, 0.03 * params.accel_noise);
  EXPECT_NEAR(ready[1].stamp - ready[0].stamp, 1.0 / params.rate, 1e-12);
  // Bias random walk: after T seconds each bias component has standard deviation walk * sqrt(T).
  ImuParams walk;
  walk.gyro_noise = 0.0;
  std::vector<double> final_bias;
  for (unsigned seed = 0; seed < 400; ++seed) {
    ImuSensor s(walk, seed);
    std::vector<ImuSample> out;
    for (int i = 0; i <= 1000; ++i) s.update(i * 1e-3, Eigen::Vector3d::Zero(), f, &out);
    final_bias.push_back(s.gyroBias().x());
  }
  EXPECT_NEAR(stddev(final_bias), walk.gyro_bias_walk * std::sqrt(1.0), 0.15 * walk.gyro_bias_walk);
}

TEST(Gripper, AcceptsAGripperThatStaysOnTheTargetAndRejectsOneThatDrifts) {
  GripperParams params;
  for (double drift : {0.0, 0.5}) {  // [m/s] of gripper drift relative to the target
    Gripper gripper(params);
    TargetMotionParams motion;
    motion.velocity = Eigen::Vector3d(0, 1, 0);
    TargetMotion target(motion, 0);
    gripper.close(0.0);
    bool grasped = false;
    for (int i = 0; i <= 150; ++i) {
      const double t = i * 1e-3;
      const Eigen::Vector3d v_g = target.velocity() + Eigen::Vector3d(drift, 0, 0);
      // Halfway through the closing the drifting gripper leaves the target.
      const Eigen::Vector3d r_g = target.position(t) + Eigen::Vector3d(t > 0.05 ? drift * (t - 0.05) : 0, 0, 0);
      grasped |= gripper.update(t, r_g, v_g, target.position(t), target.velocity());
    }
    EXPECT_EQ(gripper.state(), Gripper::State::kClosed);
    EXPECT_EQ(gripper.holding(), drift == 0.0) << "drift " << drift;
    EXPECT_EQ(grasped, drift == 0.0);
  }
}

TEST(TargetMotion, AVelocityRampAndAnAccelerationFollowTheirClosedForms) {
  TargetMotionParams p;
  p.position = Eigen::Vector3d(0, -3.5, 0.478);
  p.velocity = Eigen::Vector3d(0, 1, 0);
  p.motion = {{2.0, TargetMotionEntry::Kind::kVelocity, Eigen::Vector3d(0, 1.3, 0), 0.2},
              {4.0, TargetMotionEntry::Kind::kAcceleration, Eigen::Vector3d(0.1, 0, 0), 0.0}};
  ASSERT_EQ(p.validate(), "");
  TargetMotion target(p, 0);
  const auto truth = [&](double t) {  // piecewise: constant, ramp (constant acceleration 1.5), constant, accelerating
    Eigen::Vector3d r = p.position + Eigen::Vector3d(0, std::min(t, 2.0), 0);
    if (t > 2.0) {
      const double h = std::min(t, 2.2) - 2.0;
      r.y() += h + 0.5 * 1.5 * h * h;
    }
    if (t > 2.2) r.y() += 1.3 * (t - 2.2);
    if (t > 4.0) r.x() += 0.5 * 0.1 * (t - 4.0) * (t - 4.0);
    return r;
  };
  double worst = 0.0;
  for (int i = 1; i <= 6000; ++i) {  // physics steps of 1 ms
    const double t = i * 1e-3;
    target.advance(t);
    worst = std::max(worst, (target.position(t) - truth(t)).norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(target.velocity().y(), 1.3, 1e-12);  // the ramp ends exactly on its velocity
  EXPECT_NEAR(target.velocity().x(), 0.2, 1e-9);   // 0.1 m/s^2 for 2 s
  EXPECT_NEAR(target.velocity().z(), 0.0, 1e-15);
}

TEST(TargetMotion, TheRandomWalkIsSeededHorizontalAndGrowsWithTheSquareRootOfTime) {
  TargetMotionParams p;
  p.velocity = Eigen::Vector3d(0, 1, 0);
  p.velocity_random_walk = 0.1;  // [m/s per sqrt(s)]
  const auto run = [&](unsigned seed) {
    TargetMotion target(p, seed);
    for (int i = 1; i <= 4000; ++i) target.advance(i * 1e-3);
    return target.velocity();
  };
  EXPECT_EQ(run(3), run(3));  // the same seed repeats
  EXPECT_NE(run(3), run(4));
  std::vector<double> vx;
  for (unsigned seed = 0; seed < 400; ++seed) {
    const Eigen::Vector3d v = run(seed);
    EXPECT_EQ(v.z(), 0.0);  // a cart: it does not leave its floor
    vx.push_back(v.x());
  }
  const double mean = std::accumulate(vx.begin(), vx.end(), 0.0) / vx.size();
  double var = 0.0;
  for (double x : vx) var += (x - mean) * (x - mean);
  EXPECT_NEAR(std::sqrt(var / (vx.size() - 1)), 0.1 * std::sqrt(4.0), 0.02);  // sigma sqrt(t)
}

TEST(TargetMotion, SetReplacesTheScriptAndBadScriptsAreNamed) {
  TargetMotionParams p;
  p.motion = {{1.0, TargetMotionEntry::Kind::kVelocity, Eigen::Vector3d(5, 0, 0), 0.0}};
  TargetMotion target(p, 0);
  target.set(3.0, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 1, 0));  // placed ahead of time
  for (int i = 1; i <= 2000; ++i) target.advance(i * 1e-3);
  EXPECT_LT((target.position(2.0) - Eigen::Vector3d(1, 1, 3)).norm(), 1e-12);  // the script's step is gone
  TargetMotionParams bad = p;
  bad.motion.push_back({0.5, TargetMotionEntry::Kind::kVelocity, Eigen::Vector3d::Zero(), 0.0});
  EXPECT_NE(bad.validate().find("motion[1]"), std::string::npos) << bad.validate();
  bad = p;
  bad.motion[0].ramp = -1.0;
  EXPECT_NE(bad.validate().find("ramp"), std::string::npos);
  bad = p;
  bad.velocity_random_walk = std::nan("");
  EXPECT_NE(bad.validate().find("velocity_random_walk"), std::string::npos);
}

TEST(SimWorld, TheTargetIsSeenByItsOwnMotionCaptureAtCaptureInstants) {
  SimWorldParams p;
  p.mocap.position_noise = 0.002;
  p.target.position = Eigen::Vector3d(0, 0, 0.5);
  p.target.velocity = Eigen::Vector3d(0, 1, 0);
  SimWorld world(p);
  world.resetHover(Eigen::Vector3d(0, 0, 3), 0.0);
  world.setTargetMotion(p.target);
  world.setRotorCommand(Eigen::Vector4d::Constant(p.vehicle.mass * p.vehicle.gravity / 4));
  std::vector<MocapSample> seen;
  for (int i = 0; i < 2000; ++i) {
    const StepOutput out = world.step(1e-3);
    seen.insert(seen.end(), out.target_mocap.begin(), out.target_mocap.end());
  }
  // 200 Hz for 2 s, released 8 ms after capture: the capture instants from 0 to 1.992 s.
  ASSERT_EQ(seen.size(), 399u);
  std::vector<double> error;
  for (size_t k = 0; k < seen.size(); ++k) {
    EXPECT_NEAR(seen[k].stamp, k * 0.005, 1e-12);
    const Eigen::Vector3d truth = p.target.position + p.target.velocity * seen[k].stamp;
    error.push_back((seen[k].position - truth).y());
  }
  const double mean = std::accumulate(error.begin(), error.end(), 0.0) / error.size();
  double var = 0.0;
  for (double e : error) var += (e - mean) * (e - mean);
  EXPECT_NEAR(std::sqrt(var / error.size()), 0.002, 0.0004);  // the mocap's noise, about the capture-instant truth
  EXPECT_LT(std::abs(mean), 0.0005);
}

TEST(RadioLink, DelaysDropsAndRateLimitMatchTheirParameters) {
  RadioLinkParams params;
  params.drop_probability = 0.05;
  RadioLink<int> link(params, 3);
  std::vector<int> received;
  std::vector<double> arrival;
  int next = 0;
  for (int i = 0; i < 200000; ++i) {  // 200 s at 1 kHz, one packet every 10 ms (100 Hz)
    const double now = i * 1e-3;
    if (i % 10 == 0) link.send(now, next++);
    const size_t before = received.size();
    link.update(now, &received);
    for (size_t k = before; k < received.size(); ++k) arrival.push_back(now);
  }
  const double loss = 1.0 - double(received.size()) / next;
  EXPECT_NEAR(loss, params.drop_probability, 0.01);
  EXPECT_TRUE(std::is_sorted(received.begin(), received.end()));
  for (size_t k = 0; k < received.size(); ++k) {
    const double sent = received[k] * 0.010;
    EXPECT_GE(arrival[k] - sent, params.latency - 1e-9);
    EXPECT_LE(arrival[k] - sent, params.latency + params.jitter + 1e-3 + 1e-9);
  }
  // Sent at 400 Hz over a 100 Hz link: at most 100 packets a second get through.
  RadioLink<int> slow(params, 4);
  std::vector<int> got;
  for (int i = 0; i < 10000; ++i) {
    if (i % 2 == 0) slow.send(i * 1e-3 * 0.5, i);
    slow.update(i * 1e-3 * 0.5, &got);
  }
  EXPECT_LE(got.size(), 5.0 * params.max_rate + 1);
  EXPECT_GT(got.size(), 0.9 * 5.0 * params.max_rate * (1 - params.drop_probability));
}

}  // namespace
}  // namespace quad_sim_ode

// The lockstep radio link forwards each packet as soon as its arrival is drawn (transmit, at the send
// and at the instants the channel frees); it must carry the same packets at the same instants as the
// link delivering on a 1 kHz clock (update), up to that clock's step.
TEST(RadioLink, TransmitAtOnceMatchesDeliveryOnAClock) {
  quad_sim_ode::RadioLinkParams params;
  params.max_rate = 150.0;  // the channel is busy at some sends: packets wait and are overwritten
  quad_sim_ode::RadioLink<int> clocked(params, 11), at_once(params, 11);
  std::vector<std::pair<double, int>> on_clock, forwarded;
  std::vector<int> out;
  double next_free = -1.0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = 1e-3 * k;
    if (k % 5 == 0) {  // a command every 5 ms
      clocked.send(t, k);
      at_once.send(t, k);
      next_free = t;  // try at once
    }
    if (next_free >= 0.0 && t >= next_free - 1e-12) {
      while (const auto sent = at_once.transmit(t)) forwarded.push_back(*sent);
      const std::optional<double> free = at_once.nextTransmission();
      next_free = free ? *free : -1.0;
    }
    out.clear();
    clocked.update(t, &out);
    for (int p : out) on_clock.emplace_back(t, p);
  }
  // The clocked link has not delivered yet what arrives after its last step.
  while (!forwarded.empty() && forwarded.back().first > 3.0) forwarded.pop_back();
  ASSERT_GT(on_clock.size(), 300u);
  ASSERT_EQ(forwarded.size(), on_clock.size());
  EXPECT_EQ(at_once.dropped(), clocked.dropped());
  EXPECT_GT(clocked.overwritten(), 0);
  for (size_t i = 0; i < on_clock.size(); ++i) {
    EXPECT_EQ(forwarded[i].second, on_clock[i].second) << i;
    EXPECT_LE(forwarded[i].first, on_clock[i].first + 1e-12) << i;  // delivered at the first clock step after it arrived
    EXPECT_GT(forwarded[i].first, on_clock[i].first - 1e-3 - 1e-12) << i;
  }
}
