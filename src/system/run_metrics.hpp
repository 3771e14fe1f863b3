#pragma once
// The figures of a closed-loop run (design, "Run output"): tracking error, safety, limits,
// planning effort and target visibility, accumulated from the loop's samples and replans
// and written as summary.json.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/decimating_series.hpp"
#include "system/tracking_loop.hpp"
#include "vio/trajectory_file.hpp"

namespace quadtrack::system {

/// How well the VIO did as the loop's odometry (summary.json `vio`).
struct VioSummary {
  /// posyaw-aligned, over the control steps it tracked (as `quadtrack eval`), m; past
  /// RunMetrics::kMaxOdometryPoses tracked steps (5.5 min) over a uniform subsample of them,
  /// as is the rotation error
  double ate_rmse = 0.0;
  double ate_percent_of_path = 0.0;
  double path_length = 0.0;       ///< of the true trajectory over those steps, m
  double rotation_rmse_deg = 0.0;
  double position_error_rmse = 0.0;  ///< unaligned: what the loop flew on, over every step, m
  double final_drift = 0.0;       ///< unaligned position error at the last step, m
  int frames = 0;                 ///< stereo pairs whose estimates reached the loop
  int resets = 0;
  int restarts = 0;               ///< restarts from nothing (injected faults)
  int imu_spikes_rejected = 0;    ///< IMU readings dropped by the spike filter
  double tracking_fraction = 0.0;  ///< of the control steps flown on a tracking estimate
  double time_p50_ms = 0.0;        ///< front plus back end per pair (a subsample's past VioReport::kMaxTimingSamples)
  double time_p99_ms = 0.0;
  double front_end_mean_ms = 0.0;
  double back_end_mean_ms = 0.0;
  double time_offset = 0.0;        ///< s the VIO took the image stamps to be late, at the end (told + estimated)
};

/// How the loop came back from one fault window (a camera blackout, an IMU gap, a tag
/// occlusion) or VIO reset (a window of no length).
struct FaultRecovery {
  std::string kind;  ///< "camera_blackout", "imu_gap", "tag_occlusion", "vio_reset"
  double start_s = 0.0;
  double end_s = 0.0;
  /// s from the window's end to the first control step on which the target was seen (an
  /// accepted measurement) while the odometry tracked; unset when that never came.
  std::optional<double> recovery_s;
};

/// What the injected faults did, and the loop's recoveries (summary.json `faults`).
struct FaultSummary {
  FaultCounts counts;
  std::vector<FaultRecovery> windows;  ///< in time order; those that ended within the run
  /// The longest recovery, s (0 without windows), and how many windows never recovered.
  double recovery_max_s = 0.0;
  int unrecovered = 0;
};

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
  int nonfinite_setpoints = 0;       ///< control steps whose reference or estimate was not finite
  double min_clearance = 0.0;        ///< m
  double max_velocity_axis = 0.0;    ///< largest per-axis |v| of the UAV, m/s
  double max_acceleration_axis = 0.0;  ///< largest per-axis |a| of the UAV, m/s²
  double max_setpoint_velocity_axis = 0.0;  ///< of the planned trajectory flown, m/s
  double max_setpoint_acceleration_axis = 0.0;
  int replans = 0;
  int planning_failures = 0;         ///< replans that did not give a tracking trajectory
  double planning_time_p50_ms = 0.0;  ///< p50 and p99 over a subsample past RunMetrics::kMaxPlanningTimes replans
  double planning_time_p99_ms = 0.0;
  double planning_time_max_ms = 0.0;
  double target_visible_fraction = 0.0;  ///< of the control steps whose last frame gave a measurement
  /// The longest time without a measurement, s: from the first control step of a stretch
  /// without one to the next step with one (or to the end of the run).
  double target_longest_unseen_s = 0.0;
  double target_estimate_error_rms = 0.0;  ///< EKF position against truth, m, over steps with an estimate
  std::optional<VioSummary> vio;       ///< when the VIO was the odometry
  std::optional<FaultSummary> faults;  ///< when the scenario injected faults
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
  /// What the VIO did (from the loop's outcome), for the `vio` figures.
  void setVioReport(VioReport report) { vio_report_ = std::move(report); }
  /// The run's faults: their windows are watched for the loop's recovery from now on.
  void setFaults(const scenario::FaultSpec& spec);
  /// What the faults did (from the loop's outcome), for the `faults` counts.
  void setFaultCounts(const FaultCounts& counts) { fault_counts_ = counts; }

  /// The figures so far; the times are the caller's.
  RunSummary summary(double sim_time_s, double wall_time_s, bool interrupted) const;

  /// How many tracked control steps' poses are held for the aligned ATE: at most
  /// kMaxOdometryPoses, whatever the run's length.
  std::size_t odometryPosesHeld() const { return tracked_odometry_.values().size(); }

  static constexpr std::size_t kMaxOdometryPoses = 1 << 15;  ///< 5.5 min of control steps at 100 Hz
  static constexpr std::size_t kMaxPlanningTimes = 1 << 14;  ///< 27 min of replans at 10 Hz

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
  std::optional<double> unseen_since_s_;  ///< the first step of the current stretch without a measurement
  double longest_unseen_s_ = 0.0;          ///< of the stretches that ended
  long estimates_ = 0;
  double estimate_square_sum_ = 0.0;
  // Every replan's time up to the capacity, then a uniform subsample (quantiles estimated
  // from it past 27 min at 10 Hz); the count and the largest are exact.
  common::DecimatingSeries<double> planning_times_ms_{kMaxPlanningTimes};
  double planning_time_max_ms_ = 0.0;
  int planning_failures_ = 0;
  std::map<std::string, int> events_;
  nlohmann::json options_;
  // The odometry against the truth, for the VIO's figures. The unaligned error, the final
  // drift, the tracked fraction and the path length are summed over every control step; the
  // aligned ATE takes the tracked steps' poses, every one up to kMaxOdometryPoses, then a
  // uniform subsample of them: a flight of hours holds 4 MB of them, not 46 MB an hour.
  struct OdometryStep {
    vio::StampedPose estimate;
    vio::StampedPose truth;
  };

  long odometry_steps_ = 0;
  long odometry_tracked_steps_ = 0;
  double odometry_square_sum_ = 0.0;
  double odometry_final_error_m_ = 0.0;
  double tracked_path_length_m_ = 0.0;
  std::optional<Eigen::Vector3d> last_tracked_truth_;
  common::DecimatingSeries<OdometryStep> tracked_odometry_{kMaxOdometryPoses};
  std::optional<VioReport> vio_report_;
  bool has_faults_ = false;
  std::vector<FaultRecovery> fault_windows_;  ///< every window of the spec, recovery filled in as it comes
  FaultCounts fault_counts_;
  int nonfinite_setpoints_ = 0;

  void watchRecoveries(const LoopSample& sample);
  void watchOdometry(const LoopSample& sample);
  FaultSummary faultSummary(double sim_time_s) const;

  VioSummary vioSummary(const VioReport& report) const;
};

/// The q-quantile (0..1) of the values by linear interpolation; 0 when empty.
double quantile(std::vector<double> values, double q);

}  // namespace quadtrack::system
