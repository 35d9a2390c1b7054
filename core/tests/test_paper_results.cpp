// Independent checks of hil_core against the closed forms of the seed papers (cited in full
// in README.md, "References"). Every expected value below is a formula typed in from a paper (or
// derived by hand from the paper's matrices, with the derivation stated in the comment);
// none is produced by calling the code under test. The code under test only supplies
// the "actual" side (allocation matrices, ranks, kernel/LP answers).
//
// Seeds:
//   [000] G. Michieletto, M. Ryll, A. Franchi, "Fundamental Actuation Properties of
//         Multi-rotors: Force-Moment Decoupling and Fail-safe Robustness", IEEE Transactions
//         on Robotics 34(3), pp. 702-715, 2018
//   [thesis] S. Orelli, "Nonlinear geometric control of partially-coupled underactuated
//         floating vehicles", MSc thesis, Sapienza University of Rome, 2025
//   [003] F. Morbidi, D. Bicego, M. Ryll, A. Franchi, "Energy-Efficient Trajectory Generation
//         for a Hexarotor with Dual-Tilting Propellers", IEEE/RSJ IROS 2018, pp. 6226-6232
//
// Sign conventions used to read the papers: [000] writes the drag term as c_tau_i z_i with
// c_tau_i = -kappa c_tau^+ (c_tau_i > 0 for CW), i.e. our -k_i c_tau z_i with k = +1 CCW.
// [000] eq. 33 has c_tau_1 = +c_tau, so rotor 1 is CW. The text of eq. (32) is garbled by
// the OCR; the prose below it ("first a rotation alpha_i about O_B O_Pi, then beta about the
// y-axis of the intermediate frame") gives z_i = R_z(theta_i) R_x(alpha_i) R_y(beta) e3, which
// is also what the single-angle matrices (35)-(36) and [003] eq. 4b require.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "hil/core/allocation.hpp"
#include "hil/core/analysis.hpp"
#include "hil/core/geometry.hpp"

using namespace hil::core;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
const double kS3 = std::sqrt(3.0);
const double kH = std::sqrt(3.0) / 2.0;  // sqrt(3)/2

// [000] realistic propeller data (the Tilt-Hex class of vehicle, Sec. VI-A).
constexpr double kCf = 2.508e-5;   // N s^2
constexpr double kCtau = 4.80e-7;  // N m s^2
constexpr double kArm = 0.3726;    // m
constexpr double kMass = 1.8;      // kg
// r = c_f l / c_tau  ([000] Sec. III-B and V-A), about 19.47 here.
const double kR = kCf * kArm / kCtau;
// An (unrealistically short-armed) variant with r = 1/2 < 1, for the r < 1 statements.
const double kArmSmallR = 0.5 * kCtau / kCf;

using Mat36 = Eigen::Matrix<double, 3, 6>;

double max_abs(const Eigen::MatrixXd& M) { return M.cwiseAbs().maxCoeff(); }
int rank_of(const Eigen::MatrixXd& M) { return numerical_rank(M, max_abs(M)); }

// ||A - B||_F / ||B||_F with a size check.
double rel_diff(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  EXPECT_EQ(A.rows(), B.rows());
  EXPECT_EQ(A.cols(), B.cols());
  if (A.rows() != B.rows() || A.cols() != B.cols()) return 1e300;
  return (A - B).norm() / B.norm();
}

Propulsion propulsion(double cf, double ctau) {
  Propulsion p;
  p.c_f_Ns2 = cf;
  p.c_tau_Nms2 = ctau;
  p.min_speed_radps = 0.0;
  p.max_speed_radps = 700.0;  // ~12 N per rotor with kCf, as the Tilt-Hex motors ([000] VI-A)
  p.time_constant_s = 0.005;
  return p;
}

std::vector<Rotor> hexarotor_rotors(double alpha, double beta, double gamma, double cf = kCf, double ctau = kCtau,
                                    double arm = kArm) {
  HexarotorGeometry g;
  g.alpha_rad = alpha;
  g.beta_rad = beta;
  g.gamma_rad = gamma;
  g.arm_length_m = arm;
  g.coaxial_offset_m = 0.0;  // [000] neglects the vertical offset of the Y pairs
  g.rotor1_spin = SpinDirection::kCw;
  return make_hexarotor(g, propulsion(cf, ctau));
}

Airframe hexarotor_airframe(double alpha, double beta, double gamma, double arm = kArm) {
  Airframe af;
  af.name = "paper-hexarotor";
  af.mass_kg = kMass;
  af.gravity_mps2 = 9.81;
  af.J_B_kgm2 = Eigen::Vector3d(0.05, 0.05, 0.09).asDiagonal();
  af.rotors = hexarotor_rotors(alpha, beta, gamma, kCf, kCtau, arm);
  return af;
}

// ---------------------------------------------------------------- [000] closed forms
// Eq. (34): G2(0,0,0) = c_tau [ ... ] with r = c_f l / c_tau.
Mat36 G2_000(double ct, double r) {
  Mat36 G;
  G << 0, kH * r, kH * r, 0, -kH * r, -kH * r,  //
      -r, -r / 2, r / 2, r, r / 2, -r / 2,      //
      1, -1, 1, -1, 1, -1;
  return ct * G;
}

// Eq. (35): G2(alpha,0,0), with A = s(alpha) + r c(alpha), B = c(alpha) - r s(alpha).
Mat36 G2_a00(double a, double ct, double r) {
  const double A = std::sin(a) + r * std::cos(a);
  const double B = std::cos(a) - r * std::sin(a);
  Mat36 G;
  G << 0, kH * A, kH * A, 0, -kH * A, -kH * A,  //
      -A, -A / 2, A / 2, A, A / 2, -A / 2,      //
      B, -B, B, -B, B, -B;
  return ct * G;
}

// Eq. (36): G2(0,beta,0).
Mat36 G2_0b0(double b, double ct, double r) {
  const double s = std::sin(b), c = std::cos(b);
  Mat36 G;
  G << s, -0.5 * (s - r * kS3 * c), -0.5 * (s - r * kS3 * c), s, -0.5 * (s + r * kS3 * c),
      -0.5 * (s + r * kS3 * c),  //
      -r * c, -0.5 * (kS3 * s + r * c), 0.5 * (kS3 * s + r * c), r * c, -0.5 * (kS3 * s - r * c),
      0.5 * (kS3 * s - r * c),  //
      c, -c, c, -c, c, -c;
  return ct * G;
}

// Eq. (37): G2(0,0,gamma).
Mat36 G2_00g(double g, double ct, double r) {
  Mat36 G;
  G << 0, r * std::sin(kPi / 3 - g), r * kH, r * std::sin(kPi - g), -r * kH,
      r * std::sin(5 * kPi / 3 - g),  //
      -r, -r * std::cos(kPi / 3 - g), r / 2, -r * std::cos(kPi - g), r / 2,
      -r * std::cos(5 * kPi / 3 - g),  //
      1, -1, 1, -1, 1, -1;
  return ct * G;
}

// Eq. (47): G1(0,beta,0). As printed the c_f factor is missing (F1 columns are c_f z_i,
// eq. 6); we restore it.
Mat36 G1_0b0(double b, double cf) {
  const double s = std::sin(b), c = std::cos(b);
  Mat36 G;
  G << s, 0.5 * s, -0.5 * s, -s, -0.5 * s, 0.5 * s,  //
      0, kH * s, kH * s, 0, -kH * s, -kH * s,        //
      c, c, c, c, c, c;
  return cf * G;
}

// Eq. (53): G1(0,0,gamma) = c_f [0; 0; 1 ... 1].
Mat36 G1_00g(double cf) {
  Mat36 G = Mat36::Zero();
  G.row(2).setOnes();
  return cf * G;
}

std::vector<double> degs(std::initializer_list<double> d) {
  std::vector<double> out;
  for (double x : d) out.push_back(x * kDeg);
  return out;
}

std::string deg_str(double rad) { return std::to_string(rad / kDeg) + " deg"; }

}  // namespace

// =====================================================================================
// [000] Sec. V-B..V-E, eqs. (34)-(37), (47), (53): the hexarotor family matrices.
// =====================================================================================

// Eq. (34): moment matrix of the standard star hexarotor.
TEST(PaperSeed000Matrices, G2_000_Eq34) {
  const Allocation a = allocation(hexarotor_rotors(0, 0, 0));
  EXPECT_LT(rel_diff(a.F2, G2_000(kCtau, kR)), 1e-12);
}

// Eq. (35): G2(alpha,0,0) for several alpha in (-pi/2, pi/2].
TEST(PaperSeed000Matrices, G2_alpha00_Eq35) {
  for (double al : degs({-70, -35, -5, 10, 35, 60, 90})) {
    SCOPED_TRACE("alpha = " + deg_str(al));
    const Allocation a = allocation(hexarotor_rotors(al, 0, 0));
    EXPECT_LT(rel_diff(a.F2, G2_a00(al, kCtau, kR)), 1e-12);
  }
}

// Eq. (36): G2(0,beta,0), for the realistic r and for r = 1/2.
TEST(PaperSeed000Matrices, G2_0beta0_Eq36) {
  for (double arm : {kArm, kArmSmallR}) {
    const double r = kCf * arm / kCtau;
    for (double be : degs({-70, -25, -5, 15, 25, 50, 80})) {
      SCOPED_TRACE("beta = " + deg_str(be) + ", r = " + std::to_string(r));
      const Allocation a = allocation(hexarotor_rotors(0, be, 0, kCf, kCtau, arm));
      EXPECT_LT(rel_diff(a.F2, G2_0b0(be, kCtau, r)), 1e-12);
    }
  }
}

// Eq. (37): G2(0,0,gamma), gamma in [0, pi/3] (star to Y shape).
TEST(PaperSeed000Matrices, G2_00gamma_Eq37) {
  for (double ga : degs({0, 5, 20, 30, 45, 60})) {
    SCOPED_TRACE("gamma = " + deg_str(ga));
    const Allocation a = allocation(hexarotor_rotors(0, 0, ga));
    EXPECT_LT(rel_diff(a.F2, G2_00g(ga, kCtau, kR)), 1e-12);
  }
}

// Eq. (47) (with the missing c_f restored) and eq. (53): force matrices.
TEST(PaperSeed000Matrices, G1_0beta0_Eq47_And_G1_00gamma_Eq53) {
  for (double be : degs({-60, -25, 10, 25, 70})) {
    SCOPED_TRACE("beta = " + deg_str(be));
    const Allocation a = allocation(hexarotor_rotors(0, be, 0));
    EXPECT_LT(rel_diff(a.F1, G1_0b0(be, kCf)), 1e-12);
  }
  for (double ga : degs({0, 15, 30, 60})) {
    SCOPED_TRACE("gamma = " + deg_str(ga));
    const Allocation a = allocation(hexarotor_rotors(0, 0, ga));
    EXPECT_LT(rel_diff(a.F1, G1_00g(kCf)), 1e-12);
  }
}

// =====================================================================================
// [000] determinants (40), (41), (43), (44) and Prop. 8's det(G2 G2^T).
//
// OCR/typo corrections (derived by hand from (34)-(37)):
// * Every entry of G2 is c_tau times a bracket, so det(G2 G2^T) (3x3, entries ~ c_tau^2)
//   scales as c_tau^6. The printed "c_tau^2" in (40), (41) and "c^2" in Prop. 8 are typos
//   for c_tau^6.
// * (alpha,0,0): write G2 = c_tau diag(A, A, B) N with A = s(alpha) + r c(alpha),
//   B = c(alpha) - r s(alpha) and N the constant rows n1 = (0, h, h, 0, -h, -h), h = sqrt3/2,
//   n2 = (-1, -1/2, 1/2, 1, 1/2, -1/2), n3 = (1,-1,1,-1,1,-1). Then n1.n1 = n2.n2 = 3,
//   n3.n3 = 6 and all cross products vanish, so G2 G2^T = c_tau^2 diag(3A^2, 3A^2, 6B^2) and
//     det = 54 c_tau^6 (s(alpha) + r c(alpha))^4 (c(alpha) - r s(alpha))^2       (40, corrected)
//   Removing column k: N N^T - v v^T with v = column k of N, v1^2 + v2^2 = 1, v3^2 = 1, so
//   det(M - v v^T) = det(M) (1 - v^T M^-1 v) = det(M) (1 - 1/3 - 1/6) = det(M)/2:
//     det(kG2 kG2^T) = 27 c_tau^6 (s(alpha) + r c(alpha))^4 (c(alpha) - r s(alpha))^2  (41)
// * (0,beta,0): (43) is printed "54c^2r^2β(1 + (r^2 - 1)c^2β)^2". From (36): row1.row1 =
//   row2.row2 = 3(s^2 + r^2 c^2), row3.row3 = 6 c^2, cross products 0 (s = sin beta,
//   c = cos beta), and s^2 + r^2 c^2 = 1 + (r^2 - 1) c^2. Hence
//     det = 54 c_tau^6 cos^2(beta) (1 + (r^2 - 1) cos^2(beta))^2                     (43)
//   i.e. the printed "c^2 r^2 β" is a garbled "c_tau^6 c^2β" (there is NO r^2 factor: at
//   beta = 0 the formula must give 54 c_tau^6 r^4, the value of (34)/Prop. 8). Every column
//   has v1^2 + v2^2 = s^2 + r^2 c^2 and v3^2 = c^2, so again the removed-column factor is 1/2:
//     det(kG2 kG2^T) = 27 c_tau^6 cos^2(beta) (1 + (r^2 - 1) cos^2(beta))^2          (44)
// * (0,0,gamma): the columns are (r s(theta_i), -r c(theta_i), +-1) with the odd and the even
//   theta_i each three angles 2pi/3 apart, so G2 G2^T = c_tau^2 diag(3r^2, 3r^2, 6) and
//     det = 54 c_tau^6 r^4 for every gamma                                    (Prop. 8 text)
// =====================================================================================

namespace {
double det_gram(const Eigen::MatrixXd& G) { return (G * G.transpose()).determinant(); }
}  // namespace

// Eqs. (40)-(41), corrected power of c_tau, over a range of alpha and every failed rotor k.
TEST(PaperSeed000Determinants, AlphaHexarotor_Eq40_Eq41) {
  const double ct6 = std::pow(kCtau, 6);
  for (double al : degs({-80, -60, -35, -10, 1, 10, 35, 55, 75, 90})) {
    SCOPED_TRACE("alpha = " + deg_str(al));
    const double A = std::sin(al) + kR * std::cos(al);
    const double B = std::cos(al) - kR * std::sin(al);
    const double expected40 = 54 * ct6 * std::pow(A, 4) * B * B;
    const double expected41 = 27 * ct6 * std::pow(A, 4) * B * B;
    const Allocation a = allocation(hexarotor_rotors(al, 0, 0));
    EXPECT_NEAR(det_gram(a.F2), expected40, 1e-9 * expected40);
    for (int k = 0; k < 6; ++k) {
      SCOPED_TRACE("rotor lost = " + std::to_string(k + 1));
      EXPECT_NEAR(det_gram(without_rotors(a, {k}).F2), expected41, 1e-9 * expected41);
    }
  }
}

// Eqs. (43)-(44), decoded as above, for the realistic r (> 1) and for r = 1/2 (< 1).
TEST(PaperSeed000Determinants, BetaHexarotor_Eq43_Eq44) {
  const double ct6 = std::pow(kCtau, 6);
  for (double arm : {kArm, kArmSmallR}) {
    const double r = kCf * arm / kCtau;
    for (double be : degs({-85, -60, -25, -5, 0, 5, 15, 25, 45, 70, 89})) {
      SCOPED_TRACE("beta = " + deg_str(be) + ", r = " + std::to_string(r));
      const double c2 = std::cos(be) * std::cos(be);
      const double q = 1 + (r * r - 1) * c2;
      const double expected43 = 54 * ct6 * c2 * q * q;
      const double expected44 = 27 * ct6 * c2 * q * q;
      const Allocation a = allocation(hexarotor_rotors(0, be, 0, kCf, kCtau, arm));
      EXPECT_NEAR(det_gram(a.F2), expected43, 1e-9 * expected43);
      for (int k = 0; k < 6; ++k) {
        SCOPED_TRACE("rotor lost = " + std::to_string(k + 1));
        EXPECT_NEAR(det_gram(without_rotors(a, {k}).F2), expected44, 1e-9 * expected44);
      }
    }
  }
}

// Prop. 8 proof: det(G2 G2^T)(0,0,gamma) = 54 c_tau^6 r^4 independently of gamma, and
// det(kG2 kG2^T) "is never null in the domain of interest" (checked as rank kG2 = 3).
TEST(PaperSeed000Determinants, GammaHexarotor_Prop8) {
  const double expected = 54 * std::pow(kCtau, 6) * std::pow(kR, 4);
  for (double ga : degs({0, 5, 15, 30, 45, 60})) {
    SCOPED_TRACE("gamma = " + deg_str(ga));
    const Allocation a = allocation(hexarotor_rotors(0, 0, ga));
    EXPECT_NEAR(det_gram(a.F2), expected, 1e-9 * expected);
    for (int k = 0; k < 6; ++k) {
      SCOPED_TRACE("rotor lost = " + std::to_string(k + 1));
      EXPECT_EQ(rank_of(without_rotors(a, {k}).F2), 3);
    }
  }
}

// Prop. 6 proof: (40)-(41) vanish at tan(alpha) = -r (A = 0: rows 1-2 of (35) vanish, rank 1)
// and at tan(alpha) = 1/r (B = 0: row 3 vanishes, rank 2); same for every kG2.
TEST(PaperSeed000Determinants, AlphaHexarotorSingularAngles) {
  const double a_rank1 = -std::atan(kR);       // tan(alpha) = -r
  const double a_rank2 = std::atan(1.0 / kR);  // tan(alpha) = 1/r
  const Allocation a1 = allocation(hexarotor_rotors(a_rank1, 0, 0));
  const Allocation a2 = allocation(hexarotor_rotors(a_rank2, 0, 0));
  EXPECT_EQ(rank_of(a1.F2), 1);
  EXPECT_EQ(rank_of(a2.F2), 2);
  for (int k = 0; k < 6; ++k) {
    SCOPED_TRACE("rotor lost = " + std::to_string(k + 1));
    EXPECT_LT(rank_of(without_rotors(a1, {k}).F2), 3);
    EXPECT_LT(rank_of(without_rotors(a2, {k}).F2), 3);
  }
}

// Prop. 7: the stated singular set "c^2(beta) = 1/(1 - r^2)" is EMPTY: by (43) the factor is
// 1 + (r^2 - 1)c^2 = s^2 + r^2 c^2 > 0 for r > 0, and for 0 < r < 1 the required cos^2 would
// be 1/(1 - r^2) > 1. So for r < 1 (here r = 1/2) G2(0,beta,0) and every kG2 keep rank 3 on
// the whole open interval |beta| < pi/2; the only rank loss is at cos(beta) = 0, where row 3
// of (36) vanishes (rank 2).
TEST(PaperSeed000Determinants, BetaHexarotorRankForSmallR) {
  for (double be : degs({-89, -75, -60, -45, -30, -15, 0, 15, 30, 45, 60, 75, 89})) {
    SCOPED_TRACE("beta = " + deg_str(be));
    const Allocation a = allocation(hexarotor_rotors(0, be, 0, kCf, kCtau, kArmSmallR));
    EXPECT_EQ(rank_of(a.F2), 3);
    for (int k = 0; k < 6; ++k) EXPECT_EQ(rank_of(without_rotors(a, {k}).F2), 3);
  }
  for (double arm : {kArm, kArmSmallR}) {
    const Allocation a = allocation(hexarotor_rotors(0, kPi / 2, 0, kCf, kCtau, arm));
    EXPECT_EQ(rank_of(a.F2), 2);
  }
}

// =====================================================================================
// [000] kernel structure: eq. (42) and eqs. (49)-(52) (and (45)-(46)).
// =====================================================================================

// Eq. (42): ker(kG2(alpha,0,0)) = span(h_{k+1} + h_{k-2}, h_{k+2} + h_{k-1}) (indices mod 6,
// the k-th entry removed). For k = 6 these are (1,0,0,1,0) and (0,1,0,0,1).
TEST(PaperSeed000Kernels, AlphaHexarotorEq42) {
  for (double al : degs({-60, -20, 0, 10, 35, 80})) {
    SCOPED_TRACE("alpha = " + deg_str(al));
    const Allocation a = allocation(hexarotor_rotors(al, 0, 0));
    const double scale = a.F2.norm();
    // k = 6, the example printed in the paper.
    {
      const Allocation a6 = without_rotors(a, {5});
      Eigen::VectorXd v1(5), v2(5);
      v1 << 1, 0, 0, 1, 0;
      v2 << 0, 1, 0, 0, 1;
      EXPECT_LT((a6.F2 * v1).norm(), 1e-12 * scale);
      EXPECT_LT((a6.F2 * v2).norm(), 1e-12 * scale);
    }
    // Every k (1-based), with the paper's h^k_i construction.
    for (int k = 1; k <= 6; ++k) {
      SCOPED_TRACE("k = " + std::to_string(k));
      auto h = [k](int i) {                    // canonical basis of R^5: 1 at entry (i mod 6), k-th removed
        int idx6 = ((i - 1) % 6 + 6) % 6 + 1;  // 1..6
        Eigen::VectorXd e = Eigen::VectorXd::Zero(5);
        const int idx5 = idx6 < k ? idx6 : idx6 - 1;  // idx6 != k by construction
        e(idx5 - 1) = 1.0;
        return e;
      };
      const Allocation ak = without_rotors(a, {k - 1});
      const Eigen::VectorXd w1 = h(k + 1) + h(k - 2);
      const Eigen::VectorXd w2 = h(k + 2) + h(k - 1);
      EXPECT_LT((ak.F2 * w1).norm(), 1e-12 * scale);
      EXPECT_LT((ak.F2 * w2).norm(), 1e-12 * scale);
      // and the kernel is exactly 2-dimensional (rank kG2 = 3 away from the singular alphas)
      EXPECT_EQ(kernel_basis(ak.F2).cols(), 2);
    }
  }
}

// Eqs. (49)-(52): with rotor 6 failed, u = (u1, u2, u3, u4, u5) with
//   D = 2c(gamma) + 1, P = sqrt3 s(gamma) - c(gamma) + 1, Q = -sqrt3 s(gamma) - c(gamma) + 1,
//   u1 = u4 + Q/D, u2 = -(P/D) u4 + 3/D, u3 = -(P/D) u4 + P/D, u5 = 1
// lies in ker(6G2(0,0,gamma)) for any u4 (checked by hand: all three rows vanish identically).
// For 0 < gamma <= pi/3, u4 = (1 - Q/D)/2 makes it strictly positive (Q < 0 < P, 3/P > 1),
// while at gamma = 0 the same choice gives u3 = 0, the structural zero of Prop. 6.
TEST(PaperSeed000Kernels, GammaHexarotorEq49to52) {
  for (double ga : degs({0, 5, 15, 30, 45, 60})) {
    SCOPED_TRACE("gamma = " + deg_str(ga));
    const double s = std::sin(ga), c = std::cos(ga);
    const double D = 2 * c + 1, P = kS3 * s - c + 1, Q = -kS3 * s - c + 1;
    const Allocation a6 = without_rotors(allocation(hexarotor_rotors(0, 0, ga)), {5});
    const double scale = a6.F2.norm();
    auto u_of = [&](double u4) {
      Eigen::VectorXd u(5);
      u << u4 + Q / D, -(P / D) * u4 + 3 / D, -(P / D) * u4 + P / D, u4, 1.0;
      return u;
    };
    for (double u4 : {-1.0, 0.0, 0.3, 0.75, 2.0}) {
      EXPECT_LT((a6.F2 * u_of(u4)).norm(), 1e-12 * scale * u_of(u4).norm()) << "u4 = " << u4;
    }
    const Eigen::VectorXd u = u_of(0.5 * (1 - Q / D));
    if (ga > 0) {
      EXPECT_GT(u.minCoeff(), 0.0);
      // (28): 6G1 u != 0 with G1 from (53)
      EXPECT_GT((a6.F1 * u).norm(), 0.1 * kCf);
    } else {
      EXPECT_NEAR(u(2), 0.0, 1e-15);
    }
  }
}

// Eqs. (45)-(46): with rotor 6 failed, eps = -tan(beta)/(sqrt3 r),
//   u1 = (eps+1)/(2eps) u3 - (eps+1)/(eps-1), u2 = u3 - (eps+1)/(eps-1),
//   u4 = (eps+1)/(2eps) u3 + 1, u5 = 1   lies in ker(6G2(0,beta,0)).
TEST(PaperSeed000Kernels, BetaHexarotorEq45to46) {
  for (double arm : {kArm, kArmSmallR}) {
    const double r = kCf * arm / kCtau;
    for (double be : degs({-60, -25, -5, 5, 20, 60})) {
      SCOPED_TRACE("beta = " + deg_str(be) + ", r = " + std::to_string(r));
      const double eps = -std::tan(be) / (kS3 * r);
      const Allocation a6 = without_rotors(allocation(hexarotor_rotors(0, be, 0, kCf, kCtau, arm)), {5});
      for (double u3 : {0.5 * std::abs(eps), 0.3, 2.0}) {
        Eigen::VectorXd u(5);
        const double a = (eps + 1) / (2 * eps), b = (eps + 1) / (eps - 1);
        u << a * u3 - b, u3 - b, u3, a * u3 + 1, 1.0;
        EXPECT_LT((a6.F2 * u).norm(), 1e-12 * a6.F2.norm() * u.norm()) << "u3 = " << u3;
      }
    }
  }
}

// =====================================================================================
// [000] Props. 2, 5-8 through analyze_airframe (Def. 6 static hover, Defs. 8-9 robustness).
// =====================================================================================

// Prop. 2 for the healthy (0,0,0) hexarotor: statically hoverable, u = 1 in ker F2.
// ker G2(0,0,0) = {u1 = u4, u2 = u5, u3 = u6} (g_i = -g_{i+3} in (34), g1, g2, g3 independent),
// so the max-margin u with sum 1 is 1/6 (all equal) and d* = e3 (eq. 30, G1 from (53)).
TEST(PaperSeed000Hover, HealthyStarHexarotorIsStaticallyHoverable_Prop2) {
  const Airframe af = hexarotor_airframe(0, 0, 0);
  const Allocation a = allocation(af.rotors);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(6);
  EXPECT_LT((a.F2 * ones).norm(), 1e-12 * a.F2.norm());
  EXPECT_LT((a.F1 * ones - 6 * kCf * Eigen::Vector3d::UnitZ()).norm(), 1e-12 * kCf);

  const AirframeAnalysis an = analyze_airframe(af, {}, false);
  EXPECT_TRUE(an.hover.rank_F2_full);
  EXPECT_TRUE(an.hover.positive_kernel);
  EXPECT_TRUE(an.hover.force_in_kernel);
  EXPECT_TRUE(an.hover.statically_hoverable);
  EXPECT_NEAR(an.hover.hover_margin, 1.0 / 6.0, 1e-7);
  ASSERT_EQ(an.hover.u_bar.size(), 6);
  EXPECT_LT((an.hover.u_bar - ones / 6.0).norm(), 1e-6);
  EXPECT_LT((an.hover.d_star_B - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  // Sec. III-A: a collinear balanced multirotor is UC with a single decoupled direction.
  EXPECT_EQ(an.actuation.coupling, Coupling::kUncoupled);
  EXPECT_EQ(an.actuation.free_force_dim, 1);
  EXPECT_TRUE(an.actuation.SD1);
}

// Prop. 5: the (0,0,0)-hexarotor is fully vulnerable. Geometric reason (eq. 39): with rotor k
// lost, rank kG2 = 3 (41) still holds but every u in ker kG2 has u_{k+3} = 0, so (26) fails
// while (28) holds (u = h_{k+1} + h_{k-2} gives a vertical force).
TEST(PaperSeed000Hover, StarHexarotorIsFullyVulnerable_Prop5) {
  const AirframeAnalysis an = analyze_airframe(hexarotor_airframe(0, 0, 0), {}, false);
  EXPECT_EQ(an.robustness, Robustness::kFullyVulnerable);
  ASSERT_EQ(an.single_losses.size(), 6u);
  for (const LossCase& lc : an.single_losses) {
    ASSERT_EQ(lc.lost.size(), 1u);
    SCOPED_TRACE("rotor lost = " + std::to_string(lc.lost[0] + 1));
    EXPECT_TRUE(lc.hover.rank_F2_full);
    EXPECT_FALSE(lc.hover.positive_kernel);
    EXPECT_TRUE(lc.hover.force_in_kernel);
    EXPECT_FALSE(lc.hover.statically_hoverable);
  }
}

// Prop. 6: (alpha,0,0) fully vulnerable for any alpha (away from tan alpha = -r, 1/r), for
// the same structural-zero reason (eq. 42).
TEST(PaperSeed000Hover, AlphaHexarotorIsFullyVulnerable_Prop6) {
  for (double al : degs({-70, -35, -10, 10, 20, 35, 60, 90})) {
    SCOPED_TRACE("alpha = " + deg_str(al));
    const AirframeAnalysis an = analyze_airframe(hexarotor_airframe(al, 0, 0), {}, false);
    EXPECT_EQ(an.robustness, Robustness::kFullyVulnerable);
    ASSERT_EQ(an.single_losses.size(), 6u);
    for (const LossCase& lc : an.single_losses) {
      SCOPED_TRACE("rotor lost = " + std::to_string(lc.lost.at(0) + 1));
      EXPECT_TRUE(lc.hover.rank_F2_full);
      EXPECT_FALSE(lc.hover.positive_kernel);
      EXPECT_FALSE(lc.hover.statically_hoverable);
    }
  }
}

// Prop. 7: (0,beta,0) fully robust for beta in (-pi/2, pi/2), beta != 0, |tan beta| !=
// sqrt3 r. Realistic r (sqrt3 r ~ 33.7, i.e. |beta| < 88.3 deg gives |eps| < 1) and r = 1/2
// (sqrt3 r ~ 0.866, |beta| = 40.9 deg excluded; 60 deg gives |eps| = 2 > 1 where (45)-(46)
// are still positive for large u3, as both coefficients of u3 are then positive).
TEST(PaperSeed000Hover, BetaHexarotorIsFullyRobust_Prop7) {
  for (double be : degs({-60, -25, -5, 5, 15, 25, 45, 70})) {
    SCOPED_TRACE("beta = " + deg_str(be) + " (realistic r)");
    const AirframeAnalysis an = analyze_airframe(hexarotor_airframe(0, be, 0), {}, false);
    EXPECT_EQ(an.robustness, Robustness::kFullyRobust);
    for (const LossCase& lc : an.single_losses) EXPECT_TRUE(lc.hover.statically_hoverable);
  }
  for (double be : degs({-60, -20, 20, 35, 60})) {
    SCOPED_TRACE("beta = " + deg_str(be) + " (r = 1/2)");
    const AirframeAnalysis an = analyze_airframe(hexarotor_airframe(0, be, 0, kArmSmallR), {}, false);
    EXPECT_EQ(an.robustness, Robustness::kFullyRobust);
  }
}

// Prop. 8: (0,0,gamma) fully robust for gamma in (0, pi/3] (incl. the Y shape).
TEST(PaperSeed000Hover, GammaHexarotorIsFullyRobust_Prop8) {
  for (double ga : degs({5, 15, 30, 45, 60})) {
    SCOPED_TRACE("gamma = " + deg_str(ga));
    const AirframeAnalysis an = analyze_airframe(hexarotor_airframe(0, 0, ga), {}, false);
    EXPECT_EQ(an.robustness, Robustness::kFullyRobust);
    for (const LossCase& lc : an.single_losses) {
      SCOPED_TRACE("rotor lost = " + std::to_string(lc.lost.at(0) + 1));
      EXPECT_TRUE(lc.hover.statically_hoverable);
    }
  }
}

// Sec. VI-A: the Tilt-Hex (35 deg, 25 deg, 0) is fully actuated (D3, hence UC) and fully
// robust (Prop. 7 + Table II: alpha is uninfluential for robustness, beta != 0 gives it).
// Sec. VI-B: after a loss it is partially coupled with a decoupled direction not along z_B.
TEST(PaperSeed000Hover, TiltHexIsFullyActuatedAndFullyRobust) {
  const AirframeAnalysis an = analyze_airframe(hexarotor_airframe(35 * kDeg, 25 * kDeg, 0), {}, false);
  EXPECT_EQ(an.actuation.rank_F, 6);
  EXPECT_TRUE(an.actuation.D3);
  EXPECT_EQ(an.actuation.coupling, Coupling::kUncoupled);
  EXPECT_TRUE(an.hover.statically_hoverable);
  EXPECT_EQ(an.robustness, Robustness::kFullyRobust);
  ASSERT_EQ(an.single_losses.size(), 6u);
  for (const LossCase& lc : an.single_losses) {
    SCOPED_TRACE("rotor lost = " + std::to_string(lc.lost.at(0) + 1));
    EXPECT_TRUE(lc.hover.statically_hoverable);
    EXPECT_EQ(lc.actuation.coupling, Coupling::kPartiallyCoupled);
    EXPECT_LT(std::abs(lc.hover.d_star_B.z()), 1.0 - 1e-6);
  }
}

// =====================================================================================
// [000] Props. 2 and 3 with explicit rotor lists (Sec. IV).
// =====================================================================================

namespace {
// p_i = l R_z((i-1) 2pi/n) e1, z_i = e3, spins given per rotor (paper c_tau_i > 0 <=> CW).
std::vector<Rotor> flat_star(int n, const std::vector<SpinDirection>& spins) {
  std::vector<Rotor> rotors;
  for (int i = 0; i < n; ++i) {
    const double th = 2 * kPi * i / n;
    Rotor ro;
    ro.p_B_m = kArm * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
    ro.z_B = Eigen::Vector3d::UnitZ();
    ro.c_f_Ns2 = kCf;
    ro.c_tau_Nms2 = kCtau;
    ro.spin = spins.at(i);
    ro.max_speed_radps = 700.0;
    rotors.push_back(ro);
  }
  return rotors;
}
}  // namespace

// Prop. 2: n even >= 4, c_tau_i = +c_tau (CW) for odd i and -c_tau (CCW) for even i:
// F2 columns are (c_f l s(theta_i), -c_f l c(theta_i), c_tau_i) (eq. 18), rank F2 = 3,
// F2 1 = 0, F1 1 = n c_f e3; the max-margin u is 1/n (margin 1/n = the largest possible).
TEST(PaperSeed000Props, AlternatingStarMultirotorHovers_Prop2) {
  for (int n : {4, 6, 8}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    std::vector<SpinDirection> spins;
    for (int i = 0; i < n; ++i) spins.push_back(i % 2 == 0 ? SpinDirection::kCw : SpinDirection::kCcw);
    const Allocation a = allocation(flat_star(n, spins));
    Eigen::MatrixXd F2(3, n);
    for (int i = 0; i < n; ++i) {
      const double th = 2 * kPi * i / n;
      F2.col(i) << kCf * kArm * std::sin(th), -kCf * kArm * std::cos(th), (i % 2 == 0 ? 1.0 : -1.0) * kCtau;
    }
    EXPECT_LT(rel_diff(a.F2, F2), 1e-12);
    EXPECT_EQ(rank_of(a.F2), 3);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
    EXPECT_LT((a.F2 * ones).norm(), 1e-12 * a.F2.norm());
    EXPECT_LT((a.F1 * ones - n * kCf * Eigen::Vector3d::UnitZ()).norm(), 1e-12 * kCf);
    const StaticHover h = analyze_static_hover(a);
    EXPECT_TRUE(h.statically_hoverable);
    EXPECT_NEAR(h.hover_margin, 1.0 / n, 1e-7);
    ASSERT_EQ(h.u_bar.size(), n);
    EXPECT_LT((h.u_bar - ones / n).norm(), 1e-6);
    EXPECT_LT((h.d_star_B - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  }
}

// Prop. 3: the 4-rotor with c_tau pattern (+,+,-,-) (CW, CW, CCW, CCW) has
// F2 = [f21 f22 -f21 -f22] (eq. 29), rank 2, so (11) fails and it cannot hover.
TEST(PaperSeed000Props, PairedSpinQuadrotorCannotHover_Prop3) {
  const Allocation a =
      allocation(flat_star(4, {SpinDirection::kCw, SpinDirection::kCw, SpinDirection::kCcw, SpinDirection::kCcw}));
  const double scale = a.F2.norm();
  EXPECT_LT((a.F2.col(2) + a.F2.col(0)).norm(), 1e-12 * scale);
  EXPECT_LT((a.F2.col(3) + a.F2.col(1)).norm(), 1e-12 * scale);
  EXPECT_EQ(rank_of(a.F2), 2);
  const StaticHover h = analyze_static_hover(a);
  EXPECT_FALSE(h.rank_F2_full);
  EXPECT_FALSE(h.statically_hoverable);
}

// =====================================================================================
// [000] Sec. III-B: tilted quadrotor, eqs. (19)-(22).
//
// Reading of the paper: (19) has column 1 = c_f (0, s(alpha), c(alpha)); with the right-handed
// R_x that is R_x(-alpha) e3, so in the convention of eqs. (31)-(33)/(2.4) this quadrotor has
// alpha_1 = -alpha (alternating). (20), column 1, row 2 = -c_tau (s(alpha) + r c(alpha))
// = c_f (p1 x z1)_y + c_tau_1 z1_y = -c_f l c(alpha) + c_tau_1 s(alpha) forces c_tau_1 = -c_tau:
// rotor 1 is CCW, then CW, CCW, CW (|c_tau_i| = c_tau). So the platform is
// make_tilted_multirotor(n = 4, phi = 0, alpha = -alpha, beta = 0, rotor 1 CCW).
// =====================================================================================

namespace {
Eigen::Matrix<double, 3, 4> quad_F1(double a) {  // eq. (19)
  const double s = std::sin(a), c = std::cos(a);
  Eigen::Matrix<double, 3, 4> F;
  F << 0, s, 0, -s,  //
      s, 0, -s, 0,   //
      c, c, c, c;
  return kCf * F;
}
Eigen::Matrix<double, 3, 4> quad_F2(double a) {  // eq. (20)
  const double S = std::sin(a) + kR * std::cos(a), C = std::cos(a) - kR * std::sin(a);
  Eigen::Matrix<double, 3, 4> F;
  F << 0, S, 0, -S,  //
      -S, 0, S, 0,   //
      -C, C, -C, C;
  return kCtau * F;
}
// Explicit rotors: z_i = column i of (19) / c_f, p_i = l R_z((i-1) pi/2) e1, CCW, CW, CCW, CW.
std::vector<Rotor> quad_rotors(double a) {
  const Eigen::Matrix<double, 3, 4> Z = quad_F1(a) / kCf;
  std::vector<Rotor> rotors;
  for (int i = 0; i < 4; ++i) {
    const double th = kPi / 2 * i;
    Rotor ro;
    ro.p_B_m = kArm * Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
    ro.z_B = Z.col(i);
    ro.c_f_Ns2 = kCf;
    ro.c_tau_Nms2 = kCtau;
    ro.spin = i % 2 == 0 ? SpinDirection::kCcw : SpinDirection::kCw;
    ro.max_speed_radps = 700.0;
    rotors.push_back(ro);
  }
  return rotors;
}
std::vector<Rotor> quad_from_generator(double a) {
  TiltedMultirotorGeometry g;
  g.n = 4;
  g.phi_rad = 0.0;
  g.alpha_rad = -a;
  g.beta_rad = 0.0;
  g.arm_length_m = kArm;
  g.rotor1_spin = SpinDirection::kCcw;
  return make_tilted_multirotor(g, propulsion(kCf, kCtau));
}
}  // namespace

// Eqs. (19)-(20) from explicit rotors and from the thesis generator (alpha -> -alpha).
TEST(PaperSeed000TiltedQuad, F1F2Eq19Eq20) {
  for (double al : degs({0, 10, 20, 45, 70, 90})) {
    SCOPED_TRACE("alpha = " + deg_str(al));
    const Allocation a = allocation(quad_rotors(al));
    EXPECT_LT(rel_diff(a.F1, quad_F1(al)), 1e-12);
    EXPECT_LT(rel_diff(a.F2, quad_F2(al)), 1e-12);
    const Allocation g = allocation(quad_from_generator(al));
    EXPECT_LT(rel_diff(g.F1, quad_F1(al)), 1e-12);
    EXPECT_LT(rel_diff(g.F2, quad_F2(al)), 1e-12);
  }
}

// Eqs. (21)-(22): B2 = 1 spans ker F2, F1 A2 = 2c_f diag(s, -s, 0), F1 B2 = 4c_f c(alpha) e3.
// Hence alpha in (0, pi/2): PC and SD1 with the decoupled direction e3; alpha = 0: UC (SD1);
// alpha = pi/2: FC (dim F_B = 0).
TEST(PaperSeed000TiltedQuad, CouplingEq21Eq22) {
  Eigen::Matrix<double, 4, 3> A2;
  A2 << 0, -1, -1, 1, 0, 1, 0, 1, -1, -1, 0, 1;
  const Eigen::Vector4d B2 = Eigen::Vector4d::Ones();
  for (double al : degs({0, 10, 20, 45, 70, 90})) {
    SCOPED_TRACE("alpha = " + deg_str(al));
    const Allocation a = allocation(quad_rotors(al));
    const double s = std::sin(al), c = std::cos(al);
    Eigen::Matrix3d F1A2 = Eigen::Vector3d(s, -s, 0).asDiagonal();
    F1A2 *= 2 * kCf;
    EXPECT_LT((a.F1 * A2 - F1A2).norm(), 1e-12 * kCf);
    EXPECT_LT((a.F1 * B2 - 4 * kCf * c * Eigen::Vector3d::UnitZ()).norm(), 1e-12 * kCf);
    EXPECT_LT((a.F2 * B2).norm(), 1e-12 * a.F2.norm());
    EXPECT_EQ(kernel_basis(a.F2).cols(), 1);

    const ActuationClass ac = classify_actuation(a);
    EXPECT_EQ(ac.rank_F2, 3);
    if (al == 0) {
      EXPECT_EQ(ac.rank_F1, 1);
      EXPECT_EQ(ac.free_force_dim, 1);
      EXPECT_EQ(ac.coupling, Coupling::kUncoupled);
      EXPECT_TRUE(ac.SD1);
    } else if (std::abs(al - kPi / 2) < 1e-12) {
      EXPECT_EQ(ac.rank_F1, 2);  // F = span{e1, e2}
      EXPECT_EQ(ac.free_force_dim, 0);
      EXPECT_EQ(ac.coupling, Coupling::kFullyCoupled);
      EXPECT_FALSE(ac.D1);
    } else {
      EXPECT_EQ(ac.rank_F1, 3);
      EXPECT_EQ(ac.free_force_dim, 1);
      EXPECT_EQ(ac.coupling, Coupling::kPartiallyCoupled);
      EXPECT_TRUE(ac.D1);
      EXPECT_FALSE(ac.D2);
      EXPECT_TRUE(ac.SD1);
      EXPECT_FALSE(ac.SD2);
      EXPECT_FALSE(ac.D3);
      // the decoupled direction is e3 (F1 B2 along e3), which is also d* (eq. 30)
      const StaticHover h = analyze_static_hover(a);
      EXPECT_LT((h.d_star_B - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
    }
  }
}

// Sec. III-B: rank F2 = 2 at tan(alpha) = 1/r and 1 at tan(alpha) = -r.
TEST(PaperSeed000TiltedQuad, SingularTilts) {
  EXPECT_EQ(rank_of(allocation(quad_rotors(std::atan(1.0 / kR))).F2), 2);
  EXPECT_EQ(rank_of(allocation(quad_rotors(-std::atan(kR))).F2), 1);
}

// =====================================================================================
// [thesis] ch. 2 eqs. (2.3)-(2.4), ch. 7 Table 7.1 and eqs. (7.3)-(7.5).
// =====================================================================================

namespace {
Allocation thesis_quad() {
  TiltedMultirotorGeometry g;
  g.n = 4;
  g.phi_rad = 0.0;
  g.alpha_rad = 35 * kDeg;
  g.beta_rad = 25 * kDeg;
  g.arm_length_m = 0.525;
  g.rotor1_spin = SpinDirection::kCcw;
  return allocation(make_tilted_multirotor(g, propulsion(0.01, 0.002)));
}
}  // namespace

// Eq. (7.3): F printed to 4 decimals (so |diff| <= 0.5e-4 entrywise).
TEST(PaperThesis, ControlInputMatrixEq7_3) {
  Eigen::Matrix<double, 6, 4> F73;
  F73 << 0.0042, -0.0052, -0.0042, 0.0052,  //
      -0.0052, -0.0042, 0.0052, 0.0042,     //
      0.0074, 0.0074, 0.0074, 0.0074,       //
      -0.0008, 0.0029, 0.0008, -0.0029,     //
      -0.0029, -0.0008, 0.0029, 0.0008,     //
      -0.0042, 0.0042, -0.0042, 0.0042;
  const Allocation a = thesis_quad();
  const Eigen::MatrixXd F = a.F();
  ASSERT_EQ(F.rows(), 6);
  ASSERT_EQ(F.cols(), 4);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_LE(std::abs(F(i, j) - F73(i, j)), 0.5e-4 + 1e-12) << "entry (" << i << "," << j << ")";
}

// Eqs. (7.4)-(7.5) and Sec. 7.1/7.2 text: b = 1/2 [1 1 1 1] in ker F2, d* = e3, rank F = 4,
// rank F1 = rank F2 = 3, partially coupled with a single decoupled direction.
TEST(PaperThesis, HoverDirectionAndCouplingEq7_4_7_5) {
  const Allocation a = thesis_quad();
  const Eigen::Vector4d b = 0.5 * Eigen::Vector4d::Ones();
  EXPECT_LT((a.F2 * b).norm(), 1e-12 * a.F2.norm());
  const Eigen::Vector3d f = a.F1 * b;
  EXPECT_GT(f.norm(), 0.0);
  EXPECT_LT((f / f.norm() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);

  const StaticHover h = analyze_static_hover(a);
  EXPECT_TRUE(h.statically_hoverable);
  EXPECT_LT((h.d_star_B - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  ASSERT_EQ(h.u_bar.size(), 4);
  EXPECT_LT((h.u_bar / h.u_bar.norm() - b).norm(), 1e-6);  // ker F2 is 1-D: u_bar ~ b

  const ActuationClass ac = classify_actuation(a);
  EXPECT_EQ(ac.rank_F, 4);
  EXPECT_EQ(ac.rank_F1, 3);
  EXPECT_EQ(ac.rank_F2, 3);
  EXPECT_EQ(ac.free_force_dim, 1);
  EXPECT_EQ(ac.coupling, Coupling::kPartiallyCoupled);
  EXPECT_TRUE(ac.SD1);
  EXPECT_FALSE(ac.D2);
}

// =====================================================================================
// [003] Sec. II: dual-tilt hexarotor F(alpha, beta), eqs. (4)-(8), Remark 2.
// In [003] u_i is the rotor force f_i, i.e. c_f = 1 and c_tau = c_f^tau in our terms; with a
// general c_f every column scales by c_f, so det F scales by c_f^6 (c_f^tau = c_tau / c_f).
//
// OCR notes: in (5) the 5th row lists only five entries; the missing (5,6) entry, derived
// from (3)-(4) (even rotor: local torque (-c sb, -V cb, W cb) rotated by R_z(5pi/3)), is
// sqrt3/2 c_f^tau s(beta) - 1/2 V c(beta). The Case-3 curve is printed
// "beta = ±arctan(sqrt(-V/c_f^tau) sin(alpha))", which is imaginary on the stated interval
// alpha in [-arctan(l/c_f^tau), 0] (there V >= 0). Solving (7) for tan^2(beta) gives
//   tan^2(beta) = -V sin(alpha) / c_f^tau,  i.e.  beta = ±arctan(sqrt(-V sin(alpha) / c_f^tau)),
// real exactly on that interval; sin(alpha) belongs under the root.
// =====================================================================================

namespace {
constexpr double kFastHexArm = 0.315;      // Table I
constexpr double kFastHexCfTau = 1.91e-2;  // Table I, c_f^tau [m]

Allocation dual_tilt(double a, double b, double cf = 1.0, double cftau = kFastHexCfTau) {
  DualTiltHexarotorGeometry g;
  g.alpha_rad = a;
  g.beta_rad = b;
  g.arm_length_m = kFastHexArm;
  g.rotor1_spin = SpinDirection::kCw;
  return allocation(make_dual_tilt_hexarotor(g, propulsion(cf, cftau * cf)));
}

// Eq. (5) (c_f = 1), with V = l c(alpha) + c s(alpha), W = l s(alpha) - c c(alpha).
Eigen::Matrix<double, 6, 6> F_eq5(double a, double b, double l, double c) {
  const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
  const double V = l * ca + c * sa, W = l * sa - c * ca;
  Eigen::Matrix<double, 6, 6> F;
  F << sb, 0.5 * sb - kH * cb * sa, -0.5 * sb + kH * cb * sa, -sb, -0.5 * sb - kH * cb * sa,
      0.5 * sb + kH * cb * sa,  //
      -cb * sa, kH * sb + 0.5 * cb * sa, kH * sb + 0.5 * cb * sa, -cb * sa, -kH * sb + 0.5 * cb * sa,
      -kH * sb + 0.5 * cb * sa,                              //
      cb * ca, cb * ca, cb * ca, cb * ca, cb * ca, cb * ca,  //
      c * sb, -0.5 * c * sb + kH * V * cb, -0.5 * c * sb + kH * V * cb, c * sb, -0.5 * c * sb - kH * V * cb,
      -0.5 * c * sb - kH * V * cb,  //
      -V * cb, -kH * c * sb - 0.5 * V * cb, kH * c * sb + 0.5 * V * cb, V * cb, -kH * c * sb + 0.5 * V * cb,
      kH * c * sb - 0.5 * V * cb,  // last entry restored
      -W * cb, W * cb, -W * cb, W * cb, -W * cb, W * cb;
  return F;
}

// Eq. (6).
double det_eq6(double a, double b, double l, double c) {
  const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
  const double V = l * ca + c * sa, W = l * sa - c * ca;
  const double k = V * sa * cb * cb + c * sb * sb;
  return -54 * ca * cb * cb * k * k * W;
}

// Hadamard bound |det M| <= prod ||col_i||, used as the scale of the det tolerance.
double hadamard(const Eigen::MatrixXd& M) {
  double h = 1.0;
  for (int j = 0; j < M.cols(); ++j) h *= M.col(j).norm();
  return h;
}
}  // namespace

// Eq. (5) entrywise (c_f = 1).
TEST(PaperSeed003, AllocationMatrixEq5) {
  for (double al : degs({-60, -10, 0, 3, 20, 55, 80}))
    for (double be : degs({-40, 0, 15, 60})) {
      SCOPED_TRACE("alpha = " + deg_str(al) + ", beta = " + deg_str(be));
      EXPECT_LT(rel_diff(dual_tilt(al, be).F(), F_eq5(al, be, kFastHexArm, kFastHexCfTau)), 1e-12);
    }
}

// [000] eq. (32) with both tilts (e.g. the Tilt-Hex, Sec. VI-A): z_i = R_z(theta_i)
// R_x(alpha_i) R_y(beta) e3, rotor 1 CW, gamma = 0 is exactly the geometry of [003] eq. (4),
// so [000]'s (alpha, beta, 0)-hexarotor must have F = c_f * eq. (5) with c_f^tau = c_tau/c_f
// (eq. 5 is per unit thrust). This pins the rotation order that (35)-(37) cannot see.
TEST(PaperSeed003, Seed000AlphaBetaHexarotorMatchesEq5) {
  const double cftau = kCtau / kCf;
  for (const auto& [al, be] :
       std::vector<std::pair<double, double>>{{35 * kDeg, 25 * kDeg}, {-20 * kDeg, 40 * kDeg}, {60 * kDeg, -15 * kDeg}}) {
    SCOPED_TRACE("alpha = " + deg_str(al) + ", beta = " + deg_str(be));
    const Allocation a = allocation(hexarotor_rotors(al, be, 0));
    EXPECT_LT(rel_diff(a.F(), kCf * F_eq5(al, be, kArm, cftau)), 1e-12);
  }
}

// Eq. (6) over a grid (c_f = 1) and with Table I's c_f (det scaled by c_f^6).
TEST(PaperSeed003, DeterminantEq6) {
  for (double al : degs({-85, -60, -30, -10, 0, 2, 3.5, 10, 30, 55, 80, 90}))
    for (double be : degs({-75, -40, -15, 0, 15, 40, 75, 90})) {
      SCOPED_TRACE("alpha = " + deg_str(al) + ", beta = " + deg_str(be));
      const Eigen::MatrixXd F = dual_tilt(al, be).F();
      EXPECT_NEAR(F.determinant(), det_eq6(al, be, kFastHexArm, kFastHexCfTau), 1e-11 * hadamard(F));
    }
  const double cf = 9.902e-4, ctau = 1.896e-5;  // Table I
  for (double al : degs({-30, 10, 55}))
    for (double be : degs({-20, 15})) {
      SCOPED_TRACE("Table I c_f, alpha = " + deg_str(al) + ", beta = " + deg_str(be));
      const Eigen::MatrixXd F = dual_tilt(al, be, cf, ctau / cf).F();
      EXPECT_NEAR(F.determinant(), std::pow(cf, 6) * det_eq6(al, be, kFastHexArm, ctau / cf), 1e-11 * hadamard(F));
    }
}

// Remark 2: det F(alpha, 0) = -54 V^2 W c(alpha) s^2(alpha);
//           det F(0, beta) = 54 (c_f^tau)^3 c^2(beta) s^4(beta).
TEST(PaperSeed003, Remark2SpecialCases) {
  const double l = kFastHexArm, c = kFastHexCfTau;
  for (double al : degs({-80, -45, -5, 3, 20, 60, 85})) {
    SCOPED_TRACE("alpha = " + deg_str(al));
    const double V = l * std::cos(al) + c * std::sin(al), W = l * std::sin(al) - c * std::cos(al);
    const Eigen::MatrixXd F = dual_tilt(al, 0).F();
    EXPECT_NEAR(F.determinant(), -54 * V * V * W * std::cos(al) * std::pow(std::sin(al), 2), 1e-11 * hadamard(F));
  }
  for (double be : degs({-80, -45, -5, 20, 60, 85})) {
    SCOPED_TRACE("beta = " + deg_str(be));
    const Eigen::MatrixXd F = dual_tilt(0, be).F();
    EXPECT_NEAR(F.determinant(), 54 * std::pow(c, 3) * std::pow(std::cos(be), 2) * std::pow(std::sin(be), 4),
                1e-11 * hadamard(F));
  }
}

// Cases 1-4 of Sec. II-B: rank F at the singular configurations.
TEST(PaperSeed003, SingularityCasesRanks) {
  const double l = kFastHexArm, c = kFastHexCfTau;
  // Case 1: cos(alpha) = 0 -> rank 5.
  for (double be : degs({0, 20, -35})) EXPECT_EQ(rank_of(dual_tilt(kPi / 2, be).F()), 5);
  // Case 2: cos(beta) = 0 -> rank 4 (Fig. 2b: alpha = 0, beta = -pi/2).
  for (double al : degs({0, 20, -50})) {
    EXPECT_EQ(rank_of(dual_tilt(al, kPi / 2).F()), 4);
    EXPECT_EQ(rank_of(dual_tilt(al, -kPi / 2).F()), 4);
  }
  // Case 3.1: V = 0, i.e. alpha = -arctan(l/c), with beta = 0 (it is the beta = 0 member of
  // the curve (7); with beta != 0 the factor c s^2(beta) keeps (6) nonzero) -> rank 4.
  EXPECT_EQ(rank_of(dual_tilt(-std::atan(l / c), 0).F()), 4);
  // Case 3.2: alpha = 0 (beta = 0): conventional hexarotor -> rank 4.
  EXPECT_EQ(rank_of(dual_tilt(0, 0).F()), 4);
  // Case 3: points of the curve (7), beta = ±arctan(sqrt(-V s(alpha)/c)) -> rank 4.
  for (double al : degs({-5, -30, -60, -85})) {
    const double V = l * std::cos(al) + c * std::sin(al);
    ASSERT_GE(-V * std::sin(al) / c, 0.0);
    const double be = std::atan(std::sqrt(-V * std::sin(al) / c));
    SCOPED_TRACE("alpha = " + deg_str(al) + ", beta = " + deg_str(be));
    EXPECT_NEAR(V * std::sin(al) * std::pow(std::cos(be), 2) + c * std::pow(std::sin(be), 2), 0.0, 1e-14);
    EXPECT_EQ(rank_of(dual_tilt(al, be).F()), 4);
    EXPECT_EQ(rank_of(dual_tilt(al, -be).F()), 4);
  }
  // Case 4: W = 0, alpha = arctan(c/l) (eq. 8) -> rank 5 (6th row vanishes).
  for (double be : degs({0, 20, -40})) EXPECT_EQ(rank_of(dual_tilt(std::atan(c / l), be).F()), 5);
  // A regular configuration (the one flown in Sec. IV, alpha = 55, beta = 15 deg) -> rank 6.
  EXPECT_EQ(rank_of(dual_tilt(55 * kDeg, 15 * kDeg).F()), 6);
}

// Case 4 critical angles quoted in the text: arctan(1.7e-2/0.315) = 3.0892 deg; for Table I,
// c_f^tau = c_tau/c_f = 1.896e-5/9.902e-4 = 0.019148 gives 3.4785 deg (Sec. IV), and the
// rounded 1.91e-2 gives 3.4699 deg; Case 3.1: -arctan(l/c_f^tau) = -86.5215 deg. At each
// critical alpha the implementation's F has rank 5 (Case 4) / 4 (Case 3.1, beta = 0).
TEST(PaperSeed003, CriticalTiltAngles) {
  const double l = kFastHexArm;
  EXPECT_NEAR(std::atan(1.7e-2 / l) / kDeg, 3.0892, 5e-5);
  const double cftau_table = 1.896e-5 / 9.902e-4;
  EXPECT_NEAR(std::atan(cftau_table / l) / kDeg, 3.4785, 5e-5);
  EXPECT_NEAR(-std::atan(l / cftau_table) / kDeg, -86.5215, 5e-5);
  EXPECT_NEAR(std::atan(1.91e-2 / l) / kDeg, 3.47, 0.01);
  for (double c : {1.7e-2, 1.91e-2, cftau_table}) {
    SCOPED_TRACE("c_f^tau = " + std::to_string(c));
    const Allocation a4 = dual_tilt(std::atan(c / l), 0, 1.0, c);
    EXPECT_EQ(rank_of(a4.F()), 5);
    EXPECT_LT(a4.F2.row(2).cwiseAbs().maxCoeff(), 1e-15);  // 6th row of F is zero
    EXPECT_EQ(rank_of(dual_tilt(-std::atan(l / c), 0, 1.0, c).F()), 4);
  }
}
