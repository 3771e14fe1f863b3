#include "planning/qp/qp_solver.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::planning::qp {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;

// ‖v‖∞, and infinity when v holds a NaN (maxCoeff would skip it).
double infNorm(const Eigen::VectorXd& v) {
  if (v.size() == 0) return 0.0;
  if (!v.allFinite()) return INFINITY;
  return v.cwiseAbs().maxCoeff();
}

// The rows of l ≤ Ax ≤ u split into equalities E x = d and inequalities G x ≤ h (an upper
// bound as +a, a lower bound as -a), remembering where each came from.
struct SplitConstraints {
  SparseMatrix E;
  Eigen::VectorXd d;
  SparseMatrix G;
  Eigen::VectorXd h;
  std::vector<Eigen::Index> equality_row;  // row of A of each equality
  std::vector<Eigen::Index> bound_row;     // row of A of each inequality
  std::vector<double> bound_sign;          // +1 upper, -1 lower
};

SplitConstraints splitConstraints(const QpProblem& problem) {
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

// The Newton system of the iteration in its augmented, quasi-definite form
//   [P + δI   Eᵀ    Gᵀ      ] [dx]
//   [E        -δI   0       ] [dy]
//   [G        0     -S/Z - δI] [dz].
// Keeping the inequality block (instead of forming P + GᵀWG) avoids the cancellation of
// huge terms near the solution, where s/z of the active bounds tends to 0 and that of the
// others to infinity. Only the last diagonal block changes between iterations, so the
// sparsity pattern is assembled and analysed (fill-reducing ordering, elimination tree)
// once per solve; each iteration overwrites that diagonal and refactors numerically.
class NewtonSystem {
 public:
  NewtonSystem(const SparseMatrix& P_full, const SplitConstraints& c, double delta)
      : n_(P_full.rows()), me_(c.E.rows()), base_delta_(delta), delta_(delta) {
    Triplets entries;
    for (Eigen::Index col = 0; col < P_full.outerSize(); ++col) {
      for (SparseMatrix::InnerIterator it(P_full, col); it; ++it) {
        if (it.row() >= it.col()) entries.emplace_back(it.row(), it.col(), it.value());
      }
    }
    for (Eigen::Index col = 0; col < c.E.outerSize(); ++col) {
      for (SparseMatrix::InnerIterator it(c.E, col); it; ++it) entries.emplace_back(n_ + it.row(), it.col(), it.value());
    }
    for (Eigen::Index col = 0; col < c.G.outerSize(); ++col) {
      for (SparseMatrix::InnerIterator it(c.G, col); it; ++it) {
        entries.emplace_back(n_ + me_ + it.row(), it.col(), it.value());
      }
    }
    const Eigen::Index size = n_ + me_ + c.G.rows();
    for (Eigen::Index i = 0; i < size; ++i) entries.emplace_back(i, i, i < n_ ? delta : -delta);
    K_.resize(size, size);
    K_.setFromTriplets(entries.begin(), entries.end());
    K_.makeCompressed();
    // In lower column-major storage with sorted rows the diagonal leads each column.
    diagonal_.resize(size);
    for (Eigen::Index i = 0; i < size; ++i) diagonal_[i] = K_.valuePtr()[K_.outerIndexPtr()[i]] - (i < n_ ? delta : -delta);
    ldlt_.analyzePattern(K_);
  }

  // Factors the system for the slack/multiplier ratios s/z of the inequalities. When a
  // pivot vanishes (near the end s/z spans 1e-10..1e16), δ is raised by 10³ up to three
  // times, as regularised interior-point solvers do; more refinement then removes it.
  bool factorize(const Eigen::VectorXd& s_over_z) {
    for (delta_ = base_delta_; delta_ <= base_delta_ * kMaxDeltaGrowth; delta_ *= kDeltaGrowth) {
      for (Eigen::Index i = 0; i < diagonal_.size(); ++i) {
        const double extra = i < n_ ? delta_ : (i < n_ + me_ ? -delta_ : -delta_ - s_over_z[i - n_ - me_]);
        K_.valuePtr()[K_.outerIndexPtr()[i]] = diagonal_[i] + extra;
      }
      ldlt_.factorize(K_);
      if (ldlt_.info() == Eigen::Success) return true;
    }
    return false;
  }

  // Solution of the unregularised system, by the regularised factors and two steps of
  // iterative refinement (which removes the O(δ) error).
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const {
    Eigen::VectorXd solution = ldlt_.solve(rhs);
    const int refinements = delta_ > base_delta_ ? 8 : 2;
    for (int refinement = 0; refinement < refinements; ++refinement) solution += ldlt_.solve(rhs - multiply(solution));
    return solution;
  }

 private:
  Eigen::VectorXd multiply(const Eigen::VectorXd& v) const {
    Eigen::VectorXd product = K_.selfadjointView<Eigen::Lower>() * v;
    product.head(n_) -= delta_ * v.head(n_);
    product.tail(product.size() - n_) += delta_ * v.tail(product.size() - n_);
    return product;
  }

  static constexpr double kDeltaGrowth = 1e3;
  static constexpr double kMaxDeltaGrowth = 1.5e9;  // three raises

  Eigen::Index n_;
  Eigen::Index me_;
  double base_delta_;
  double delta_;  // the δ of the current factorisation
  SparseMatrix K_;
  Eigen::VectorXd diagonal_;  // K's diagonal without δ and the s/z terms
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> ldlt_;
};

// True when (y, z ≥ 0) proves l ≤ Ax ≤ u empty (Farkas): every feasible x has
// xᵀ(Eᵀy + Gᵀz) ≤ dᵀy + hᵀz, so ‖Eᵀy + Gᵀz‖∞ ≤ ε·(-(dᵀy + hᵀz)) leaves feasible points
// only at ‖x‖₁ ≥ 1/ε.
bool provesInfeasibility(const SplitConstraints& c, const Eigen::VectorXd& y, const Eigen::VectorXd& z, double epsilon) {
  const double farkas = -(c.d.dot(y) + c.h.dot(z));
  return farkas > 0.0 && infNorm(c.E.transpose() * y + c.G.transpose() * z) <= epsilon * farkas;
}

// ‖x‖∞ (of the equilibrated problem) beyond which the iterate is tested as a direction of
// unbounded descent.
constexpr double kUnboundedNorm = 1e10;

// Largest step in (0, 1] keeping v + α dv ≥ 0.
double maxStep(const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
  double alpha = 1.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (dv[i] < 0.0) alpha = std::min(alpha, -v[i] / dv[i]);
  }
  return alpha;
}

}  // namespace

bool QpSolverOptions::isValid(std::string* error) const {
  if (max_iterations < 1) return common::reportInvalid(error, "qp.max_iterations must be at least 1");
  if (!(tolerance > 0.0 && tolerance < 1.0)) return common::reportInvalid(error, "qp.tolerance must lie in (0, 1)");
  if (!(infeasibility_tolerance > 0.0 && infeasibility_tolerance < 1.0)) {
    return common::reportInvalid(error, "qp.infeasibility_tolerance must lie in (0, 1)");
  }
  // δ = 0 leaves a zero pivot in the equality block of the quasi-definite matrix.
  if (!(regularization > 0.0 && regularization < 1e-3)) return common::reportInvalid(error, "qp.regularization must lie in (0, 1e-3)");
  return true;
}

const char* toString(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kPrimalInfeasible: return "primal_infeasible";
    case QpStatus::kDualInfeasible: return "dual_infeasible";
    case QpStatus::kIterationLimit: return "iteration_limit";
    case QpStatus::kInvalidInput: return "invalid_input";
    case QpStatus::kNumericalError: return "numerical_error";
  }
  return "unknown";
}

QpSolver::QpSolver(QpSolverOptions options) : options_(options) {}

QpResult QpSolver::solveEquilibrated(const QpProblem& problem, const Eigen::VectorXd& row_scale) const {
  QpResult result;
  const Eigen::Index n = problem.variables();
  const SparseMatrix P_full = problem.P.selfadjointView<Eigen::Upper>();
  const SplitConstraints c = splitConstraints(problem);
  // Rows of the split problem back in the caller's units: the oracle (and the corridor)
  // judge violations there, and a row scaled down by 1e4 (acceleration of a 0.05 s
  // segment) would otherwise converge only to 1e-6.
  Eigen::VectorXd unscale_e(c.E.rows());
  for (Eigen::Index k = 0; k < unscale_e.size(); ++k) unscale_e[k] = 1.0 / row_scale[c.equality_row[static_cast<std::size_t>(k)]];
  Eigen::VectorXd unscale_i(c.G.rows());
  for (Eigen::Index k = 0; k < unscale_i.size(); ++k) unscale_i[k] = 1.0 / row_scale[c.bound_row[static_cast<std::size_t>(k)]];
  const Eigen::Index me = c.E.rows();
  const Eigen::Index mi = c.G.rows();
  const double tol = options_.tolerance;
  const double tol_inf = options_.infeasibility_tolerance;

  // Start: the minimiser of ½xᵀPx + qᵀx + ½‖Gx - h‖² subject to Ex = d (the system with
  // S/Z = I), slacks shifted to be positive, unit multipliers.
  NewtonSystem newton(P_full, c, options_.regularization);
  Eigen::VectorXd x;
  Eigen::VectorXd y;
  {
    if (!newton.factorize(Eigen::VectorXd::Ones(mi))) {
      result.status = QpStatus::kNumericalError;
      result.message = "the KKT matrix could not be factored at the start";
      return result;
    }
    Eigen::VectorXd rhs(n + me + mi);
    rhs << -problem.q, c.d, c.h;
    const Eigen::VectorXd solution = newton.solve(rhs);
    x = solution.head(n);
    y = solution.segment(n, me);
  }
  Eigen::VectorXd s = c.h - c.G * x;
  if (mi > 0 && s.minCoeff() < 1.0) s.array() += 1.0 - s.minCoeff();
  Eigen::VectorXd z = Eigen::VectorXd::Ones(mi);

  const double scale_q = 1.0 + infNorm(problem.q);
  const double scale_b = 1.0 + std::max(infNorm(c.d), infNorm(c.h));
  const double scale_b_unscaled = 1.0 + std::max(infNorm(c.d.cwiseProduct(unscale_e)), infNorm(c.h.cwiseProduct(unscale_i)));
  for (result.iterations = 0; result.iterations <= options_.max_iterations; ++result.iterations) {
    const Eigen::VectorXd Px = P_full * x;
    const Eigen::VectorXd rd = Px + problem.q + c.E.transpose() * y + c.G.transpose() * z;
    const Eigen::VectorXd re = c.E * x - c.d;
    const Eigen::VectorXd ri = c.G * x + s - c.h;
    const double mu = mi > 0 ? s.dot(z) / static_cast<double>(mi) : 0.0;
    const double objective = 0.5 * x.dot(Px) + problem.q.dot(x);
    result.dual_residual = infNorm(rd);
    result.gap = mu;
    const double primal = std::max(infNorm(re), infNorm(ri));
    const double primal_unscaled = std::max(infNorm(re.cwiseProduct(unscale_e)), infNorm(ri.cwiseProduct(unscale_i)));
    const bool primal_feasible = primal <= tol * scale_b && primal_unscaled <= tol * scale_b_unscaled;
    if (primal_feasible && result.dual_residual <= tol * (scale_q + infNorm(Px)) &&
        mu <= tol * (1.0 + std::abs(objective))) {
      result.status = QpStatus::kOptimal;
      break;
    }
    // On an infeasible QP the multipliers grow about linearly while Eᵀy + Gᵀz stays near
    // -(Px + q): the iterate (y, z) becomes a Farkas certificate only slowly, the step
    // (dy, dz) below (which lacks that constant part) much sooner. Neither is tested while
    // x is primal feasible (only a nearly infeasible QP has such multipliers).
    if (!primal_feasible && provesInfeasibility(c, y, z, tol_inf)) {
      result.status = QpStatus::kPrimalInfeasible;
      break;
    }
    // A direction of unbounded descent: P dx ≈ 0, E dx ≈ 0, G dx ≤ 0, qᵀdx < 0.
    const double x_norm = infNorm(x);
    if (x_norm > kUnboundedNorm) {
      const Eigen::VectorXd direction = x / x_norm;
      const bool recedes = infNorm(P_full * direction) <= tol_inf * scale_q && infNorm(c.E * direction) <= tol_inf &&
                           (mi == 0 || (c.G * direction).maxCoeff() <= tol_inf);
      if (recedes && problem.q.dot(direction) < -tol_inf * scale_q) {
        result.status = QpStatus::kDualInfeasible;
        break;
      }
    }
    if (result.iterations == options_.max_iterations) {
      result.status = QpStatus::kIterationLimit;
      break;
    }

    if (!newton.factorize(s.cwiseQuotient(z))) {
      result.status = QpStatus::kNumericalError;
      result.message = fmt::format("the KKT matrix could not be factored at iteration {}", result.iterations);
      return result;
    }
    // Newton step for P dx + Eᵀdy + Gᵀdz = -rd, E dx = -re, G dx + ds = -ri and
    // Z ds + S dz = -rc; eliminating ds = -(rc + S dz) / z leaves the augmented system.
    auto step = [&](const Eigen::VectorXd& rc, Eigen::VectorXd& dx, Eigen::VectorXd& dy, Eigen::VectorXd& dz,
                    Eigen::VectorXd& ds) {
      Eigen::VectorXd rhs(n + me + mi);
      rhs << -rd, -re, -ri + rc.cwiseQuotient(z);
      const Eigen::VectorXd solution = newton.solve(rhs);
      dx = solution.head(n);
      dy = solution.segment(n, me);
      dz = solution.tail(mi);
      ds = -(rc + s.cwiseProduct(dz)).cwiseQuotient(z);
    };
    Eigen::VectorXd dx, dy, dz, ds;
    step(s.cwiseProduct(z), dx, dy, dz, ds);  // predictor (affine scaling)
    if (mi > 0) {
      const double alpha_affine = std::min(maxStep(s, ds), maxStep(z, dz));
      const double mu_affine = (s + alpha_affine * ds).dot(z + alpha_affine * dz) / static_cast<double>(mi);
      const double sigma = std::pow(mu_affine / mu, 3);
      const Eigen::VectorXd rc = s.cwiseProduct(z) + ds.cwiseProduct(dz) - Eigen::VectorXd::Constant(mi, sigma * mu);
      step(rc, dx, dy, dz, ds);  // Mehrotra's corrector
    }
    if (!primal_feasible && provesInfeasibility(c, dy, dz.cwiseMax(0.0), tol_inf)) {
      result.status = QpStatus::kPrimalInfeasible;
      y = dy;  // the certificate is the multipliers' direction of divergence
      z = dz.cwiseMax(0.0);
      break;
    }
    const double alpha = mi > 0 ? std::min(1.0, 0.99 * std::min(maxStep(s, ds), maxStep(z, dz))) : 1.0;
    x += alpha * dx;
    y += alpha * dy;
    z += alpha * dz;
    s += alpha * ds;
    if (!x.allFinite() || !y.allFinite() || !z.allFinite() || !s.allFinite()) {
      result.status = QpStatus::kNumericalError;
      result.message = fmt::format("the iterates lost finiteness at iteration {}", result.iterations);
      result.x = Eigen::VectorXd::Zero(n);
      result.y = Eigen::VectorXd::Zero(problem.constraints());
      return result;
    }
  }

  result.x = x;
  result.y = Eigen::VectorXd::Zero(problem.constraints());
  for (Eigen::Index k = 0; k < me; ++k) result.y[c.equality_row[static_cast<std::size_t>(k)]] += y[k];
  for (Eigen::Index k = 0; k < mi; ++k) {
    result.y[c.bound_row[static_cast<std::size_t>(k)]] += c.bound_sign[static_cast<std::size_t>(k)] * z[k];
  }
  result.objective = problem.objective(x);
  result.primal_residual = problem.maxViolation(x);
  if (result.status == QpStatus::kIterationLimit) {
    result.message = fmt::format("no convergence in {} iterations", options_.max_iterations);
  }
  return result;
}

QpResult QpSolver::solve(const QpProblem& problem) const {
  QpResult result;
  if (!options_.isValid(&result.message) || !problem.isValid(&result.message)) return result;
  // Equilibration: x = D x̃ with D_ii = 1 / sqrt(P_ii) (for P_ii > 1) gives the scaled
  // cost a unit diagonal, then each row of A D is scaled to unit ∞-norm (factors R). The
  // snap term of a short segment (≈ d^-7) otherwise dwarfs the rest of the problem. The
  // multipliers come back as y = R ỹ, and optimality is judged again unscaled.
  const Eigen::Index n = problem.variables();
  const SparseMatrix P_full = problem.P.selfadjointView<Eigen::Upper>();
  Eigen::VectorXd column(n);
  for (Eigen::Index i = 0; i < n; ++i) column[i] = 1.0 / std::sqrt(std::max(1.0, P_full.coeff(i, i)));
  SparseMatrix AD = problem.A * column.asDiagonal();
  Eigen::VectorXd row = Eigen::VectorXd::Ones(problem.constraints());
  for (Eigen::Index col = 0; col < AD.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(AD, col); it; ++it) row[it.row()] = std::max(row[it.row()] == 1.0 ? 0.0 : row[it.row()], std::abs(it.value()));
  }
  for (Eigen::Index i = 0; i < row.size(); ++i) row[i] = row[i] > 0.0 ? 1.0 / row[i] : 1.0;
  QpProblem scaled;
  scaled.P = SparseMatrix(column.asDiagonal() * problem.P * column.asDiagonal()).triangularView<Eigen::Upper>();
  scaled.q = column.cwiseProduct(problem.q);
  scaled.A = row.asDiagonal() * AD;
  scaled.l = row.cwiseProduct(problem.l);
  scaled.u = row.cwiseProduct(problem.u);
  result = solveEquilibrated(scaled, row);
  if (result.status == QpStatus::kNumericalError) return result;
  result.x = column.cwiseProduct(result.x);
  result.y = row.cwiseProduct(result.y);
  result.objective = problem.objective(result.x);
  result.primal_residual = problem.maxViolation(result.x);
  const Eigen::VectorXd Px = P_full * result.x;
  result.dual_residual = infNorm(Px + problem.q + problem.A.transpose() * result.y);
  if (result.ok()) {
    // Unscaled, the residuals may be larger than the scaled ones the iteration stopped on.
    const double dual_scale = 1.0 + std::max(infNorm(problem.q), infNorm(Px));
    const double primal_scale = 1.0 + std::max(infNorm(problem.A * result.x), 1.0);
    if (result.dual_residual > 1e3 * options_.tolerance * dual_scale ||
        result.primal_residual > 1e3 * options_.tolerance * primal_scale) {
      result.status = QpStatus::kIterationLimit;
      result.message = fmt::format("converged when scaled, but unscaled residuals are {:.2e} (dual), {:.2e} (primal)",
                                   result.dual_residual, result.primal_residual);
    }
  }
  return result;
}

}  // namespace quadtrack::planning::qp
