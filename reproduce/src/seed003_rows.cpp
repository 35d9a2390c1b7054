// Seed 003 (morbidi2018) rows: the singularity conditions of eq. 6 on a sweep of the tilt
// angles, and the energy of Sec. IV with our BLDC model (eqs. 12-15) on the paper's trajectory.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "hil/config/airframe_file.hpp"
#include "hil/core/allocation.hpp"
#include "hil/core/analysis.hpp"
#include "hil/core/bldc.hpp"
#include "hil/core/geometry.hpp"
#include "rows_internal.hpp"

namespace hil::reproduce {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

// Eq. 6 (c_f = 1): det F = -54 c(a) c^2(b) (V s(a) c^2(b) + c s^2(b))^2 W,
// V = l c(a) + c s(a), W = l s(a) - c c(a), c = c_f^tau.
struct Eq6 {
  double det, V, W, k;
};
Eq6 eq6(double a, double b, double l, double c) {
  const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
  const double V = l * ca + c * sa, W = l * sa - c * ca, k = V * sa * cb * cb + c * sb * sb;
  return {-54 * ca * cb * cb * k * k * W, V, W, k};
}

}  // namespace

Row dual_tilt_row(const Context& c) {
  const config::AirframeFile af = config::load_airframe_file(c.airframes_dir + "/fast-hex.yaml");
  core::DualTiltHexarotorGeometry g = std::get<core::DualTiltHexarotorGeometry>(af.generator.value().geometry);
  const double l = g.arm_length_m;
  const double cft = af.generator->propulsion.c_tau_Nms2 / af.generator->propulsion.c_f_Ns2;  // c_f^tau [m]
  core::Propulsion unit = af.generator->propulsion;  // eq. 5 is per unit thrust: c_f = 1
  unit.c_f_Ns2 = 1.0;
  unit.c_tau_Nms2 = cft;
  std::vector<double> alphas, betas;
  for (int d = -90; d <= 90; d += 5) alphas.push_back(d * kDeg), betas.push_back(d * kDeg);
  alphas.push_back(std::atan(cft / l));   // Case 4 (eq. 8)
  alphas.push_back(-std::atan(l / cft));  // Case 3.1
  int points = 0, singular = 0, mismatches = 0;
  double worst = 0.0;
  const auto check = [&](double a, double b) {
    g.alpha_rad = a, g.beta_rad = b;
    const Eigen::MatrixXd F = core::allocation(core::make_dual_tilt_hexarotor(g, unit)).F();
    double hadamard = 1.0;
    for (int j = 0; j < F.cols(); ++j) hadamard *= F.col(j).norm();
    const Eq6 e = eq6(a, b, l, cft);
    worst = std::max(worst, std::abs(F.determinant() - e.det) / hadamard);
    const bool rank_deficient = core::numerical_rank(F, F.cwiseAbs().maxCoeff()) < 6;
    constexpr double kZero = 1e-12;  // each factor of (6) is O(l) or O(1)
    const bool eq6_zero = std::abs(std::cos(a)) < kZero || std::abs(std::cos(b)) < kZero || std::abs(e.k) < kZero ||
                          std::abs(e.W) < kZero;
    ++points;
    singular += rank_deficient ? 1 : 0;
    mismatches += rank_deficient != eq6_zero ? 1 : 0;
  };
  for (double a : alphas)
    for (double b : betas) check(a, b);
  // Case 3: the curve (7), beta = +-arctan(sqrt(-V s(alpha) / c)) (sin(alpha) under the root; as
  // printed the root is imaginary on the stated interval).
  for (double a : {-5 * kDeg, -30 * kDeg, -60 * kDeg, -85 * kDeg}) {
    const double b = std::atan(std::sqrt(-eq6(a, 0, l, cft).V * std::sin(a) / cft));
    check(a, b), check(a, -b);
  }
  Row r;
  r.id = "003-eq6";
  r.seed = "003";
  r.title = "det F(alpha, beta) of the dual-tilt hexarotor and its singular configurations";
  r.source = "seed 003 Sec. II-B, eq. (6), Cases 1-4, eqs. (7)-(8)";
  r.paper_value = "det(F) = -54 c(a) c^2(b) (V s(a) c^2(b) + c_f^tau s^2(b))^2 W; F singular iff c(a) = 0 (Case 1), c(b) = 0 "
                  "(Case 2), V s(a) c^2(b) + c_f^tau s^2(b) = 0 (Case 3), W = 0 i.e. alpha = arctan(c_f^tau / l) (Case 4)";
  r.our_value = fmt("%.0f configurations (alpha, beta in -90..90 step 5 deg, the critical alphas, Case-3 curve points): ", points) +
                fmt("max |det F - (6)| / Hadamard bound %.1e; %.0f rank-deficient, ", worst, singular) +
                fmt("%.0f where rank F < 6 and (6) = 0 disagree", mismatches);
  r.command = "hil analyze --family dual_tilt_hexarotor --sweep alpha=-90:90:5 --beta B (rank F), det F against (6)";
  r.tolerance = "det within 1e-11 of the Hadamard bound; the singular set exactly that of (6)";
  r.agrees = worst <= 1e-11 && mismatches == 0;
  r.reason = "Case 3 read with sin(alpha) under the root: beta = +-arctan(sqrt(-V s(alpha) / c_f^tau)) (as printed, "
             "+-arctan(sqrt(-V / c_f^tau) s(alpha)), it is imaginary on the stated interval); the missing (5,6) entry of (5) "
             "restored from (3)-(4).";
  if (!r.agrees) r.reason = "the determinant or the singular set differs (see data); " + r.reason;
  r.data = {{"configurations", points},
            {"rank_deficient", singular},
            {"mismatches", mismatches},
            {"max_det_difference_over_hadamard", worst},
            {"c_f_tau_m", cft},
            {"arm_m", l}};
  return r;
}

namespace {

// The paper's first test (Sec. IV): from the origin to [4, 6, 8] m, yaw 0 -> 45 deg, 15 s,
// rest to rest, at (alpha, beta) = (0, 0) and (55, 15) deg. The minimum-energy trajectory
// itself is not printed; we fly the minimum-jerk quintic between the same boundary states (an
// upper bound of the optimum). At (0, 0) the thrust tilts the body (rank-4 allocation of F);
// the fully actuated (55, 15) holds the body level (an assumption: the paper's attitude along
// its optimum is not printed) and F^-1 gives the inputs.
struct Flight {
  std::vector<Eigen::VectorXd> w_radps;  // per step, the six rotor speeds
  double dt_s = 1e-3;
};

Flight paper_trajectory_speeds(const config::AirframeFile& af, double alpha_rad, double beta_rad) {
  core::DualTiltHexarotorGeometry g = std::get<core::DualTiltHexarotorGeometry>(af.generator.value().geometry);
  g.alpha_rad = alpha_rad, g.beta_rad = beta_rad;
  const core::Allocation alloc = core::allocation(core::make_dual_tilt_hexarotor(g, af.generator->propulsion));
  const bool full = alpha_rad != 0.0 || beta_rad != 0.0;
  Eigen::MatrixXd A(full ? 6 : 4, 6);  // the wrench the inputs make: F, or thrust along z_B and the moments
  if (full) A = alloc.F();
  else A << alloc.F1.row(2), alloc.F2;
  const Eigen::MatrixXd A_pinv = A.completeOrthogonalDecomposition().pseudoInverse();
  const double T = 15.0, m = af.airframe.mass_kg, grav = af.airframe.gravity_mps2;
  const Eigen::Vector3d p_f(4, 6, 8);
  const double yaw_f = 45 * kDeg;
  const Eigen::Matrix3d J = af.airframe.J_B_kgm2;
  Flight f;
  const int n = static_cast<int>(T / f.dt_s);
  std::vector<Eigen::Matrix3d> R(static_cast<size_t>(n + 1));
  std::vector<Eigen::Vector3d> f_W(static_cast<size_t>(n + 1));
  for (int k = 0; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    const double sdd = (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);  // minimum jerk: 10s^3 - 15s^4 + 6s^5
    const double sp = 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5);
    const auto i = static_cast<size_t>(k);
    f_W[i] = m * (p_f * sdd + grav * Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d z = full ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(f_W[i].normalized());
    const Eigen::Vector3d xc(std::cos(yaw_f * sp), std::sin(yaw_f * sp), 0), y = z.cross(xc).normalized();
    R[i].col(0) = y.cross(z), R[i].col(1) = y, R[i].col(2) = z;
  }
  Eigen::Vector3d omega_prev = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<size_t>(k);
    const Eigen::AngleAxisd d(R[i].transpose() * R[i + 1]);
    const Eigen::Vector3d omega = d.axis() * d.angle() / f.dt_s;  // body rate over the step
    const Eigen::Vector3d tau = J * (omega - omega_prev) / f.dt_s + omega.cross(J * omega);
    omega_prev = omega;
    Eigen::VectorXd wrench(A.rows());
    if (full) wrench << R[i].transpose() * f_W[i], tau;
    else wrench << f_W[i].norm(), tau;
    const Eigen::VectorXd u = A_pinv * wrench;
    f.w_radps.push_back(u.cwiseMax(0.0).cwiseSqrt());
  }
  return f;
}

// Eq. 15 with eqs. 12-14 (core/bldc.hpp), the speeds scaled by `w_scale` (1: rad/s; 1/2pi: the
// speeds in rev/s, the unit Table I's c_f and c_tau are given in) and that drag coefficient.
double energy_J(const Flight& f, double w_scale, double c_tau, const core::BldcParams& p) {
  double E = 0.0;
  for (size_t k = 0; k < f.w_radps.size(); ++k)
    for (int i = 0; i < f.w_radps[k].size(); ++i) {
      const double w = w_scale * f.w_radps[k](i);
      const double w_dot = k + 1 < f.w_radps.size() ? w_scale * (f.w_radps[k + 1](i) - f.w_radps[k](i)) / f.dt_s : 0.0;
      E += core::bldc_electrical(p, w, w_dot, c_tau).power_W * f.dt_s;
    }
  return E;
}

}  // namespace

Row energy_row(const Context& c) {
  const config::AirframeFile af = config::load_airframe_file(c.airframes_dir + "/fast-hex.yaml");
  const Flight f = paper_trajectory_speeds(af, 0.0, 0.0);
  const Flight tilted = paper_trajectory_speeds(af, 55 * kDeg, 15 * kDeg);
  const core::BldcParams p;                                      // Table I, MK3638
  const double two_pi_sq = 4 * kPi * kPi;
  const double c_tau_si = af.generator->propulsion.c_tau_Nms2;  // per (rad/s)^2
  const double E_si = energy_J(f, 1.0, c_tau_si, p);
  const double E_rev = energy_J(f, 1.0 / (2 * kPi), c_tau_si * two_pi_sq, p);  // Table I's 1.896e-5 per (rev/s)^2
  const double E_tilted_si = energy_J(tilted, 1.0, c_tau_si, p), E_tilted_rev = energy_J(tilted, 1.0 / (2 * kPi), c_tau_si * two_pi_sq, p);
  // Hover: per rotor T = mg/6 at w_h; momentum theory's ideal power T^1.5 / sqrt(2 rho A) is a
  // floor for the shaft power c_tau w^3 of any real propeller (rho = 1.225 kg/m^3, r = 0.1524 m).
  const double T = af.airframe.weight_N() / 6, w_h = std::sqrt(T / af.generator->propulsion.c_f_Ns2);
  const double P_ideal = std::pow(T, 1.5) / std::sqrt(2 * 1.225 * kPi * 0.1524 * 0.1524);
  const double P_shaft_si = c_tau_si * std::pow(w_h, 3);
  const double P_shaft_rev = c_tau_si * two_pi_sq * std::pow(w_h / (2 * kPi), 2) * (w_h / (2 * kPi));
  constexpr double kPaperJ = 1693.3;
  Row r;
  r.id = "003-energy";
  r.seed = "003";
  r.title = "energy of the FAST-Hex (alpha = beta = 0) from the origin to [4, 6, 8] m, yaw 45 deg, in 15 s";
  r.source = "seed 003 Sec. IV, eqs. (12)-(17), Table I";
  r.paper_value = "\"the total energy consumed was 1.6933 kJ\" (alpha = beta = 0; 2.6404 kJ at alpha 55, beta 15 deg)";
  r.our_value = fmt("%.1f kJ (SI: Table I's c_f, c_tau per (rev/s)^2 converted to rad/s, w in rad/s in eq. 12); ", E_si / 1e3) +
                fmt("%.2f kJ with w in rev/s in eq. 12; at alpha 55, beta 15 deg (level body): %.1f kJ SI, ", E_rev / 1e3, E_tilted_si / 1e3) +
                fmt("%.2f kJ rev/s: ratio to alpha = beta = 0 %.2f (SI), %.2f (rev/s), the paper's 2.6404 / 1.6933 = 1.56",
                    E_tilted_rev / 1e3, E_tilted_si / E_si, E_tilted_rev / E_rev);
  r.command = "hil reproduce --only 003-energy: core::bldc_electrical (eqs. 12-14) integrated (eq. 15) on a minimum-jerk flight, "
              "rotor speeds from the rank-4 allocation of F(0, 0) (and F(55, 15 deg)^-1, level body)";
  r.tolerance = "10 % of 1.6933 kJ";
  r.agrees = std::abs(E_si - kPaperJ) <= 0.1 * kPaperJ;
  r.reason =
      fmt("In SI units the hover alone costs 6 x %.1f W for 15 s: Table I's motor (T_f = 0.04 N m, K_E = 9.5493/760 V s/rad, "
          "R = 0.07 ohm) at w_h = %.1f rad/s (the paper's own 2 pi sqrt(mg/(6 c_f)) = 395.483 rad/s, i.e. c_f per (rev/s)^2). ",
          core::bldc_electrical(p, w_h, 0, c_tau_si).power_W, w_h) +
      fmt("The paper's 1.69 kJ comes within reach only if eq. 12 is fed w in rev/s with the per-(rev/s)^2 coefficients (%.2f kJ, "
          "%+.0f %%; no other mix of rev/s and rad/s in eqs. 12-14 comes closer): then the propeller's shaft power c_tau w^3 is %.1f W per rotor, ",
          E_rev / 1e3, 100 * (E_rev - kPaperJ) / kPaperJ, P_shaft_rev) +
      fmt("below momentum theory's ideal hover power of %.1f W for %.2f N on a 0.1524 m propeller, which no propeller can beat ",
          P_ideal, T) +
      fmt("(SI: %.1f W). Table I's units therefore allow the SI figure, not 1.69 kJ. Also stated: w_h = 356.047 rad/s (3400 rpm) in "
          "the same sentence as 395.483 rad/s; the optimal trajectory is not printed, so ours is a minimum-jerk flight between the "
          "same boundary states (an upper bound of the optimum; the hover dominates either way).",
          P_shaft_si) +
      fmt(" The ratio of the tilted (55, 15 deg) to the untilted flight, which does not depend on the unit reading of the scale, "
          "is %.2f (SI) / %.2f (rev/s) with a level body against the paper's 1.56: the paper does not print the attitude along "
          "its tilted optimum, and hover at alpha 55, beta 15 deg needs 1 / (cos 55 cos 15) = 1.80 times the inputs.",
          E_tilted_si / E_si, E_tilted_rev / E_rev);
  r.data = {{"paper_kJ", kPaperJ / 1e3},
            {"ours_si_kJ", E_si / 1e3},
            {"ours_w_in_revps_kJ", E_rev / 1e3},
            {"paper_tilted_kJ", 2.6404},
            {"ours_tilted_si_kJ", E_tilted_si / 1e3},
            {"ours_tilted_w_in_revps_kJ", E_tilted_rev / 1e3},
            {"hover_speed_radps", w_h},
            {"ideal_hover_power_per_rotor_W", P_ideal},
            {"shaft_power_per_rotor_si_W", P_shaft_si},
            {"shaft_power_per_rotor_revps_W", P_shaft_rev}};
  return r;
}

}  // namespace hil::reproduce
