// Rotor-loss detection and controller switching (seed 000 Sec. VI, the Tilt-Hex procedure):
//  - detection from ESC telemetry, checked every 10 ms (Sec. VI-A): failure flags, telemetry
//    silence, and commanded-vs-measured speed mismatch;
//  - on a loss, switch from the healthy controller (HC) to the failed controller (FC): the
//    static-hover law with the failed columns removed from F1, F2 and b, d* recomputed by the
//    LP (GeometricController with a failed mask). A policy may also stop the rotor opposite
//    the failed one when the pair loss hovers with a larger margin (what Exp. 1-2 did);
//  - when the stopped rotors are available again they are restarted; once every one spins
//    faster than 16 Hz (the ESC's minimum closed-loop rate) the HC takes over and the
//    reference returns smoothly from where the vehicle is;
//  - a loss after which the remaining rotors cannot hover statically (Def. 6), or can only
//    below their minimum or above their maximum speed (analysis.hpp HoverAuthority), is
//    handled by a slow descent on the healthy law with the failed rotors off, and reported.
//  - the stop-opposite policy decides on the whole set of failed rotors (disabled_rotors);
//  - FailsafeConfig::allocation chooses the failed controller's allocation: the thesis'
//    mapper, or the limit-respecting one (controller.hpp AllocationMethod), prebuilt with
//    the controllers.
// update() neither throws nor allocates, except the first time an unforeseen combination of
// failed rotors needs its controller built (single losses and their pairs are prebuilt).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <numbers>
#include <span>
#include <vector>

#include "hil/core/controller.hpp"
#include "hil/core/motor.hpp"

namespace hil::core {

// Failure-flag bits of an ESC, as carried in DroneCAN esc.StatusExtended.status_flags
// (docs/dronecan.md). Shared by the virtual ESC, the SIL plant and the detector.
namespace esc_flags {
inline constexpr std::uint32_t kMotorFailed = 1u << 0;     // motor stopped by a failure
inline constexpr std::uint32_t kDegraded = 1u << 1;        // thrust efficiency below 100 %
inline constexpr std::uint32_t kStuck = 1u << 2;           // speed frozen, commands ignored
inline constexpr std::uint32_t kCommandTimeout = 1u << 3;  // no command for 200 ms: output zeroed
inline constexpr std::uint32_t kSpeedLimited = 1u << 4;    // command outside [w_min, w_max]
inline constexpr std::uint32_t kInitializing = 1u << 5;    // restarted (RestartNode): commands ignored for now
inline constexpr std::uint32_t kLoss = kMotorFailed | kStuck;
}  // namespace esc_flags

// What an ESC does and reports, stated once for the virtual ESC, the SIL plant and the bridge.
// No command this long and the output goes to zero (AP_Periph's ESC timeout).
inline constexpr double kEscCommandTimeout_s = 0.2;
inline constexpr double kRadpsPerRpm = 2.0 * std::numbers::pi / 60.0;
inline constexpr double kRpmPerRadps = 60.0 / (2.0 * std::numbers::pi);
// Node health from the failure flags, as DroneCAN NodeStatus.health and EscTelemetry's
// Health carry it (0 OK, 1 WARNING, 2 ERROR, 3 CRITICAL).
inline std::uint8_t esc_health(std::uint32_t flags) {
  using namespace esc_flags;
  if (flags & kMotorFailed) return 3;
  return (flags & (kCommandTimeout | kDegraded | kStuck)) ? 1 : 0;  // speed limiting is saturation, not a fault
}

// The flags a motor's own state raises (the ESC adds command timeout and speed limiting).
inline std::uint32_t motor_failure_flags(const MotorState& s) {
  std::uint32_t f = 0;
  if (s.mode == MotorMode::kFailed) f |= esc_flags::kMotorFailed;
  if (s.mode == MotorMode::kStuck) f |= esc_flags::kStuck;
  if (s.thrust_efficiency < 1.0) f |= esc_flags::kDegraded;
  return f;
}

enum class StopOpposite { kAuto, kAlways, kNever };
const char* to_string(StopOpposite s);

struct FailsafeConfig {
  double check_period_s = 0.010;  // flags polled every 10 ms (Sec. VI-A)
  // No ESC status this long = lost: ten 100 Hz Status periods, which 10 % frame loss never
  // drops in a row (the bridge's own "offline" after 300 ms follows AP_Periph and PX4 ESCs).
  double silence_timeout_s = 0.1;
  // |commanded - measured| above this fraction of w_max for `mismatch_hold_s` = lost, once
  // the rotor has followed a command of this controller.
  double mismatch_fraction = 0.2;
  double mismatch_hold_s = 0.1;
  double restart_speed_hz = 16.0;  // switch back to HC above this on every restarted rotor
  double return_time_s = 3.0;      // smooth return to the reference after switching back
  StopOpposite stop_opposite = StopOpposite::kAuto;
  // A failed rotor coasts down (seed 000 Sec. VII: thrust half-life 0.1 s). A healthy rotor
  // stopped on purpose follows the same decay, so the pair's moments keep cancelling instead
  // of the coasting rotor's moment acting alone.
  double spin_down_half_life_s = 0.1;
  // Seed 000 Sec. VII: "the actual current position in the moment of failure is used as new
  // reference position".
  bool hold_position_on_failure = false;
  double descent_rate_mps = 0.5;  // no static hover left: descend at this rate
  // The failed controller's allocation (issue 13): `thesis`, the wrench mapper of orelli2025
  // (5.12)-(5.17) with its saturation; `limits`, the limit-respecting programs of
  // limit_allocator.hpp and a turn to the hover attitude paced by the authority left.
  AllocationMethod allocation = AllocationMethod::kThesis;
};

// What the controller knows of rotor i from the ESC telemetry of this tick.
struct RotorReport {
  double omega_radps = 0.0;
  std::uint32_t flags = 0;
  bool online = false;
  double status_age_s = 0.0;
};

enum class FailsafeMode : std::uint8_t {
  kNominal,        // HC, every rotor in use
  kFailed,         // FC on the remaining rotors
  kRestarting,     // FC; the stopped rotors spin up
  kNoStaticHover,  // the remaining rotors cannot hover statically: descending
};
const char* to_string(FailsafeMode m);

struct FailsafeEvent {
  enum class Kind : std::uint8_t {
    kLossDetected,
    kSwitchedToFailed,
    kNoStaticHover,
    kRotorDegraded,
    kRestarting,
    kSwitchedToHealthy
  };
  Kind kind;
  double t_s;
  int rotor;           // -1 when not about one rotor
  std::uint32_t mask;  // failed (detections) or disabled (switches) rotors
  const char* reason;  // static text
};
const char* to_string(FailsafeEvent::Kind k);

// The rotor whose arm points most nearly opposite rotor i's (in the body xy plane).
int opposite_rotor(const Airframe& af, int i);
// The rotors to disable when `failed` rotors are lost under the policy: for kAuto, the
// opposite rotors are added when that set hovers statically with a larger margin (26).
std::uint32_t disabled_rotors(const Airframe& af, std::uint32_t failed, StopOpposite policy);

class FailsafeController {
 public:
  FailsafeController(const Airframe& af, const ControllerConfig& cc, const FailsafeConfig& fc);

  // One control tick at sim time t_s; telemetry has one entry per rotor (may be empty when
  // none has arrived yet: then nothing is detected).
  void update(double t_s, const MeasuredState& x, const ControllerReference& ref, std::span<const RotorReport> telemetry,
              double dt_s, ControllerOutput& out) noexcept;

  FailsafeMode mode() const { return mode_; }
  std::uint32_t failed_mask() const { return failed_; }
  std::uint32_t disabled_mask() const { return disabled_; }
  const GeometricController& active() const { return *active_; }
  std::span<const FailsafeEvent> events() const { return {events_.data(), n_events_}; }
  void clear_events() { n_events_ = 0; }

 private:
  void emit(FailsafeEvent::Kind k, double t, int rotor, std::uint32_t mask, const char* reason) noexcept;
  void detect(double t_s, std::span<const RotorReport> tel) noexcept;
  GeometricController* controller_for(std::uint32_t disabled) noexcept;
  void switch_to(double t_s, const MeasuredState& x, std::span<const RotorReport> tel) noexcept;

  Airframe af_;
  ControllerConfig cc_;
  FailsafeConfig fc_;
  int n_;
  std::vector<std::pair<std::uint32_t, std::unique_ptr<GeometricController>>> controllers_;  // by disabled mask
  GeometricController* active_ = nullptr;
  FailsafeMode mode_ = FailsafeMode::kNominal;
  std::uint32_t failed_ = 0, disabled_ = 0, degraded_warned_ = 0, seen_online_ = 0;
  std::uint32_t tracked_ = 0;  // rotors that have followed a command of this controller
  double next_check_s_ = 0.0;
  std::array<double, kMaxRotors> mismatch_since_s_{};
  RotorVector last_cmd_;
  RotorVector spin_down_from_radps_;  // speed of each rotor stopped on purpose, at the switch
  // Reference shaping: hold position on failure, descent, smooth return after switching back.
  bool ref_override_ = false;
  Eigen::Vector3d p_hold_W_m_ = Eigen::Vector3d::Zero();
  double t_switch_s_ = 0.0;
  bool returning_ = false;
  Eigen::Vector3d p_return_from_W_m_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_return_from_WB_ = Eigen::Quaterniond::Identity();
  std::array<FailsafeEvent, 32> events_{};
  std::size_t n_events_ = 0;
};

}  // namespace hil::core
