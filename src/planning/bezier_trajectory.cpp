#include "planning/bezier_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planning/bernstein.hpp"

namespace quadtrack::planning {

BezierTrajectory::BezierTrajectory(double start_time, std::vector<BezierSegment> segments)
    : start_time_(start_time), segments_(std::move(segments)) {
  if (!std::isfinite(start_time)) throw std::invalid_argument("BezierTrajectory: start time must be finite");
  for (const BezierSegment& segment : segments_) {
    if (!std::isfinite(segment.duration) || segment.duration <= 0.0) {
      throw std::invalid_argument("BezierTrajectory: every segment needs a finite duration > 0");
    }
    if (segment.control_points.cols() != segments_.front().control_points.cols() || segment.control_points.cols() < 1 ||
        !segment.control_points.allFinite()) {
      throw std::invalid_argument("BezierTrajectory: segments need the same number (>= 1) of finite control points");
    }
    segment_starts_.push_back(total_duration_);
    total_duration_ += segment.duration;
  }
}

int BezierTrajectory::degree() const {
  return segments_.empty() ? -1 : static_cast<int>(segments_.front().control_points.cols()) - 1;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> BezierTrajectory::derivativeControlPoints(std::size_t segment,
                                                                                   int derivative) const {
  if (derivative < 0) throw std::invalid_argument("BezierTrajectory: derivative order must be >= 0");
  const BezierSegment& s = segments_.at(segment);
  const int n = degree();
  if (derivative > n) return Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 1);
  // Hodograph by repeated differences, p'_i = m (p_{i+1} - p_i) for degree m, and
  // d^r/dt^r = duration^-r d^r/dτ^r.
  Eigen::Matrix<double, 3, Eigen::Dynamic> points = s.control_points;
  for (int order = 0; order < derivative; ++order) {
    const Eigen::Index m = points.cols() - 1;
    points = ((static_cast<double>(m) / s.duration) * (points.rightCols(m) - points.leftCols(m))).eval();
  }
  return points;
}

Eigen::Vector3d BezierTrajectory::evaluate(double t, int derivative) const {
  if (derivative < 0) throw std::invalid_argument("BezierTrajectory: derivative order must be >= 0");
  if (segments_.empty()) return Eigen::Vector3d::Zero();
  const double local = std::clamp(t - start_time_, 0.0, total_duration_);
  // The last segment whose start is at or before `local`.
  const auto next = std::upper_bound(segment_starts_.begin(), segment_starts_.end(), local);
  const auto j = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (next - segment_starts_.begin()) - 1));
  const double tau = std::clamp((local - segment_starts_[j]) / segments_[j].duration, 0.0, 1.0);
  return deCasteljau(derivativeControlPoints(j, derivative), tau);
}

}  // namespace quadtrack::planning
