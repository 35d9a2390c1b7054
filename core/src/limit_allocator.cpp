#include "hil/core/limit_allocator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hil::core {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Moment planes whose normal has no component along tau (|n . tau| below this times |tau|)
// do not bound s; thrust planes with |n_T| below this do not bound T.
constexpr double kParallel = 1e-12;

// Moore-Penrose pseudo-inverse through the SVD (construction time only).
Eigen::MatrixXd pinv(const Eigen::MatrixXd& M) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  Eigen::VectorXd inv = sv;
  for (Eigen::Index i = 0; i < sv.size(); ++i) inv[i] = sv[i] > 1e-12 * sv[0] ? 1.0 / sv[i] : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

// Support function of the zonotope {gens u : lo <= u <= hi} in the direction `normal`.
template <typename Normal, typename Generators>
double support(const Normal& normal, const Generators& gens, const LimitAllocator::VectorN& lo,
               const LimitAllocator::VectorN& hi) {
  double h = 0.0;
  for (Eigen::Index l = 0; l < gens.cols(); ++l) {
    const double g = normal.dot(gens.col(l));
    h += std::max(g * lo[l], g * hi[l]);
  }
  return h;
}

// The normal of the hyperplane through three 4-D generators (generalised cross product, as
// hover_authority: the signed 3x3 minors); not normalised.
Eigen::Vector4d normal_to(const Eigen::Matrix<double, 4, 3>& C) {
  Eigen::Vector4d nu;
  for (int m = 0; m < 4; ++m) {
    Eigen::Matrix3d minor;
    for (int r = 0, q = 0; r < 4; ++r) {
      if (r != m) minor.row(q++) = C.row(r);
    }
    nu[m] = ((m % 2) ? -1.0 : 1.0) * minor.determinant();
  }
  return nu;
}
}  // namespace

LimitAllocator::LimitAllocator(const Eigen::MatrixXd& F1, const Eigen::MatrixXd& F2, const Eigen::Vector3d& d_star_B,
                               const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max)
    : n_(static_cast<int>(F2.cols())) {
  if (n_ < 1 || n_ > kMaxAllocatorRotors || F1.rows() != 3 || F2.rows() != 3 || F1.cols() != n_ || u_min.size() != n_ ||
      u_max.size() != n_) {
    throw std::invalid_argument("LimitAllocator: F1, F2 must be 3 x n and the limits n long, 1 <= n <= 16");
  }
  if ((u_max - u_min).minCoeff() < 0.0) throw std::invalid_argument("LimitAllocator: u_max < u_min");
  A_.resize(4, n_);
  A_.topRows(3) = F2;
  A_.row(3) = d_star_B.transpose() * F1;
  lo_ = u_min;
  hi_ = u_max;
  y_mid_ = A_ * (0.5 * (lo_ + hi_));
  scale_tau_ = std::max(F2.cwiseAbs().maxCoeff(), 1e-300);
  scale_T_ = std::max(A_.row(3).cwiseAbs().maxCoeff(), 1e-300);
  Eigen::Matrix<double, 4, Eigen::Dynamic> G(4, n_);  // scaled generators
  G.topRows(3) = A_.topRows(3) / scale_tau_;
  G.row(3) = A_.row(3) / scale_T_;
  // A^+ = (S A)^+ S with S = diag(1/scale_tau (x3), 1/scale_T).
  A_pinv_ = pinv(G);
  A_pinv_.leftCols(3) /= scale_tau_;
  A_pinv_.col(3) /= scale_T_;
  add_moment_planes(G.topRows(3));
  add_thrust_planes(G);
}

// Facets of the moment zonotope {F2 u}: normals orthogonal to 2 generators. M: the scaled F2.
void LimitAllocator::add_moment_planes(const Eigen::Matrix<double, 3, Eigen::Dynamic>& M) {
  moment_planes_.reserve(static_cast<size_t>(n_ * (n_ - 1)));
  for (int i = 0; i < n_; ++i) {
    for (int j = i + 1; j < n_; ++j) {
      Eigen::Vector3d v = M.col(i).cross(M.col(j));
      if (!(v.norm() > 1e-9)) continue;
      v.normalize();
      for (double sign : {1.0, -1.0}) {
        const Eigen::Vector3d nv = sign * v;
        moment_planes_.push_back({nv / scale_tau_, support(nv, M, lo_, hi_)});
      }
    }
  }
}

// Facets of the 4-D zonotope {[F2 u; d*^T F1 u]}: normals orthogonal to 3 generators, each
// with the rotors it holds at a limit. G: the scaled generators. With fewer than 3 independent
// columns the zonotope is flat and T is bounded by its extremes.
void LimitAllocator::add_thrust_planes(const Eigen::Matrix<double, 4, Eigen::Dynamic>& G) {
  planes_.reserve(static_cast<size_t>(n_ * (n_ - 1) * (n_ - 2) / 3 + 2));
  for (int i = 0; i < n_; ++i) {
    for (int j = i + 1; j < n_; ++j) {
      for (int k = j + 1; k < n_; ++k) {
        Eigen::Matrix<double, 4, 3> C;
        C << G.col(i), G.col(j), G.col(k);
        Eigen::Vector4d nu = normal_to(C);
        if (!(nu.norm() > 1e-9)) continue;
        nu.normalize();
        for (double sign : {1.0, -1.0}) {
          const Eigen::Vector4d v = sign * nu;
          std::uint32_t at_max = 0, at_min = 0;
          for (int l = 0; l < n_; ++l) {
            const double g = v.dot(G.col(l));
            if (l == i || l == j || l == k || std::abs(g) <= 1e-9 * G.col(l).norm()) continue;
            (g > 0.0 ? at_max : at_min) |= 1u << l;
          }
          planes_.push_back({v.head<3>() / scale_tau_, v[3] / scale_T_, support(v, G, lo_, hi_), at_max, at_min});
        }
      }
    }
  }
  if (!planes_.empty()) return;
  double t_lo = 0.0, t_hi = 0.0;
  for (int l = 0; l < n_; ++l) {
    t_lo += std::min(A_(3, l) * lo_[l], A_(3, l) * hi_[l]);
    t_hi += std::max(A_(3, l) * lo_[l], A_(3, l) * hi_[l]);
  }
  planes_.push_back({Eigen::Vector3d::Zero(), 1.0, t_hi, 0u, 0u});
  planes_.push_back({Eigen::Vector3d::Zero(), -1.0, -t_lo, 0u, 0u});
}

double LimitAllocator::max_moment_scale(const Eigen::Vector3d& tau) const noexcept {
  double s = 1.0;
  const double tn = tau.norm();
  for (const Plane3& p : moment_planes_) {
    if (p.h < 0.0) return 0.0;  // zero moment is outside the limits
    const double along = p.n.dot(tau);
    if (along > kParallel * tn * p.n.norm()) s = std::min(s, p.h / along);
  }
  return std::max(0.0, s);
}

void LimitAllocator::thrust_range(const Eigen::Vector3d& tau, double& lo, double& hi) const noexcept {
  lo = -kInf;
  hi = kInf;
  for (const Plane4& p : planes_) {
    const double room = p.h - p.n_tau.dot(tau);
    if (p.n_T > kParallel / scale_T_)
      hi = std::min(hi, room / p.n_T);
    else if (p.n_T < -kParallel / scale_T_)
      lo = std::max(lo, room / p.n_T);
  }
}

LimitAllocator::Result LimitAllocator::solve(const Eigen::Vector3d& tau, double T_des, VectorN& u) const noexcept {
  Result res;
  // 1. Moment first, direction kept.
  res.moment_scale = max_moment_scale(tau);
  for (const Plane3& p : moment_planes_) res.feasible = res.feasible && p.h >= 0.0;
  const Eigen::Vector3d alpha = res.moment_scale * tau;
  // 2. Then the thrust along d*, the closest to the demand in the range the moment leaves.
  thrust_range(alpha, res.thrust_lo_N, res.thrust_hi_N);
  res.thrust_N = res.thrust_lo_N <= res.thrust_hi_N ? std::clamp(T_des, res.thrust_lo_N, res.thrust_hi_N)
                                                    : 0.5 * (res.thrust_lo_N + res.thrust_hi_N);
  if (!std::isfinite(res.thrust_N)) res.thrust_N = T_des;
  // 3. The input: the least-norm one, projected onto the box and {A u = y} if need be.
  Eigen::Vector4d y;
  y << alpha, res.thrust_N;
  const VectorN r = A_pinv_ * y;
  const Eigen::Vector4d S(1.0 / scale_tau_, 1.0 / scale_tau_, 1.0 / scale_tau_, 1.0 / scale_T_);
  const Eigen::Vector4d ys = S.cwiseProduct(y);
  auto clamp_at = [&](const Eigen::Vector4d& lambda, VectorN& out) {
    out = r - A_.transpose() * S.cwiseProduct(lambda);
    out = out.cwiseMax(lo_).cwiseMin(hi_);
  };
  // Dual of min 1/2 |u - r|^2 s.t. S A u = S y, u in the box: g(l) = 1/2 |u(l) - r|^2 + l.(S A u(l) - S y).
  auto dual = [&](const VectorN& uu, const Eigen::Vector4d& lambda, const Eigen::Vector4d& resid) {
    return 0.5 * (uu - r).squaredNorm() + lambda.dot(resid);
  };
  const double tol = 1e-9 * std::max(1.0, hi_.maxCoeff());
  Eigen::Vector4d lambda = Eigen::Vector4d::Zero();
  clamp_at(lambda, u);
  Eigen::Vector4d resid = S.cwiseProduct(A_ * u) - ys;
  VectorN trial(n_);
  for (res.iterations = 0; res.iterations < kMaxIterations && resid.norm() > tol; ++res.iterations) {
    Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
    for (int l = 0; l < n_; ++l) {
      const double v = r[l] - A_.col(l).dot(S.cwiseProduct(lambda));
      if (v > lo_[l] && v < hi_[l]) {
        const Eigen::Vector4d a = S.cwiseProduct(A_.col(l));
        H.noalias() += a * a.transpose();
      }
    }
    H.diagonal().array() += 1e-12 * (H.trace() + 1.0);
    const Eigen::Vector4d delta = H.ldlt().solve(resid);
    const double g0 = dual(u, lambda, resid), slope = resid.dot(delta);
    double t = 1.0;
    Eigen::Vector4d next = lambda;
    for (int ls = 0; ls < 20; ++ls, t *= 0.5) {
      next = lambda + t * delta;
      clamp_at(next, trial);
      const Eigen::Vector4d rt = S.cwiseProduct(A_ * trial) - ys;
      if (dual(trial, next, rt) >= g0 + 1e-4 * t * slope) break;
    }
    lambda = next;
    clamp_at(lambda, u);
    resid = S.cwiseProduct(A_ * u) - ys;
  }
  if (resid.norm() > tol) {
    decompose(y, u);
    res.decomposed = true;
    resid = S.cwiseProduct(A_ * u) - ys;
  }
  res.exact = resid.norm() <= tol;
  return res;
}

void LimitAllocator::decompose(const Eigen::Vector4d& y, VectorN& u) const noexcept {
  const VectorN mid = 0.5 * (lo_ + hi_);
  const Eigen::Vector4d d = y - y_mid_;
  // The facet where the ray y_mid + rho d leaves the zonotope (rho >= 1 since y is inside).
  double rho = kInf;
  const Plane4* facet = nullptr;
  for (const Plane4& p : planes_) {
    const double along = p.n_tau.dot(d.head<3>()) + p.n_T * d[3];
    if (!(along > 0.0)) continue;
    const double to = (p.h - p.n_tau.dot(y_mid_.head<3>()) - p.n_T * y_mid_[3]) / along;
    if (to < rho) {
      rho = to;
      facet = &p;
    }
  }
  if (facet == nullptr || !(rho >= 1.0 - 1e-9) || !std::isfinite(rho)) {
    u = mid;  // y is the middle (d = 0), or numerically outside: the best guess
    return;
  }
  // The facet point: its fixed rotors at their bounds, the free ones solved (closest to the
  // middle of their range when more than 3 are free).
  const Eigen::Vector4d y_f = y_mid_ + rho * d;
  VectorN u_f = mid;
  Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxAllocatorRotors> AF(4, n_);
  AF.setZero();
  for (int l = 0; l < n_; ++l) {
    if ((facet->at_max >> l) & 1u)
      u_f[l] = hi_[l];
    else if ((facet->at_min >> l) & 1u)
      u_f[l] = lo_[l];
    else
      AF.col(l) = A_.col(l);
  }
  const Eigen::Vector4d S(1.0 / scale_tau_, 1.0 / scale_tau_, 1.0 / scale_tau_, 1.0 / scale_T_);
  const Eigen::Vector4d rhs = S.cwiseProduct(y_f - A_ * u_f);  // A_F (u_F - mid_F), scaled
  const auto AFs = S.asDiagonal() * AF;
  Eigen::Matrix4d H = AFs * AFs.transpose();
  H.diagonal().array() += 1e-12 * (H.trace() + 1.0);
  const Eigen::Vector4d z = H.ldlt().solve(rhs);
  u_f += AFs.transpose() * z;  // zero on the fixed rotors (their columns are zero in AF)
  u_f = u_f.cwiseMax(lo_).cwiseMin(hi_);
  u = mid + (u_f - mid) / rho;
  u = u.cwiseMax(lo_).cwiseMin(hi_);
}

}  // namespace hil::core
