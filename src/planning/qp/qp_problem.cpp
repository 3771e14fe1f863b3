#include "planning/qp/qp_problem.hpp"

#include <cmath>

#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::planning::qp {
namespace {

bool allFinite(const Eigen::SparseMatrix<double>& m) {
  for (Eigen::Index k = 0; k < m.nonZeros(); ++k) {
    if (!std::isfinite(m.valuePtr()[k])) return false;
  }
  return true;
}

}  // namespace

bool QpProblem::isValid(std::string* error) const {
  const Eigen::Index n = q.size();
  if (P.rows() != n || P.cols() != n) return common::reportInvalid(error, fmt::format("P is {}x{}, expected {}x{}", P.rows(), P.cols(), n, n));
  if (A.cols() != n) return common::reportInvalid(error, fmt::format("A has {} columns, expected {}", A.cols(), n));
  if (l.size() != A.rows() || u.size() != A.rows()) {
    return common::reportInvalid(error, fmt::format("A has {} rows but l has {} and u has {}", A.rows(), l.size(), u.size()));
  }
  if (!q.allFinite() || !allFinite(P) || !allFinite(A)) return common::reportInvalid(error, "P, q and A must be finite");
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    if (std::isnan(l[i]) || std::isnan(u[i])) return common::reportInvalid(error, fmt::format("bound {} is NaN", i));
    if (l[i] > u[i]) return common::reportInvalid(error, fmt::format("bound {}: l = {} is greater than u = {}", i, l[i], u[i]));
    if (l[i] == INFINITY || u[i] == -INFINITY) return common::reportInvalid(error, fmt::format("bound {} excludes every value", i));
  }
  return true;
}

double QpProblem::objective(const Eigen::VectorXd& x) const {
  return 0.5 * x.dot(P.selfadjointView<Eigen::Upper>() * x) + q.dot(x);
}

double QpProblem::maxViolation(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd ax = A * x;
  double violation = 0.0;
  for (Eigen::Index i = 0; i < ax.size(); ++i) violation = std::max({violation, l[i] - ax[i], ax[i] - u[i]});
  return violation;
}

}  // namespace quadtrack::planning::qp
