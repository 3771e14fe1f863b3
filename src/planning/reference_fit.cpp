#include "planning/reference_fit.hpp"

#include <algorithm>

#include "common/dense_solvers.hpp"
#include "planning/bernstein.hpp"

namespace quadtrack::planning {
namespace {

// values at time t, linear between the (increasing, non-empty) times, clamped at the ends.
template <typename Value>
Value interpolate(const std::vector<double>& times, const std::vector<Value>& values, double t) {
  if (t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  const auto next = std::upper_bound(times.begin(), times.end(), t);
  const auto i = static_cast<std::size_t>(next - times.begin());
  const double span = times[i] - times[i - 1];
  const double w = span > 0.0 ? (t - times[i - 1]) / span : 1.0;
  return (1.0 - w) * values[i - 1] + w * values[i];
}

}  // namespace

Eigen::Vector3d SampledPath::at(double t) const {
  if (times.empty()) return Eigen::Vector3d::Zero();
  return interpolate(times, positions, t);
}

double SampledPath::sigmaAt(double t) const {
  if (sigmas_m.empty() || sigmas_m.size() != times.size()) return 0.0;
  return interpolate(times, sigmas_m, t);
}

std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> fitReference(const SampledPath& path,
                                                                   const Eigen::Vector3d& offset, double start_time,
                                                                   const std::vector<double>& durations, int degree) {
  // Four samples per coefficient keep the fit well determined and close to the L2 fit.
  const int samples = 4 * (degree + 1);
  Eigen::MatrixXd basis(samples, degree + 1);
  for (int k = 0; k < samples; ++k) {
    basis.row(k) = bernsteinBasis(degree, static_cast<double>(k) / (samples - 1)).transpose();
  }
  // Every segment's samples in one right-hand side (3 columns a segment), one QR for all.
  Eigen::MatrixXd values(samples, 3 * static_cast<Eigen::Index>(durations.size()));
  double segment_start = start_time;
  for (std::size_t segment = 0; segment < durations.size(); ++segment) {
    const double duration = durations[segment];
    for (int k = 0; k < samples; ++k) {
      const double t = segment_start + duration * static_cast<double>(k) / (samples - 1);
      values.block<1, 3>(k, 3 * static_cast<Eigen::Index>(segment)) = (path.at(t) + offset).transpose();
    }
    segment_start += duration;
  }
  const Eigen::MatrixXd coefficients = common::solveLeastSquares(basis, values);
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> reference;
  for (std::size_t segment = 0; segment < durations.size(); ++segment) {
    reference.emplace_back(coefficients.middleCols<3>(3 * static_cast<Eigen::Index>(segment)).transpose());
  }
  return reference;
}

}  // namespace quadtrack::planning
