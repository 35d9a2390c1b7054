#include "linear_program.hpp"

#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>

#include <cmath>
#include <vector>

namespace hil::core::lp {

namespace {
double to_coin(double v) {
  if (v == kInf) return COIN_DBL_MAX;
  if (v == -kInf) return -COIN_DBL_MAX;
  return v;
}
std::vector<double> to_coin(const Eigen::VectorXd& v) {
  std::vector<double> out(static_cast<size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<size_t>(i)] = to_coin(v[i]);
  return out;
}
}  // namespace

Solution maximize(const Problem& p) {
  std::vector<int> rows, cols;
  std::vector<double> values;
  for (Eigen::Index j = 0; j < p.A.cols(); ++j) {
    for (Eigen::Index i = 0; i < p.A.rows(); ++i) {
      if (p.A(i, j) != 0.0) {
        rows.push_back(static_cast<int>(i));
        cols.push_back(static_cast<int>(j));
        values.push_back(p.A(i, j));
      }
    }
  }
  CoinPackedMatrix matrix(true, rows.data(), cols.data(), values.data(), static_cast<CoinBigIndex>(values.size()));
  // Empty trailing rows/columns are dropped by the triplet constructor: restore them.
  matrix.setDimensions(static_cast<int>(p.A.rows()), static_cast<int>(p.A.cols()));

  ClpSimplex model;
  model.setLogLevel(0);
  const auto col_lo = to_coin(p.col_lo), col_hi = to_coin(p.col_hi);
  const auto row_lo = to_coin(p.row_lo), row_hi = to_coin(p.row_hi);
  const auto obj = to_coin(p.c);
  model.loadProblem(matrix, col_lo.data(), col_hi.data(), obj.data(), row_lo.data(), row_hi.data());
  model.setOptimizationDirection(-1.0);  // maximize
  model.primal();

  Solution s;
  switch (model.status()) {
    case 0: s.status = Status::kOptimal; break;
    case 1: s.status = Status::kInfeasible; return s;
    case 2: s.status = Status::kUnbounded; return s;
    default: s.status = Status::kFailed; return s;
  }
  s.x = Eigen::Map<const Eigen::VectorXd>(model.primalColumnSolution(), p.A.cols());
  s.objective = p.c.dot(s.x);
  return s;
}

}  // namespace hil::core::lp
