#include "planning/trajectory_metrics.hpp"

#include <cmath>
#include <stdexcept>

#include "planning/bernstein.hpp"

namespace quadtrack::planning {

double arcLength(const BezierTrajectory& trajectory, int intervals_per_segment) {
  if (intervals_per_segment < 2 || intervals_per_segment % 2 != 0) {
    throw std::invalid_argument("arcLength: intervals_per_segment must be even and >= 2");
  }
  double length = 0.0;
  for (std::size_t j = 0; j < trajectory.segments().size(); ++j) {
    // Each segment on its own hodograph: the speed may jump at a joint (in a trajectory not
    // made by the QP). Simpson weights 1, 4, 2, 4, ..., 4, 1 times h / 3.
    const Eigen::Matrix<double, 3, Eigen::Dynamic> velocity = trajectory.derivativeControlPoints(j, 1);
    double sum = 0.0;
    for (int k = 0; k <= intervals_per_segment; ++k) {
      const double weight = (k == 0 || k == intervals_per_segment) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
      sum += weight * deCasteljau(velocity, static_cast<double>(k) / intervals_per_segment).norm();
    }
    length += sum * trajectory.segments()[j].duration / intervals_per_segment / 3.0;
  }
  return length;
}

double meanDistanceToTarget(const BezierTrajectory& trajectory, const SampledPath& target,
                            const Eigen::Vector3d& offset, double step) {
  if (!(step > 0.0)) throw std::invalid_argument("meanDistanceToTarget: step must be > 0");
  if (trajectory.empty()) return 0.0;
  const auto intervals = static_cast<int>(std::ceil(trajectory.duration() / step));
  double sum = 0.0;
  for (int k = 0; k <= intervals; ++k) {
    const double t = trajectory.startTime() + trajectory.duration() * k / intervals;
    sum += (trajectory.evaluate(t) - (target.at(t) + offset)).norm();
  }
  return sum / (intervals + 1);
}

}  // namespace quadtrack::planning
