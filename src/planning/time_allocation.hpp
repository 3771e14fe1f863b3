#pragma once
// Segment durations for the Bézier QP from the corridor geometry and the limits: the
// waypoints (start, one point in each overlap of consecutive cubes, goal) are timed along a
// trapezoidal speed profile (accelerate from the start speed, cruise, brake to rest).

#include <vector>

#include <Eigen/Core>

namespace quadtrack::planning {

/// Options of the time allocation.
struct TimeAllocationOptions {
  double max_speed = 2.0;          ///< m/s along the path
  double max_acceleration = 3.0;   ///< m/s² along the path
  double min_duration = 0.05;      ///< s; no segment is shorter
};

/// Time (s) a trapezoidal profile takes to cover arc length s of a path of length total,
/// starting at speed start_speed and ending at rest.
double trapezoidTime(double s, double total, double start_speed, const TimeAllocationOptions& options);

/// Durations of the segments between consecutive waypoints (at least two waypoints).
std::vector<double> allocateSegmentTimes(const std::vector<Eigen::Vector3d>& waypoints, double start_speed,
                                         const TimeAllocationOptions& options);

}  // namespace quadtrack::planning
