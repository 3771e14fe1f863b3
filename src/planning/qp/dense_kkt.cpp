#include "planning/qp/dense_kkt.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::planning::qp {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using RowMajorMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

template <typename Derived>
double infNorm(const Eigen::MatrixBase<Derived>& v) {
  return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff();
}

// ‖M‖∞ and ‖Mᵀ‖∞ of a dense matrix.
double rowSumNorm(const Eigen::MatrixXd& M) { return M.size() == 0 ? 0.0 : M.cwiseAbs().rowwise().sum().maxCoeff(); }
double columnSumNorm(const Eigen::MatrixXd& M) { return M.size() == 0 ? 0.0 : M.cwiseAbs().colwise().sum().maxCoeff(); }

}  // namespace

DenseKkt::DenseKkt(const SparseMatrix& P_full, const SplitConstraints& c, double delta)
    : n_(P_full.rows()), me_(c.E.rows()), mi_(c.G.rows()), base_delta_(kCondensedDeltaRatio * delta), P_(P_full), E_(c.E) {
  const RowMajorMatrix G_rows = c.G;
  Eigen::VectorXd column_sums = Eigen::VectorXd::Zero(n_);
  double largest_row_sum = 0.0;
  for (Eigen::Index row = 0; row < mi_; ++row) {
    const auto k = static_cast<std::size_t>(row);
    // splitConstraints puts a ranged row's +a before its -a.
    const bool pairs = row + 1 < mi_ && c.bound_row[k + 1] == c.bound_row[k] && c.bound_sign[k] > 0.0 && c.bound_sign[k + 1] < 0.0;
    const bool upper = c.bound_sign[k] > 0.0;
    distinct_.push_back({upper || pairs ? row : -1, pairs ? row + 1 : (upper ? -1 : row)});
    distinct_of_.push_back(distinct_.size() - 1);
    if (pairs) distinct_of_.push_back(distinct_.size() - 1);
    row_begin_.push_back(static_cast<Eigen::Index>(column_.size()));
    const double sign = upper ? 1.0 : -1.0;  // entries of a_u from those of the row
    double row_sum = 0.0;
    for (RowMajorMatrix::InnerIterator it(G_rows, row); it; ++it) {
      column_.push_back(it.col());
      value_.push_back(sign * it.value());
      row_sum += std::abs(it.value());
      column_sums[it.col()] += (pairs ? 2.0 : 1.0) * std::abs(it.value());
    }
    largest_row_sum = std::max(largest_row_sum, row_sum);
    if (pairs) ++row;
  }
  row_begin_.push_back(static_cast<Eigen::Index>(column_.size()));
  norms_ = {rowSumNorm(P_), rowSumNorm(E_), columnSumNorm(E_), largest_row_sum, infNorm(column_sums)};
}

std::unique_ptr<DenseKkt> DenseKkt::create(const SparseMatrix& P_full, const SplitConstraints& c, double delta,
                                           Eigen::Index max_variables) {
  if (max_variables <= 0 || P_full.rows() > max_variables) return nullptr;
  return std::unique_ptr<DenseKkt>(new DenseKkt(P_full, c, delta));
}

double DenseKkt::weakWeight(Eigen::Index row) const {
  return row < 0 || weight_[row] > kStrongWeight ? 0.0 : weight_[row];
}

double DenseKkt::rowDot(std::size_t u, const Eigen::VectorXd& v) const {
  double sum = 0.0;
  const auto end = static_cast<std::size_t>(row_begin_[u + 1]);
  for (auto e = static_cast<std::size_t>(row_begin_[u]); e < end; ++e) sum += value_[e] * v[column_[e]];
  return sum;
}

bool DenseKkt::factorize(const Eigen::VectorXd& s_over_z) {
  s_over_z_ = s_over_z;
  return factorizeRaisingDelta(base_delta_, [this](double delta) { return factorizeWith(delta); });
}

bool DenseKkt::factorizeWith(double delta) {
  delta_ = delta;
  // kInequalityDeltaRatio: the inequality block's own δ stays below the active s/z.
  weight_ = (s_over_z_.array() + kInequalityDeltaRatio * delta).inverse().matrix();
  strong_.clear();
  for (Eigen::Index i = 0; i < mi_; ++i) {
    if (weight_[i] > kStrongWeight) strong_.push_back(i);
  }
  const auto strong = static_cast<Eigen::Index>(strong_.size());
  const Eigen::Index size = n_ + me_ + strong;
  // The lower triangle only: LDLT reads no other.
  K_.setZero(size, size);
  K_.topLeftCorner(n_, n_) = P_;
  K_.diagonal().head(n_).array() += delta;
  double* H = K_.data();
  for (std::size_t u = 0; u < distinct_.size(); ++u) {
    const double weight = weakWeight(distinct_[u].upper) + weakWeight(distinct_[u].lower);
    const auto begin = static_cast<std::size_t>(row_begin_[u]);
    const auto end = static_cast<std::size_t>(row_begin_[u + 1]);
    // Columns ascend within a row: a ≥ b is the lower triangle.
    for (std::size_t b = begin; b < end; ++b) {
      const double weighted = weight * value_[b];
      double* column = H + column_[b] * size;
      for (std::size_t a = b; a < end; ++a) column[column_[a]] += weighted * value_[a];
    }
  }
  K_.block(n_, 0, me_, n_) = E_;
  K_.diagonal().segment(n_, me_).setConstant(-delta);
  for (Eigen::Index k = 0; k < strong; ++k) {
    const Eigen::Index row = strong_[static_cast<std::size_t>(k)];
    const std::size_t u = distinctOf(row);
    const double sign = distinct_[u].upper == row ? 1.0 : -1.0;
    for (auto e = static_cast<std::size_t>(row_begin_[u]); e < static_cast<std::size_t>(row_begin_[u + 1]); ++e) {
      K_(n_ + me_ + k, column_[e]) = sign * value_[e];
    }
    K_(n_ + me_ + k, n_ + me_ + k) = -s_over_z_[row] - kInequalityDeltaRatio * delta;
  }
  ldlt_.compute(K_);
  if (ldlt_.info() != Eigen::Success) return false;
  // A quasi-definite K has exactly n positive pivots whatever the pivoting order, so other
  // signs mean rounding broke the factorisation down; the refined solves' residual check
  // (and the fallback to AugmentedKkt) guard its accuracy otherwise.
  const auto& D = ldlt_.vectorD();
  return (D.array() > 0.0).count() == n_ && (D.array() < 0.0).count() == me_ + strong;
}

// The weak rows' dz eliminated: r' = r_x + G_weakᵀ W r_weak; K gives (dx, dy, dz_strong),
// then dz_weak = W (G dx - r_weak).
void DenseKkt::condensedSolve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const {
  const auto strong = static_cast<Eigen::Index>(strong_.size());
  const auto r_i = rhs.tail(mi_);
  auto weighted = [&](Eigen::Index row) { return row < 0 ? 0.0 : weakWeight(row) * r_i[row]; };
  reduced_.resize(n_ + me_ + strong);
  reduced_.head(n_ + me_) = rhs.head(n_ + me_);
  for (std::size_t u = 0; u < distinct_.size(); ++u) {
    const double coefficient = weighted(distinct_[u].upper) - weighted(distinct_[u].lower);
    if (coefficient == 0.0) continue;
    const auto end = static_cast<std::size_t>(row_begin_[u + 1]);
    for (auto e = static_cast<std::size_t>(row_begin_[u]); e < end; ++e) reduced_[column_[e]] += coefficient * value_[e];
  }
  for (Eigen::Index k = 0; k < strong; ++k) reduced_[n_ + me_ + k] = r_i[strong_[static_cast<std::size_t>(k)]];
  ldltSolveInPlace(ldlt_, reduced_);
  solution->resize(n_ + me_ + mi_);
  solution->head(n_ + me_) = reduced_.head(n_ + me_);
  auto dz = solution->tail(mi_);
  for (std::size_t u = 0; u < distinct_.size(); ++u) {
    const double a_dx = rowDot(u, reduced_);  // reads dx, the head of reduced_
    const Eigen::Index upper = distinct_[u].upper;
    const Eigen::Index lower = distinct_[u].lower;
    if (upper >= 0 && weight_[upper] <= kStrongWeight) dz[upper] = weight_[upper] * (a_dx - r_i[upper]);
    if (lower >= 0 && weight_[lower] <= kStrongWeight) dz[lower] = weight_[lower] * (-a_dx - r_i[lower]);
  }
  for (Eigen::Index k = 0; k < strong; ++k) dz[strong_[static_cast<std::size_t>(k)]] = reduced_[n_ + me_ + k];
}

// rhs minus the unregularised matrix times the solution, judged part by part as in
// BlockKkt::checkResidual.
bool DenseKkt::checkResidual(const Eigen::VectorXd& rhs, const Eigen::VectorXd& solution, Eigen::VectorXd* residual) const {
  if (!solution.allFinite()) return false;
  const auto dx = solution.head(n_);
  const auto dy = solution.segment(n_, me_);
  const auto dz = solution.tail(mi_);
  *residual = rhs;
  auto r_x = residual->head(n_);
  auto r_e = residual->segment(n_, me_);
  auto r_i = residual->tail(mi_);
  r_x.noalias() -= P_ * dx;
  r_x.noalias() -= E_.transpose() * dy;
  r_e.noalias() -= E_ * dx;
  r_i += s_over_z_.cwiseProduct(dz);
  for (std::size_t u = 0; u < distinct_.size(); ++u) {
    const Eigen::Index upper = distinct_[u].upper;
    const Eigen::Index lower = distinct_[u].lower;
    const double dz_net = (upper >= 0 ? dz[upper] : 0.0) - (lower >= 0 ? dz[lower] : 0.0);  // of a_u
    double a_dx = 0.0;
    const auto end = static_cast<std::size_t>(row_begin_[u + 1]);
    for (auto e = static_cast<std::size_t>(row_begin_[u]); e < end; ++e) {
      a_dx += value_[e] * dx[column_[e]];
      r_x[column_[e]] -= value_[e] * dz_net;
    }
    if (upper >= 0) r_i[upper] -= a_dx;
    if (lower >= 0) r_i[lower] += a_dx;
  }
  return solveWithinTarget(rhs, solution, *residual, s_over_z_, n_, me_, norms_);
}

bool DenseKkt::solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const {
  condensedSolve(rhs, solution);
  for (int refinement = 0; refinement < kMaxRefinements; ++refinement) {
    if (checkResidual(rhs, *solution, &residual_)) return true;
    condensedSolve(residual_, &correction_);
    *solution += correction_;
  }
  return checkResidual(rhs, *solution, &residual_);
}

}  // namespace quadtrack::planning::qp
