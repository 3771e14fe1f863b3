#include "planning/time_allocation.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::planning {

double trapezoidTime(double s, double total, double start_speed, const TimeAllocationOptions& options) {
  const double a = options.max_acceleration;
  const double v0 = std::clamp(start_speed, 0.0, options.max_speed);
  s = std::clamp(s, 0.0, total);
  // Peak speed: the cruise speed, or lower when the path is too short to reach it.
  const double peak = std::min(options.max_speed, std::sqrt((2.0 * a * total + v0 * v0) / 2.0));
  const double accelerate = (peak * peak - v0 * v0) / (2.0 * a);
  const double brake = peak * peak / (2.0 * a);
  const double cruise = std::max(0.0, total - accelerate - brake);
  const double t_accelerate = (peak - v0) / a;
  if (s <= accelerate) return (-v0 + std::sqrt(v0 * v0 + 2.0 * a * s)) / a;
  if (s <= accelerate + cruise) return t_accelerate + (s - accelerate) / peak;
  const double remaining = std::max(0.0, total - s);
  const double t_total = t_accelerate + cruise / peak + peak / a;
  return t_total - std::sqrt(2.0 * remaining / a);
}

std::vector<double> allocateSegmentTimes(const std::vector<Eigen::Vector3d>& waypoints, double start_speed,
                                         const TimeAllocationOptions& options) {
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < waypoints.size(); ++i) arc.push_back(arc.back() + (waypoints[i] - waypoints[i - 1]).norm());
  std::vector<double> durations;
  for (std::size_t i = 1; i < arc.size(); ++i) {
    const double duration = trapezoidTime(arc[i], arc.back(), start_speed, options) -
                            trapezoidTime(arc[i - 1], arc.back(), start_speed, options);
    durations.push_back(std::max(duration, options.min_duration));
  }
  return durations;
}

}  // namespace quadtrack::planning
