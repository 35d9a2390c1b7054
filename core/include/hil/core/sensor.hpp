// Full-state feedback of seed 000 Sec. VII (motion capture + IMU): the true state is sampled
// at 100 Hz, loaded with the Gaussian noise of Table III and delivered t_f = 12 ms late.
//   p_meas = p + n_p,  v_meas = v + n_v,  R_meas = R exp([n_R]x),  omega_meas = omega + n_omega,
//   n_* ~ N(0, (scale s_*)^2 I). Pending samples wait in a fixed-capacity ring; sample() and
// latest() neither allocate nor throw. Delivery is in order (a FIFO link): a sample is never
// delivered before an earlier one, also when the extra delay is lowered.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <random>

#include "hil/core/rigid_body.hpp"

namespace hil::core {

struct StateSensorConfig {
  double sample_rate_hz = 100.0;               // pose feedback rate (Sec. VII)
  std::int64_t delay_ns = 12'000'000;          // t_f = 12 ms (Sec. VII)
  double noise_scale = 1.0;                    // multiplies every std below; 0 = perfect sensor
  double position_std_m = 6.4e-4;              // Table III, p
  double velocity_std_mps = 1.4e-3;            // Table III, p'
  double attitude_std_rad = 1.2e-3;            // Table III, R (per axis of the rotation vector)
  double angular_velocity_std_radps = 2.7e-3;  // Table III, omega
  std::uint64_t seed = 1;                      // seed of the sensor's own std::mt19937_64
};

struct Measurement {
  std::int64_t sample_time_ns = 0;    // when the truth was sampled
  std::int64_t delivery_time_ns = 0;  // when it became available
  std::uint64_t sequence = 0;         // 0, 1, 2, ... over the taken samples
  RigidBodyState state;               // noisy state at sample_time_ns
};

class StateSensor {
 public:
  // Largest number of samples in flight (delay + extra delay < kCapacity sample periods).
  static constexpr int kCapacity = 64;

  explicit StateSensor(const StateSensorConfig& config = {});

  // Call every physics or control step with the true state at sim time t_ns (non-decreasing).
  // Samples are taken on the grid k * period (period = round(1e9 / rate)); a call at or
  // after a grid point takes one sample with sample time t_ns (the caller's steps should
  // divide the period: 2 kHz physics and 500 Hz control both do for 100 Hz).
  void sample(std::int64_t t_ns, const RigidBodyState& truth);

  // The newest measurement delivered at or before t_ns; nullopt until the first delivery.
  // Use `sequence` or `sample_time_ns` to tell a new measurement from a repeated one.
  std::optional<Measurement> latest(std::int64_t t_ns);

  // Fault hooks: while dropped out no samples are taken (those in flight still arrive);
  // the extra delay is added to the delivery time of samples taken from now on.
  void set_dropout(bool dropout) { dropout_ = dropout; }
  void set_extra_delay_ns(std::int64_t extra_delay_ns) { extra_delay_ns_ = extra_delay_ns; }
  void set_noise_scale(double scale) { config_.noise_scale = scale; }
  bool dropout() const { return dropout_; }
  std::int64_t extra_delay_ns() const { return extra_delay_ns_; }

  std::int64_t period_ns() const { return period_ns_; }
  std::uint64_t samples_taken() const { return sequence_; }
  std::uint32_t overflows() const { return overflows_; }  // ring full: oldest pending dropped
  const StateSensorConfig& config() const { return config_; }

  // Back to t = 0: nothing pending or delivered, RNG reseeded.
  void reset();

 private:
  // std * N(0, I), drawn x, y, z in that order (argument evaluation order is unspecified).
  Eigen::Vector3d noise3(double std) {
    Eigen::Vector3d n;
    for (int i = 0; i < 3; ++i) n[i] = std * normal_(rng_);
    return n;
  }

  StateSensorConfig config_;
  std::int64_t period_ns_ = 10'000'000;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::array<Measurement, kCapacity> ring_{};
  int head_ = 0;   // oldest pending
  int count_ = 0;  // pending samples
  std::optional<Measurement> delivered_;
  std::int64_t next_sample_ns_ = 0;
  bool started_ = false;
  std::uint64_t sequence_ = 0;
  std::int64_t last_delivery_ns_ = 0;
  bool dropout_ = false;
  std::int64_t extra_delay_ns_ = 0;
  std::uint32_t overflows_ = 0;
};

}  // namespace hil::core
