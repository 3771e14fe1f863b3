#include "vio/marginalization.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Geometry>

#include "common/dense_solvers.hpp"
#include "common/rotation.hpp"
#include "common/validation.hpp"
#include "vio/pose_manifold.hpp"

namespace quadtrack::vio {

namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Eigenvalues below this (relative to the largest) are treated as unobservable directions.
constexpr double kRelativeEigenvalueFloor = 1e-12;

// x ⊖ x₀ for one block, and its derivative with respect to a right perturbation of x.
Eigen::VectorXd blockDifference(const MarginalizationPrior::Block& block, const double* x,
                                Eigen::MatrixXd* d_difference) {
  const Eigen::Map<const Eigen::VectorXd> value(x, block.ambient_size);
  if (!block.is_pose) {
    if (d_difference != nullptr) *d_difference = Eigen::MatrixXd::Identity(block.tangent_size, block.tangent_size);
    return value - block.linearisation_point;
  }
  const Eigen::Quaterniond q0(block.linearisation_point.data() + 3);
  const Eigen::Vector3d dtheta = common::logQuaternion(q0.conjugate() * poseRotation(x));
  Eigen::VectorXd difference(kPoseTangentSize);
  difference << value.head<3>() - block.linearisation_point.head<3>(), dtheta;
  if (d_difference != nullptr) {
    *d_difference = Eigen::MatrixXd::Identity(kPoseTangentSize, kPoseTangentSize);
    d_difference->bottomRightCorner<3, 3>() = common::rightJacobianInverseSO3(dtheta);
  }
  return difference;
}

struct LinearisedTerm {
  Eigen::VectorXd residual;
  std::vector<Eigen::MatrixXd> tangent_jacobians;  // per block
};

// Evaluates one term with tangent Jacobians, robustified to first order (√ρ' scaling).
bool linearise(const MarginalizationTerm& term, const std::set<const double*>& pose_blocks, LinearisedTerm* out) {
  const int num_residuals = term.cost->num_residuals();
  const std::vector<int32_t>& sizes = term.cost->parameter_block_sizes();
  out->residual.resize(num_residuals);
  std::vector<RowMajorMatrix> ambient(sizes.size());
  std::vector<double*> jacobian_pointers(sizes.size());
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    ambient[k].resize(num_residuals, sizes[k]);
    jacobian_pointers[k] = ambient[k].data();
  }
  if (!term.cost->Evaluate(term.blocks.data(), out->residual.data(), jacobian_pointers.data())) return false;
  double scale = 1.0;
  if (term.loss != nullptr) {
    double rho[3];
    term.loss->Evaluate(out->residual.squaredNorm(), rho);
    scale = std::sqrt(std::max(rho[1], 0.0));
  }
  out->residual *= scale;
  out->tangent_jacobians.resize(sizes.size());
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const bool is_pose = pose_blocks.count(term.blocks[k]) > 0;
    out->tangent_jacobians[k] = scale * (is_pose ? Eigen::MatrixXd(ambient[k] * posePlusJacobian(term.blocks[k]))
                                                 : Eigen::MatrixXd(ambient[k]));
  }
  return out->residual.allFinite() && std::all_of(out->tangent_jacobians.begin(), out->tangent_jacobians.end(),
                                                  [](const Eigen::MatrixXd& J) { return J.allFinite(); });
}

// A⁺ of a symmetric positive semi-definite matrix, dropping directions below the floor.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A) {
  if (A.rows() == 0) return A;
  const common::SymmetricEigen eigen = common::symmetricEigen(A);
  const double floor = kRelativeEigenvalueFloor * std::max(eigen.values.maxCoeff(), 1e-300);
  const Eigen::VectorXd inverse =
      eigen.values.unaryExpr([floor](double value) { return value > floor ? 1.0 / value : 0.0; });
  return eigen.vectors * inverse.asDiagonal() * eigen.vectors.transpose();
}

}  // namespace

std::unique_ptr<MarginalizationPrior> MarginalizationPrior::build(const std::vector<MarginalizationTerm>& terms,
                                                                  const std::set<const double*>& marginalised,
                                                                  const std::set<const double*>& pose_blocks,
                                                                  std::string* error) {
  // Index every block: marginalised ones first, then the kept ones, in order of appearance.
  struct Slot {
    int offset = 0;
    int tangent_size = 0;
  };
  std::map<const double*, Slot> slots;
  std::vector<Block> kept;
  int marginalised_size = 0;
  int kept_size = 0;
  for (const bool want_marginalised : {true, false}) {
    for (const MarginalizationTerm& term : terms) {
      for (std::size_t k = 0; k < term.blocks.size(); ++k) {
        double* address = term.blocks[k];
        if ((marginalised.count(address) > 0) != want_marginalised || slots.count(address) > 0) continue;
        const int ambient_size = term.cost->parameter_block_sizes()[k];
        const bool is_pose = pose_blocks.count(address) > 0;
        const int tangent_size = is_pose ? kPoseTangentSize : ambient_size;
        // The marginalised pass runs first, so marginalised_size is final for kept blocks.
        slots[address] = Slot{want_marginalised ? marginalised_size : marginalised_size + kept_size, tangent_size};
        if (want_marginalised) {
          marginalised_size += tangent_size;
          continue;
        }
        kept_size += tangent_size;
        kept.push_back(Block{address, ambient_size, tangent_size, is_pose,
                             Eigen::Map<const Eigen::VectorXd>(address, ambient_size)});
      }
    }
  }
  if (kept_size == 0) {
    common::reportInvalid(error, "marginalization keeps no parameter block");
    return nullptr;
  }

  const int total = marginalised_size + kept_size;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(total, total);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(total);
  for (const MarginalizationTerm& term : terms) {
    LinearisedTerm linearised;
    if (!linearise(term, pose_blocks, &linearised)) {
      common::reportInvalid(error, "a marginalised residual did not evaluate to finite values");
      return nullptr;
    }
    for (std::size_t a = 0; a < term.blocks.size(); ++a) {
      const Slot& slot_a = slots.at(term.blocks[a]);
      const Eigen::MatrixXd& J_a = linearised.tangent_jacobians[a];
      b.segment(slot_a.offset, slot_a.tangent_size) += J_a.transpose() * linearised.residual;
      for (std::size_t c = 0; c < term.blocks.size(); ++c) {
        const Slot& slot_c = slots.at(term.blocks[c]);
        H.block(slot_a.offset, slot_c.offset, slot_a.tangent_size, slot_c.tangent_size) +=
            J_a.transpose() * linearised.tangent_jacobians[c];
      }
    }
  }

  const int m = marginalised_size;
  const Eigen::MatrixXd H_mm_inverse = pseudoInverse(H.topLeftCorner(m, m));
  const Eigen::MatrixXd H_rm = H.bottomLeftCorner(kept_size, m);
  const Eigen::MatrixXd H_prior = H.bottomRightCorner(kept_size, kept_size) - H_rm * H_mm_inverse * H_rm.transpose();
  const Eigen::VectorXd b_prior = b.tail(kept_size) - H_rm * H_mm_inverse * b.head(m);

  // H* = V S Vᵀ  →  J_p = √S Vᵀ, r_p = √S⁻¹ Vᵀ b*, over the observable directions.
  const common::SymmetricEigen eigen = common::symmetricEigen(H_prior);
  const double floor = kRelativeEigenvalueFloor * std::max(eigen.values.maxCoeff(), 1e-300);
  std::vector<int> observable;
  for (int k = 0; k < kept_size; ++k) {
    if (eigen.values[k] > floor) observable.push_back(k);
  }
  if (observable.empty()) {
    common::reportInvalid(error, "marginalization left no observable direction");
    return nullptr;
  }
  auto prior = std::unique_ptr<MarginalizationPrior>(new MarginalizationPrior());
  prior->blocks_ = std::move(kept);
  const int rank = static_cast<int>(observable.size());
  prior->jacobian_.resize(rank, kept_size);
  prior->residual_.resize(rank);
  for (int row = 0; row < rank; ++row) {
    const int k = observable[row];
    const double sqrt_eigenvalue = std::sqrt(eigen.values[k]);
    prior->jacobian_.row(row) = sqrt_eigenvalue * eigen.vectors.col(k).transpose();
    prior->residual_[row] = eigen.vectors.col(k).dot(b_prior) / sqrt_eigenvalue;
  }
  return prior;
}

std::vector<double*> MarginalizationPrior::addresses() const {
  std::vector<double*> addresses;
  for (const Block& block : blocks_) addresses.push_back(block.address);
  return addresses;
}

MarginalizationFactor::MarginalizationFactor(std::shared_ptr<const MarginalizationPrior> prior)
    : prior_(std::move(prior)) {
  set_num_residuals(static_cast<int>(prior_->residual().size()));
  for (const MarginalizationPrior::Block& block : prior_->blocks()) {
    mutable_parameter_block_sizes()->push_back(block.ambient_size);
  }
}

bool MarginalizationFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const auto& blocks = prior_->blocks();
  const Eigen::MatrixXd& J_p = prior_->jacobian();
  Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
  r = prior_->residual();
  int offset = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const MarginalizationPrior::Block& block = blocks[k];
    Eigen::MatrixXd d_difference;
    const Eigen::VectorXd difference = blockDifference(block, parameters[k], &d_difference);
    const auto J_block = J_p.middleCols(offset, block.tangent_size);
    r += J_block * difference;
    if (jacobians != nullptr && jacobians[k] != nullptr) {
      Eigen::Map<RowMajorMatrix> ambient(jacobians[k], num_residuals(), block.ambient_size);
      ambient = block.is_pose ? Eigen::MatrixXd(J_block * d_difference * posePlusJacobianPseudoInverse(parameters[k]))
                              : Eigen::MatrixXd(J_block * d_difference);
    }
    offset += block.tangent_size;
  }
  return true;
}

}  // namespace quadtrack::vio
