#include "planning/qp/split_constraints.hpp"

#include <cmath>

namespace quadtrack::planning::qp {

SplitConstraints splitConstraints(const QpProblem& problem) {
  using Triplets = std::vector<Eigen::Triplet<double>>;
  const Eigen::SparseMatrix<double, Eigen::RowMajor> rows = problem.A;
  SplitConstraints split;
  Triplets e_entries;
  Triplets g_entries;
  std::vector<double> d;
  std::vector<double> h;
  auto addRow = [&rows](Triplets& entries, Eigen::Index target, Eigen::Index row, double sign) {
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(rows, row); it; ++it) {
      entries.emplace_back(target, it.col(), sign * it.value());
    }
  };
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const double lo = problem.l[i];
    const double hi = problem.u[i];
    if (lo == hi) {
      addRow(e_entries, static_cast<Eigen::Index>(d.size()), i, 1.0);
      d.push_back(lo);
      split.equality_row.push_back(i);
      continue;
    }
    if (std::isfinite(hi)) {
      addRow(g_entries, static_cast<Eigen::Index>(h.size()), i, 1.0);
      h.push_back(hi);
      split.bound_row.push_back(i);
      split.bound_sign.push_back(1.0);
    }
    if (std::isfinite(lo)) {
      addRow(g_entries, static_cast<Eigen::Index>(h.size()), i, -1.0);
      h.push_back(-lo);
      split.bound_row.push_back(i);
      split.bound_sign.push_back(-1.0);
    }
  }
  const Eigen::Index n = problem.variables();
  split.E.resize(static_cast<Eigen::Index>(d.size()), n);
  split.E.setFromTriplets(e_entries.begin(), e_entries.end());
  split.G.resize(static_cast<Eigen::Index>(h.size()), n);
  split.G.setFromTriplets(g_entries.begin(), g_entries.end());
  split.d = Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
  split.h = Eigen::Map<const Eigen::VectorXd>(h.data(), static_cast<Eigen::Index>(h.size()));
  return split;
}

}  // namespace quadtrack::planning::qp
