#include "hil/core/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "linear_program.hpp"

namespace hil::core {

namespace {

double max_abs(const Eigen::MatrixXd& M) { return M.size() == 0 ? 0.0 : M.cwiseAbs().maxCoeff(); }

// M scaled so that its largest entry is 1: the LPs then see O(1) numbers whatever
// the units (F2 entries of a real airframe are ~1e-6 N m per (rad/s)^2).
Eigen::MatrixXd normalized(const Eigen::MatrixXd& M) {
  const double s = max_abs(M);
  return s > 0.0 ? Eigen::MatrixXd(M / s) : M;
}

// Linear constraints added to the kernel polytope: lo <= A u.
struct ExtraRows {
  Eigen::MatrixXd A;
  Eigen::VectorXd lo;
};

// Lower bounds that count as met at the solver's precision (u is O(1/n) with sum u = 1).
constexpr double kBoundSlack = 1e-10;
// A component whose largest reachable value is within this of the current level is fixed.
constexpr double kLevelTolerance = 1e-9;

// The lexicographic max-min ("leximin") input of the kernel polytope
//   P = {u : F2 u = 0, sum u = 1, extra.A u >= extra.lo},
// found by progressive filling: maximise the smallest entry t (the first level is the hover
// margin, eq. 26); fix the entries that cannot exceed t (a linear program each); maximise
// the smallest of the others; and so on until every entry is fixed. The leximin point of a
// convex set is unique, and the criterion treats every rotor alike, so the result depends
// neither on the vertex the simplex lands on nor on the order of the rotors.
struct MarginResult {
  bool feasible = false;
  double margin = -lp::kInf;  // the first level: max over P of min_i u_i
  Eigen::VectorXd u;          // the leximin point of P (empty when P is empty)
};

MarginResult leximin_kernel_input(const Eigen::MatrixXd& F2s, const ExtraRows& extra = {}) {
  const int n = static_cast<int>(F2s.cols());
  const int k = static_cast<int>(extra.A.rows());
  MarginResult r;
  // Variables [u; t]; rows: F2 u = 0 (3), sum u = 1, extra rows (k), then u_i - t >= 0 for
  // the free entries (their lower bound -inf switches the row off for fixed entries).
  lp::Problem p;
  p.A = Eigen::MatrixXd::Zero(4 + k + n, n + 1);
  p.A.topLeftCorner(3, n) = F2s;
  p.A.block(3, 0, 1, n).setOnes();
  if (k > 0) p.A.block(4, 0, k, n) = extra.A;
  p.A.bottomLeftCorner(n, n).setIdentity();
  p.A.bottomRightCorner(n, 1).setConstant(-1.0);
  p.row_lo = Eigen::VectorXd::Zero(4 + k + n);
  p.row_hi = Eigen::VectorXd::Zero(4 + k + n);
  p.row_lo[3] = p.row_hi[3] = 1.0;
  if (k > 0) {
    p.row_lo.segment(4, k) = extra.lo;
    p.row_hi.segment(4, k).setConstant(lp::kInf);
  }
  p.row_hi.tail(n).setConstant(lp::kInf);
  p.col_lo = Eigen::VectorXd::Constant(n + 1, -lp::kInf);
  p.col_hi = Eigen::VectorXd::Constant(n + 1, lp::kInf);

  std::vector<bool> fixed(static_cast<size_t>(n), false);
  int n_fixed = 0;
  bool first = true;
  while (n_fixed < n) {
    // The current level: the largest smallest free entry.
    p.c = Eigen::VectorXd::Zero(n + 1);
    p.c[n] = 1.0;
    p.col_lo[n] = -lp::kInf;
    p.col_hi[n] = lp::kInf;
    const lp::Solution s = lp::maximize(p);
    if (s.status != lp::Status::kOptimal) {
      if (first) return r;  // P is empty
      break;                // numerically stuck: keep the last point (within the tolerances)
    }
    const double t = s.x[n];
    r.u = s.x.head(n);
    if (first) {
      r.feasible = true;
      r.margin = t;
      first = false;
      if (t < -kMarginTolerance) return r;  // no u >= 0 in ker F2: no u_bar to refine
    }
    // Fix every free entry that cannot rise above t while the free entries stay >= t.
    p.col_lo[n] = p.col_hi[n] = t - kBoundSlack;
    std::vector<int> blocked;
    int lowest = -1;
    double lowest_max = lp::kInf;
    for (int i = 0; i < n; ++i) {
      if (fixed[static_cast<size_t>(i)]) continue;
      double reach = r.u[i];
      if (reach <= t + kLevelTolerance) {  // at the level in this solution: can it rise?
        p.c = Eigen::VectorXd::Zero(n + 1);
        p.c[i] = 1.0;
        const lp::Solution m = lp::maximize(p);
        reach = m.status == lp::Status::kOptimal ? m.x[i] : t;
      }
      if (reach <= t + kLevelTolerance) blocked.push_back(i);
      if (reach < lowest_max) {
        lowest_max = reach;
        lowest = i;
      }
    }
    if (blocked.empty()) blocked.push_back(lowest);  // progress whatever the tolerances
    for (int i : blocked) {
      fixed[static_cast<size_t>(i)] = true;
      ++n_fixed;
      // The entry keeps its level as a lower bound: u_i >= t (its row no longer involves t).
      const Eigen::Index row = 4 + k + i;
      p.A(row, n) = 0.0;
      p.row_lo[row] = t - kBoundSlack;
    }
  }
  return r;
}

// (28): max over u >= 0, F2 u = 0, sum u = 1 of +-(F1 u)_j, j = 1..3. The normalised
// polytope's image under F1 is {0} iff every one of these six optima is 0.
struct ForceResult {
  double best = 0.0;          // largest |(F1s u)_j| reachable
  Eigen::VectorXd objective;  // the +-(F1s)_j row reaching it
};

ForceResult max_kernel_force(const Eigen::MatrixXd& F1s, const Eigen::MatrixXd& F2s) {
  const int n = static_cast<int>(F2s.cols());
  ForceResult r;
  r.objective = Eigen::VectorXd::Zero(n);
  lp::Problem p;
  p.A = Eigen::MatrixXd::Zero(4, n);
  p.A.topRows(3) = F2s;
  p.A.row(3).setOnes();
  p.row_lo = Eigen::VectorXd::Zero(4);
  p.row_hi = Eigen::VectorXd::Zero(4);
  p.row_lo[3] = p.row_hi[3] = 1.0;
  p.col_lo = Eigen::VectorXd::Zero(n);
  p.col_hi = Eigen::VectorXd::Constant(n, lp::kInf);
  for (int j = 0; j < 3; ++j) {
    for (double sign : {1.0, -1.0}) {
      p.c = sign * F1s.row(j).transpose();
      const lp::Solution s = lp::maximize(p);
      if (s.status != lp::Status::kOptimal) return r;  // no u >= 0 in ker F2 at all
      // Ties within the solver's precision go to the first row and sign: the choice then
      // depends on the body axes only, never on the vertex or the rotor order.
      if (s.objective > r.best + kLevelTolerance) {
        r.best = s.objective;
        r.objective = sign * F1s.row(j).transpose();
      }
    }
  }
  return r;
}

}  // namespace

int numerical_rank(const Eigen::MatrixXd& M, double scale) {
  if (M.size() == 0) return 0;
  if (!(scale > 0.0)) scale = max_abs(M);
  if (!(scale > 0.0)) return 0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const auto& sv = svd.singularValues();
  return static_cast<int>((sv.array() > kRankTolerance * scale).count());
}

Eigen::MatrixXd kernel_basis(const Eigen::MatrixXd& F2) {
  const int n = static_cast<int>(F2.cols());
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(F2, Eigen::ComputeFullV);
  const int rank = numerical_rank(F2, max_abs(F2));
  return svd.matrixV().rightCols(n - rank);
}

const char* to_string(Coupling c) {
  switch (c) {
    case Coupling::kFullyCoupled: return "FC";
    case Coupling::kPartiallyCoupled: return "PC";
    case Coupling::kUncoupled: return "UC";
  }
  return "?";
}

const char* to_string(Robustness r) {
  switch (r) {
    case Robustness::kFullyRobust: return "fully robust";
    case Robustness::kPartiallyRobust: return "partially robust";
    case Robustness::kFullyVulnerable: return "fully vulnerable";
  }
  return "?";
}

ActuationClass classify_actuation(const Allocation& a) {
  ActuationClass c;
  if (a.n() == 0) return c;
  const Eigen::MatrixXd F1 = a.F1, F2 = a.F2;
  c.rank_F1 = numerical_rank(F1, max_abs(F1));
  c.rank_F2 = numerical_rank(F2, max_abs(F2));
  // F mixes N and N m rows: rank of the row-block-normalised F (same rank exactly).
  Eigen::MatrixXd F(6, a.n());
  F << normalized(F1), normalized(F2);
  c.rank_F = numerical_rank(F, 1.0);
  c.force_dim = c.rank_F1;
  // dim F_B = rank(F1 B2), B2 an orthonormal basis of ker F2 (eqs. 12-14).
  const Eigen::MatrixXd B2 = kernel_basis(F2);
  c.free_force_dim = B2.cols() == 0 ? 0 : numerical_rank(F1 * B2, max_abs(F1));
  // Def. 1 (F_B is a subspace of F, so equal dimensions mean F_B = F).
  if (c.free_force_dim == 0) {
    c.coupling = Coupling::kFullyCoupled;
  } else if (c.free_force_dim == c.force_dim) {
    c.coupling = Coupling::kUncoupled;
  } else {
    c.coupling = Coupling::kPartiallyCoupled;
  }
  // Def. 2
  c.D1 = c.free_force_dim >= 1;
  c.D2 = c.free_force_dim >= 2;
  c.D3 = c.free_force_dim == 3;
  c.SD1 = c.free_force_dim == 1;
  c.SD2 = c.free_force_dim == 2;
  return c;
}

StaticHover analyze_static_hover(const Allocation& a) {
  StaticHover h;
  const int n = a.n();
  if (n == 0) return h;
  const Eigen::MatrixXd F1s = normalized(a.F1), F2s = normalized(a.F2);
  h.rank_F2_full = numerical_rank(F2s, 1.0) == 3;  // (11)

  const MarginResult m = leximin_kernel_input(F2s);
  // The LP optimum is exact only to the solver's tolerance: report |t| < tol as 0.
  h.hover_margin = std::abs(m.margin) < kMarginTolerance ? 0.0 : m.margin;
  h.positive_kernel = m.feasible && m.margin > kMarginTolerance;  // (26)

  const ForceResult f = max_kernel_force(F1s, F2s);
  h.force_in_kernel = f.best > kMarginTolerance;                                      // (28)
  h.statically_hoverable = h.rank_F2_full && h.positive_kernel && h.force_in_kernel;  // Def. 6

  // u_bar: the leximin point of {u >= 0 in ker F2, sum u = 1}, whose smallest entry is the
  // hover margin; defined when (26) or (28) holds, i.e. when that set is not empty.
  if (h.positive_kernel || h.force_in_kernel) h.u_bar = m.u.cwiseMax(0.0);  // -1e-10 is 0
  // Prop. 4 needs F1 u_bar != 0. Should the leximin point carry no net force (the thrusts
  // cancel), average it with the leximin point of the inputs reaching the largest force
  // component of (28): still in ker F2, as positive, and F1 u != 0. Both points are unique.
  if (h.u_bar.size() == n && (F1s * h.u_bar).norm() <= kMarginTolerance && h.force_in_kernel) {
    ExtraRows best_force{f.objective.transpose(), Eigen::VectorXd::Constant(1, f.best - kLevelTolerance)};
    const MarginResult w = leximin_kernel_input(F2s, best_force);
    if (w.u.size() == n) h.u_bar = 0.5 * (h.u_bar + w.u.cwiseMax(0.0));
  }
  if (h.u_bar.size() == n) {
    const Eigen::Vector3d f_B = a.F1 * h.u_bar;  // eq. 30
    if ((F1s * h.u_bar).norm() > kMarginTolerance) h.d_star_B = f_B.normalized();
  }
  return h;
}

HoverInput hover_input(const StaticHover& h, const Allocation& a, const std::vector<Rotor>& rotors, double weight_N) {
  HoverInput in;
  const int n = a.n();
  if (h.u_bar.size() != n || static_cast<int>(rotors.size()) != n || h.d_star_B.isZero()) {
    return in;
  }
  const double thrust_per_ubar = (a.F1 * h.u_bar).norm();
  in.defined = true;
  in.u = h.u_bar * (weight_N / thrust_per_ubar);
  in.speed_radps = in.u.cwiseMax(0.0).cwiseSqrt();
  in.percent_of_max.resize(n);
  in.within_limits = true;
  for (int i = 0; i < n; ++i) {
    const Rotor& r = rotors[static_cast<size_t>(i)];
    const double w = in.speed_radps[i];
    in.percent_of_max[i] = r.max_speed_radps > 0.0 ? 100.0 * w / r.max_speed_radps : 0.0;
    const double tol = 1e-9 * std::max(1.0, r.max_speed_radps);
    if (w < r.min_speed_radps - tol || w > r.max_speed_radps + tol) in.within_limits = false;
  }
  return in;
}

namespace {
// The halfspaces n_alpha . alpha + n_T T <= h bounding Z = {[J^-1 F2 u; d*^T F1 u] : u in the
// box}: for every 3 generators (columns) spanning a plane of R^4, both normals of that plane
// with the box's support h = sum_l max(n.g_l u_min_l, n.g_l u_max_l). Every facet of Z is among
// them (a zonotope's facet normal is orthogonal to the generators of the facet) and every one
// supports Z, so their intersection is Z.
struct Halfspace {
  Eigen::Vector3d n_alpha;
  double n_T;
  double h;
};
std::vector<Halfspace> zonotope_halfspaces(const Eigen::Matrix<double, 4, Eigen::Dynamic>& G, const Eigen::VectorXd& lo,
                                           const Eigen::VectorXd& hi) {
  std::vector<Halfspace> out;
  const int n = static_cast<int>(G.cols());
  const double scale = G.cwiseAbs().maxCoeff();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) {
        Eigen::Matrix<double, 4, 3> C;
        C << G.col(i), G.col(j), G.col(k);
        Eigen::Vector4d nu;  // generalised cross product: orthogonal to the three columns
        for (int m = 0; m < 4; ++m) {
          Eigen::Matrix3d minor;
          for (int r = 0, q = 0; r < 4; ++r) {
            if (r != m) minor.row(q++) = C.row(r);
          }
          nu[m] = ((m % 2) ? -1.0 : 1.0) * minor.determinant();
        }
        const double norm = nu.norm();
        if (!(norm > 1e-9 * scale * scale * scale)) continue;  // the three are not independent
        nu /= norm;
        for (double sign : {1.0, -1.0}) {
          const Eigen::Vector4d v = sign * nu;
          double h = 0.0;
          for (int l = 0; l < n; ++l) {
            const double g = v.dot(G.col(l));
            h += std::max(g * lo[l], g * hi[l]);
          }
          out.push_back({v.head<3>(), v[3], h});
        }
      }
    }
  }
  return out;
}
}  // namespace

HoverAuthority hover_authority(const StaticHover& h, const Allocation& a, const std::vector<Rotor>& rotors,
                               const Eigen::Matrix3d& J_B, double weight_N) {
  HoverAuthority out;
  const int n = a.n();
  if (!h.statically_hoverable || h.d_star_B.isZero() || static_cast<int>(rotors.size()) != n || n < 4) return out;
  out.defined = true;
  Eigen::Matrix<double, 4, Eigen::Dynamic> G(4, n);
  G.topRows(3) = J_B.inverse() * a.F2;
  G.row(3) = h.d_star_B.transpose() * a.F1;
  Eigen::VectorXd lo(n), hi(n);
  for (int i = 0; i < n; ++i) {
    lo[i] = rotors[static_cast<size_t>(i)].min_input();
    hi[i] = rotors[static_cast<size_t>(i)].max_input();
  }
  const std::vector<Halfspace> hs = zonotope_halfspaces(G, lo, hi);
  // Zero moment: the thrust interval along d*; and whether T = W lies in it.
  out.thrust_min_N = -lp::kInf;
  out.thrust_max_N = lp::kInf;
  constexpr double kFlat = 1e-12;
  for (const Halfspace& p : hs) {
    if (p.n_T > kFlat) out.thrust_max_N = std::min(out.thrust_max_N, p.h / p.n_T);
    if (p.n_T < -kFlat) out.thrust_min_N = std::max(out.thrust_min_N, p.h / p.n_T);
  }
  // The slice T = W: the signed distance from alpha = 0 to each plane.
  double margin = lp::kInf;
  bool empty = false;
  for (const Halfspace& p : hs) {
    const double room = p.h - p.n_T * weight_N;
    const double na = p.n_alpha.norm();
    if (na <= 1e-9 * std::abs(p.n_T)) {
      empty = empty || room < -1e-9 * std::max(1.0, weight_N);
      continue;
    }
    if (room / na < margin) {
      margin = room / na;
      out.weakest_direction_B = p.n_alpha / na;
    }
  }
  out.angular_acceleration_margin_radps2 = empty ? -lp::kInf : margin;
  out.within_limits = !empty && margin >= -1e-9;
  // The tilt to the hover attitude: rotate d* onto e3 about d* x e3 (body frame).
  out.tilt_rad = std::acos(std::clamp(h.d_star_B.z(), -1.0, 1.0));
  const Eigen::Vector3d axis = h.d_star_B.cross(Eigen::Vector3d::UnitZ());
  if (axis.norm() < 1e-6 || !out.within_limits) {
    out.tilt_axis_acceleration_radps2 = out.within_limits ? margin : 0.0;
  } else {
    // Largest t with +-t axis in the slice (accelerate, then brake): the smaller of the two.
    double reach = lp::kInf;
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector3d v = sign * axis.normalized();
      for (const Halfspace& p : hs) {
        const double along = p.n_alpha.dot(v);
        if (along > 1e-12 * p.n_alpha.norm()) reach = std::min(reach, (p.h - p.n_T * weight_N) / along);
      }
    }
    out.tilt_axis_acceleration_radps2 = std::max(0.0, reach);
  }
  return out;
}

Eigen::VectorXd expand_to_all(const Eigen::VectorXd& v_active, const std::vector<int>& active, int n_rotors, double fill) {
  Eigen::VectorXd out = Eigen::VectorXd::Constant(n_rotors, fill);
  if (v_active.size() != static_cast<Eigen::Index>(active.size())) return out;
  for (size_t j = 0; j < active.size(); ++j) out[active[j]] = v_active[static_cast<Eigen::Index>(j)];
  return out;
}

const char* to_string(LimitVerdict v) {
  switch (v) {
    case LimitVerdict::kRecoverable: return "recoverable";
    case LimitVerdict::kOutsideLimits: return "outside_limits";
    case LimitVerdict::kTooLittleAuthority: return "too_little_authority";
    case LimitVerdict::kNotHoverable: return "not_hoverable";
  }
  return "?";
}

LimitVerdict limit_verdict(const StaticHover& h, const HoverAuthority& a, double mass_kg, double gravity_mps2, double height_m) {
  if (!h.statically_hoverable) return LimitVerdict::kNotHoverable;
  if (!a.defined || !a.within_limits) return LimitVerdict::kOutsideLimits;
  if (!(a.angular_acceleration_margin_radps2 >= kMinAuthorityRadps2)) return LimitVerdict::kTooLittleAuthority;
  if (a.tilt_rad > 1e-3) {
    if (!(a.tilt_axis_acceleration_radps2 > 0.0)) return LimitVerdict::kTooLittleAuthority;
    const double t_turn = 2.0 * std::sqrt(a.tilt_rad / a.tilt_axis_acceleration_radps2);
    const double deficit = gravity_mps2 - a.thrust_max_N * std::cos(a.tilt_rad) / mass_kg;
    if (deficit > 0.0 && 0.5 * deficit * t_turn * t_turn > height_m) return LimitVerdict::kTooLittleAuthority;
  }
  return LimitVerdict::kRecoverable;
}

namespace {
LossCase loss_case(const Airframe& af, const Allocation& all, std::vector<int> removed, std::vector<int> lost) {
  LossCase lc;
  lc.lost = std::move(lost);
  const Allocation a = without_rotors(all, removed);
  lc.actuation = classify_actuation(a);
  lc.hover = analyze_static_hover(a);
  std::vector<Rotor> rotors;
  for (int i = 0; i < af.n_rotors(); ++i) {
    if (std::find(removed.begin(), removed.end(), i) == removed.end()) rotors.push_back(af.rotors[static_cast<size_t>(i)]);
  }
  lc.authority = hover_authority(lc.hover, a, rotors, af.J_B_kgm2, af.weight_N());
  return lc;
}
}  // namespace

namespace {
AirframeAnalysis analyze_airframe_uncached(const Airframe& af, const std::vector<int>& failed, bool pairs);

// Every number of `af` the analysis reads, bit for bit, and the request: two airframes with
// the same key get the same analysis.
std::string analysis_key(const Airframe& af, const std::vector<int>& failed, bool pairs) {
  std::string k;
  const auto put = [&k](const void* p, std::size_t n) { k.append(static_cast<const char*>(p), n); };
  const auto put_int = [&put](int v) { put(&v, sizeof v); };
  put_int(af.n_rotors());
  put(&af.mass_kg, sizeof(double));
  put(af.J_B_kgm2.data(), 9 * sizeof(double));
  put(&af.gravity_mps2, sizeof(double));
  for (const Rotor& r : af.rotors) {
    put(r.p_B_m.data(), 3 * sizeof(double));
    put(r.z_B.data(), 3 * sizeof(double));
    for (const double v : {r.c_f_Ns2, r.c_tau_Nms2, r.min_speed_radps, r.max_speed_radps, r.time_constant_s}) put(&v, sizeof v);
    put_int(r.spin == SpinDirection::kCcw ? 1 : -1);
  }
  put_int(static_cast<int>(failed.size()));
  for (const int i : failed) put_int(i);
  put_int(pairs ? 1 : 0);
  return k;
}
}  // namespace

// The analysis is a pure function of its arguments and costs dozens of linear programs; a
// run asks for the same ones many times (the plant, the controller's prebuilt failsafe laws,
// each of which looks up its own, the CLI's checks, a campaign's plan): kept, at most a
// few thousand, shared by threads.
AirframeAnalysis analyze_airframe(const Airframe& af, const std::vector<int>& failed, bool pairs) {
  static std::mutex mutex;
  static std::map<std::string, AirframeAnalysis> kept;
  const std::string key = analysis_key(af, failed, pairs);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = kept.find(key); it != kept.end()) return it->second;
  }
  AirframeAnalysis a = analyze_airframe_uncached(af, failed, pairs);
  const std::lock_guard<std::mutex> lock(mutex);
  if (kept.size() >= 4096) kept.clear();
  kept.emplace(key, a);
  return a;
}

namespace {
AirframeAnalysis analyze_airframe_uncached(const Airframe& af, const std::vector<int>& failed, bool pairs) {
  const int n = af.n_rotors();
  AirframeAnalysis out;
  out.failed = failed;
  std::sort(out.failed.begin(), out.failed.end());
  out.failed.erase(std::unique(out.failed.begin(), out.failed.end()), out.failed.end());
  for (int k : out.failed) {
    if (k < 0 || k >= n) {
      throw std::invalid_argument("rotor " + std::to_string(k + 1) + " does not exist (the airframe has " + std::to_string(n) +
                                  " rotors, numbered from 1)");
    }
  }
  std::vector<Rotor> active_rotors;
  for (int i = 0; i < n; ++i) {
    if (!std::binary_search(out.failed.begin(), out.failed.end(), i)) {
      out.active.push_back(i);
      active_rotors.push_back(af.rotors[static_cast<size_t>(i)]);
    }
  }
  const Allocation all = allocation(af.rotors);
  out.allocation = without_rotors(all, out.failed);
  out.actuation = classify_actuation(out.allocation);
  out.hover = analyze_static_hover(out.allocation);
  out.hover_input = hover_input(out.hover, out.allocation, active_rotors, af.weight_N());
  out.authority = hover_authority(out.hover, out.allocation, active_rotors, af.J_B_kgm2, af.weight_N());

  // Defs. 8-9: robustness to the loss of one more healthy rotor.
  int robust_losses = 0;
  for (int k : out.active) {
    std::vector<int> removed = out.failed;
    removed.push_back(k);
    out.single_losses.push_back(loss_case(af, all, removed, {k}));
    if (out.single_losses.back().hover.statically_hoverable) ++robust_losses;
  }
  if (!out.single_losses.empty() && robust_losses == static_cast<int>(out.single_losses.size())) {
    out.robustness = Robustness::kFullyRobust;
  } else if (robust_losses > 0) {
    out.robustness = Robustness::kPartiallyRobust;
  } else {
    out.robustness = Robustness::kFullyVulnerable;
  }
  if (pairs) {
    for (size_t x = 0; x < out.active.size(); ++x) {
      for (size_t y = x + 1; y < out.active.size(); ++y) {
        std::vector<int> removed = out.failed;
        removed.push_back(out.active[x]);
        removed.push_back(out.active[y]);
        out.pair_losses.push_back(loss_case(af, all, removed, {out.active[x], out.active[y]}));
      }
    }
  }
  return out;
}
}  // namespace

}  // namespace hil::core
