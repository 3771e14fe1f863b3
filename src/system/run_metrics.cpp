#include "system/run_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "common/version.hpp"

namespace quadtrack::system {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double position = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - static_cast<double>(below)) * (values[above] - values[below]);
}

void RunMetrics::onSample(const LoopSample& sample) {
  ++samples_;
  error_sum_ += sample.tracking_error_xy_m;
  error_square_sum_ += sample.tracking_error_xy_m * sample.tracking_error_xy_m;
  error_max_ = std::max(error_max_, sample.tracking_error_xy_m);
  if (sample.collision) ++collisions_;
  min_clearance_ = std::min(min_clearance_, sample.clearance_m);
  max_velocity_axis_ = std::max(max_velocity_axis_, sample.uav_truth.v_world.cwiseAbs().maxCoeff());
  max_acceleration_axis_ = std::max(max_acceleration_axis_, sample.a_world_truth.cwiseAbs().maxCoeff());
  max_setpoint_velocity_axis_ = std::max(max_setpoint_velocity_axis_, sample.setpoint.v_world.cwiseAbs().maxCoeff());
  max_setpoint_acceleration_axis_ =
      std::max(max_setpoint_acceleration_axis_, sample.setpoint.a_world.cwiseAbs().maxCoeff());
  if (sample.target_visible) ++visible_;
  if (sample.target_estimate) {
    ++estimates_;
    estimate_square_sum_ += (sample.target_estimate->head<2>() - sample.target_truth_xy).squaredNorm();
  }
}

void RunMetrics::onEvent(const LoopEvent& event) { ++events_[event.kind]; }

void RunMetrics::onReplan(const ReplanRecord& replan) {
  planning_times_ms_.push_back(replan.result.timing_ms.total);
  if (!replan.result.ok()) ++planning_failures_;
}

RunSummary RunMetrics::summary(double sim_time_s, double wall_time_s, bool interrupted) const {
  RunSummary s;
  s.scenario = scenario_;
  s.seed = seed_;
  s.sim_time_s = sim_time_s;
  s.wall_time_s = wall_time_s;
  s.interrupted = interrupted;
  const double n = std::max<double>(1.0, static_cast<double>(samples_));
  s.tracking_error_mean = error_sum_ / n;
  s.tracking_error_rms = std::sqrt(error_square_sum_ / n);
  s.tracking_error_max = error_max_;
  s.collisions = collisions_;
  s.min_clearance = samples_ > 0 ? min_clearance_ : 0.0;
  s.max_velocity_axis = max_velocity_axis_;
  s.max_acceleration_axis = max_acceleration_axis_;
  s.max_setpoint_velocity_axis = max_setpoint_velocity_axis_;
  s.max_setpoint_acceleration_axis = max_setpoint_acceleration_axis_;
  s.replans = static_cast<int>(planning_times_ms_.size());
  s.planning_failures = planning_failures_;
  s.planning_time_p50_ms = quantile(planning_times_ms_, 0.5);
  s.planning_time_p99_ms = quantile(planning_times_ms_, 0.99);
  s.planning_time_max_ms = quantile(planning_times_ms_, 1.0);
  s.target_visible_fraction = static_cast<double>(visible_) / n;
  s.target_estimate_error_rms =
      estimates_ > 0 ? std::sqrt(estimate_square_sum_ / static_cast<double>(estimates_)) : 0.0;
  s.events = events_;
  s.options = options_;
  return s;
}

nlohmann::json RunSummary::toJson() const {
  nlohmann::json j;
  j["scenario"] = scenario;
  j["seed"] = seed;
  j["quadtrack_version"] = common::kVersion;
  j["sim_time_s"] = sim_time_s;
  j["wall_time_s"] = wall_time_s;
  j["real_time_factor"] = wall_time_s > 0.0 ? sim_time_s / wall_time_s : 0.0;
  j["interrupted"] = interrupted;
  j["tracking_error_xy"] = {{"mean", tracking_error_mean}, {"rms", tracking_error_rms}, {"max", tracking_error_max}};
  j["collisions"] = collisions;
  j["min_clearance"] = min_clearance;
  j["max_velocity_axis"] = max_velocity_axis;
  j["max_acceleration_axis"] = max_acceleration_axis;
  j["setpoint"] = {{"max_velocity_axis", max_setpoint_velocity_axis},
                   {"max_acceleration_axis", max_setpoint_acceleration_axis}};
  j["planning"] = {{"replans", replans},
                   {"failures", planning_failures},
                   {"time_ms", {{"p50", planning_time_p50_ms}, {"p99", planning_time_p99_ms}, {"max", planning_time_max_ms}}}};
  j["target"] = {{"visible_fraction", target_visible_fraction}, {"estimate_error_xy", {{"rms", target_estimate_error_rms}}}};
  j["events"] = events;
  if (!options.is_null()) j["options"] = options;
  return j;
}

}  // namespace quadtrack::system
