#include "system/target_path.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::system {

planning::SampledPath scenarioTargetPath(const scenario::Scenario& scenario, double step) {
  const double z = scenario.world.bounds.min.z() + scenario.target.height;
  const std::vector<Eigen::Vector2d>& waypoints = scenario.target.waypoints;
  const double speed = scenario.target.speed;
  planning::SampledPath path;
  path.times.push_back(0.0);
  path.positions.emplace_back(waypoints.front().x(), waypoints.front().y(), z);
  if (speed <= 0.0) return path;
  double t = 0.0;
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    const Eigen::Vector2d leg = waypoints[i] - waypoints[i - 1];
    const int steps = std::max(1, static_cast<int>(std::ceil(leg.norm() / (speed * step))));
    for (int k = 1; k <= steps; ++k) {
      const Eigen::Vector2d p = waypoints[i - 1] + leg * (static_cast<double>(k) / steps);
      t += leg.norm() / steps / speed;
      path.times.push_back(t);
      path.positions.emplace_back(p.x(), p.y(), z);
    }
  }
  return path;
}

}  // namespace quadtrack::system
