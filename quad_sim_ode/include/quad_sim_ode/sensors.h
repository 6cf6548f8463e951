// Sensors and links of the lab, each with its rate, latency, noise and a seeded generator:
// motion capture (Vicon), IMU (gyro + accelerometer with bias random walks), the radio link (XBee),
// the gripper with its grasp rule. The target's motion is target_motion.h. ROS-free.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <deque>
#include <optional>
#include <random>
#include <vector>

#include "quad_sim_ode/quadrotor_sim.h"

namespace quad_sim_ode {

// Items released at a given time, in order.
template <typename T>
class DelayLine {
 public:
  void push(double release_time, const T& item) { items_.push_back({release_time, item}); }
  // Appends every item due at `now` to *out.
  void popReady(double now, std::vector<T>* out) {
    while (!items_.empty() && items_.front().first <= now + 1e-12) {
      out->push_back(items_.front().second);
      items_.pop_front();
    }
  }
  size_t size() const { return items_.size(); }

 private:
  std::deque<std::pair<double, T>> items_;
};

struct MocapParams {
  double rate = 200.0;                  // [Hz]
  double latency = 0.008;               // [s]
  double position_noise = 0.001;        // standard deviation per axis [m]
  double attitude_noise = 0.001745;     // standard deviation of the rotation angle per axis [rad] (0.1 deg)
  double dropout_probability = 0.0;     // chance that a sample is lost
};

struct MocapSample {
  double stamp = 0.0;  // time of measurement [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
};

class MocapSensor {
 public:
  MocapSensor(const MocapParams& params, unsigned seed);
  // Call every physics step: measures at multiples of 1/rate, releases after the latency.
  void update(double now, const SimState& truth, std::vector<MocapSample>* ready);
  int dropped() const { return dropped_; }

 private:
  MocapParams params_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  long next_index_ = 0;
  int dropped_ = 0;
  DelayLine<MocapSample> line_;
};

struct ImuParams {
  double rate = 500.0;              // [Hz]
  double latency = 0.0;             // [s]
  double gyro_noise = 0.002;        // white noise, standard deviation per sample [rad/s]
  double gyro_bias_walk = 1e-4;     // bias random walk [rad/s / sqrt(s)]
  double accel_noise = 0.03;        // [m/s^2] per sample
  double accel_bias_walk = 1e-3;    // [m/s^2 / sqrt(s)]
};

struct ImuSample {
  double stamp = 0.0;
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // gyro, body frame [rad/s]
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  // specific force, body frame [m/s^2]
};

class ImuSensor {
 public:
  ImuSensor(const ImuParams& params, unsigned seed);
  // Call every physics step with the true body rates and the specific force R^T (a + g e3).
  // Samples taken so far (one per 1 / rate of sim time).
  long samplesTaken() const { return next_index_; }
  void update(double now, const Eigen::Vector3d& omega_B, const Eigen::Vector3d& specific_force_B,
              std::vector<ImuSample>* ready);
  const Eigen::Vector3d& gyroBias() const { return gyro_bias_; }

 private:
  ImuParams params_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  long next_index_ = 0;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();
  DelayLine<ImuSample> line_;
};

struct RadioLinkParams {
  double latency = 0.010;           // fixed part of the delay [s]
  double jitter = 0.002;            // extra delay, uniform in [0, jitter] [s]
  double drop_probability = 0.01;   // chance that a packet is lost
  double max_rate = 100.0;          // packets per second the link carries [Hz]; 0 = unlimited
};

// A lossy, rate-limited, delaying link. While the channel is busy, a newer packet replaces the one
// waiting (the newest command matters). Deliveries keep their order.
template <typename T>
class RadioLink {
 public:
  RadioLink(const RadioLinkParams& params, unsigned seed) : params_(params), rng_(seed) {}

  void send(double now, const T& packet) {
    ++sent_;
    if (uniform_(rng_) < params_.drop_probability) {
      ++dropped_;
      return;
    }
    if (has_waiting_) {
      ++dropped_;  // the channel is still busy: this newer packet replaces the waiting one
      ++overwritten_;
    }
    waiting_ = packet;
    waiting_since_ = now;
    has_waiting_ = true;
  }

  // When the channel is free at `now`, starts sending the waiting packet: its arrival instant and the
  // packet (the arrival is drawn here, so a caller may forward it at once with that instant).
  std::optional<std::pair<double, T>> transmit(double now) {
    // 1 ns of slack: a channel that frees at a command's instant up to round-off is free (commands come
    // at the rate the channel carries; with an exact comparison a lockstep run then depended on which
    // of two messages arrived first).
    if (!has_waiting_ || now < channel_free_ - 1e-9) return std::nullopt;
    const double slot = params_.max_rate > 0.0 ? 1.0 / params_.max_rate : 0.0;
    const double start = std::max(waiting_since_, channel_free_);
    channel_free_ = start + slot;
    double arrival = start + params_.latency + params_.jitter * uniform_(rng_);
    arrival = std::max(arrival, last_arrival_);
    last_arrival_ = arrival;
    latency_sum_ += arrival - waiting_since_;
    ++delivered_;
    has_waiting_ = false;
    return std::make_pair(arrival, waiting_);
  }
  // The instant a waiting packet can start (the channel frees); nothing when none waits.
  std::optional<double> nextTransmission() const {
    if (!has_waiting_) return std::nullopt;
    return std::max(waiting_since_, channel_free_);
  }

  // Delivers what has arrived by `now`.
  void update(double now, std::vector<T>* delivered) {
    if (const auto sent = transmit(now)) line_.push(sent->first, sent->second);
    line_.popReady(now, delivered);
  }

  long sent() const { return sent_; }
  long dropped() const { return dropped_; }  // lost plus overwritten
  long overwritten() const { return overwritten_; }
  long delivered() const { return delivered_; }
  double meanLatency() const { return delivered_ > 0 ? latency_sum_ / delivered_ : 0.0; }

 private:
  RadioLinkParams params_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  T waiting_{};
  double waiting_since_ = 0.0;
  bool has_waiting_ = false;
  double channel_free_ = -1e9;
  double last_arrival_ = -1e9;
  double latency_sum_ = 0.0;
  long sent_ = 0, dropped_ = 0, overwritten_ = 0, delivered_ = 0;
  DelayLine<T> line_;
};

struct GripperParams {
  double closing_time = 0.1;          // [s] (T_g,min of table 7.1)
  double position_tolerance = 0.03;   // |r_G - r_T| allowed during the whole closing [m]
  double velocity_tolerance = 0.3;    // |v_G - v_T| allowed during the whole closing [m/s]
  double target_mass = 0.05;          // mass that rides at the gripper once held [kg]
};

// Gripper state machine and grasp rule: CLOSE starts closing for closing_time; the grasp succeeds only
// if the gripper centre stayed within both tolerances of the target for the whole interval.
class Gripper {
 public:
  enum class State { kOpen = 0, kClosing = 1, kClosed = 2 };
  explicit Gripper(const GripperParams& params) : params_(params) {}

  void close(double now);
  void open();
  // Call every step with the gripper and target kinematics; returns true on the step the grasp succeeds.
  bool update(double now, const Eigen::Vector3d& gripper_position, const Eigen::Vector3d& gripper_velocity,
              const Eigen::Vector3d& target_position, const Eigen::Vector3d& target_velocity);

  State state() const { return state_; }
  bool holding() const { return holding_; }
  double positionError() const { return position_error_; }
  double velocityError() const { return velocity_error_; }
  double maxPositionErrorWhileClosing() const { return max_position_error_; }
  const GripperParams& params() const { return params_; }

 private:
  GripperParams params_;
  State state_ = State::kOpen;
  bool holding_ = false;
  bool rule_held_ = true;
  double closing_since_ = 0.0;
  double position_error_ = 0.0, velocity_error_ = 0.0, max_position_error_ = 0.0;
};

}  // namespace quad_sim_ode
