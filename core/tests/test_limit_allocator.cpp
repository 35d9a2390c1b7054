// The limit-respecting allocation of the failed controller (issue 13, limit_allocator.hpp)
// against independent computations: stages 1 and 2 against the same linear programs solved
// with COIN-OR Clp (the analysis' solver, built here from the matrices), stage 3 against the
// closed form on four rotors (A square: the input is unique) and a brute-force projection on
// the one-parameter family of five rotors. Plus its cost per control cycle.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <numbers>
#include <random>

#include "hil/core/analysis.hpp"
#include "hil/core/controller.hpp"
#include "hil/core/geometry.hpp"
#include "linear_program.hpp"

using namespace hil::core;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Airframe hexarotor(double alpha_deg, double beta_deg) {
  Airframe af;
  af.name = "hex";
  af.mass_kg = 1.8;
  af.J_B_kgm2 = Eigen::Vector3d(1.1549e-2, 1.1368e-2, 1.9444e-2).asDiagonal();
  af.rotors = make_hexarotor({alpha_deg * kDeg, beta_deg * kDeg, 0.0, 0.3726, 0, SpinDirection::kCw},
                             {2.50821e-5, 4.80263e-7, 100.53, 691.69, 0.005});
  return af;
}

struct Case {
  AirframeAnalysis a;
  Eigen::VectorXd lo, hi;
  Eigen::Matrix<double, 4, Eigen::Dynamic> A;
  LimitAllocator alloc;
};

Case make_case(const Airframe& af, const std::vector<int>& lost) {
  AirframeAnalysis a = analyze_airframe(af, lost, false);
  const int n = a.allocation.n();
  Eigen::VectorXd lo(n), hi(n);
  for (int j = 0; j < n; ++j) {
    lo[j] = af.rotors[static_cast<size_t>(a.active[static_cast<size_t>(j)])].min_input();
    hi[j] = af.rotors[static_cast<size_t>(a.active[static_cast<size_t>(j)])].max_input();
  }
  Eigen::Matrix<double, 4, Eigen::Dynamic> A(4, n);
  A.topRows(3) = a.allocation.F2;
  A.row(3) = a.hover.d_star_B.transpose() * a.allocation.F1;
  LimitAllocator alloc(a.allocation.F1, a.allocation.F2, a.hover.d_star_B, lo, hi);
  return {std::move(a), lo, hi, A, std::move(alloc)};
}

// Clp: max s s.t. F2 u - s tau = 0, lo <= u <= hi, 0 <= s <= 1 (variables [u; s]).
double clp_moment_scale(const Case& c, const Eigen::Vector3d& tau) {
  const int n = static_cast<int>(c.lo.size());
  // Scaled: u = u_s v (v of order 1), rows divided by the moment a full input makes.
  const double u_s = c.hi.maxCoeff(), row_s = c.A.topRows(3).cwiseAbs().maxCoeff() * u_s;
  lp::Problem p;
  p.c = Eigen::VectorXd::Zero(n + 1);
  p.c[n] = 1.0;
  p.A.resize(3, n + 1);
  p.A << c.A.topRows(3) * (u_s / row_s), -tau / row_s;
  p.row_lo = p.row_hi = Eigen::VectorXd::Zero(3);
  p.col_lo.resize(n + 1);
  p.col_hi.resize(n + 1);
  p.col_lo << c.lo / u_s, 0.0;
  p.col_hi << c.hi / u_s, 1.0;
  const lp::Solution s = lp::maximize(p);
  return s.status == lp::Status::kOptimal ? s.x[n] : -1.0;
}

// Clp: min / max of d*^T F1 u s.t. F2 u = alpha, lo <= u <= hi.
bool clp_thrust_range(const Case& c, const Eigen::Vector3d& alpha, double& t_lo, double& t_hi) {
  const int n = static_cast<int>(c.lo.size());
  lp::Problem p;
  p.A = c.A.topRows(3);
  p.row_lo = p.row_hi = alpha;
  p.col_lo = c.lo;
  p.col_hi = c.hi;
  p.c = c.A.row(3).transpose();
  lp::Solution mx = lp::maximize(p);
  p.c = -p.c;
  lp::Solution mn = lp::maximize(p);
  if (mx.status != lp::Status::kOptimal || mn.status != lp::Status::kOptimal) return false;
  t_hi = c.A.row(3).dot(mx.x);
  t_lo = c.A.row(3).dot(mn.x);
  (void)n;
  return true;
}

void expect_in_box_and_on_target(const Case& c, const LimitAllocator::VectorN& u, const Eigen::Vector3d& alpha, double T) {
  for (Eigen::Index j = 0; j < u.size(); ++j) {
    EXPECT_GE(u[j], c.lo[j]);
    EXPECT_LE(u[j], c.hi[j]);
  }
  const Eigen::Vector4d y = c.A * u;
  EXPECT_NEAR((y.head<3>() - alpha).norm(), 0.0, 1e-6 * (1.0 + alpha.norm())) << alpha.transpose();
  EXPECT_NEAR(y[3], T, 1e-6 * (1.0 + std::abs(T)));
}

// Moments on the scale of the attitude loop's demands: up to a few times the authority.
Eigen::Vector3d random_moment(std::mt19937& rng, double scale_Nm) {
  std::normal_distribution<double> g(0.0, 1.0);
  return scale_Nm * Eigen::Vector3d(g(rng), g(rng), g(rng));
}
}  // namespace

TEST(LimitAllocator, MomentScaleAndThrustRangeMatchClpOnPairSingleAndNoLoss) {
  const Airframe tilt_hex = hexarotor(35, 25);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  for (const std::vector<int>& lost : {std::vector<int>{0, 5}, std::vector<int>{0}, std::vector<int>{}}) {
    const Case c = make_case(tilt_hex, lost);
    int scaled = 0, decomposed = 0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d tau = random_moment(rng, k < 100 ? 0.05 : 3.0);
      const double s = c.alloc.max_moment_scale(tau);
      const double s_clp = clp_moment_scale(c, tau);
      ASSERT_GE(s_clp, 0.0);
      EXPECT_NEAR(s, s_clp, 1e-6) << "lost " << lost.size() << " tau " << tau.transpose();
      if (s < 1.0) ++scaled;
      // Thrust range at a moment inside the attainable set.
      const Eigen::Vector3d alpha = 0.9 * s * tau;
      double lo = 0, hi = 0, lo_clp = 0, hi_clp = 0;
      c.alloc.thrust_range(alpha, lo, hi);
      ASSERT_TRUE(clp_thrust_range(c, alpha, lo_clp, hi_clp));
      EXPECT_NEAR(lo, lo_clp, 1e-6 * (1.0 + std::abs(lo_clp)));
      EXPECT_NEAR(hi, hi_clp, 1e-6 * (1.0 + std::abs(hi_clp)));
      // The whole solve: moment s* tau, thrust the demand clamped into that range, u in the box.
      const double T_des = 10.0 + 20.0 * frac(rng);
      LimitAllocator::VectorN u;
      const LimitAllocator::Result r = c.alloc.solve(tau, T_des, u);
      EXPECT_TRUE(r.exact) << "lost " << lost.size() << " s " << s << " iterations " << r.iterations << " T " << r.thrust_N
                           << " in [" << r.thrust_lo_N << ", " << r.thrust_hi_N << "]";
      decomposed += r.decomposed;
      EXPECT_TRUE(r.feasible);
      EXPECT_NEAR(r.moment_scale, s, 1e-12);
      double lo_s = 0, hi_s = 0;
      c.alloc.thrust_range(s * tau, lo_s, hi_s);
      EXPECT_NEAR(r.thrust_N, std::clamp(T_des, lo_s, hi_s), 1e-6 * T_des);
      expect_in_box_and_on_target(c, u, s * tau, r.thrust_N);
    }
    EXPECT_GT(scaled, 20) << "the sample should reach the limits; lost " << lost.size();
    std::printf("[ sample   ] %zu rotors left: %d of 200 moments scaled, %d inputs by the facet decomposition\n",
                static_cast<size_t>(c.lo.size()), scaled, decomposed);
  }
}

// Four rotors left: A = [F2; d*^T F1] is square, so the input is A^-1 [s* tau; T*] (closed form).
TEST(LimitAllocator, FourRotorsGiveTheUniqueInputOfTheClosedForm) {
  const Case c = make_case(hexarotor(35, 25), {0, 5});
  ASSERT_EQ(c.lo.size(), 4);
  const Eigen::Matrix4d A = c.A;
  std::mt19937 rng(7);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d tau = random_moment(rng, 0.2);
    LimitAllocator::VectorN u;
    const LimitAllocator::Result r = c.alloc.solve(tau, 17.7, u);
    Eigen::Vector4d y;
    y << r.moment_scale * tau, r.thrust_N;
    const Eigen::Vector4d u_closed = A.partialPivLu().solve(y);
    EXPECT_LT((Eigen::Vector4d(u) - u_closed).norm(), 1e-4 * c.hi.maxCoeff()) << tau.transpose();
  }
}

// Five rotors: {u : A u = y} is a line u0 + t k; the projection of r = A^+ y onto its part in
// the box is a clamp of t (brute force over a fine grid as a second check).
TEST(LimitAllocator, FiveRotorsGiveTheProjectionOfTheLeastNormInput) {
  const Case c = make_case(hexarotor(35, 25), {0});
  ASSERT_EQ(c.lo.size(), 5);
  const Eigen::MatrixXd A = c.A;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
  const Eigen::VectorXd k = lu.kernel().col(0).normalized();
  const Eigen::MatrixXd A_pinv = A.completeOrthogonalDecomposition().pseudoInverse();
  std::mt19937 rng(5);
  int projected = 0;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector3d tau = random_moment(rng, 0.3);
    LimitAllocator::VectorN u;
    const LimitAllocator::Result r = c.alloc.solve(tau, 17.7, u);
    ASSERT_TRUE(r.exact);
    Eigen::Vector4d y;
    y << r.moment_scale * tau, r.thrust_N;
    const Eigen::VectorXd u0 = A_pinv * y;  // least-norm: orthogonal to k, so r = u0
    double t_lo = -1e300, t_hi = 1e300;
    for (int j = 0; j < 5; ++j) {
      if (std::abs(k[j]) < 1e-12) continue;
      const double a = (c.lo[j] - u0[j]) / k[j], b = (c.hi[j] - u0[j]) / k[j];
      t_lo = std::max(t_lo, std::min(a, b));
      t_hi = std::min(t_hi, std::max(a, b));
    }
    ASSERT_LE(t_lo, t_hi + 1e-6 * c.hi.maxCoeff());
    const double t = std::clamp(0.0, t_lo, std::max(t_lo, t_hi));
    if (t != 0.0) ++projected;
    const Eigen::VectorXd u_ref = u0 + t * k;
    EXPECT_LT((Eigen::VectorXd(u) - u_ref).norm(), 1e-3 * c.hi.maxCoeff()) << tau.transpose();
    // Brute force: no point of the family in the box is closer to u0.
    double best = 1e300;
    for (int g = 0; g <= 2000; ++g) {
      const double tg = t_lo + (std::max(t_lo, t_hi) - t_lo) * g / 2000.0;
      best = std::min(best, std::abs(tg));
    }
    EXPECT_LE((Eigen::VectorXd(u) - u0).norm(), best + 1e-3 * c.hi.maxCoeff());
  }
  EXPECT_GT(projected, 5) << "the sample should need the projection";
}

// Beta-hex without two adjacent rotors hovers by Def. 6 only below w_min: with zero moment the
// rotors in their limits give more thrust than the weight (the closest they can do is the
// least of it, and the vehicle would climb: the failsafe descends there instead).
TEST(LimitAllocator, HoverOutsideTheLimitsLeavesOnlyMoreThrustThanTheWeight) {
  const Airframe beta = hexarotor(0, 20);  // airframes/beta-hex.yaml: (0, 20, 0) deg
  const AirframeAnalysis a = analyze_airframe(beta, {3, 4}, false);
  ASSERT_TRUE(a.hover.statically_hoverable);
  ASSERT_FALSE(a.authority.within_limits);
  const Case c = make_case(beta, {3, 4});
  LimitAllocator::VectorN u;
  const LimitAllocator::Result r = c.alloc.solve(Eigen::Vector3d::Zero(), beta.weight_N(), u);
  EXPECT_TRUE(r.feasible);
  EXPECT_GT(r.thrust_lo_N, beta.weight_N());
  EXPECT_NEAR(r.thrust_N, r.thrust_lo_N, 1e-9);
  EXPECT_NEAR(r.thrust_lo_N, a.authority.thrust_min_N, 1e-6 * r.thrust_lo_N);  // the analysis' zero-moment range
  expect_in_box_and_on_target(c, u, Eigen::Vector3d::Zero(), r.thrust_N);
}

// Cost per control cycle (500 Hz leaves 2 ms): the allocator alone and the failed controller's
// whole update with each allocation, on the tilt-hex pair and single loss.
TEST(LimitAllocator, CostPerControlCycle) {
  const Airframe af = hexarotor(35, 25);
  for (const std::vector<int>& lost : {std::vector<int>{0, 5}, std::vector<int>{0}}) {
    const Case c = make_case(af, lost);
    std::mt19937 rng(3);
    std::vector<Eigen::Vector3d> taus;
    for (int k = 0; k < 1000; ++k) taus.push_back(random_moment(rng, k % 2 ? 0.05 : 1.0));
    LimitAllocator::VectorN u;
    double worst_us = 0.0, sum_us = 0.0, sink = 0.0;
    const int reps = 20;
    for (int rep = 0; rep < reps; ++rep) {
      for (const Eigen::Vector3d& tau : taus) {
        const auto t0 = std::chrono::steady_clock::now();
        const LimitAllocator::Result r = c.alloc.solve(tau, 17.7, u);
        const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        sink += r.thrust_N + u[0];
        sum_us += us;
        worst_us = std::max(worst_us, us);
      }
    }
    const double mean_us = sum_us / (reps * taus.size());
    // The controller's update, thesis vs limits, on the same states.
    double upd_us[2] = {0, 0};
    for (int m = 0; m < 2; ++m) {
      ControllerConfig cc;
      cc.gains = default_gains(af);
      cc.allocation = m ? AllocationMethod::kLimits : AllocationMethod::kThesis;
      std::uint32_t mask = 0;
      for (int i : lost) mask |= 1u << i;
      GeometricController ctl(af, cc, mask);
      MeasuredState x;
      ControllerReference ref;
      ControllerOutput out;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < 20000; ++k) {
        x.p_W_m = Eigen::Vector3d(0.01 * std::sin(k), 0.0, 0.02 * std::cos(0.3 * k));
        x.omega_B_radps = Eigen::Vector3d(0.3 * std::sin(0.7 * k), 0.2 * std::cos(k), 0.1);
        ctl.update(x, ref, 0.002, out);
        sink += out.omega_cmd_radps[1];
      }
      upd_us[m] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / 20000;
    }
    std::printf(
        "[ cost     ] %zu rotors left: limit allocator mean %.2f us, worst %.1f us per solve; controller update thesis %.2f us, "
        "limits %.2f us (%g)\n",
        static_cast<size_t>(c.lo.size()), mean_us, worst_us, upd_us[0], upd_us[1], sink * 0.0);
    EXPECT_LT(mean_us, 100.0);  // generous: a shared 2-core machine; 500 Hz leaves 2000 us
  }
}
