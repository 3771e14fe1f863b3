#pragma once
// The target reference of the tracking term (paper, after eq. 10): the predicted target
// path plus the desired offset, fitted with Bernstein polynomials on the same segment
// times as the trajectory, f_T = c_0ᵀ b(t), by least squares per segment.

#include <vector>

#include <Eigen/Core>

namespace quadtrack::planning {

/// A sampled path: increasing times (s) and positions (m, world), linearly interpolated.
struct SampledPath {
  std::vector<double> times;
  std::vector<Eigen::Vector3d> positions;
  /// Per sample (or empty when unknown): the position's standard deviation along its most
  /// uncertain horizontal direction, m, e.g. from a prediction's covariance.
  std::vector<double> sigmas_m = {};

  /// Position at time t, clamped to the first and last samples; zero when empty.
  Eigen::Vector3d at(double t) const;
  /// The standard deviation at time t, interpolated and clamped as at(); 0 without sigmas.
  double sigmaAt(double t) const;
};

/// Control points (3 × (degree + 1)) per segment of the least-squares Bernstein fit of
/// path + offset over [start_time, start_time + Σ durations].
std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> fitReference(const SampledPath& path,
                                                                   const Eigen::Vector3d& offset, double start_time,
                                                                   const std::vector<double>& durations, int degree);

}  // namespace quadtrack::planning
