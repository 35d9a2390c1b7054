#include "hil/core/failsafe.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hil::core {

namespace {

bool bit(std::uint32_t mask, int i) { return ((mask >> i) & 1u) != 0; }

std::vector<int> indices(std::uint32_t mask, int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) {
    if (bit(mask, i)) v.push_back(i);
  }
  return v;
}

// Hover margin (26) with the rotors of `mask` removed; -inf when not statically hoverable.
double margin_without(const Airframe& af, std::uint32_t mask) {
  const AirframeAnalysis a = analyze_airframe(af, indices(mask, af.n_rotors()), false);
  return a.hover.statically_hoverable ? a.hover.hover_margin : -std::numeric_limits<double>::infinity();
}

// Quintic blend 0 -> 1 with zero velocity and acceleration at both ends.
double smooth_step(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}

}  // namespace

const char* to_string(StopOpposite s) {
  switch (s) {
    case StopOpposite::kAuto: return "auto";
    case StopOpposite::kAlways: return "always";
    case StopOpposite::kNever: return "never";
  }
  return "?";
}

const char* to_string(FailsafeMode m) {
  switch (m) {
    case FailsafeMode::kNominal: return "nominal";
    case FailsafeMode::kFailed: return "failed";
    case FailsafeMode::kRestarting: return "restarting";
    case FailsafeMode::kNoStaticHover: return "no_static_hover";
  }
  return "?";
}

const char* to_string(FailsafeEvent::Kind k) {
  using K = FailsafeEvent::Kind;
  switch (k) {
    case K::kLossDetected: return "loss_detected";
    case K::kSwitchedToFailed: return "switched_to_failed";
    case K::kNoStaticHover: return "no_static_hover";
    case K::kRotorDegraded: return "rotor_degraded";
    case K::kRestarting: return "restarting";
    case K::kSwitchedToHealthy: return "switched_to_healthy";
  }
  return "?";
}

int opposite_rotor(const Airframe& af, int i) {
  const Eigen::Vector2d pi = af.rotors[static_cast<size_t>(i)].p_B_m.head<2>();
  int best = -1;
  double best_cos = 2.0;
  for (int j = 0; j < af.n_rotors(); ++j) {
    if (j == i) continue;
    const Eigen::Vector2d pj = af.rotors[static_cast<size_t>(j)].p_B_m.head<2>();
    const double c = pi.norm() > 0 && pj.norm() > 0 ? pi.dot(pj) / (pi.norm() * pj.norm()) : 1.0;
    if (c < best_cos - 1e-9) {
      best_cos = c;
      best = j;
    }
  }
  return best;
}

std::uint32_t disabled_rotors(const Airframe& af, std::uint32_t failed, StopOpposite policy) {
  if (policy == StopOpposite::kNever || failed == 0) return failed;
  std::uint32_t with_opposite = failed;
  for (int i = 0; i < af.n_rotors(); ++i) {
    const int j = bit(failed, i) ? opposite_rotor(af, i) : -1;
    if (j >= 0) with_opposite |= 1u << j;
  }
  if (policy == StopOpposite::kAlways) return with_opposite;
  // Auto: stop the opposite rotors only when that hovers with a larger margin (26).
  return margin_without(af, with_opposite) > margin_without(af, failed) ? with_opposite : failed;
}

FailsafeController::FailsafeController(const Airframe& af, const ControllerConfig& cc, const FailsafeConfig& fc)
    : af_(af), cc_(cc), fc_(fc), n_(af.n_rotors()) {
  // The healthy controller throws (with the analysis' reason) when the airframe cannot hover.
  controllers_.emplace_back(0u, std::make_unique<GeometricController>(af, cc, 0u));
  active_ = controllers_.front().second.get();
  // Prebuild the FC of every single loss under the policy, so that the switch is immediate.
  for (int i = 0; i < n_; ++i) {
    controller_for(disabled_rotors(af, 1u << i, fc.stop_opposite));
    for (int j = i + 1; j < n_; ++j) controller_for(disabled_rotors(af, (1u << i) | (1u << j), fc.stop_opposite));
  }
  last_cmd_ = RotorVector::Zero(n_);
  spin_down_from_radps_ = RotorVector::Zero(n_);
}

GeometricController* FailsafeController::controller_for(std::uint32_t disabled) noexcept {
  for (auto& [mask, c] : controllers_) {
    if (mask == disabled) return c.get();
  }
  std::unique_ptr<GeometricController> c;
  ControllerConfig cc = cc_;
  if (disabled != 0) cc.allocation = fc_.allocation;
  try {
    c = std::make_unique<GeometricController>(af_, cc, disabled);
  } catch (const std::exception&) {
    // Not statically hoverable without these rotors: remembered as null.
  }
  // Hoverable by Def. 6 only below w_min or above w_max (e.g. beta-hex without two adjacent
  // rotors): the static-hover law would pin the rotors at their limits and climb away; descend
  // instead, as with no static hover at all (issue 13, docs/analyze-json.md "Authority").
  if (c && disabled != 0 && c->authority().defined && !c->authority().within_limits) c.reset();
  controllers_.emplace_back(disabled, std::move(c));
  return controllers_.back().second.get();
}

void FailsafeController::emit(FailsafeEvent::Kind k, double t, int rotor, std::uint32_t mask, const char* reason) noexcept {
  if (n_events_ < events_.size()) events_[n_events_++] = FailsafeEvent{k, t, rotor, mask, reason};
}

void FailsafeController::detect(double t_s, std::span<const RotorReport> tel) noexcept {
  if (static_cast<int>(tel.size()) != n_ || t_s + 1e-9 < next_check_s_) return;
  next_check_s_ = t_s + fc_.check_period_s;
  for (int i = 0; i < n_; ++i) {
    const RotorReport& r = tel[static_cast<size_t>(i)];
    if (r.online) seen_online_ |= 1u << i;
    if (bit(disabled_, i) || bit(failed_, i)) continue;
    const char* reason = nullptr;
    if (r.flags & esc_flags::kMotorFailed) {
      reason = "ESC failure flag: motor failed";
    } else if (r.flags & esc_flags::kStuck) {
      reason = "ESC failure flag: rotor stuck";
    } else if (r.flags & esc_flags::kInitializing) {
      reason = "ESC restarting: commands ignored while it initialises";
    } else if (bit(seen_online_, i) && (!r.online || r.status_age_s > fc_.silence_timeout_s)) {
      reason = "ESC telemetry silent";
    } else {
      const double w_max = af_.rotors[static_cast<size_t>(i)].max_speed_radps;
      // Judged only once the rotor has followed this controller's command: a controller
      // started (or restarted after a process kill) while the ESCs have zeroed their
      // outputs, or whose first commands are still on their way, would otherwise take
      // every stopped rotor for lost (as silence counts only once a rotor was online).
      if (std::abs(last_cmd_[i] - r.omega_radps) > fc_.mismatch_fraction * w_max) {
        double& since = mismatch_since_s_[static_cast<size_t>(i)];
        if (bit(tracked_, i) && since <= 0.0) since = t_s;
        if (bit(tracked_, i) && t_s - since >= fc_.mismatch_hold_s) reason = "commanded and measured speed differ";
      } else {
        if (last_cmd_[i] > fc_.mismatch_fraction * w_max) tracked_ |= 1u << i;  // followed a command to turn
        mismatch_since_s_[static_cast<size_t>(i)] = 0.0;
      }
    }
    if ((r.flags & esc_flags::kDegraded) && !bit(degraded_warned_, i)) {
      degraded_warned_ |= 1u << i;
      emit(FailsafeEvent::Kind::kRotorDegraded, t_s, i, failed_, "ESC reports reduced thrust efficiency");
    }
    if (reason != nullptr) {
      failed_ |= 1u << i;
      emit(FailsafeEvent::Kind::kLossDetected, t_s, i, failed_, reason);
    }
  }
}

void FailsafeController::switch_to(double t_s, const MeasuredState& x, std::span<const RotorReport> tel) noexcept {
  // The policy decides on the whole set of failed rotors: stopping the opposite of each
  // failed rotor separately would stop four rotors on a pair loss (no static hover left)
  // where the pair alone hovers. Prebuilt for every single and pair loss.
  disabled_ = disabled_rotors(af_, failed_, fc_.stop_opposite);
  // How fast the failed rotors still turn: the last report, coasted over its age (a silent
  // ESC's last report is old). The rotors stopped on purpose start their spin-down no higher,
  // so that the pair's moments cancel from the switch on.
  double failed_radps = 0.0;
  for (int i = 0; i < n_; ++i) {
    if (!bit(failed_, i)) continue;
    const RotorReport& r = tel[static_cast<size_t>(i)];
    failed_radps = std::max(failed_radps, r.omega_radps * std::exp2(-r.status_age_s / (2.0 * fc_.spin_down_half_life_s)));
  }
  for (int i = 0; i < n_; ++i) {
    if (bit(disabled_, i) && !bit(failed_, i) && spin_down_from_radps_[i] == 0.0)
      spin_down_from_radps_[i] = std::min(last_cmd_[i], failed_radps);
  }
  GeometricController* fc = controller_for(disabled_);
  t_switch_s_ = t_s;
  p_hold_W_m_ = x.p_W_m;
  returning_ = false;
  if (fc != nullptr) {
    active_ = fc;
    fc->begin_transition();  // limits: turn to the hover attitude within the authority
    mode_ = FailsafeMode::kFailed;
    ref_override_ = fc_.hold_position_on_failure;
    emit(FailsafeEvent::Kind::kSwitchedToFailed, t_s, -1, disabled_, "failed controller on the remaining rotors");
  } else {
    // No static hover left: the healthy law with the failed rotors off, descending.
    disabled_ = failed_;
    active_ = controllers_.front().second.get();
    mode_ = FailsafeMode::kNoStaticHover;
    ref_override_ = true;
    emit(FailsafeEvent::Kind::kNoStaticHover, t_s, -1, failed_, "remaining rotors cannot hover statically: descending");
  }
}

void FailsafeController::update(double t_s, const MeasuredState& x, const ControllerReference& ref,
                                std::span<const RotorReport> tel, double dt_s, ControllerOutput& out) noexcept {
  const std::uint32_t known = failed_;
  detect(t_s, tel);
  if (failed_ != known) switch_to(t_s, x, tel);

  const double restart_radps = 2.0 * std::numbers::pi * fc_.restart_speed_hz;
  if (mode_ == FailsafeMode::kFailed && static_cast<int>(tel.size()) == n_) {
    // Restart once every failed rotor is available again (flags clear, ESC reporting; an ESC
    // still initialising after a RestartNode ignores commands: not yet).
    bool back = true;
    for (int i = 0; i < n_; ++i) {
      const RotorReport& r = tel[static_cast<size_t>(i)];
      if (bit(failed_, i))
        back = back && r.online && (r.flags & (esc_flags::kLoss | esc_flags::kInitializing)) == 0 &&
               r.status_age_s <= fc_.silence_timeout_s;
    }
    if (back) {
      mode_ = FailsafeMode::kRestarting;
      emit(FailsafeEvent::Kind::kRestarting, t_s, -1, disabled_, "stopped rotors available: restarting them");
    }
  } else if (mode_ == FailsafeMode::kRestarting && static_cast<int>(tel.size()) == n_) {
    bool spinning = true;
    for (int i = 0; i < n_; ++i) {
      if (bit(disabled_, i)) spinning = spinning && tel[static_cast<size_t>(i)].omega_radps >= restart_radps;
    }
    if (spinning) {
      emit(FailsafeEvent::Kind::kSwitchedToHealthy, t_s, -1, disabled_, "restarted rotors above 16 Hz: healthy controller");
      failed_ = disabled_ = degraded_warned_ = 0;
      spin_down_from_radps_.setZero();
      mismatch_since_s_.fill(0.0);
      active_ = controllers_.front().second.get();
      mode_ = FailsafeMode::kNominal;
      ref_override_ = false;
      returning_ = true;
      t_switch_s_ = t_s;
      p_return_from_W_m_ = x.p_W_m;
      q_return_from_WB_ = Eigen::Quaterniond(x.R_WB);
    }
  }

  ControllerReference r = ref;
  if (mode_ == FailsafeMode::kNoStaticHover) {
    r.p_W_m = p_hold_W_m_ - Eigen::Vector3d::UnitZ() * fc_.descent_rate_mps * (t_s - t_switch_s_);
  } else if (ref_override_) {
    r.p_W_m = p_hold_W_m_;
  } else if (returning_) {
    const double s = smooth_step((t_s - t_switch_s_) / fc_.return_time_s);
    r.p_W_m = p_return_from_W_m_ + s * (ref.p_W_m - p_return_from_W_m_);
    r.R_WR = q_return_from_WB_.slerp(s, Eigen::Quaterniond(ref.R_WR)).toRotationMatrix();
    returning_ = s < 1.0;
  }
  active_->update(x, r, dt_s, out);
  for (int i = 0; i < n_; ++i) {
    if (mode_ == FailsafeMode::kRestarting && bit(disabled_, i)) {
      out.omega_cmd_radps[i] = std::max(af_.rotors[static_cast<size_t>(i)].min_speed_radps, 1.25 * restart_radps);
    } else if (bit(disabled_, i) && !bit(failed_, i) && spin_down_from_radps_[i] > 0.0) {
      // Stopped on purpose: spin down like the failed rotor, w = w0 2^(-t / (2 t_1/2)).
      const double w = spin_down_from_radps_[i] * std::exp2(-(t_s - t_switch_s_) / (2.0 * fc_.spin_down_half_life_s));
      out.omega_cmd_radps[i] = w >= af_.rotors[static_cast<size_t>(i)].min_speed_radps ? w : 0.0;
    } else if (bit(disabled_, i)) {
      out.omega_cmd_radps[i] = 0.0;
    }
  }
  last_cmd_ = out.omega_cmd_radps;
}

}  // namespace hil::core
