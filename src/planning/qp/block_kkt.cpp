#include "planning/qp/block_kkt.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

namespace quadtrack::planning::qp {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using RowMajorMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

// Regularisation of S relative to its diagonal, with a floor relative to δ.
constexpr double kSchurDeltaRatio = 1e-15;
constexpr double kSchurDeltaFloor = 1e-6;

// Union-find over the variables, with path halving.
class DisjointSets {
 public:
  explicit DisjointSets(Eigen::Index size) : parent_(static_cast<std::size_t>(size)) {
    std::iota(parent_.begin(), parent_.end(), Eigen::Index{0});
  }
  Eigen::Index find(Eigen::Index i) {
    while (parent_[static_cast<std::size_t>(i)] != i) {
      auto& p = parent_[static_cast<std::size_t>(i)];
      p = parent_[static_cast<std::size_t>(p)];
      i = p;
    }
    return i;
  }
  void unite(Eigen::Index a, Eigen::Index b) { parent_[static_cast<std::size_t>(find(a))] = find(b); }

 private:
  std::vector<Eigen::Index> parent_;
};

template <typename Derived>
double infNorm(const Eigen::MatrixBase<Derived>& v) {
  return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff();
}

// ‖M‖∞, the largest absolute row sum.
double rowSumNorm(const SparseMatrix& M) {
  Eigen::VectorXd sums = Eigen::VectorXd::Zero(M.rows());
  for (Eigen::Index col = 0; col < M.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(M, col); it; ++it) sums[it.row()] += std::abs(it.value());
  }
  return infNorm(sums);
}

// ‖Mᵀ‖∞, the largest absolute column sum.
double columnSumNorm(const SparseMatrix& M) {
  double largest = 0.0;
  for (Eigen::Index col = 0; col < M.outerSize(); ++col) {
    double sum = 0.0;
    for (SparseMatrix::InnerIterator it(M, col); it; ++it) sum += std::abs(it.value());
    largest = std::max(largest, sum);
  }
  return largest;
}

// Index into S's values of entry (row, col), row ≥ col, of a compressed lower matrix.
Eigen::Index valueIndex(const SparseMatrix& S, Eigen::Index row, Eigen::Index col) {
  const auto* begin = S.innerIndexPtr() + S.outerIndexPtr()[col];
  const auto* end = S.innerIndexPtr() + S.outerIndexPtr()[col + 1];
  return static_cast<Eigen::Index>(std::lower_bound(begin, end, static_cast<int>(row)) - S.innerIndexPtr());
}

}  // namespace

BlockKkt::BlockKkt(const SparseMatrix& P_full, const SplitConstraints& c, double delta)
    : P_(P_full), E_(c.E), G_(c.G), n_(P_full.rows()), me_(c.E.rows()), mi_(c.G.rows()), base_delta_(kCondensedDeltaRatio * delta),
      norms_{rowSumNorm(P_), rowSumNorm(E_), columnSumNorm(E_), rowSumNorm(G_), columnSumNorm(G_)} {}

namespace {

// Which block each variable falls in, and its index there.
struct VariablePartition {
  std::vector<std::vector<Eigen::Index>> variables;  // sorted, per block
  std::vector<Eigen::Index> block_of;
  std::vector<Eigen::Index> local_of;
};

// Blocks = connected components of the variables under P's off-diagonal entries and the
// inequality rows; empty when one exceeds max_block_size.
std::optional<VariablePartition> partitionVariables(const SparseMatrix& P_full, const RowMajorMatrix& G_rows,
                                                    Eigen::Index max_block_size) {
  const Eigen::Index n = P_full.rows();
  DisjointSets sets(n);
  for (Eigen::Index col = 0; col < P_full.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(P_full, col); it; ++it) sets.unite(it.row(), it.col());
  }
  for (Eigen::Index row = 0; row < G_rows.outerSize(); ++row) {
    RowMajorMatrix::InnerIterator it(G_rows, row);
    if (!it) continue;
    const Eigen::Index first = it.col();
    for (++it; it; ++it) sets.unite(first, it.col());
  }
  VariablePartition partition;
  partition.block_of.resize(static_cast<std::size_t>(n));
  partition.local_of.resize(static_cast<std::size_t>(n));
  std::vector<Eigen::Index> block_of_root(static_cast<std::size_t>(n), -1);
  for (Eigen::Index i = 0; i < n; ++i) {
    auto& block = block_of_root[static_cast<std::size_t>(sets.find(i))];
    if (block < 0) {
      block = static_cast<Eigen::Index>(partition.variables.size());
      partition.variables.emplace_back();
    }
    auto& variables = partition.variables[static_cast<std::size_t>(block)];
    if (static_cast<Eigen::Index>(variables.size()) >= max_block_size) return std::nullopt;
    partition.block_of[static_cast<std::size_t>(i)] = block;
    partition.local_of[static_cast<std::size_t>(i)] = static_cast<Eigen::Index>(variables.size());
    variables.push_back(i);
  }
  return partition;
}

// The rows listed of a row-major matrix, restricted to the block's columns, as a dense
// matrix in the block's local column order.
Eigen::MatrixXd denseRows(const RowMajorMatrix& M, const std::vector<Eigen::Index>& rows, const VariablePartition& partition,
                          Eigen::Index block) {
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()),
                                                static_cast<Eigen::Index>(partition.variables[static_cast<std::size_t>(block)].size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (RowMajorMatrix::InnerIterator it(M, rows[r]); it; ++it) {
      if (partition.block_of[static_cast<std::size_t>(it.col())] != block) continue;
      dense(static_cast<Eigen::Index>(r), partition.local_of[static_cast<std::size_t>(it.col())]) = it.value();
    }
  }
  return dense;
}

}  // namespace

std::unique_ptr<BlockKkt> BlockKkt::create(const SparseMatrix& P_full, const SplitConstraints& c, double delta,
                                           Eigen::Index max_block_size) {
  const RowMajorMatrix G_rows = c.G;
  const RowMajorMatrix E_rows = c.E;
  const RowMajorMatrix P_rows = P_full;
  const std::optional<VariablePartition> partition = partitionVariables(P_full, G_rows, max_block_size);
  if (!partition) return nullptr;
  std::unique_ptr<BlockKkt> kkt(new BlockKkt(P_full, c, delta));
  kkt->blocks_.resize(partition->variables.size());
  for (std::size_t b = 0; b < kkt->blocks_.size(); ++b) kkt->blocks_[b].variables = partition->variables[b];
  auto blockOf = [&](Eigen::Index column) -> Block& { return kkt->blocks_[static_cast<std::size_t>(partition->block_of[static_cast<std::size_t>(column)])]; };
  for (Eigen::Index row = 0; row < G_rows.outerSize(); ++row) {
    RowMajorMatrix::InnerIterator it(G_rows, row);
    if (it) blockOf(it.col()).inequality_rows.push_back(row);
  }
  for (Eigen::Index row = 0; row < E_rows.outerSize(); ++row) {
    for (RowMajorMatrix::InnerIterator it(E_rows, row); it; ++it) {
      auto& rows = blockOf(it.col()).equality_rows;
      if (rows.empty() || rows.back() != row) rows.push_back(row);
    }
  }
  for (std::size_t b = 0; b < kkt->blocks_.size(); ++b) {
    Block& block = kkt->blocks_[b];
    const auto index = static_cast<Eigen::Index>(b);
    block.P = denseRows(P_rows, block.variables, *partition, index);
    block.G = denseRows(G_rows, block.inequality_rows, *partition, index);
    block.E = denseRows(E_rows, block.equality_rows, *partition, index);
    // The two sides of a ranged row of A are consecutive rows ±a of G with one g gᵀ.
    for (std::size_t r = 0; r < block.inequality_rows.size(); ++r) {
      const bool pairs = r + 1 < block.inequality_rows.size() &&
                         c.bound_row[static_cast<std::size_t>(block.inequality_rows[r + 1])] == c.bound_row[static_cast<std::size_t>(block.inequality_rows[r])];
      block.distinct_rows.push_back({static_cast<Eigen::Index>(r), pairs ? static_cast<Eigen::Index>(r + 1) : -1});
      if (pairs) ++r;
    }
    block.distinct_G.resize(static_cast<Eigen::Index>(block.distinct_rows.size()), block.G.cols());
    for (std::size_t u = 0; u < block.distinct_rows.size(); ++u) block.distinct_G.row(static_cast<Eigen::Index>(u)) = block.G.row(block.distinct_rows[u].first);
    block.weighted_G.resize(block.distinct_G.rows(), block.G.cols());
    block.H.resize(block.G.cols(), block.G.cols());
  }
  kkt->analyzeSchurPattern();
  return kkt;
}

// S couples two equality rows when they share a block; its pattern, the place of each
// block's contribution in it and the elimination order are fixed for the whole solve.
void BlockKkt::analyzeSchurPattern() {
  std::vector<Eigen::Triplet<double>> pattern;
  for (Eigen::Index i = 0; i < me_; ++i) pattern.emplace_back(i, i, 1.0);
  for (const Block& block : blocks_) {
    for (std::size_t a = 0; a < block.equality_rows.size(); ++a) {
      for (std::size_t b = 0; b < a; ++b) pattern.emplace_back(block.equality_rows[a], block.equality_rows[b], 1.0);
    }
  }
  S_.resize(me_, me_);
  S_.setFromTriplets(pattern.begin(), pattern.end());
  S_.makeCompressed();
  for (Eigen::Index i = 0; i < me_; ++i) schur_diagonal_.push_back(valueIndex(S_, i, i));
  for (Block& block : blocks_) {
    for (std::size_t a = 0; a < block.equality_rows.size(); ++a) {
      for (std::size_t b = 0; b <= a; ++b) block.schur_entries.push_back(valueIndex(S_, block.equality_rows[a], block.equality_rows[b]));
    }
  }
  schur_ldlt_.analyzePattern(S_);
}

bool BlockKkt::factorize(const Eigen::VectorXd& s_over_z) {
  s_over_z_ = s_over_z;
  return factorizeRaisingDelta(base_delta_, [this](double delta) { return factorizeWith(delta); });
}

bool BlockKkt::factorizeWith(double delta) {
  delta_ = delta;
  // kInequalityDeltaRatio: the inequality block's own δ stays below the active s/z.
  weight_ = (s_over_z_.array() + kInequalityDeltaRatio * delta).inverse().matrix();
  strong_weight_ = weight_.array() > kStrongWeight;
  double* schur = S_.valuePtr();
  std::fill(schur, schur + S_.nonZeros(), 0.0);
  for (Block& block : blocks_) {
    if (!factorizeBlock(block, delta)) return false;
    const Eigen::MatrixXd& C = schurTerm(block);
    std::size_t entry = 0;
    for (Eigen::Index a = 0; a < C.rows(); ++a) {
      for (Eigen::Index b = 0; b <= a; ++b) schur[block.schur_entries[entry++]] += C(a, b);
    }
  }
  // Relative regularisation: S's smallest pivots (equalities nearly fixed by active
  // bounds on both sides) can be far below an absolute δ.
  for (const Eigen::Index index : schur_diagonal_) schur[index] += std::max(kSchurDeltaRatio * schur[index], kSchurDeltaFloor * delta);
  if (me_ == 0) return true;
  schur_ldlt_.factorize(S_);
  return schur_ldlt_.info() == Eigen::Success && (schur_ldlt_.vectorD().array() > 0.0).all();
}

// H_b from the weak rows only, and the strong rows (weights above kStrongWeight, the
// active bounds near the end) through C_b = G_L H_b⁻¹ G_Lᵀ + (S/Z)_L: forming G_LᵀW_LG_L
// with weights up to 1e16 would round H_b's small pivots (the directions no bound holds,
// ~1e-3) to noise. Both are factored with diagonal pivoting, robust for semidefinite
// matrices.
bool BlockKkt::factorizeBlock(Block& block, double delta) const {
  const auto rows = static_cast<Eigen::Index>(block.inequality_rows.size());
  block.strong.clear();
  for (Eigen::Index r = 0; r < rows; ++r) {
    if (strong_weight_[block.inequality_rows[static_cast<std::size_t>(r)]]) block.strong.push_back(r);
  }
  // H_b = Σ w g gᵀ over the weak rows, both sides of a ranged row at once.
  auto weakWeight = [&](Eigen::Index r) {
    const Eigen::Index row = block.inequality_rows[static_cast<std::size_t>(r)];
    return strong_weight_[row] ? 0.0 : weight_[row];
  };
  for (std::size_t u = 0; u < block.distinct_rows.size(); ++u) {
    const auto [first, second] = block.distinct_rows[u];
    const double weight = weakWeight(first) + (second >= 0 ? weakWeight(second) : 0.0);
    block.weighted_G.row(static_cast<Eigen::Index>(u)) = weight * block.distinct_G.row(static_cast<Eigen::Index>(u));
  }
  block.H.noalias() = block.distinct_G.transpose().lazyProduct(block.weighted_G);
  block.H += block.P;
  block.H.diagonal().array() += delta;
  block.ldlt.compute(block.H);
  if (block.ldlt.info() != Eigen::Success || !(block.ldlt.vectorD().array() > 0.0).all()) return false;
  if (block.strong.empty()) return true;
  const auto k = static_cast<Eigen::Index>(block.strong.size());
  block.G_strong.resize(k, block.G.cols());
  block.strong_d.resize(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    block.G_strong.row(i) = block.G.row(block.strong[static_cast<std::size_t>(i)]);
    block.strong_d[i] = 1.0 / weight_[block.inequality_rows[static_cast<std::size_t>(block.strong[static_cast<std::size_t>(i)])]];
  }
  block.U = block.G_strong.transpose();
  ldltSolveInPlace(block.ldlt, block.U);
  block.C.resize(k, k);
  block.C.noalias() = block.G_strong.lazyProduct(block.U);
  block.C.diagonal() += block.strong_d;
  block.strong_ldlt.compute(block.C);
  return block.strong_ldlt.info() == Eigen::Success && (block.strong_ldlt.vectorD().array() > 0.0).all();
}

// E_b M_b E_bᵀ with M_b = H_b⁻¹ - U_b C_b⁻¹ U_bᵀ (Woodbury: M_b is the inverse of H_b plus
// the strong rows' G_LᵀW_LG_L without forming it).
const Eigen::MatrixXd& BlockKkt::schurTerm(Block& block) const {
  if (block.equality_rows.empty()) {
    block.term.resize(0, 0);
    return block.term;
  }
  // With H_b = Πᵀ L D Lᵀ Π: E H_b⁻¹ Eᵀ = Wᵀ D⁻¹ W for W = L⁻¹ Π Eᵀ, one triangular solve.
  block.W = block.E.transpose();
  block.W = block.ldlt.transpositionsP() * block.W;
  block.ldlt.matrixL().solveInPlace(block.W);
  block.scaled_W = block.ldlt.vectorD().cwiseInverse().asDiagonal() * block.W;
  block.term.resize(block.W.cols(), block.W.cols());
  block.term.noalias() = block.W.transpose().lazyProduct(block.scaled_W);
  if (block.strong.empty()) return block.term;
  block.EU.resize(block.E.rows(), block.U.cols());
  block.EU.noalias() = block.E.lazyProduct(block.U);
  block.CinvUE = block.EU.transpose();
  ldltSolveInPlace(block.strong_ldlt, block.CinvUE);
  block.term.noalias() -= block.EU.lazyProduct(block.CinvUE);
  return block.term;
}

// The block's local system [H_b G_Lᵀ; G_L -(S/Z)_L] [dx; dz_L] = [f; r_L].
void BlockKkt::solveLocal(const Block& block, const Eigen::VectorXd& f, const Eigen::VectorXd& r_strong, Eigen::VectorXd* dx,
                          Eigen::VectorXd* dz_strong) const {
  *dx = f;
  ldltSolveInPlace(block.ldlt, *dx);
  if (block.strong.empty()) return;
  dz_strong->resize(r_strong.size());
  dz_strong->noalias() = block.G_strong * *dx;
  *dz_strong -= r_strong;
  ldltSolveInPlace(block.strong_ldlt, *dz_strong);
  dx->noalias() -= block.U * *dz_strong;
}

// dz of the weak rows eliminated: r' = r_x + G_weakᵀ W r_weak. Per block the local system
// gives dx = t_b - M_b E_bᵀ dy with t_b its solution for (r'_b, r_L); the equalities then
// need S dy = E t - r_e. Finally dz_weak = W (G dx - r_weak).
void BlockKkt::condensedSolve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const {
  const auto r_i = rhs.tail(mi_);
  weak_weighted_ = (strong_weight_).select(0.0, weight_.cwiseProduct(r_i));
  reduced_ = rhs.head(n_);
  reduced_.noalias() += G_.transpose() * weak_weighted_;
  dx_.resize(n_);
  dz_.resize(mi_);
  auto solveBlocks = [&](const Eigen::VectorXd& right) {
    for (const Block& block : blocks_) {
      block.f.resize(static_cast<Eigen::Index>(block.variables.size()));
      for (std::size_t k = 0; k < block.variables.size(); ++k) block.f[static_cast<Eigen::Index>(k)] = right[block.variables[k]];
      block.r_strong.resize(static_cast<Eigen::Index>(block.strong.size()));
      for (std::size_t k = 0; k < block.strong.size(); ++k) {
        block.r_strong[static_cast<Eigen::Index>(k)] = r_i[block.inequality_rows[static_cast<std::size_t>(block.strong[k])]];
      }
      solveLocal(block, block.f, block.r_strong, &block.local_dx, &block.local_dz);
      for (std::size_t k = 0; k < block.variables.size(); ++k) dx_[block.variables[k]] = block.local_dx[static_cast<Eigen::Index>(k)];
      for (std::size_t k = 0; k < block.strong.size(); ++k) {
        dz_[block.inequality_rows[static_cast<std::size_t>(block.strong[k])]] = block.local_dz[static_cast<Eigen::Index>(k)];
      }
    }
  };
  dy_.setZero(me_);
  if (me_ > 0) {
    solveBlocks(reduced_);
    schur_rhs_.noalias() = E_ * dx_;
    schur_rhs_ -= rhs.segment(n_, me_);
    dy_ = schur_ldlt_.solve(schur_rhs_);
  }
  reduced_.noalias() -= E_.transpose() * dy_;
  solveBlocks(reduced_);
  // dz_weak = W (G dx - r_weak), the strong rows' dz kept from the local solves.
  G_dx_.noalias() = G_ * dx_;
  for (Eigen::Index i = 0; i < mi_; ++i) {
    if (!strong_weight_[i]) dz_[i] = weight_[i] * (G_dx_[i] - r_i[i]);
  }
  solution->resize(n_ + me_ + mi_);
  solution->head(n_) = dx_;
  solution->segment(n_, me_) = dy_;
  solution->tail(mi_) = dz_;
}

// rhs minus the unregularised matrix times the solution, and whether each part of it is
// within kResidualTarget (see residualWithinTarget); G_dx is G times the solution's dx,
// which the condensed solves have already formed.
bool BlockKkt::checkResidual(const Eigen::VectorXd& rhs, const Eigen::VectorXd& solution, const Eigen::VectorXd& G_dx,
                             Eigen::VectorXd* residual) const {
  if (!solution.allFinite()) return false;
  const auto dx = solution.head(n_);
  const auto dy = solution.segment(n_, me_);
  const auto dz = solution.tail(mi_);
  // Accumulated in place: this runs at least once per solve.
  *residual = rhs;
  auto r_x = residual->head(n_);
  auto r_e = residual->segment(n_, me_);
  auto r_i = residual->tail(mi_);
  r_x.noalias() -= P_ * dx;
  r_x.noalias() -= E_.transpose() * dy;
  r_x.noalias() -= G_.transpose() * dz;
  r_e.noalias() -= E_ * dx;
  r_i += s_over_z_.cwiseProduct(dz);
  r_i -= G_dx;
  return solveWithinTarget(rhs, solution, *residual, s_over_z_, n_, me_, norms_);
}

bool BlockKkt::solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const {
  condensedSolve(rhs, solution);
  // G dx is linear in the solution: refinement steps add their G dx to it.
  solution_G_dx_ = G_dx_;
  for (int refinement = 0; refinement < kMaxRefinements; ++refinement) {
    if (checkResidual(rhs, *solution, solution_G_dx_, &residual_)) return true;
    condensedSolve(residual_, &correction_);
    *solution += correction_;
    solution_G_dx_ += G_dx_;
  }
  return checkResidual(rhs, *solution, solution_G_dx_, &residual_);
}

}  // namespace quadtrack::planning::qp
