#include "hil/core/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hil::core {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

// Diagonal gain times vector.
Eigen::Vector3d ref_gain(const Eigen::Vector3d& k, const Eigen::Vector3d& v) { return k.cwiseProduct(v); }

// Moore-Penrose pseudo-inverse through the SVD (construction time only).
Eigen::MatrixXd pinv(const Eigen::MatrixXd& M) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  const double tol = 1e-12 * (s.size() ? s[0] : 0.0);
  Eigen::VectorXd inv = s;
  for (Eigen::Index i = 0; i < s.size(); ++i) inv[i] = s[i] > tol ? 1.0 / s[i] : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

static_assert(kMaxAllocatorRotors == kMaxRotors);

const char* to_string(AllocationMethod a) { return a == AllocationMethod::kLimits ? "limits" : "thesis"; }

ControllerGains default_gains(const Airframe& af) {
  constexpr double kWp = 1.5, kWr = 15.0, kZeta = 0.9;
  ControllerGains g;
  g.k_p.setConstant(af.mass_kg * kWp * kWp);
  g.k_v.setConstant(2.0 * kZeta * af.mass_kg * kWp);
  const Eigen::Vector3d J = af.J_B_kgm2.diagonal();
  g.k_R = J * kWr * kWr;
  g.k_omega = J * 2.0 * kZeta * kWr;
  return g;
}

GeometricController::GeometricController(const Airframe& af, const ControllerConfig& cfg, uint32_t failed_mask)
    : mass_kg_(af.mass_kg),
      gravity_mps2_(af.gravity_mps2),
      J_B_(af.J_B_kgm2),
      cfg_(cfg),
      failed_mask_(failed_mask),
      n_all_(af.n_rotors()),
      n_(0) {
  if (n_all_ > kMaxRotors) throw std::invalid_argument("at most 16 rotors are supported");
  std::vector<int> failed;
  for (int i = 0; i < n_all_; ++i) {
    if ((failed_mask >> i) & 1u) {
      failed.push_back(i);
    } else {
      active_[n_++] = i;
    }
  }
  const AirframeAnalysis a = analyze_airframe(af, failed, false);
  hover_ = a.hover;
  authority_ = a.authority;
  if (!hover_.statically_hoverable) {
    std::string why = !hover_.rank_F2_full      ? "rank F2 < 3: the rotors cannot produce every moment"
                      : !hover_.positive_kernel ? "no u > 0 in ker F2: some moment direction is lost (26)"
                                                : "no u >= 0 in ker F2 gives a force (28)";
    throw std::invalid_argument(af.name + " is not statically hoverable with rotors " +
                                (failed.empty() ? std::string("all healthy") : "lost") + ": " + why);
  }
  F1_ = a.allocation.F1;
  F2_ = a.allocation.F2;
  F2_pinv_ = pinv(a.allocation.F2);
  b_ = hover_.u_bar.normalized();  // (5.15): unit b in ker F2
  F1b_norm_ = (F1_ * b_).norm();
  full_pose_capable_ = a.actuation.D3 && n_ >= 6;
  if (full_pose_capable_) F_pinv_ = pinv(a.allocation.F());
  u_min_.resize(n_);
  u_max_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    const Rotor& r = af.rotors[static_cast<size_t>(active_[j])];
    u_min_[j] = r.min_input();
    u_max_[j] = r.max_input();
  }
  if (cfg.allocation == AllocationMethod::kLimits) {
    limits_.emplace(a.allocation.F1, a.allocation.F2, hover_.d_star_B, Eigen::VectorXd(u_min_), Eigen::VectorXd(u_max_));
  }
  full_pose_active_ = full_pose_capable_ && cfg.law != ControlLawChoice::kStaticHover;
  if (cfg.law == ControlLawChoice::kFullPose && !full_pose_capable_) {
    throw std::invalid_argument(af.name + " is not fully actuated (D3): the full-pose law needs rank F = 6");
  }
}

bool GeometricController::within_limits(const RotorVector& u, double margin) const noexcept {
  for (int j = 0; j < n_; ++j) {
    const double span = u_max_[j] - u_min_[j];
    if (u[j] < u_min_[j] + margin * span || u[j] > u_max_[j] - margin * span) return false;
  }
  return true;
}

void GeometricController::map_static_hover(const Eigen::Vector3d& f_r_W, const Eigen::Vector3d& tau_r, const Eigen::Matrix3d& R,
                                           RotorVector& u, ControllerOutput& out) const noexcept {
  const Eigen::Vector3d Rd = R * hover_.d_star_B;
  RotorVector u_tau = F2_pinv_ * tau_r;  // (5.14)
  // (5.17): thrust scale along b that best matches f_r given the moment's own force.
  const double c_des = (f_r_W - R * (F1_ * u_tau)).dot(Rd) / F1b_norm_;
  // Interval of c keeping s u_tau + b c within the limits (b > 0 entrywise).
  auto c_range = [&](double s, double& lo, double& hi) {
    lo = -kInf;
    hi = kInf;
    for (int j = 0; j < n_; ++j) {
      lo = std::max(lo, (u_min_[j] - s * u_tau[j]) / b_[j]);
      hi = std::min(hi, (u_max_[j] - s * u_tau[j]) / b_[j]);
    }
    return lo <= hi;
  };
  double s = 1.0, lo = 0.0, hi = 0.0;
  if (!c_range(1.0, lo, hi)) {
    // Largest moment scale that still fits some thrust (bisection, no allocation).
    double ok = 0.0, bad = 1.0;
    c_range(0.0, lo, hi);
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (ok + bad);
      double l = 0.0, h = 0.0;
      if (c_range(mid, l, h))
        ok = mid;
      else
        bad = mid;
    }
    s = ok;
    c_range(s, lo, hi);
    out.moment_scaled = true;
  }
  const double c = lo <= hi ? std::clamp(c_des, lo, hi) : c_des;
  u = s * u_tau + b_ * c;  // (5.12), (5.15)
  out.tau_r_B_Nm = s * tau_r;
  // Spurious force (5.21): the part of R F1 u_tau off the preferential direction.
  const Eigen::Vector3d f_tau = R * (F1_ * (s * u_tau));
  out.spurious_force_W_N = f_tau - Rd * Rd.dot(f_tau);
}

void GeometricController::map_limits(const Eigen::Vector3d& f_r_W, const Eigen::Vector3d& tau_r, const Eigen::Matrix3d& R,
                                     RotorVector& u, ControllerOutput& out) const noexcept {
  const Eigen::Vector3d Rd = R * hover_.d_star_B;
  // The thrust along d* the position loop asks for: as (5.17), f_r . R d*.
  const LimitAllocator::Result r = limits_->solve(tau_r, f_r_W.dot(Rd), u);
  out.moment_scaled = r.moment_scale < 1.0 - 1e-12;
  out.tau_r_B_Nm = r.moment_scale * tau_r;
  const Eigen::Vector3d f = R * (F1_ * u);
  out.spurious_force_W_N = f - Rd * Rd.dot(f);  // (5.21) for this input
}

// (5.9): e_R = 1/2 vee(R_d^T R - R^T R_d).
Eigen::Vector3d GeometricController::attitude_error(const Eigen::Matrix3d& Rd, const Eigen::Matrix3d& R) {
  return 0.5 * vee(Rd.transpose() * R - R.transpose() * Rd);
}

// (5.10): tau_r = w x J w - K_R e_R - K_w e_w (e_w = w when the reference turns not).
Eigen::Vector3d GeometricController::attitude_moment(const Eigen::Vector3d& w, const Eigen::Vector3d& e_R,
                                                     const Eigen::Vector3d& e_w) const {
  return w.cross(J_B_ * w) - cfg_.gains.k_R.cwiseProduct(e_R) - cfg_.gains.k_omega.cwiseProduct(e_w);
}

// Full pose: R_d = R_r, wrench [R^T f_r; tau_r] through F^+; the switch to and from the static
// hover law on the rotor limits. True (u and out written) while the full-pose law flies.
bool GeometricController::full_pose_step(const MeasuredState& x, const ControllerReference& ref, double dt_s, RotorVector& u,
                                         ControllerOutput& out) noexcept {
  const Eigen::Matrix3d& R = x.R_WB;
  const Eigen::Vector3d& w = x.omega_B_radps;
  const Eigen::Matrix3d& Rd = ref.R_WR;
  const Eigen::Vector3d e_R = attitude_error(Rd, R);
  const Eigen::Vector3d tau = attitude_moment(w, e_R, w);
  Eigen::Matrix<double, 6, 1> wrench;
  wrench << R.transpose() * out.f_r_W_N, tau;
  u = F_pinv_ * wrench;
  const bool fits = within_limits(u, 0.0);
  const bool fits_with_margin = within_limits(u, cfg_.full_pose_resume_margin);
  if (full_pose_active_ && !fits) {
    full_pose_active_ = false;  // fall back: the rotors cannot give this lateral force
    full_pose_ok_s_ = 0.0;
  } else if (!full_pose_active_) {
    full_pose_ok_s_ = fits_with_margin ? full_pose_ok_s_ + dt_s : 0.0;
    if (full_pose_ok_s_ >= cfg_.full_pose_resume_s || cfg_.law == ControlLawChoice::kFullPose) {
      full_pose_active_ = fits;
    }
  }
  if (!full_pose_active_) return false;
  out.R_WD = Rd;
  out.e_R = e_R;
  out.tau_r_B_Nm = tau;
  out.spurious_force_W_N.setZero();  // D3: no force is tied to the moment
  return true;
}

// (5.5)-(5.6): R_d = R_w R_b with R_b d* = e3 and R_w e3 = f_r / |f_r|, heading from R_r.
Eigen::Matrix3d GeometricController::hover_attitude(const Eigen::Vector3d& f_r_W, const Eigen::Matrix3d& R_WR) const {
  const Eigen::Matrix3d R_b = Eigen::Quaterniond::FromTwoVectors(hover_.d_star_B, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double f_norm = f_r_W.norm();
  const Eigen::Vector3d w3 = f_norm > 1e-9 ? Eigen::Vector3d(f_r_W / f_norm) : Eigen::Vector3d::UnitZ();
  Eigen::Vector3d y = w3.cross(R_WR.col(0));
  if (y.norm() < 1e-6) y = w3.cross(R_WR.col(1));  // heading along the thrust: use e2
  y.normalize();
  Eigen::Matrix3d R_w;
  R_w << y.cross(w3), y, w3;
  return R_w * R_b;
}

// Limit-aware: the turn from the attitude at the switch to the hover attitude R_d = R_w R_b is
// paced so that its angular acceleration stays within the authority left (issue 13). Turns
// R_d by the offset still left; w_d, a_d: the turn's rate and acceleration in the frame of R_d.
void GeometricController::paced_turn(const Eigen::Matrix3d& R, double dt_s, Eigen::Matrix3d& R_WD, Eigen::Vector3d& w_d,
                                     Eigen::Vector3d& a_d) noexcept {
  if (transition_pending_) {
    transition_pending_ = false;
    const Eigen::AngleAxisd offset(Eigen::Matrix3d(R_WD.transpose() * R));  // R = R_d(0): no jump
    const double a_max = cfg_.transition_acceleration_fraction *
                         std::max(authority_.tilt_axis_acceleration_radps2, authority_.angular_acceleration_margin_radps2);
    transition_angle_rad_ = offset.angle();
    transition_axis_ = offset.axis();
    transition_t_s_ = 0.0;
    // Quintic blend: peak |phi''| = 10 / sqrt(3) theta / T^2 at a_max.
    transition_T_s_ =
        a_max > 0.0 && transition_angle_rad_ > 1e-3 ? std::sqrt(10.0 / std::sqrt(3.0) * transition_angle_rad_ / a_max) : 0.0;
    transition_active_ = transition_T_s_ > 0.0;
  }
  if (!transition_active_) return;
  const double T = transition_T_s_, tau_n = std::clamp(transition_t_s_ / T, 0.0, 1.0);
  const double sigma = tau_n * tau_n * tau_n * (10.0 - 15.0 * tau_n + 6.0 * tau_n * tau_n);
  const double dsigma = 30.0 * tau_n * tau_n * (1.0 - tau_n) * (1.0 - tau_n) / T;
  const double ddsigma = 60.0 * tau_n * (1.0 - tau_n) * (1.0 - 2.0 * tau_n) / (T * T);
  // R_d = R_w R_b Exp((1 - sigma) theta a): the offset left shrinks to zero.
  R_WD = R_WD * Eigen::AngleAxisd((1.0 - sigma) * transition_angle_rad_, transition_axis_).toRotationMatrix();
  w_d = -dsigma * transition_angle_rad_ * transition_axis_;
  a_d = -ddsigma * transition_angle_rad_ * transition_axis_;
  transition_t_s_ += dt_s;
  transition_active_ = transition_t_s_ < T;
}

// The static-hover law: R_d (5.5)-(5.6), e_R (5.9), tau_r (5.10) and the wrench mapper, the
// thesis' (5.12)-(5.17) or the limit-respecting one with the paced turn's feed-forward.
void GeometricController::static_hover_step(const MeasuredState& x, const ControllerReference& ref, double dt_s,
                                            RotorVector& u, ControllerOutput& out) noexcept {
  const Eigen::Matrix3d& R = x.R_WB;
  const Eigen::Vector3d& w = x.omega_B_radps;
  out.R_WD = hover_attitude(out.f_r_W_N, ref.R_WR);
  if (!limits_) {
    out.e_R = attitude_error(out.R_WD, R);
    // (5.10) drives w itself to zero.
    map_static_hover(out.f_r_W_N, attitude_moment(w, out.e_R, w), R, u, out);
    return;
  }
  Eigen::Vector3d w_d = Eigen::Vector3d::Zero(), a_d = Eigen::Vector3d::Zero();  // in the frame of R_d
  paced_turn(R, dt_s, out.R_WD, w_d, a_d);
  const Eigen::Matrix3d& Rd = out.R_WD;
  out.e_R = attitude_error(Rd, R);
  // (5.10) with the turn's feed-forward (the reference's own rate and acceleration).
  const Eigen::Matrix3d RtRd = R.transpose() * Rd;
  const Eigen::Vector3d e_w = w - RtRd * w_d;
  const Eigen::Vector3d tau = attitude_moment(w, out.e_R, e_w) + J_B_ * (RtRd * a_d);
  map_limits(out.f_r_W_N, tau, R, u, out);
}

void GeometricController::update(const MeasuredState& x, const ControllerReference& ref, double dt_s,
                                 ControllerOutput& out) noexcept {
  out.moment_scaled = false;
  out.saturated_mask = 0;
  out.e_p_W_m = x.p_W_m - ref.p_W_m;
  // (5.4) position PD plus gravity.
  out.f_r_W_N = -ref_gain(cfg_.gains.k_p, out.e_p_W_m) - ref_gain(cfg_.gains.k_v, x.v_W_mps) +
                mass_kg_ * gravity_mps2_ * Eigen::Vector3d::UnitZ();

  RotorVector u(n_);
  const bool use_full_pose = full_pose_capable_ && cfg_.law != ControlLawChoice::kStaticHover && full_pose_step(x, ref, dt_s, u, out);
  if (!use_full_pose) static_hover_step(x, ref, dt_s, u, out);
  out.law = use_full_pose ? ControlLaw::kFullPose : ControlLaw::kStaticHover;
  out.psi = 0.5 * (3.0 - (out.R_WD.transpose() * x.R_WB).trace());  // (5.8)

  out.omega_cmd_radps.setZero(n_all_);
  for (int j = 0; j < n_; ++j) {
    double uj = u[j];
    if (uj <= u_min_[j] + 1e-9 * u_max_[j] || uj >= u_max_[j] * (1.0 - 1e-9)) out.saturated_mask |= 1u << active_[j];
    uj = std::clamp(uj, u_min_[j], u_max_[j]);
    out.omega_cmd_radps[active_[j]] = std::sqrt(uj);
  }
}

}  // namespace hil::core
