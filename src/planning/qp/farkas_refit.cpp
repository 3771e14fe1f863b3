#include "planning/qp/farkas_refit.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/QR>

namespace quadtrack::planning::qp {
namespace {

// Entries below this fraction of the largest are the certificate's noise (the
// interior-point multipliers of rows far from their bounds, about μ/s), not its support.
// On the stretch probes of the paper and course scenarios, 1e-6 kept 44-92 rows whose
// refit failed, 1e-3 kept 13-49 and the next refit succeeded (each keeps 10-13 after).
constexpr double kSupportFraction = 1e-3;
// Active-set steps before giving up: a certificate that still applies is refitted in
// zero or one step; one that needs more is usually lost, and each step costs a dense
// least-squares solve, while the interior-point method costs about ten.
constexpr int kMaxSteps = 3;

// The support rows of an old certificate as the unknowns of the refit (see the header).
struct SignedRows {
  std::vector<Eigen::Index> rows;  // rows of A in the support
  std::vector<double> signs;       // σ_r
  std::vector<bool> constrained;   // inequality rows, w_r ≥ 0
  Eigen::MatrixXd B;               // (n + 1) × k: σ_r a_r over σ_r b_r
  Eigen::VectorXd w;               // the old weights |y_r|
};

// False when the support leans on an infinite bound (then it proves nothing).
bool signedRows(const QpProblem& problem, const Eigen::VectorXd& y, SignedRows& s) {
  const Eigen::Index m = problem.constraints();
  const Eigen::Index n = problem.variables();
  const double largest = y.cwiseAbs().maxCoeff();
  std::vector<Eigen::Index> column_of(static_cast<std::size_t>(m), -1);
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!(std::abs(y[i]) > kSupportFraction * largest)) continue;
    const double sign = y[i] > 0.0 ? 1.0 : -1.0;
    if (!std::isfinite(sign > 0.0 ? problem.u[i] : problem.l[i])) return false;
    column_of[static_cast<std::size_t>(i)] = static_cast<Eigen::Index>(s.rows.size());
    s.rows.push_back(i);
    s.signs.push_back(sign);
    s.constrained.push_back(problem.l[i] != problem.u[i]);
  }
  const auto k = static_cast<Eigen::Index>(s.rows.size());
  s.B = Eigen::MatrixXd::Zero(n + 1, k);
  s.w.resize(k);
  for (Eigen::Index r = 0; r < k; ++r) {
    const Eigen::Index i = s.rows[static_cast<std::size_t>(r)];
    const double sign = s.signs[static_cast<std::size_t>(r)];
    s.B(n, r) = sign * (sign > 0.0 ? problem.u[i] : problem.l[i]);
    s.w[r] = std::abs(y[i]);
  }
  for (Eigen::Index col = 0; col < problem.A.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(problem.A, col); it; ++it) {
      const Eigen::Index r = column_of[static_cast<std::size_t>(it.row())];
      if (r >= 0) s.B(col, r) = s.signs[static_cast<std::size_t>(r)] * it.value();
    }
  }
  return k > 0;
}

// Moves w towards the least-squares solution of B w = t over the passive unknowns (the
// minimum-norm correction, so w changes no more than it must), as far as the sign
// constraints allow; those it stops at leave the passive set. True when the full step
// was taken (w is then the least-squares solution).
bool activeSetStep(const SignedRows& s, const Eigen::VectorXd& t, std::vector<bool>& passive, Eigen::VectorXd& w) {
  std::vector<Eigen::Index> columns;
  for (Eigen::Index r = 0; r < w.size(); ++r) {
    if (passive[static_cast<std::size_t>(r)]) columns.push_back(r);
  }
  const auto p = static_cast<Eigen::Index>(columns.size());
  Eigen::MatrixXd B_passive(s.B.rows(), p);
  for (Eigen::Index c = 0; c < p; ++c) B_passive.col(c) = s.B.col(columns[static_cast<std::size_t>(c)]);
  const Eigen::VectorXd correction = B_passive.completeOrthogonalDecomposition().solve(t - s.B * w);
  double alpha = 1.0;
  Eigen::Index blocking = -1;
  for (Eigen::Index c = 0; c < p; ++c) {
    const Eigen::Index r = columns[static_cast<std::size_t>(c)];
    if (!s.constrained[static_cast<std::size_t>(r)] || w[r] + correction[c] >= 0.0) continue;
    const double limit = w[r] / -correction[c];
    if (limit < alpha) alpha = limit, blocking = r;
  }
  for (Eigen::Index c = 0; c < p; ++c) w[columns[static_cast<std::size_t>(c)]] += alpha * correction[c];
  if (blocking < 0) return true;
  w[blocking] = 0.0;
  passive[static_cast<std::size_t>(blocking)] = false;
  return false;
}

// −(uᵀy₊ + lᵀy₋), or −∞ when y leans on an infinite bound.
double farkasMargin(const QpProblem& problem, const Eigen::VectorXd& y) {
  double bound_sum = 0.0;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y[i] == 0.0) continue;
    const double bound = y[i] > 0.0 ? problem.u[i] : problem.l[i];
    if (!std::isfinite(bound)) return -INFINITY;
    bound_sum += bound * y[i];
  }
  return -bound_sum;
}

}  // namespace

bool provesInfeasible(const QpProblem& problem, const Eigen::VectorXd& y, double epsilon) {
  if (y.size() != problem.constraints() || !y.allFinite()) return false;
  const double margin = farkasMargin(problem, y);
  if (!(margin > 0.0)) return false;
  const Eigen::VectorXd At_y = problem.A.transpose() * y;
  return At_y.size() == 0 || At_y.cwiseAbs().maxCoeff() <= epsilon * margin;
}

bool refitFarkasCertificate(const QpProblem& problem, double epsilon, Eigen::VectorXd& y) {
  const Eigen::Index m = problem.constraints();
  const Eigen::Index n = problem.variables();
  if (y.size() != m || m == 0 || !y.allFinite() || !(y.cwiseAbs().maxCoeff() > 0.0)) return false;
  SignedRows s;
  if (!signedRows(problem, y, s)) return false;
  Eigen::VectorXd t = Eigen::VectorXd::Zero(n + 1);
  t[n] = -1.0;
  Eigen::VectorXd w = s.w;
  const double old_margin = -s.B.row(n).dot(w);
  if (old_margin > 0.0) w /= old_margin;  // a start of the target's scale
  std::vector<bool> passive(s.rows.size(), true);
  bool converged = false;
  for (int step = 0; step < kMaxSteps && !converged; ++step) converged = activeSetStep(s, t, passive, w);
  if (!converged) return false;

  Eigen::VectorXd refitted = Eigen::VectorXd::Zero(m);
  for (std::size_t r = 0; r < s.rows.size(); ++r) refitted[s.rows[r]] = s.signs[r] * w[static_cast<Eigen::Index>(r)];
  if (!provesInfeasible(problem, refitted, epsilon)) return false;
  y = refitted;
  return true;
}

}  // namespace quadtrack::planning::qp
