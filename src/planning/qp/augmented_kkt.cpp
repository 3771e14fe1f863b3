#include "planning/qp/augmented_kkt.hpp"

#include <vector>

namespace quadtrack::planning::qp {

AugmentedKkt::AugmentedKkt(const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& c, double delta)
    : n_(P_full.rows()), me_(c.E.rows()), base_delta_(delta), delta_(delta) {
  using SparseMatrix = Eigen::SparseMatrix<double>;
  std::vector<Eigen::Triplet<double>> entries;
  for (Eigen::Index col = 0; col < P_full.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(P_full, col); it; ++it) {
      if (it.row() >= it.col()) entries.emplace_back(it.row(), it.col(), it.value());
    }
  }
  for (Eigen::Index col = 0; col < c.E.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(c.E, col); it; ++it) entries.emplace_back(n_ + it.row(), it.col(), it.value());
  }
  for (Eigen::Index col = 0; col < c.G.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(c.G, col); it; ++it) entries.emplace_back(n_ + me_ + it.row(), it.col(), it.value());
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

bool AugmentedKkt::factorize(const Eigen::VectorXd& s_over_z) {
  return factorizeRaisingDelta(base_delta_, [&](double delta) {
    delta_ = delta;
    for (Eigen::Index i = 0; i < diagonal_.size(); ++i) {
      const double extra = i < n_ ? delta : (i < n_ + me_ ? -delta : -delta - s_over_z[i - n_ - me_]);
      K_.valuePtr()[K_.outerIndexPtr()[i]] = diagonal_[i] + extra;
    }
    ldlt_.factorize(K_);
    return ldlt_.info() == Eigen::Success;
  });
}

bool AugmentedKkt::solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const {
  *solution = ldlt_.solve(rhs);
  // Refinement removes the O(δ) error of the regularised factors.
  const int refinements = delta_ > base_delta_ ? 8 : 2;
  for (int refinement = 0; refinement < refinements; ++refinement) *solution += ldlt_.solve(rhs - multiply(*solution));
  return true;
}

// The unregularised matrix times v.
Eigen::VectorXd AugmentedKkt::multiply(const Eigen::VectorXd& v) const {
  Eigen::VectorXd product = K_.selfadjointView<Eigen::Lower>() * v;
  product.head(n_) -= delta_ * v.head(n_);
  product.tail(product.size() - n_) += delta_ * v.tail(product.size() - n_);
  return product;
}

}  // namespace quadtrack::planning::qp
