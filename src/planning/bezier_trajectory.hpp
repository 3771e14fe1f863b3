#pragma once
// A piecewise Bézier trajectory (paper eq. 9), stored as position control points per
// segment with the scale factor already applied: on segment j, starting at T_{j-1},
// f(T_{j-1} + τ·duration_j) = Σ_i p_ij b_n^i(τ), τ ∈ [0, 1].

#include <vector>

#include <Eigen/Core>

namespace quadtrack::planning {

/// One segment: its duration (s, > 0) and its n + 1 control points (m, one per column).
struct BezierSegment {
  double duration = 0.0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> control_points;
};

/// Piecewise Bézier curve of one degree, evaluable with any derivative at any time.
class BezierTrajectory {
 public:
  BezierTrajectory() = default;
  /// Segments back to back from start_time (s). All segments must share one degree and
  /// have positive durations; throws std::invalid_argument otherwise.
  BezierTrajectory(double start_time, std::vector<BezierSegment> segments);

  /// The derivative of this order (0 = position, 1 = velocity, ...) at time t; t is
  /// clamped to [startTime(), endTime()]. Zero for an empty trajectory.
  Eigen::Vector3d evaluate(double t, int derivative = 0) const;
  /// Control points of the derivative of this order on segment j, in m/s^order: the
  /// curve's hodograph, whose convex hull bounds the derivative (eq. 18).
  Eigen::Matrix<double, 3, Eigen::Dynamic> derivativeControlPoints(std::size_t segment, int derivative) const;

  bool empty() const { return segments_.empty(); }
  double startTime() const { return start_time_; }
  double endTime() const { return start_time_ + total_duration_; }
  double duration() const { return total_duration_; }
  /// Polynomial degree n (control points per segment minus one); -1 when empty.
  int degree() const;
  const std::vector<BezierSegment>& segments() const { return segments_; }

 private:
  double start_time_ = 0.0;
  double total_duration_ = 0.0;
  std::vector<BezierSegment> segments_;
  std::vector<double> segment_starts_;  // start time of each segment, relative to start_time_
};

}  // namespace quadtrack::planning
