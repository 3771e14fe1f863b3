#include "scenario/scenario_writer.hpp"

#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace quadtrack::scenario {

namespace {

// fmt's "{}" is the shortest decimal that reads back to the same double.
std::string number(double value) { return fmt::format("{}", value); }

std::string vector3(const Eigen::Vector3d& v) {
  return fmt::format("[{}, {}, {}]", number(v.x()), number(v.y()), number(v.z()));
}

std::string boxOf(const common::AxisBox& box) {
  return fmt::format("{{min: {}, max: {}}}", vector3(box.min), vector3(box.max));
}

std::string windowsOf(const std::vector<TimeWindow>& windows) {
  std::vector<std::string> items;
  for (const TimeWindow& w : windows) items.push_back(fmt::format("[{}, {}]", number(w.start_s), number(w.end_s)));
  return fmt::format("[{}]", fmt::join(items, ", "));
}

void writeComment(std::ostringstream& out, const std::string& comment) {
  if (comment.empty()) return;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << (line.empty() ? "#" : "# " + line) << '\n';
}

}  // namespace

std::string formatFaultsYaml(const FaultSpec& f) {
  std::vector<std::string> resets;
  for (const double t_s : f.vio.resets) resets.push_back(number(t_s));
  std::ostringstream out;
  out << "faults:\n";
  out << fmt::format("  camera: {{drop_probability: {}, blackouts: {}}}\n", number(f.camera.drop_probability),
                     windowsOf(f.camera.blackouts));
  out << fmt::format("  imu: {{gaps: {}, outlier_probability: {}}}\n", windowsOf(f.imu.gaps),
                     number(f.imu.outlier_probability));
  out << fmt::format("  tag: {{false_detection_rate: {}, occlusions: {}}}\n", number(f.tag.false_detection_rate),
                     windowsOf(f.tag.occlusions));
  out << fmt::format("  vio: {{resets: [{}]}}\n", fmt::join(resets, ", "));
  out << fmt::format("  clock: {{jitter_ms: {}}}\n", number(f.clock.jitter_ms));
  return out.str();
}

std::string formatScenarioYaml(const Scenario& s, const std::string& comment) {
  if (s.world.pointcloud_path) throw std::invalid_argument("formatScenarioYaml: a point-cloud map is not written");
  if (!(s.loop == LoopSpec{}) || !(s.simulation == SimulationSpec{}) || s.faults.any()) {
    throw std::invalid_argument("formatScenarioYaml: the loop, simulation and faults sections are not written");
  }
  std::ostringstream out;
  writeComment(out, comment);
  out << "version: 1\n";
  out << "name: " << s.name << '\n';
  out << "duration: " << number(s.duration) << '\n';
  out << "seed: " << s.seed << '\n';
  out << "world:\n";
  out << "  bounds: " << boxOf(s.world.bounds) << '\n';
  out << "  resolution: " << number(s.world.resolution) << '\n';
  out << "  obstacles:" << (s.world.obstacles.empty() ? " []" : "") << '\n';
  for (const common::AxisBox& box : s.world.obstacles) out << "    - " << boxOf(box) << '\n';
  out << "uav:\n";
  out << "  start: {position: " << vector3(s.uav.start_position) << ", yaw: " << number(s.uav.start_yaw) << "}\n";
  out << "  radius: " << number(s.uav.radius) << '\n';
  out << "  limits: {velocity: " << number(s.uav.max_velocity)
      << ", acceleration: " << number(s.uav.max_acceleration) << "}\n";
  out << "target:\n";
  out << "  tag: {family: " << s.target.tag.family << ", id: " << s.target.tag.id
      << ", size: " << number(s.target.tag.size) << "}\n";
  out << "  height: " << number(s.target.height) << '\n';
  out << "  path:\n";
  out << "    speed: " << number(s.target.speed) << '\n';
  if (s.target.max_turn_rate) out << "    max_turn_rate: " << number(*s.target.max_turn_rate) << '\n';
  if (s.target.max_acceleration) out << "    max_acceleration: " << number(*s.target.max_acceleration) << '\n';
  out << "    waypoints:\n";
  for (const Eigen::Vector2d& p : s.target.waypoints) out << "      - [" << number(p.x()) << ", " << number(p.y()) << "]\n";
  if (!(s.planner == PlannerSpec{})) out << "planner:\n";
  if (s.planner.horizon) out << "  horizon: " << number(*s.planner.horizon) << '\n';
  if (s.planner.min_horizon) out << "  min_horizon: " << number(*s.planner.min_horizon) << '\n';
  if (s.planner.max_heading_change) out << "  max_heading_change: " << number(*s.planner.max_heading_change) << '\n';
  if (s.planner.view_fraction) out << "  view_fraction: " << number(*s.planner.view_fraction) << '\n';
  if (s.planner.lost_horizon) out << "  lost_horizon: " << number(*s.planner.lost_horizon) << '\n';
  out << "tracking:\n";
  out << "  offset: " << vector3(s.tracking.offset) << '\n';
  out << "  weights: {tracking: " << number(s.tracking.weight_tracking)
      << ", length: " << number(s.tracking.weight_length) << "}\n";
  return out.str();
}

}  // namespace quadtrack::scenario
