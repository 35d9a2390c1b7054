// Limit-respecting allocation for the failed controller (issue 13, docs/analyze-json.md
// "Limit-aware allocation"). The thesis' wrench mapper (orelli2025 (5.12)-(5.17)) looks for
// u = s F2^+ tau + b c along one kernel direction b; with the rotors' speed limits
// u_min <= u <= u_max (u_i = w_i^2) the remaining rotors can do more. This allocator solves,
// in strict priority, the linear programs
//   1. moment:  s* = max s in [0, 1]  s.t.  F2 u = s tau,          u_min <= u <= u_max
//   2. force:   T* = the T closest to T_des  s.t.  F2 u = s* tau, d*^T F1 u = T, u in the box
//   3. input:   u* = the point of {u in the box : F2 u = s* tau, d*^T F1 u = T*} closest
//               to the least-norm input r = [F2; d*^T F1]^+ [s* tau; T*]
// (the moment keeps its direction, as the thesis law's scaling does).
//
// 1 and 2 are exact and cheap: the attainable set {[F2 u; d*^T F1 u] : u in the box} is a
// zonotope whose facets are known at construction (their normals are orthogonal to 2 of the
// moment generators in R^3, or to 3 of the generators in R^4; the same construction as
// hover_authority), so s* is one ratio per moment facet and [T_lo, T_hi] one ratio per
// facet of the 4-D zonotope. 3: when r is inside the limits (the usual case) u* = r. Else the
// projection onto the box and the affine subspace, solved in its dual (4 unknowns) by a
// semismooth Newton method: u(lambda) = clamp(r - A^T lambda), A D A^T delta = A u - y with D
// the unclamped rotors, at most kMaxIterations steps. Where that has not converged (the
// target on or next to a facet of the attainable set: the feasible inputs are then a thin
// sliver, all close to u*), an exact decomposition: the ray from the image y_mid of the box's
// middle through y leaves the zonotope through a facet whose rotors are known (at their bound
// by the sign of the facet normal on their column, the facet's own 3 free), the free ones are
// solved on the facet point y_f, and u = u_mid + (u_f - u_mid) |y - y_mid| / |y_f - y_mid|
// (a convex combination of two inputs in the box: in the box, and A u = y).
//
// Everything is sized at construction; solve() neither allocates nor throws.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace hil::core {

inline constexpr int kMaxAllocatorRotors = 16;

class LimitAllocator {
 public:
  using VectorN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAllocatorRotors, 1>;
  using Matrix3N = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxAllocatorRotors>;

  struct Result {
    double moment_scale = 0.0;  // s*
    double thrust_N = 0.0;      // T* = d*^T F1 u
    double thrust_lo_N = 0.0;   // thrust range at the moment s* tau
    double thrust_hi_N = 0.0;
    int iterations = 0;       // Newton steps of the projection (0: least-norm input fitted)
    bool exact = false;       // |A u - y| within tolerance
    bool decomposed = false;  // stage 3 by the facet decomposition (the projection had not converged)
    bool feasible = true;     // zero moment is attainable at some thrust
  };

  static constexpr int kMaxIterations = 12;

  // F1, F2: the rotors in use (3 x n); d_star_B unit; u_min, u_max per rotor (w^2).
  // Throws std::invalid_argument on inconsistent sizes or n > 16 (construction time only).
  LimitAllocator(const Eigen::MatrixXd& F1, const Eigen::MatrixXd& F2, const Eigen::Vector3d& d_star_B,
                 const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max);

  // The three programs for the desired moment tau_B and thrust along d* T_des; writes u (n).
  Result solve(const Eigen::Vector3d& tau_B_Nm, double T_des_N, VectorN& u) const noexcept;

  int n() const { return n_; }
  // The largest s with s tau attainable (stage 1 alone), exposed for the tests.
  double max_moment_scale(const Eigen::Vector3d& tau_B_Nm) const noexcept;
  // [T_lo, T_hi] along d* at the moment alpha (stage 2 alone); lo > hi when alpha is not attainable.
  void thrust_range(const Eigen::Vector3d& tau_B_Nm, double& lo, double& hi) const noexcept;

 private:
  struct Plane3 {
    Eigen::Vector3d n;
    double h;
  };
  struct Plane4 {
    Eigen::Vector3d n_tau;
    double n_T;
    double h;
    std::uint32_t at_max, at_min;  // rotors at u_max / u_min on this facet; the others free
  };
  // Construction: the facets of the two zonotopes (limit_allocator.cpp).
  void add_moment_planes(const Eigen::Matrix<double, 3, Eigen::Dynamic>& M);
  void add_thrust_planes(const Eigen::Matrix<double, 4, Eigen::Dynamic>& G);
  // Stage 3 fallback: the facet decomposition (above).
  void decompose(const Eigen::Vector4d& y, VectorN& u) const noexcept;
  int n_;
  Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxAllocatorRotors> A_;       // [F2; d*^T F1]
  Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxAllocatorRotors, 4> A_pinv_;  // A^+
  VectorN lo_, hi_;
  Eigen::Vector4d y_mid_;  // A (u_min + u_max) / 2: an interior point of the zonotope
  double scale_tau_ = 1.0, scale_T_ = 1.0;
  std::vector<Plane3> moment_planes_;  // facets of {F2 u : u in the box}
  std::vector<Plane4> planes_;         // facets of {A u : u in the box}
};

}  // namespace hil::core
