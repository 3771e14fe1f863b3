#include "planning/time_allocation.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::planning {
namespace {

// Time to cover s from speed v0 at constant acceleration a (negative: braking), for an s
// the motion reaches before it would stop.
double constantAccelerationTime(double s, double v0, double a) {
  return (-v0 + std::sqrt(std::max(0.0, v0 * v0 + 2.0 * a * s))) / a;
}

}  // namespace

double trapezoidTime(double s, double total, double start_speed, double end_speed, const TimeAllocationOptions& options) {
  const double a = options.max_acceleration;
  const double v0 = std::clamp(start_speed, 0.0, options.max_speed);
  const double v1 = std::clamp(end_speed, 0.0, options.max_speed);
  s = std::clamp(s, 0.0, total);
  // Too short to reach the end speed: brake or accelerate all the way.
  const double speed_change_distance = std::abs(v0 * v0 - v1 * v1) / (2.0 * a);
  if (speed_change_distance >= total) return constantAccelerationTime(s, v0, v0 > v1 ? -a : a);
  // Peak speed: the cruise speed, or lower when the path is too short to reach it.
  const double peak = std::min(options.max_speed, std::sqrt(a * total + 0.5 * (v0 * v0 + v1 * v1)));
  const double accelerate = (peak * peak - v0 * v0) / (2.0 * a);
  const double brake = (peak * peak - v1 * v1) / (2.0 * a);
  const double cruise = std::max(0.0, total - accelerate - brake);
  const double t_accelerate = (peak - v0) / a;
  if (s <= accelerate) return constantAccelerationTime(s, v0, a);
  if (s <= accelerate + cruise) return t_accelerate + (s - accelerate) / peak;
  // Braking: at distance r before the end the speed is sqrt(v1² + 2 a r).
  const double remaining = std::max(0.0, total - s);
  const double t_total = t_accelerate + cruise / peak + (peak - v1) / a;
  return t_total - (std::sqrt(v1 * v1 + 2.0 * a * remaining) - v1) / a;
}

std::vector<double> allocateSegmentTimes(const std::vector<Eigen::Vector3d>& waypoints, double start_speed,
                                         double end_speed, const TimeAllocationOptions& options) {
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < waypoints.size(); ++i) arc.push_back(arc.back() + (waypoints[i] - waypoints[i - 1]).norm());
  std::vector<double> durations;
  for (std::size_t i = 1; i < arc.size(); ++i) {
    const double duration = trapezoidTime(arc[i], arc.back(), start_speed, end_speed, options) -
                            trapezoidTime(arc[i - 1], arc.back(), start_speed, end_speed, options);
    durations.push_back(std::max(duration, options.min_duration));
  }
  return durations;
}

}  // namespace quadtrack::planning
