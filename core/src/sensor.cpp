#include "hil/core/sensor.hpp"

#include <algorithm>
#include <cmath>

namespace hil::core {

namespace {

// Smallest multiple of period at or after t (t may be negative).
std::int64_t grid_at_or_after(std::int64_t t_ns, std::int64_t period_ns) {
  std::int64_t k = t_ns / period_ns;
  if (k * period_ns < t_ns) ++k;
  return k * period_ns;
}

}  // namespace

StateSensor::StateSensor(const StateSensorConfig& config) : config_(config), rng_(config.seed) {
  const double rate = config_.sample_rate_hz;
  period_ns_ = (std::isfinite(rate) && rate > 0.0) ? std::max<std::int64_t>(1, std::llround(1e9 / rate)) : 10'000'000;
}

void StateSensor::reset() {
  rng_.seed(config_.seed);
  normal_.reset();
  head_ = 0;
  count_ = 0;
  delivered_.reset();
  next_sample_ns_ = 0;
  started_ = false;
  sequence_ = 0;
  last_delivery_ns_ = 0;
  overflows_ = 0;
}

void StateSensor::sample(std::int64_t t_ns, const RigidBodyState& truth) {
  if (!started_) {
    next_sample_ns_ = grid_at_or_after(t_ns, period_ns_);
    started_ = true;
  }
  if (t_ns < next_sample_ns_) return;
  // One sample per call; the next grid point strictly after t_ns.
  next_sample_ns_ = grid_at_or_after(t_ns + 1, period_ns_);
  if (dropout_) return;

  if (count_ == kCapacity) {  // cannot happen with sane delays; keep the newest
    head_ = (head_ + 1) % kCapacity;
    --count_;
    ++overflows_;
  }
  Measurement& m = ring_[(head_ + count_) % kCapacity];
  ++count_;
  m.sample_time_ns = t_ns;
  m.delivery_time_ns = std::max(t_ns + config_.delay_ns + std::max<std::int64_t>(0, extra_delay_ns_), last_delivery_ns_);
  last_delivery_ns_ = m.delivery_time_ns;
  m.sequence = sequence_++;
  m.state = truth;

  const double s = config_.noise_scale;
  if (s > 0.0) {
    const double sp = s * config_.position_std_m;
    const double sv = s * config_.velocity_std_mps;
    const double sr = s * config_.attitude_std_rad;
    const double sw = s * config_.angular_velocity_std_radps;
    m.state.p_W_m += noise3(sp);
    m.state.v_W_mps += noise3(sv);
    // R_meas = R exp([n]x): a small rotation about a random body axis.
    const Eigen::Vector3d n = noise3(sr);
    const double angle = n.norm();
    if (angle > 0.0) {
      m.state.q_WB = (truth.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(angle, n / angle))).normalized();
    }
    m.state.omega_B_radps += noise3(sw);
  }
}

std::optional<Measurement> StateSensor::latest(std::int64_t t_ns) {
  while (count_ > 0 && ring_[head_].delivery_time_ns <= t_ns) {
    delivered_ = ring_[head_];
    head_ = (head_ + 1) % kCapacity;
    --count_;
  }
  return delivered_;
}

}  // namespace hil::core
