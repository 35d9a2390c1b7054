// Behaviour of the analysis API that the CLI and controllers rely on (the papers'
// closed forms are checked separately in test_paper_results.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "hil/core/analysis.hpp"
#include "hil/core/geometry.hpp"

using namespace hil::core;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Airframe hexarotor(double alpha_deg, double beta_deg, double gamma_deg, const Propulsion& prop, double mass_kg, double arm_m) {
  Airframe af;
  af.name = "test";
  af.mass_kg = mass_kg;
  af.gravity_mps2 = 9.8066;
  af.rotors = make_hexarotor({alpha_deg * kDeg, beta_deg * kDeg, gamma_deg * kDeg, arm_m, 0.0, SpinDirection::kCw}, prop);
  return af;
}
}  // namespace

TEST(Analysis, NumericalRankUsesScale) {
  Eigen::MatrixXd M(2, 2);
  M << 1e-6, 0, 0, 1e-18;
  EXPECT_EQ(numerical_rank(M, 1e-6), 1);
  EXPECT_EQ(numerical_rank(Eigen::MatrixXd::Zero(3, 3), 0.0), 0);
}

TEST(Analysis, KernelBasisIsOrthonormalAndInKernel) {
  const auto a = allocation(make_hexarotor({0.6, 0.4, 0, 0.4, 0, SpinDirection::kCw}, {1e-5, 2e-7, 0, 900, 0.005}));
  const Eigen::MatrixXd B2 = kernel_basis(a.F2);
  ASSERT_EQ(B2.cols(), 3);
  EXPECT_TRUE((B2.transpose() * B2).isApprox(Eigen::MatrixXd::Identity(3, 3), 1e-12));
  EXPECT_LT((a.F2 * B2).norm(), 1e-12 * a.F2.norm());
}

// FAST-Hex (seed 003 Table I) with alpha = beta = 0: the paper states the hover speed
// 2 pi sqrt(m g / (6 c_f)) = 395.483 rad/s, c_f given per (rev/s)^2 = 9.902e-4 N s^2.
// The formula with the paper's own m = 2.4 kg, g = 9.8066 gives 395.465 rad/s; the
// printed value is 0.005 % higher (rounded inputs), hence the 0.02 rad/s tolerance.
TEST(Analysis, HoverSpeedOfFlatFastHexMatchesSeed003) {
  const double c_f_radps = 9.902e-4 / std::pow(2 * std::numbers::pi, 2);
  const double c_tau_radps = 1.896e-5 / std::pow(2 * std::numbers::pi, 2);
  const Airframe af = hexarotor(0, 0, 0, {c_f_radps, c_tau_radps, 0.0, 750.0, 0.005}, 2.4, 0.315);
  const AirframeAnalysis r = analyze_airframe(af, {}, false);
  ASSERT_TRUE(r.hover.statically_hoverable);
  ASSERT_TRUE(r.hover_input.defined);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.hover_input.speed_radps[i], 395.483, 0.02);
  EXPECT_TRUE(r.hover_input.within_limits);
  EXPECT_NEAR(r.hover_input.percent_of_max[0], 100.0 * 395.483 / 750.0, 0.01);
  EXPECT_TRUE(r.hover.d_star_B.isApprox(Eigen::Vector3d::UnitZ(), 1e-9));
  // Balanced u: the margin is exactly 1/6 (u = 1/6 in every rotor).
  EXPECT_NEAR(r.hover.hover_margin, 1.0 / 6.0, 1e-9);
}

TEST(Analysis, HoverBeyondMaxSpeedIsReportedOutOfLimits) {
  const Airframe af = hexarotor(0, 0, 0, {1e-5, 2e-7, 0.0, 100.0, 0.005}, 10.0, 0.4);
  const AirframeAnalysis r = analyze_airframe(af, {}, false);
  ASSERT_TRUE(r.hover_input.defined);
  EXPECT_FALSE(r.hover_input.within_limits);
  EXPECT_GT(r.hover_input.percent_of_max.maxCoeff(), 100.0);
}

TEST(Analysis, TooFewRotorsCannotHover) {
  Airframe af = hexarotor(0, 0, 0, {1e-5, 2e-7, 0.0, 900.0, 0.005}, 1.0, 0.4);
  const AirframeAnalysis r = analyze_airframe(af, {0, 1, 2, 3}, false);
  EXPECT_EQ(r.active.size(), 2u);
  EXPECT_FALSE(r.hover.rank_F2_full);
  EXPECT_FALSE(r.hover.statically_hoverable);
  EXPECT_FALSE(r.hover_input.defined);
  EXPECT_EQ(r.robustness, Robustness::kFullyVulnerable);
}

TEST(Analysis, FailedRotorsAreValidated) {
  const Airframe af = hexarotor(0, 0, 0, {1e-5, 2e-7, 0.0, 900.0, 0.005}, 1.0, 0.4);
  EXPECT_THROW(analyze_airframe(af, {6}, false), std::invalid_argument);
  EXPECT_THROW(analyze_airframe(af, {-1}, false), std::invalid_argument);
  // Duplicates collapse.
  EXPECT_EQ(analyze_airframe(af, {2, 2}, false).active.size(), 5u);
}

TEST(Analysis, PairsEnumerateEveryDoubleLoss) {
  const Airframe af = hexarotor(35, 25, 0, {2.5e-5, 4.8e-7, 0.0, 700.0, 0.005}, 1.8, 0.37);
  const AirframeAnalysis r = analyze_airframe(af, {}, true);
  EXPECT_EQ(r.single_losses.size(), 6u);
  EXPECT_EQ(r.pair_losses.size(), 15u);
  // Losing an opposite pair (what the Tilt-Hex recovery does) keeps static hover.
  for (const LossCase& lc : r.pair_losses) {
    if (lc.lost == std::vector<int>{0, 3}) {
      EXPECT_TRUE(lc.hover.statically_hoverable);
    }
  }
}

TEST(Analysis, HoverInputBalancesTheWeightWithZeroMoment) {
  const Airframe af = hexarotor(35, 25, 0, {2.5e-5, 4.8e-7, 0.0, 700.0, 0.005}, 1.8, 0.37);
  const AirframeAnalysis r = analyze_airframe(af, {0}, false);
  ASSERT_TRUE(r.hover.statically_hoverable);
  const Eigen::Vector3d f = r.allocation.F1 * r.hover_input.u;
  const Eigen::Vector3d tau = r.allocation.F2 * r.hover_input.u;
  EXPECT_NEAR(f.norm(), af.weight_N(), 1e-9 * af.weight_N());
  EXPECT_TRUE(f.normalized().isApprox(r.hover.d_star_B, 1e-9));
  EXPECT_LT(tau.norm(), 1e-9);
  EXPECT_GT(r.hover_input.u.minCoeff(), 0.0);
  const Eigen::VectorXd all = expand_to_all(r.hover_input.speed_radps, r.active, 6);
  EXPECT_EQ(all[0], 0.0);
  EXPECT_EQ(all[1], r.hover_input.speed_radps[0]);
}

// ---- the preferential direction where (26) fails and (28) holds (issue 11) -----------------

namespace {

// Independent of the LPs: the leximin point (maximise the smallest entry, then the next
// smallest, ...) of P = {u >= 0 : F2 u = 0, sum u = 1} for five rotors with rank F2 = 3,
// where P is a segment: ker F2 is a plane (FullPivLU's kernel), sum u = 1 cuts a line
// u(s) = a + s b in it. Every entry is linear in s, so the order of the sorted entries
// changes only where two entries cross; the leximin point is the best of those crossings and
// the two ends of the segment, compared as sorted vectors.
std::optional<Eigen::VectorXd> leximin_on_segment(const Eigen::MatrixXd& F2) {
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(F2 / F2.cwiseAbs().maxCoeff());
  const Eigen::MatrixXd B = lu.kernel();
  EXPECT_EQ(B.cols(), 2);
  const Eigen::Vector2d w = B.transpose() * Eigen::VectorXd::Ones(B.rows());
  const Eigen::VectorXd a = B * (w / w.squaredNorm());           // sum a = 1
  const Eigen::VectorXd b = B * Eigen::Vector2d(-w.y(), w.x());  // sum b = 0
  double lo = -1e300, hi = 1e300;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (std::abs(b[i]) < 1e-14) {
      if (a[i] < -1e-12) return std::nullopt;
    } else if (b[i] > 0) {
      lo = std::max(lo, -a[i] / b[i]);
    } else {
      hi = std::min(hi, -a[i] / b[i]);
    }
  }
  if (lo > hi) return std::nullopt;
  std::vector<double> candidates = {lo, hi};
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    for (Eigen::Index j = i + 1; j < a.size(); ++j) {
      if (std::abs(b[i] - b[j]) < 1e-14) continue;
      const double s = (a[j] - a[i]) / (b[i] - b[j]);
      if (s > lo && s < hi) candidates.push_back(s);
    }
  }
  Eigen::VectorXd best;
  std::vector<double> best_sorted;
  for (double s : candidates) {
    const Eigen::VectorXd u = a + s * b;
    std::vector<double> sorted(u.data(), u.data() + u.size());
    std::sort(sorted.begin(), sorted.end());
    bool better = best_sorted.empty();
    for (size_t k = 0; k < sorted.size() && !better; ++k) {
      if (sorted[k] > best_sorted[k] + 1e-12) better = true;
      if (sorted[k] < best_sorted[k] - 1e-12) break;
    }
    if (better) {
      best = u;
      best_sorted = sorted;
    }
  }
  return best;
}

const Propulsion kTiltHexProp{2.50821e-5, 4.80263e-7, 100.53, 691.69, 0.005};

std::vector<Rotor> hexarotor_rotors(double alpha_deg, double beta_deg, double gamma_deg, double coaxial_m = 0.0) {
  return make_hexarotor({alpha_deg * kDeg, beta_deg * kDeg, gamma_deg * kDeg, 0.3726, coaxial_m, SpinDirection::kCw},
                        kTiltHexProp);
}

std::vector<Rotor> without(std::vector<Rotor> rotors, int k) {
  rotors.erase(rotors.begin() + k);
  return rotors;
}

}  // namespace

// The (35, 0, 0) alpha-hex (seed 000 Prop. 6) with rotor 1 lost: (26) fails, (28) holds.
// Closed form: rotor i sits at theta_i = (i-1) 60 deg with z_i = -s_i e_t,i + cos(a) e3,
// s_i = (-1)^(i-1) sin(a), e_t the arm's tangent; its drag sign is sigma_i = (-1)^(i-1). Then
// F2 column i = sigma_i (c_tau cos a - c_f l sin a) e3 - (c_f l cos a + c_tau sin a) e_t,i, so
// F2 u = 0 says sum sigma_i u_i = 0 and sum u_i e_t,i = 0. With u_1 = 0 these force u_4 = 0,
// u_5 = u_2, u_6 = u_3: P = {(0, x, y, 0, x, y) : x + y = 1/2}, whose leximin point is
// x = y = 1/4, and F1 u = c_f (cos a e3 - sin a sum sigma_i u_i e_t,i) = c_f (0, sin a / 2, cos a).
// The solver's vertices (x = 0 or y = 0, where the old code took d* from) tilt d* by about 30 deg
// more: (-/+0.497, 0.287, 0.819).
TEST(Analysis, PreferentialDirectionWithoutPositiveKernelIsTheLeximinOne) {
  const double alpha = 35.0 * kDeg;
  const std::vector<Rotor> rotors = without(hexarotor_rotors(35, 0, 0), 0);
  const StaticHover h = analyze_static_hover(allocation(rotors));
  ASSERT_FALSE(h.positive_kernel);
  ASSERT_TRUE(h.force_in_kernel);
  EXPECT_EQ(h.hover_margin, 0.0);
  const Eigen::Vector3d d_closed = Eigen::Vector3d(0.0, std::sin(alpha) / 2, std::cos(alpha)).normalized();
  EXPECT_LT((h.d_star_B - d_closed).norm(), 1e-9) << h.d_star_B.transpose();
  Eigen::VectorXd u_closed(5);
  u_closed << 0.25, 0.25, 0.0, 0.25, 0.25;  // rotors 2..6
  ASSERT_EQ(h.u_bar.size(), 5);
  EXPECT_LT((h.u_bar - u_closed).norm(), 1e-9) << h.u_bar.transpose();
  // The brute force agrees with the closed form.
  const auto u_brute = leximin_on_segment(allocation(rotors).F2);
  ASSERT_TRUE(u_brute.has_value());
  EXPECT_LT((*u_brute - u_closed).norm(), 1e-12);
}

// d* does not depend on the order of the rotors (the LPs see their columns permuted, so
// the simplex starts from and passes through other bases) nor on the body frame the rotors
// are written in (every LP coefficient changes; d* turns with the frame).
TEST(Analysis, PreferentialDirectionIsInvariantUnderRotorOrderAndFrame) {
  const std::vector<Rotor> rotors = without(hexarotor_rotors(35, 0, 0), 0);
  const StaticHover ref = analyze_static_hover(allocation(rotors));
  ASSERT_TRUE(ref.force_in_kernel);
  std::vector<int> order = {0, 1, 2, 3, 4};
  int permutations = 0;
  do {
    std::vector<Rotor> permuted;
    for (int k : order) permuted.push_back(rotors[static_cast<size_t>(k)]);
    const StaticHover h = analyze_static_hover(allocation(permuted));
    EXPECT_LT((h.d_star_B - ref.d_star_B).norm(), 1e-9) << "order " << order[0] << order[1] << order[2] << order[3] << order[4];
    ASSERT_EQ(h.u_bar.size(), 5);
    for (int j = 0; j < 5; ++j) EXPECT_NEAR(h.u_bar[j], ref.u_bar[order[static_cast<size_t>(j)]], 1e-9);
    ++permutations;
  } while (std::next_permutation(order.begin(), order.end()));
  EXPECT_EQ(permutations, 120);

  for (const Eigen::Matrix3d& R :
       {Eigen::Matrix3d(Rz(0.3) * Rx(0.7)), Eigen::Matrix3d(Ry(2.1) * Rz(-1.2)), Eigen::Matrix3d(Rx(std::numbers::pi))}) {
    std::vector<Rotor> turned = rotors;
    for (Rotor& r : turned) {
      r.p_B_m = R * r.p_B_m;
      r.z_B = R * r.z_B;
    }
    const StaticHover h = analyze_static_hover(allocation(turned));
    EXPECT_LT((h.d_star_B - R * ref.d_star_B).norm(), 1e-9);
    EXPECT_LT((h.u_bar - ref.u_bar).norm(), 1e-9);
  }
}

// Every single loss of five hexarotors of seed 000 (star, alpha, beta, Tilt-Hex, Y-shape):
// u_bar is the leximin point of P found by brute force, whether (26) holds (then its smallest
// entry is the hover margin) or not, and d* = F1 u_bar / |F1 u_bar| (eq. 30).
TEST(Analysis, KernelInputOfEverySingleLossIsTheLeximinPoint) {
  struct Frame {
    const char* name;
    double alpha, beta, gamma, coaxial;
  };
  int without_26 = 0;
  for (const Frame& f : {Frame{"star", 0, 0, 0, 0}, Frame{"alpha", 35, 0, 0, 0}, Frame{"beta", 0, 20, 0, 0},
                         Frame{"tilt-hex", 35, 25, 0, 0}, Frame{"y-hex", 0, 0, 60, 0.08}}) {
    for (int k = 0; k < 6; ++k) {
      SCOPED_TRACE(std::string(f.name) + " without rotor " + std::to_string(k + 1));
      const Allocation a = allocation(without(hexarotor_rotors(f.alpha, f.beta, f.gamma, f.coaxial), k));
      const StaticHover h = analyze_static_hover(a);
      const auto u = leximin_on_segment(a.F2);
      ASSERT_EQ(u.has_value(), h.positive_kernel || h.force_in_kernel);
      if (!u) continue;
      without_26 += h.positive_kernel ? 0 : 1;
      ASSERT_EQ(h.u_bar.size(), 5);
      EXPECT_LT((h.u_bar - *u).cwiseAbs().maxCoeff(), 1e-8) << h.u_bar.transpose() << " vs " << u->transpose();
      if (h.positive_kernel) {
        EXPECT_NEAR(h.hover_margin, u->minCoeff(), 1e-8);
      }
      const Eigen::Vector3d d = (a.F1 * *u).normalized();
      EXPECT_LT((h.d_star_B - d).norm(), 1e-7);
    }
  }
  EXPECT_EQ(without_26, 12);  // star and alpha: (26) fails for each single loss, (28) holds
}

// Should the leximin point carry no net force, u_bar moves half way to the leximin point of
// the inputs with the largest force component (first body axis, + before -, on ties), so
// that F1 u_bar != 0 as Prop. 4 needs. Here ker F2 = {u1 = u2, u3 = u4}; the leximin point
// is 1/4 everywhere with F1 u = 0; the largest (F1 u)_x = 1 is reached only at (1/2, 1/2, 0, 0).
TEST(Analysis, ForceFreeLeximinPointIsMovedTowardsTheLargestForce) {
  Allocation a;
  a.F1 = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 4);
  a.F2 = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 4);
  a.F1.row(0) << 1, 1, -1, -1;
  a.F2.row(0) << 1, -1, 0, 0;
  a.F2.row(1) << 0, 0, 1, -1;
  Eigen::Vector4d expected(3.0 / 8, 3.0 / 8, 1.0 / 8, 1.0 / 8);
  const StaticHover h = analyze_static_hover(a);
  EXPECT_TRUE(h.positive_kernel);
  EXPECT_NEAR(h.hover_margin, 0.25, 1e-9);
  EXPECT_TRUE(h.force_in_kernel);
  ASSERT_EQ(h.u_bar.size(), 4);
  EXPECT_LT((h.u_bar - expected).norm(), 1e-9) << h.u_bar.transpose();
  EXPECT_LT((h.d_star_B - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  // The same with the rotors in the other order.
  Allocation b = a;
  const std::vector<int> order = {2, 0, 3, 1};
  for (int j = 0; j < 4; ++j) {
    b.F1.col(j) = a.F1.col(order[static_cast<size_t>(j)]);
    b.F2.col(j) = a.F2.col(order[static_cast<size_t>(j)]);
  }
  const StaticHover hb = analyze_static_hover(b);
  ASSERT_EQ(hb.u_bar.size(), 4);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(hb.u_bar[j], expected[order[static_cast<size_t>(j)]], 1e-9);
  EXPECT_LT((hb.d_star_B - Eigen::Vector3d::UnitX()).norm(), 1e-12);
}

// Issue 13: the limit-aware authority of four rotors (a hexarotor after a pair loss), against
// a closed form. With four rotors A = [J^-1 F2; d*^T F1] is square and invertible, so
// u = A^-1 [alpha; T]: at T = W each box face u_i = u_max_i (u_min_i) is the plane
// g_i . alpha = u_max_i - u_h,i (u_h,i - u_min_i), g_i the first three entries of row i of
// A^-1 and u_h = A^-1 [0; W]; the inscribed radius is the smallest distance to them, and the
// zero-moment thrust range is where T A^-1 e4 stays in the box. d* comes from the kernel
// vector of F2 (its generalised cross product), not from the LPs.
namespace {
struct ClosedForm {
  double margin = 0, t_lo = 0, t_hi = 0, tilt_axis = 0;
};
ClosedForm four_rotor_authority(const Airframe& af, const std::vector<int>& lost) {
  std::vector<Rotor> rotors;
  for (int i = 0; i < af.n_rotors(); ++i) {
    if (std::find(lost.begin(), lost.end(), i) == lost.end()) rotors.push_back(af.rotors[static_cast<size_t>(i)]);
  }
  Eigen::Matrix<double, 3, 4> F1, F2;
  for (int j = 0; j < 4; ++j) {
    const Rotor& r = rotors[static_cast<size_t>(j)];
    F1.col(j) = r.c_f_Ns2 * r.z_B;
    F2.col(j) = r.c_f_Ns2 * r.p_B_m.cross(r.z_B) - spin_sign(r.spin) * r.c_tau_Nms2 * r.z_B;
  }
  Eigen::Vector4d k;  // ker F2: generalised cross product of the three rows
  for (int m = 0; m < 4; ++m) {
    Eigen::Matrix3d minor;
    for (int c = 0, q = 0; c < 4; ++c) {
      if (c != m) minor.col(q++) = F2.col(c);
    }
    k[m] = ((m % 2) ? -1.0 : 1.0) * minor.determinant();
  }
  if (k.sum() < 0) k = -k;
  const Eigen::Vector3d d = (F1 * k).normalized();
  Eigen::Matrix4d A;
  A.topRows(3) = af.J_B_kgm2.inverse() * F2;
  A.row(3) = d.transpose() * F1;
  const Eigen::Matrix4d Ai = A.inverse();
  const Eigen::Vector4d u_h = Ai.col(3) * af.weight_N();
  ClosedForm c;
  c.margin = 1e300;
  c.t_lo = -1e300;
  c.t_hi = 1e300;
  const Eigen::Vector3d axis = d.cross(Eigen::Vector3d::UnitZ()).normalized();
  double reach = 1e300;
  for (int i = 0; i < 4; ++i) {
    const double lo = rotors[static_cast<size_t>(i)].min_input(), hi = rotors[static_cast<size_t>(i)].max_input();
    const Eigen::Vector3d g = Ai.row(i).head<3>().transpose();
    c.margin = std::min({c.margin, (hi - u_h[i]) / g.norm(), (u_h[i] - lo) / g.norm()});
    const double ci = Ai(i, 3);
    c.t_hi = std::min(c.t_hi, ci > 0 ? hi / ci : lo / ci);
    c.t_lo = std::max(c.t_lo, ci > 0 ? lo / ci : hi / ci);
    for (double s : {1.0, -1.0}) {
      const double along = s * g.dot(axis);  // u_i = u_h,i + t along
      if (along > 0) reach = std::min(reach, (hi - u_h[i]) / along);
      if (along < 0) reach = std::min(reach, (lo - u_h[i]) / along);
    }
  }
  c.tilt_axis = reach;
  return c;
}

Airframe shipped_hexarotor(double alpha, double beta) {
  Airframe af = hexarotor(alpha, beta, 0, {2.50821e-5, 4.80263e-7, 100.53, 691.69, 0.005}, 1.8, 0.3726);
  af.gravity_mps2 = 9.81;
  af.J_B_kgm2 = Eigen::Vector3d(1.1549e-2, 1.1368e-2, 1.9444e-2).asDiagonal();
  return af;
}
}  // namespace

TEST(Authority, FourRotorsAfterAPairLossMatchTheClosedForm) {
  const Airframe tilt_hex = shipped_hexarotor(35, 25);
  for (const std::vector<int>& lost : {std::vector<int>{0, 5}, std::vector<int>{0, 3}, std::vector<int>{1, 2}}) {
    const AirframeAnalysis r = analyze_airframe(tilt_hex, lost, false);
    ASSERT_TRUE(r.hover.statically_hoverable);
    const ClosedForm c = four_rotor_authority(tilt_hex, lost);
    const HoverAuthority& a = r.authority;
    ASSERT_TRUE(a.defined);
    EXPECT_TRUE(a.within_limits);
    EXPECT_NEAR(a.angular_acceleration_margin_radps2, c.margin, 1e-6 * std::abs(c.margin) + 1e-9);
    EXPECT_NEAR(a.thrust_min_N, c.t_lo, 1e-6 * c.t_hi);
    EXPECT_NEAR(a.thrust_max_N, c.t_hi, 1e-6 * c.t_hi);
    EXPECT_NEAR(a.tilt_axis_acceleration_radps2, c.tilt_axis, 1e-6 * c.tilt_axis);
    EXPECT_EQ(limit_verdict(r.hover, a, tilt_hex.mass_kg, tilt_hex.gravity_mps2, 1.0), LimitVerdict::kRecoverable);
  }
  // Adjacent pair (1, 6): rotors 3 and 4 hover at 16 % of the maximum speed, 14.5 % is the
  // minimum: a little over 1 rad/s^2 left in the weakest direction (issue 13).
  EXPECT_GT(four_rotor_authority(tilt_hex, {0, 5}).margin, 1.0);
  EXPECT_LT(four_rotor_authority(tilt_hex, {0, 5}).margin, 1.3);
}

TEST(Authority, BetaHexAdjacentPairHoversByDef6OnlyBelowTheMinimumSpeed) {
  const Airframe beta_hex = shipped_hexarotor(0, 20);
  const AirframeAnalysis r = analyze_airframe(beta_hex, {0, 5}, false);
  ASSERT_TRUE(r.hover.statically_hoverable);  // Def. 6 ignores the limits
  const ClosedForm c = four_rotor_authority(beta_hex, {0, 5});
  EXPECT_LT(c.margin, 0.0);  // the unique hover input is below w_min on rotors 3 and 4
  EXPECT_LT(r.hover_input.speed_radps.minCoeff(), 100.53);
  EXPECT_FALSE(r.authority.within_limits);
  EXPECT_NEAR(r.authority.angular_acceleration_margin_radps2, c.margin, 1e-6 * std::abs(c.margin));
  EXPECT_EQ(limit_verdict(r.hover, r.authority, beta_hex.mass_kg, beta_hex.gravity_mps2, 1.0), LimitVerdict::kOutsideLimits);
  // The opposite pair (1, 4) keeps every rotor near 60 % of the maximum: recoverable.
  const AirframeAnalysis o = analyze_airframe(beta_hex, {0, 3}, false);
  EXPECT_NEAR(o.authority.angular_acceleration_margin_radps2, four_rotor_authority(beta_hex, {0, 3}).margin, 1e-6);
  EXPECT_EQ(limit_verdict(o.hover, o.authority, beta_hex.mass_kg, beta_hex.gravity_mps2, 1.0), LimitVerdict::kRecoverable);
}

// The transient check in closed form: tilt 30 deg at 1 rad/s^2 takes 2 sqrt(pi/6) = 1.447 s;
// with T_max = W (m = 1, g = 10) the deficit g (1 - cos 30 deg) = 1.340 m/s^2 falls 1.403 m in
// that time.
TEST(Authority, TransientCheckComparesTheTurnWithTheFall) {
  StaticHover h;
  h.statically_hoverable = true;
  HoverAuthority a;
  a.defined = a.within_limits = true;
  a.angular_acceleration_margin_radps2 = 1.0;
  a.tilt_rad = std::numbers::pi / 6;
  a.tilt_axis_acceleration_radps2 = 1.0;
  a.thrust_max_N = 10.0;  // = m g
  EXPECT_EQ(limit_verdict(h, a, 1.0, 10.0, 1.39), LimitVerdict::kTooLittleAuthority);
  EXPECT_EQ(limit_verdict(h, a, 1.0, 10.0, 1.42), LimitVerdict::kRecoverable);
  a.thrust_max_N = 10.0 / std::cos(std::numbers::pi / 6) + 1e-6;  // the headroom holds the height
  EXPECT_EQ(limit_verdict(h, a, 1.0, 10.0, 0.01), LimitVerdict::kRecoverable);
  a.angular_acceleration_margin_radps2 = 0.5 * kMinAuthorityRadps2;
  EXPECT_EQ(limit_verdict(h, a, 1.0, 10.0, 10.0), LimitVerdict::kTooLittleAuthority);
}
