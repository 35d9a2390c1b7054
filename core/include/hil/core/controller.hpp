// Geometric controllers for statically hoverable multirotors (thesis orelli2025 ch. 5,
// after Michieletto et al.):
//  - static hover: position PD + gravity (5.4), R_d = R_w R_b from the preferential
//    direction d* (5.5-5.6), attitude law (5.10), wrench mapper u = F2^+ tau_r + b c
//    (5.12-5.17) with b from the hoverability LP;
//  - full pose, for fully actuated (D3) airframes: position and a reference attitude
//    tracked independently through u = F^+ [R^T f_r; tau_r], falling back to the static
//    hover law while that input would leave the rotor limits.
// Actuator limits are met without losing the moment priority: the thrust scale c is
// clamped first, and only if no c fits is the moment scaled down (keeping its direction).
// update() does not allocate or throw.
#pragma once

#include <cstdint>
#include <optional>

#include "hil/core/analysis.hpp"
#include "hil/core/limit_allocator.hpp"

namespace hil::core {

inline constexpr int kMaxRotors = 16;
using RotorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRotors, 1>;

enum class ControlLaw { kStaticHover, kFullPose };
// How the static-hover law maps its wrench to the rotors: the thesis' mapper (5.12)-(5.17)
// with its saturation, or the limit-respecting programs of limit_allocator.hpp plus a turn to
// the hover attitude paced by the remaining authority (issue 13, docs/analyze-json.md).
enum class AllocationMethod { kThesis, kLimits };
const char* to_string(AllocationMethod a);  // "thesis", "limits"
enum class ControlLawChoice { kAuto, kStaticHover, kFullPose };

struct ControllerGains {
  Eigen::Vector3d k_p = Eigen::Vector3d::Constant(1.0);      // N/m
  Eigen::Vector3d k_v = Eigen::Vector3d::Constant(1.0);      // N s/m
  Eigen::Vector3d k_R = Eigen::Vector3d::Constant(1.0);      // N m
  Eigen::Vector3d k_omega = Eigen::Vector3d::Constant(0.1);  // N m s
};

// Gains that place the position loop at 1.5 rad/s and the attitude loop at 15 rad/s,
// both damped 0.9, for the airframe's mass and (diagonal of the) inertia.
ControllerGains default_gains(const Airframe& af);

struct ControllerConfig {
  ControllerGains gains;
  ControlLawChoice law = ControlLawChoice::kAuto;  // auto: full pose when D3
  // Full pose resumes after the fallback once its input keeps this relative margin
  // inside the limits for `full_pose_resume_s`.
  double full_pose_resume_margin = 0.05;
  double full_pose_resume_s = 0.2;
  // Static-hover allocation (the failsafe sets kLimits on its failed controllers when asked).
  AllocationMethod allocation = AllocationMethod::kThesis;
  // kLimits: after begin_transition() the desired attitude turns from the vehicle's attitude
  // to the hover attitude R_w R_b along a quintic whose peak angular acceleration is this
  // fraction of the authority about the turn's axis (HoverAuthority::tilt_axis_acceleration),
  // with its rate and acceleration fed forward. 0 (default): no pacing, R_d is the hover
  // attitude at once and the allocator's moment priority within the limits makes the turn
  // as fast as the rotors allow. Measured on the tilt-hex losing rotors 1 and 6 (core test
  // loop, no ground; peak position error): 0.29 m unpaced (as the thesis' mapper), 2.05 /
  // 1.60 / 1.18 / 0.81 / 0.53 / 0.37 / 0.25 / 0.12 / 0.24 / 0.28 m paced at 0.25 / 0.5 / 1 / 2 /
  // 4 / 10 / 30 / 100 / 300 / 10^4 times the authority: slow turns fall, and the one better
  // value is a coincidence of timing, not a rule (docs/analyze-json.md).
  double transition_acceleration_fraction = 0.0;
};

struct MeasuredState {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();
};

struct ControllerReference {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WR = Eigen::Matrix3d::Identity();  // reference attitude R_r
};

struct ControllerOutput {
  RotorVector omega_cmd_radps;  // per rotor of the airframe; failed rotors 0
  ControlLaw law = ControlLaw::kStaticHover;
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();  // desired attitude R_d
  Eigen::Vector3d e_p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d e_R = Eigen::Vector3d::Zero();                 // (5.9)
  double psi = 0.0;                                              // (5.8)
  Eigen::Vector3d f_r_W_N = Eigen::Vector3d::Zero();             // (5.4)
  Eigen::Vector3d tau_r_B_Nm = Eigen::Vector3d::Zero();          // (5.10), as implemented
  Eigen::Vector3d spurious_force_W_N = Eigen::Vector3d::Zero();  // (5.21)
  uint32_t saturated_mask = 0;
  bool moment_scaled = false;
};

class GeometricController {
 public:
  // Throws std::invalid_argument (with the analysis' reason) when the airframe, with the
  // rotors of `failed_mask` removed, is not statically hoverable.
  GeometricController(const Airframe& af, const ControllerConfig& cfg, uint32_t failed_mask = 0);

  void update(const MeasuredState& x, const ControllerReference& ref, double dt_s, ControllerOutput& out) noexcept;

  // kLimits: the next update() starts the turn from the measured attitude to the hover
  // attitude (called by the failsafe at the switch); no effect with the thesis allocation.
  void begin_transition() noexcept { transition_pending_ = limits_.has_value(); }
  bool in_transition() const { return transition_active_; }
  double transition_duration_s() const { return transition_T_s_; }
  // The limit-respecting allocator (kLimits only).
  const LimitAllocator* limit_allocator() const { return limits_ ? &*limits_ : nullptr; }

  const StaticHover& hover() const { return hover_; }
  // Limit-aware authority of the rotors in use (analysis.hpp): whether their hover is inside
  // the speed limits and how much angular acceleration is left around it.
  const HoverAuthority& authority() const { return authority_; }
  const Eigen::Vector3d& d_star_B() const { return hover_.d_star_B; }
  bool full_pose_capable() const { return full_pose_capable_; }
  uint32_t failed_mask() const { return failed_mask_; }

 private:
  using Mat3N = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxRotors>;
  using MatN3 = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxRotors, 3>;
  using MatN6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxRotors, 6>;

  // Static-hover wrench mapper with saturation (5.14-5.17); returns u of the active rotors.
  void map_static_hover(const Eigen::Vector3d& f_r_W, const Eigen::Vector3d& tau_r, const Eigen::Matrix3d& R, RotorVector& u,
                        ControllerOutput& out) const noexcept;
  bool within_limits(const RotorVector& u, double margin) const noexcept;
  // kLimits: the programs of limit_allocator.hpp for (tau_r, f_r . R d*).
  void map_limits(const Eigen::Vector3d& f_r_W, const Eigen::Vector3d& tau_r, const Eigen::Matrix3d& R, RotorVector& u,
                  ControllerOutput& out) const noexcept;
  // The steps of update(), each named after the thesis equations it implements (controller.cpp).
  static Eigen::Vector3d attitude_error(const Eigen::Matrix3d& Rd, const Eigen::Matrix3d& R);
  Eigen::Vector3d attitude_moment(const Eigen::Vector3d& w, const Eigen::Vector3d& e_R, const Eigen::Vector3d& e_w) const;
  bool full_pose_step(const MeasuredState& x, const ControllerReference& ref, double dt_s, RotorVector& u,
                      ControllerOutput& out) noexcept;
  Eigen::Matrix3d hover_attitude(const Eigen::Vector3d& f_r_W, const Eigen::Matrix3d& R_WR) const;
  void paced_turn(const Eigen::Matrix3d& R, double dt_s, Eigen::Matrix3d& R_WD, Eigen::Vector3d& w_d,
                  Eigen::Vector3d& a_d) noexcept;
  void static_hover_step(const MeasuredState& x, const ControllerReference& ref, double dt_s, RotorVector& u,
                         ControllerOutput& out) noexcept;

  double mass_kg_;
  double gravity_mps2_;
  Eigen::Matrix3d J_B_;
  ControllerConfig cfg_;
  uint32_t failed_mask_;
  int n_all_;
  int n_;  // active rotors
  int active_[kMaxRotors];
  Mat3N F1_, F2_;
  MatN3 F2_pinv_;
  MatN6 F_pinv_;
  RotorVector b_;    // unit vector in ker F2, all entries > 0
  double F1b_norm_;  // |F1 b|
  RotorVector u_min_, u_max_;
  StaticHover hover_;
  HoverAuthority authority_;
  bool full_pose_capable_;
  bool full_pose_active_;
  double full_pose_ok_s_ = 0.0;
  std::optional<LimitAllocator> limits_;
  bool transition_pending_ = false, transition_active_ = false;
  double transition_t_s_ = 0.0, transition_T_s_ = 0.0, transition_angle_rad_ = 0.0;
  Eigen::Vector3d transition_axis_ = Eigen::Vector3d::UnitX();
};

}  // namespace hil::core
