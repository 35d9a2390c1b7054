#include "hil/core/motor.hpp"

#include <algorithm>
#include <cmath>

namespace hil::core {

const char* to_string(MotorMode m) {
  switch (m) {
    case MotorMode::kHealthy: return "healthy";
    case MotorMode::kFailed: return "failed";
    case MotorMode::kStuck: return "stuck";
  }
  return "?";
}

MotorModel::MotorModel(const Rotor& rotor, const MotorConfig& config) : rotor_(rotor), config_(config) {
  if (config_.quantization_bits > 0 && config_.quantization_bits < 31 && rotor_.max_speed_radps > 0.0) {
    const double levels = static_cast<double>((1u << config_.quantization_bits) - 1u);
    quantum_radps_ = rotor_.max_speed_radps / levels;
  }
}

double MotorModel::setpoint_for(double speed_radps) const {
  if (!std::isfinite(speed_radps) || speed_radps <= 0.0) return 0.0;  // exactly 0 = stop
  const double w_min = std::max(0.0, rotor_.min_speed_radps);
  const double w_max = std::max(w_min, rotor_.max_speed_radps);
  const double w = std::clamp(speed_radps, w_min, w_max);
  if (quantum_radps_ <= 0.0) return w;
  // Nearest level, kept inside [w_min, w_max] (the lowest level at or above w_min).
  constexpr double kEps = 1e-9;
  const double lo = std::ceil(w_min / quantum_radps_ - kEps);
  const double hi = std::floor(w_max / quantum_radps_ + kEps);
  const double level = std::clamp(std::round(w / quantum_radps_), lo, hi);
  return level * quantum_radps_;
}

void MotorModel::command(double speed_radps) {
  if (!std::isfinite(speed_radps) || speed_radps < 0.0) ++state_.invalid_commands;
  if (state_.mode != MotorMode::kHealthy) return;
  state_.setpoint_radps = setpoint_for(speed_radps);
}

void MotorModel::step(double dt_s, std::mt19937_64* rng) {
  if (!(dt_s > 0.0)) return;
  double& w = state_.speed_radps;
  switch (state_.mode) {
    case MotorMode::kHealthy: {
      const double T = rotor_.time_constant_s;
      const double a = T > 0.0 ? -std::expm1(-dt_s / T) : 1.0;  // 1 - exp(-dt/T), exact ZOH
      w += a * (state_.setpoint_radps - w);
      break;
    }
    case MotorMode::kFailed: {
      // u = w^2 halves every t_1/2  <=>  w halves every 2 t_1/2.
      const double t_half = config_.failure_thrust_half_life_s;
      w = t_half > 0.0 ? w * std::exp(-std::numbers::ln2 * dt_s / (2.0 * t_half)) : 0.0;
      break;
    }
    case MotorMode::kStuck: break;
  }
  double out = w;
  const double w_max = rotor_.max_speed_radps;
  if (rng != nullptr && config_.noise_std_at_max_speed_radps > 0.0 && w_max > 0.0 && w > 0.0) {
    const double std_radps = config_.noise_std_at_max_speed_radps * w / w_max;  // Table III
    out += std_radps * normal_(*rng);
  }
  state_.output_speed_radps = std::max(0.0, out);
}

void MotorModel::fail() {
  state_.mode = MotorMode::kFailed;
  state_.setpoint_radps = 0.0;
}

void MotorModel::degrade(double thrust_fraction) {
  state_.thrust_efficiency = std::isfinite(thrust_fraction) ? std::clamp(thrust_fraction, 0.0, 1.0) : 0.0;
}

void MotorModel::stuck() { state_.mode = MotorMode::kStuck; }

void MotorModel::restore() {
  state_.mode = MotorMode::kHealthy;
  state_.thrust_efficiency = 1.0;
}

void MotorModel::apply(const MotorFault& fault) {
  switch (fault.kind) {
    case MotorFaultKind::kFail: fail(); break;
    case MotorFaultKind::kDegrade: degrade(fault.thrust_fraction); break;
    case MotorFaultKind::kStuck: stuck(); break;
    case MotorFaultKind::kRestore: restore(); break;
  }
}

void MotorModel::reset(double speed_radps) {
  const std::uint32_t invalid = state_.invalid_commands;
  state_ = MotorState{};
  state_.invalid_commands = invalid;
  const double w = std::isfinite(speed_radps) ? std::max(0.0, speed_radps) : 0.0;
  state_.speed_radps = w;
  state_.output_speed_radps = w;
  state_.setpoint_radps = setpoint_for(w);
  normal_.reset();
}

double MotorModel::effective_speed_radps() const { return std::sqrt(state_.thrust_efficiency) * state_.output_speed_radps; }

std::uint64_t motor_noise_seed(std::uint64_t run_seed, int rotor_index) {
  return run_seed * 1000 + static_cast<std::uint64_t>(rotor_index);
}

MotorConfig seed000_motor_config(const Rotor& rotor, int quantization_bits, bool noise) {
  constexpr double kNoiseFractionOfMax = 0.32 / (1023 * 0.12);
  MotorConfig c;
  c.quantization_bits = quantization_bits;
  c.noise_std_at_max_speed_radps = noise ? kNoiseFractionOfMax * rotor.max_speed_radps : 0.0;
  return c;
}

}  // namespace hil::core
