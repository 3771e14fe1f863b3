#pragma once
// The inertial residual of eq. (6) as a Ceres cost with analytic Jacobians, whitened by the
// preintegration's covariance: ‖r‖²_Σ of eq. (5) becomes ‖S r‖² with SᵀS = Σ⁻¹.
// Parameter blocks: pose_i (7), speed_bias_i (9), pose_j (7), speed_bias_j (9), laid out as
// in pose_manifold.hpp.

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "vio/imu_preintegration.hpp"
#include "vio/pose_manifold.hpp"

namespace quadtrack::vio {

/// A NavState from a pose block and a speed-bias block.
NavState navStateFromBlocks(const double* pose, const double* speed_bias);
/// Writes a NavState into a pose block and a speed-bias block.
void navStateToBlocks(const NavState& state, double* pose, double* speed_bias);

/// The whitened eq. (6) between keyframes i and j. It keeps a pointer to `preintegration`,
/// which must outlive it, and whitens with its covariance at construction (the estimator
/// builds its factors anew after re-integrating).
class ImuFactor final : public ceres::SizedCostFunction<15, kPoseSize, kSpeedBiasSize, kPoseSize, kSpeedBiasSize> {
 public:
  ImuFactor(const ImuPreintegration* preintegration, const Eigen::Vector3d& g_world);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  /// The 15 × 6 / 15 × 9 Jacobians of the unwhitened residual with respect to the tangent
  /// perturbations (δp, δθ) of each pose and (δv, δb_g, δb_a) of each speed-bias block.
  struct TangentJacobians {
    Eigen::Matrix<double, 15, 6> pose_i, pose_j;
    Eigen::Matrix<double, 15, 9> speed_bias_i, speed_bias_j;
  };
  /// The unwhitened residual of eq. (6) and its tangent Jacobians at the given blocks.
  Vector15d residualAndJacobians(double const* const* parameters, TangentJacobians* jacobians) const;

  /// S with SᵀS = Σ⁻¹, from the preintegration's covariance at construction.
  const Matrix15d& sqrtInformation() const { return sqrt_information_; }

 private:
  const ImuPreintegration* preintegration_;
  Eigen::Vector3d g_world_;
  Matrix15d sqrt_information_;
};

}  // namespace quadtrack::vio
