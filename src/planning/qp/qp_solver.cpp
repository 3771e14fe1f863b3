#include "planning/qp/qp_solver.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common/validation.hpp"
#include "planning/qp/augmented_kkt.hpp"
#include "planning/qp/block_kkt.hpp"
#include "planning/qp/dense_kkt.hpp"
#include "planning/qp/farkas_refit.hpp"
#include "planning/qp/split_constraints.hpp"

namespace quadtrack::planning::qp {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

// ‖v‖∞, and infinity when v holds a NaN (maxCoeff would skip it).
double infNorm(const Eigen::VectorXd& v) {
  if (v.size() == 0) return 0.0;
  if (!v.allFinite()) return INFINITY;
  return v.cwiseAbs().maxCoeff();
}

// The Newton system of one solve: DenseKkt when the problem has few variables, else the
// condensed BlockKkt when its blocks are small, switching for good to AugmentedKkt when
// that factorisation or a solve misses its accuracy target.
class NewtonSolver {
 public:
  NewtonSolver(const SparseMatrix& P_full, const SplitConstraints& c, const QpSolverOptions& options)
      : P_full_(P_full), c_(c), delta_(options.regularization) {
    condensed_ = DenseKkt::create(P_full, c, delta_, options.max_dense_variables);
    method_ = "dense";
    if (!condensed_ && options.max_block_size > 0) {
      condensed_ = BlockKkt::create(P_full, c, delta_, options.max_block_size);
      method_ = "block";
    }
    if (!condensed_) {
      augmented_ = std::make_unique<AugmentedKkt>(P_full, c, delta_);
      method_ = "augmented";
    }
  }

  bool factorize(const Eigen::VectorXd& s_over_z) {
    s_over_z_ = s_over_z;
    if (condensed_ && condensed_->factorize(s_over_z)) return true;
    return fallBack();
  }

  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) {
    if (condensed_ && condensed_->solve(rhs, solution)) return true;
    if (condensed_ && !fallBack()) return false;
    return augmented_->solve(rhs, solution);
  }

  /// "dense", "block" or "augmented", with "+augmented" after a fall-back.
  const std::string& method() const { return method_; }

 private:
  bool fallBack() {
    if (condensed_) method_ += "+augmented";
    condensed_.reset();
    if (!augmented_) augmented_ = std::make_unique<AugmentedKkt>(P_full_, c_, delta_);
    return augmented_->factorize(s_over_z_);
  }

  const SparseMatrix& P_full_;
  const SplitConstraints& c_;
  double delta_;
  Eigen::VectorXd s_over_z_;
  std::unique_ptr<KktSystem> condensed_;
  std::unique_ptr<AugmentedKkt> augmented_;
  std::string method_;
};

// True when (y, z ≥ 0) proves l ≤ Ax ≤ u empty (Farkas): every feasible x has
// xᵀ(Eᵀy + Gᵀz) ≤ dᵀy + hᵀz, so ‖Eᵀy + Gᵀz‖∞ ≤ ε·(-(dᵀy + hᵀz)) leaves feasible points
// only at ‖x‖₁ ≥ 1/ε. `work` (of the variables' size) holds Eᵀy + Gᵀz.
bool provesInfeasibility(const SplitConstraints& c, const Eigen::VectorXd& y, const Eigen::VectorXd& z, double epsilon,
                         Eigen::VectorXd& work) {
  const double farkas = -(c.d.dot(y) + c.h.dot(z));
  if (!(farkas > 0.0)) return false;
  work.noalias() = c.E.transpose() * y;
  work.noalias() += c.G.transpose() * z;
  return infNorm(work) <= epsilon * farkas;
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
  if (!(primal_tolerance > 0.0 && primal_tolerance < 1.0)) return common::reportInvalid(error, "qp.primal_tolerance must lie in (0, 1)");
  if (!(infeasibility_tolerance > 0.0 && infeasibility_tolerance < 1.0)) {
    return common::reportInvalid(error, "qp.infeasibility_tolerance must lie in (0, 1)");
  }
  // δ = 0 leaves a zero pivot in the equality block of the quasi-definite matrix.
  if (!(regularization > 0.0 && regularization < 1e-3)) return common::reportInvalid(error, "qp.regularization must lie in (0, 1e-3)");
  // Dense blocks beyond a few hundred variables cost more than the sparse factorisation.
  if (max_block_size < 0 || max_block_size > 256) return common::reportInvalid(error, "qp.max_block_size must lie in [0, 256]");
  // The dense matrix grows as the square of the variables (and the bounds held).
  if (max_dense_variables < 0 || max_dense_variables > 128) {
    return common::reportInvalid(error, "qp.max_dense_variables must lie in [0, 128]");
  }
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
  NewtonSolver newton(P_full, c, options_);
  Eigen::VectorXd x;
  Eigen::VectorXd y;
  {
    Eigen::VectorXd rhs(n + me + mi);
    rhs << -problem.q, c.d, c.h;
    Eigen::VectorXd solution;
    if (!newton.factorize(Eigen::VectorXd::Ones(mi)) || !newton.solve(rhs, &solution)) {
      result.status = QpStatus::kNumericalError;
      result.message = "the KKT matrix could not be factored at the start";
      return result;
    }
    x = solution.head(n);
    y = solution.segment(n, me);
  }
  Eigen::VectorXd s = c.h - c.G * x;
  if (mi > 0 && s.minCoeff() < 1.0) s.array() += 1.0 - s.minCoeff();
  Eigen::VectorXd z = Eigen::VectorXd::Ones(mi);

  const double scale_q = 1.0 + infNorm(problem.q);
  const double scale_b = 1.0 + std::max(infNorm(c.d), infNorm(c.h));
  // The iteration's vectors, sized once: an iteration allocates nothing.
  Eigen::VectorXd Px(n), rd(n), re(me), ri(mi), rhs(n + me + mi), solution(n + me + mi);
  Eigen::VectorXd dx(n), dy(me), dz(mi), ds(mi), rc(mi), dz_positive(mi), s_over_z(mi), farkas_work(n);
  const auto Et = c.E.transpose();
  const auto Gt = c.G.transpose();
  for (result.iterations = 0; result.iterations <= options_.max_iterations; ++result.iterations) {
    Px.noalias() = P_full * x;
    rd = Px + problem.q;
    rd.noalias() += Et * y;
    rd.noalias() += Gt * z;
    re.noalias() = c.E * x;
    re -= c.d;
    ri.noalias() = c.G * x;
    ri += s - c.h;
    const double mu = mi > 0 ? s.dot(z) / static_cast<double>(mi) : 0.0;
    const double objective = 0.5 * x.dot(Px) + problem.q.dot(x);
    result.dual_residual = infNorm(rd);
    result.gap = mu;
    const double primal = std::max(infNorm(re), infNorm(ri));
    const double primal_unscaled = std::max(me > 0 ? re.cwiseProduct(unscale_e).cwiseAbs().maxCoeff() : 0.0,
                                            mi > 0 ? ri.cwiseProduct(unscale_i).cwiseAbs().maxCoeff() : 0.0);
    const bool primal_feasible = primal <= tol * scale_b && primal_unscaled <= options_.primal_tolerance;
    // sᵀz = m·μ: at a primal and dual feasible point, the cost's excess over its optimum.
    if (primal_feasible && result.dual_residual <= tol * (scale_q + infNorm(Px)) &&
        static_cast<double>(mi) * mu <= tol * (1.0 + std::abs(objective))) {
      result.status = QpStatus::kOptimal;
      break;
    }
    // On an infeasible QP the multipliers grow about linearly while Eᵀy + Gᵀz stays near
    // -(Px + q): the iterate (y, z) becomes a Farkas certificate only slowly, the step
    // (dy, dz) below (which lacks that constant part) much sooner. Neither is tested while
    // x is primal feasible (only a nearly infeasible QP has such multipliers).
    if (!primal_feasible && provesInfeasibility(c, y, z, tol_inf, farkas_work)) {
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

    s_over_z = s.cwiseQuotient(z);
    if (!newton.factorize(s_over_z)) {
      result.status = QpStatus::kNumericalError;
      result.message = fmt::format("the KKT matrix could not be factored at iteration {}", result.iterations);
      return result;
    }
    // Newton step for P dx + Eᵀdy + Gᵀdz = -rd, E dx = -re, G dx + ds = -ri and
    // Z ds + S dz = -rc; eliminating ds = -(rc + S dz) / z leaves the augmented system.
    auto step = [&]() {
      rhs.head(n) = -rd;
      rhs.segment(n, me) = -re;
      rhs.tail(mi) = rc.cwiseQuotient(z) - ri;
      if (!newton.solve(rhs, &solution)) return false;
      dx = solution.head(n);
      dy = solution.segment(n, me);
      dz = solution.tail(mi);
      ds = -(rc + s.cwiseProduct(dz)).cwiseQuotient(z);
      return true;
    };
    rc = s.cwiseProduct(z);
    bool solved = step();  // predictor (affine scaling)
    if (solved && mi > 0) {
      const double alpha_affine = std::min(maxStep(s, ds), maxStep(z, dz));
      const double mu_affine = (s + alpha_affine * ds).dot(z + alpha_affine * dz) / static_cast<double>(mi);
      const double sigma = std::pow(mu_affine / mu, 3);
      rc = s.cwiseProduct(z) + ds.cwiseProduct(dz) - Eigen::VectorXd::Constant(mi, sigma * mu);
      solved = step();  // Mehrotra's corrector
    }
    if (!solved) {
      result.status = QpStatus::kNumericalError;
      result.message = fmt::format("the KKT matrix could not be factored at iteration {}", result.iterations);
      return result;
    }
    if (!primal_feasible) {
      dz_positive = dz.cwiseMax(0.0);
      if (provesInfeasibility(c, dy, dz_positive, tol_inf, farkas_work)) {
        result.status = QpStatus::kPrimalInfeasible;
        y = dy;  // the certificate is the multipliers' direction of divergence
        z = dz_positive;
        break;
      }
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

  result.kkt_method = newton.method();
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

QpResult QpSolver::solve(const QpProblem& problem) const { return solveWithHint(problem, nullptr); }

QpResult QpSolver::solve(const QpProblem& problem, const Eigen::VectorXd& previous_certificate) const {
  return solveWithHint(problem, &previous_certificate);
}

QpResult QpSolver::solveWithHint(const QpProblem& problem, const Eigen::VectorXd* previous_certificate) const {
  QpResult result;
  if (!options_.isValid(&result.message) || !problem.isValid(&result.message)) return result;
  // Equilibration: x = D x̃ with D_ii = 1 / sqrt(P_ii) (for P_ii > 1) gives the scaled
  // cost a unit diagonal, then each row of A D is scaled to unit ∞-norm (factors R). The
  // snap term of a short segment (≈ d^-7) otherwise dwarfs the rest of the problem. The
  // multipliers come back as y = R ỹ, and optimality is judged again unscaled.
  const Eigen::Index n = problem.variables();
  Eigen::VectorXd column = Eigen::VectorXd::Ones(n);
  for (Eigen::Index col = 0; col < problem.P.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(problem.P, col); it; ++it) {
      if (it.row() == col) column[col] = 1.0 / std::sqrt(std::max(1.0, it.value()));
    }
  }
  // Scaled in place on copies: D P D and R A D keep the patterns of P and A.
  QpProblem scaled;
  scaled.A = problem.A;
  Eigen::VectorXd row = Eigen::VectorXd::Zero(problem.constraints());  // ‖row of A D‖∞, then its inverse
  for (Eigen::Index col = 0; col < scaled.A.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(scaled.A, col); it; ++it) {
      it.valueRef() *= column[col];
      row[it.row()] = std::max(row[it.row()], std::abs(it.value()));
    }
  }
  for (Eigen::Index i = 0; i < row.size(); ++i) row[i] = row[i] > 0.0 ? 1.0 / row[i] : 1.0;
  for (Eigen::Index col = 0; col < scaled.A.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(scaled.A, col); it; ++it) it.valueRef() *= row[it.row()];
  }
  scaled.P = problem.P.triangularView<Eigen::Upper>();
  for (Eigen::Index col = 0; col < scaled.P.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(scaled.P, col); it; ++it) it.valueRef() *= column[it.row()] * column[col];
  }
  scaled.q = column.cwiseProduct(problem.q);
  scaled.l = row.cwiseProduct(problem.l);
  scaled.u = row.cwiseProduct(problem.u);
  // Refitted and judged in the equilibrated rows (ỹ = R⁻¹ y), as the iteration judges its own.
  // Also in the caller's rows: the equilibrated test alone only excludes feasible points of
  // small equilibrated norm, and the scaling shrinks the short segments' coefficients.
  if (previous_certificate != nullptr && previous_certificate->size() == problem.constraints()) {
    Eigen::VectorXd certificate = previous_certificate->cwiseQuotient(row);
    if (refitFarkasCertificate(scaled, options_.infeasibility_tolerance, certificate) &&
        provesInfeasible(problem, row.cwiseProduct(certificate), options_.infeasibility_tolerance)) {
      result.status = QpStatus::kPrimalInfeasible;
      result.kkt_method = "refit";
      result.x = Eigen::VectorXd::Zero(n);
      result.y = row.cwiseProduct(certificate);
      result.objective = 0.0;
      result.primal_residual = problem.maxViolation(result.x);
      return result;
    }
  }
  result = solveEquilibrated(scaled, row);
  if (result.status == QpStatus::kNumericalError) return result;
  result.x = column.cwiseProduct(result.x);
  result.y = row.cwiseProduct(result.y);
  result.objective = problem.objective(result.x);
  result.primal_residual = problem.maxViolation(result.x);
  const Eigen::VectorXd Px = problem.P.selfadjointView<Eigen::Upper>() * result.x;
  result.dual_residual = infNorm(Px + problem.q + problem.A.transpose() * result.y);
  if (result.ok()) {
    // Unscaled, the residuals may be larger than the scaled ones the iteration stopped on.
    const double dual_scale = 1.0 + std::max(infNorm(problem.q), infNorm(Px));
    if (result.dual_residual > 1e3 * options_.tolerance * dual_scale || result.primal_residual > options_.primal_tolerance) {
      result.status = QpStatus::kIterationLimit;
      result.message = fmt::format("converged when scaled, but unscaled residuals are {:.2e} (dual), {:.2e} (primal)",
                                   result.dual_residual, result.primal_residual);
    }
  }
  return result;
}

}  // namespace quadtrack::planning::qp
