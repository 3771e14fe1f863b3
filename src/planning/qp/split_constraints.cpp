#include "planning/qp/split_constraints.hpp"

#include <cmath>

namespace quadtrack::planning::qp {

SplitConstraints splitConstraints(const QpProblem& problem) {
  using RowMajorMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  const RowMajorMatrix rows = problem.A;
  // Counted first, so that E and G are filled row by row in order (no triplets to sort).
  Eigen::Index equalities = 0;
  Eigen::Index bounds = 0;
  Eigen::Index equality_entries = 0;
  Eigen::Index bound_entries = 0;
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const Eigen::Index entries = rows.outerIndexPtr()[i + 1] - rows.outerIndexPtr()[i];
    if (problem.l[i] == problem.u[i]) {
      ++equalities;
      equality_entries += entries;
      continue;
    }
    const Eigen::Index sides = (std::isfinite(problem.u[i]) ? 1 : 0) + (std::isfinite(problem.l[i]) ? 1 : 0);
    bounds += sides;
    bound_entries += sides * entries;
  }
  const Eigen::Index n = problem.variables();
  RowMajorMatrix E(equalities, n);
  RowMajorMatrix G(bounds, n);
  E.reserve(equality_entries);
  G.reserve(bound_entries);
  SplitConstraints split;
  split.d.resize(equalities);
  split.h.resize(bounds);
  auto addRow = [&rows](RowMajorMatrix& target, Eigen::Index target_row, Eigen::Index row, double sign) {
    target.startVec(target_row);
    for (RowMajorMatrix::InnerIterator it(rows, row); it; ++it) target.insertBack(target_row, it.col()) = sign * it.value();
  };
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const double lo = problem.l[i];
    const double hi = problem.u[i];
    if (lo == hi) {
      const auto k = static_cast<Eigen::Index>(split.equality_row.size());
      addRow(E, k, i, 1.0);
      split.d[k] = lo;
      split.equality_row.push_back(i);
      continue;
    }
    if (std::isfinite(hi)) {
      const auto k = static_cast<Eigen::Index>(split.bound_row.size());
      addRow(G, k, i, 1.0);
      split.h[k] = hi;
      split.bound_row.push_back(i);
      split.bound_sign.push_back(1.0);
    }
    if (std::isfinite(lo)) {
      const auto k = static_cast<Eigen::Index>(split.bound_row.size());
      addRow(G, k, i, -1.0);
      split.h[k] = -lo;
      split.bound_row.push_back(i);
      split.bound_sign.push_back(-1.0);
    }
  }
  E.finalize();
  G.finalize();
  split.E = E;
  split.G = G;
  return split;
}

}  // namespace quadtrack::planning::qp
