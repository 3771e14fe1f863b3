#pragma once
// The figures of a closed-loop run (design, "Run output"): tracking error, safety, limits,
// planning effort and target visibility, accumulated from the loop's samples and replans
// and written as summary.json.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// What the summary says about a run; every figure in SI units.
struct RunSummary {
  std::string scenario;
  std::uint64_t seed = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool interrupted = false;
  double tracking_error_mean = 0.0;  ///< ‖e_xy‖ over the control steps, m
  double tracking_error_rms = 0.0;
  double tracking_error_max = 0.0;
  int collisions = 0;                ///< control steps with the UAV sphere in an obstacle or out of bounds
  double min_clearance = 0.0;        ///< m
  double max_velocity_axis = 0.0;    ///< largest per-axis |v| of the UAV, m/s
  double max_acceleration_axis = 0.0;  ///< largest per-axis |a| of the UAV, m/s²
  double max_setpoint_velocity_axis = 0.0;  ///< of the planned trajectory flown, m/s
  double max_setpoint_acceleration_axis = 0.0;
  int replans = 0;
  int planning_failures = 0;         ///< replans that did not give a tracking trajectory
  double planning_time_p50_ms = 0.0;
  double planning_time_p99_ms = 0.0;
  double planning_time_max_ms = 0.0;
  double target_visible_fraction = 0.0;  ///< of the control steps whose last frame gave a measurement
  double target_estimate_error_rms = 0.0;  ///< EKF position against truth, m, over steps with an estimate
  std::map<std::string, int> events;   ///< count per event kind
  nlohmann::json options;  ///< the run's effective options (loop_options.hpp), null when not given

  /// The design's summary.json keys (nested objects for dotted names).
  nlohmann::json toJson() const;
};

/// Accumulates a RunSummary from the loop's output.
class RunMetrics : public LoopObserver {
 public:
  RunMetrics(std::string scenario, std::uint64_t seed) : scenario_(std::move(scenario)), seed_(seed) {}

  void onSample(const LoopSample& sample) override;
  void onEvent(const LoopEvent& event) override;
  void onReplan(const ReplanRecord& replan) override;

  /// The run's effective options, to be repeated in the summary.
  void setOptions(nlohmann::json options) { options_ = std::move(options); }

  /// The figures so far; the times are the caller's.
  RunSummary summary(double sim_time_s, double wall_time_s, bool interrupted) const;

 private:
  std::string scenario_;
  std::uint64_t seed_;
  long samples_ = 0;
  double error_sum_ = 0.0;
  double error_square_sum_ = 0.0;
  double error_max_ = 0.0;
  int collisions_ = 0;
  double min_clearance_ = INFINITY;
  double max_velocity_axis_ = 0.0;
  double max_acceleration_axis_ = 0.0;
  double max_setpoint_velocity_axis_ = 0.0;
  double max_setpoint_acceleration_axis_ = 0.0;
  long visible_ = 0;
  long estimates_ = 0;
  double estimate_square_sum_ = 0.0;
  std::vector<double> planning_times_ms_;
  int planning_failures_ = 0;
  std::map<std::string, int> events_;
  nlohmann::json options_;
};

/// The q-quantile (0..1) of the values by linear interpolation; 0 when empty.
double quantile(std::vector<double> values, double q);

}  // namespace quadtrack::system
