#include "planning/qp/qp_json.hpp"

#include <algorithm>
#include <vector>

namespace quadtrack::planning::qp {
namespace {

// OSQP's stand-in for infinity in l and u.
constexpr double kOsqpInfinity = 1e30;

nlohmann::json cscToJson(Eigen::SparseMatrix<double> matrix) {
  matrix.makeCompressed();
  const Eigen::Index nonzeros = matrix.nonZeros();
  return {{"indptr", std::vector<long>(matrix.outerIndexPtr(), matrix.outerIndexPtr() + matrix.outerSize() + 1)},
          {"indices", std::vector<long>(matrix.innerIndexPtr(), matrix.innerIndexPtr() + nonzeros)},
          {"data", std::vector<double>(matrix.valuePtr(), matrix.valuePtr() + nonzeros)}};
}

std::vector<double> boundsToJson(const Eigen::VectorXd& bounds) {
  std::vector<double> values(bounds.data(), bounds.data() + bounds.size());
  for (double& v : values) v = std::clamp(v, -kOsqpInfinity, kOsqpInfinity);
  return values;
}

}  // namespace

nlohmann::json qpToOsqpJson(const QpProblem& problem) {
  const Eigen::SparseMatrix<double> upper = problem.P.triangularView<Eigen::Upper>();
  return {{"n", problem.variables()},
          {"m", problem.constraints()},
          {"P", cscToJson(upper)},
          {"q", std::vector<double>(problem.q.data(), problem.q.data() + problem.q.size())},
          {"A", cscToJson(problem.A)},
          {"l", boundsToJson(problem.l)},
          {"u", boundsToJson(problem.u)}};
}

}  // namespace quadtrack::planning::qp
