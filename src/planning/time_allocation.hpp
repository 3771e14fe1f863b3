#pragma once
// Segment durations for the Bézier QP from the corridor geometry and the limits: the
// waypoints (start, one point in each overlap of consecutive cubes, goal) are timed along a
// trapezoidal speed profile (accelerate from the start speed, cruise, slow to the end speed:
// rest for a stop, the target's speed for a tracking trajectory).

#include <vector>

#include <Eigen/Core>

namespace quadtrack::planning {

/// Options of the time allocation.
struct TimeAllocationOptions {
  double max_speed = 2.0;          ///< m/s along the path
  double max_acceleration = 3.0;   ///< m/s² along the path
  double min_duration = 0.05;      ///< s; no segment is shorter
};

/// Time (s) the fastest trapezoidal profile takes to cover arc length s of a path of length
/// total, from start_speed to end_speed (both clamped to [0, max_speed]). When the path is
/// too short to change the speed that much, the profile accelerates or brakes throughout.
double trapezoidTime(double s, double total, double start_speed, double end_speed, const TimeAllocationOptions& options);

/// Durations of the segments between consecutive waypoints (at least two waypoints), on the
/// profile from start_speed to end_speed.
std::vector<double> allocateSegmentTimes(const std::vector<Eigen::Vector3d>& waypoints, double start_speed,
                                         double end_speed, const TimeAllocationOptions& options);

}  // namespace quadtrack::planning
