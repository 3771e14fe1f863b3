#include "system/run_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "common/version.hpp"
#include "vio/trajectory_evaluation.hpp"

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
  const bool finite = sample.setpoint.p_world.allFinite() && sample.setpoint.v_world.allFinite() &&
                      sample.setpoint.a_world.allFinite() && sample.setpoint.j_world.allFinite() &&
                      std::isfinite(sample.setpoint.yaw_rad) && std::isfinite(sample.setpoint.yaw_rate_rad_s) &&
                      sample.uav_estimate.p_world.allFinite() && sample.uav_estimate.v_world.allFinite();
  if (!finite) ++nonfinite_setpoints_;
  if (has_faults_) watchRecoveries(sample);
  min_clearance_ = std::min(min_clearance_, sample.clearance_m);
  max_velocity_axis_ = std::max(max_velocity_axis_, sample.uav_truth.v_world.cwiseAbs().maxCoeff());
  max_acceleration_axis_ = std::max(max_acceleration_axis_, sample.a_world_truth.cwiseAbs().maxCoeff());
  max_setpoint_velocity_axis_ = std::max(max_setpoint_velocity_axis_, sample.setpoint.v_world.cwiseAbs().maxCoeff());
  max_setpoint_acceleration_axis_ =
      std::max(max_setpoint_acceleration_axis_, sample.setpoint.a_world.cwiseAbs().maxCoeff());
  watchOdometry(sample);
  if (sample.target_visible) ++visible_;
  if (!sample.target_visible && !unseen_since_s_) unseen_since_s_ = sample.t_s;
  if (sample.target_visible && unseen_since_s_) {
    longest_unseen_s_ = std::max(longest_unseen_s_, sample.t_s - *unseen_since_s_);
    unseen_since_s_.reset();
  }
  if (sample.target_estimate) {
    ++estimates_;
    estimate_square_sum_ += (sample.target_estimate->head<2>() - sample.target_truth_xy).squaredNorm();
  }
}

void RunMetrics::watchOdometry(const LoopSample& sample) {
  const Eigen::Vector3d& p_truth = sample.uav_truth.p_world;
  const Eigen::Vector3d error = sample.uav_estimate.p_world - p_truth;
  ++odometry_steps_;
  odometry_square_sum_ += error.squaredNorm();
  odometry_final_error_m_ = error.norm();
  if (sample.odometry_status != OdometryStatus::kTracking) return;
  ++odometry_tracked_steps_;
  // The truth's path over the tracked steps, as evaluateTrajectory measures its matched poses.
  if (last_tracked_truth_) tracked_path_length_m_ += (p_truth - *last_tracked_truth_).norm();
  last_tracked_truth_ = p_truth;
  const auto t_ns = static_cast<std::int64_t>(std::llround(sample.t_s * 1e9));
  tracked_odometry_.push({{t_ns, sample.uav_estimate.p_world, sample.uav_estimate.q_world_body},
                          {t_ns, p_truth, sample.uav_truth.q_world_body}});
}

void RunMetrics::onEvent(const LoopEvent& event) { ++events_[event.kind]; }

void RunMetrics::setFaults(const scenario::FaultSpec& spec) {
  has_faults_ = spec.any();
  fault_windows_.clear();
  const auto add = [this](const std::vector<scenario::TimeWindow>& windows, const char* kind) {
    for (const scenario::TimeWindow& w : windows) fault_windows_.push_back({kind, w.start_s, w.end_s, std::nullopt});
  };
  add(spec.camera.blackouts, "camera_blackout");
  add(spec.imu.gaps, "imu_gap");
  add(spec.tag.occlusions, "tag_occlusion");
  for (const double t_s : spec.vio.resets) fault_windows_.push_back({"vio_reset", t_s, t_s, std::nullopt});
  std::stable_sort(fault_windows_.begin(), fault_windows_.end(),
                   [](const FaultRecovery& a, const FaultRecovery& b) { return a.start_s < b.start_s; });
}

// A window has recovered at the first step after its end with the target seen on a
// tracking estimate.
void RunMetrics::watchRecoveries(const LoopSample& sample) {
  const bool nominal = sample.target_visible && sample.odometry_status == OdometryStatus::kTracking;
  if (!nominal) return;
  for (FaultRecovery& window : fault_windows_) {
    if (!window.recovery_s && sample.t_s >= window.end_s) window.recovery_s = sample.t_s - window.end_s;
  }
}

FaultSummary RunMetrics::faultSummary(double sim_time_s) const {
  FaultSummary f;
  f.counts = fault_counts_;
  for (const FaultRecovery& window : fault_windows_) {
    if (window.end_s > sim_time_s) continue;  // not over within the run
    f.windows.push_back(window);
    if (window.recovery_s) {
      f.recovery_max_s = std::max(f.recovery_max_s, *window.recovery_s);
    } else {
      ++f.unrecovered;
    }
  }
  return f;
}

void RunMetrics::onReplan(const ReplanRecord& replan) {
  planning_times_ms_.push(replan.result.timing_ms.total);
  planning_time_max_ms_ = std::max(planning_time_max_ms_, replan.result.timing_ms.total);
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
  s.nonfinite_setpoints = nonfinite_setpoints_;
  s.min_clearance = samples_ > 0 ? min_clearance_ : 0.0;
  s.max_velocity_axis = max_velocity_axis_;
  s.max_acceleration_axis = max_acceleration_axis_;
  s.max_setpoint_velocity_axis = max_setpoint_velocity_axis_;
  s.max_setpoint_acceleration_axis = max_setpoint_acceleration_axis_;
  s.replans = static_cast<int>(planning_times_ms_.pushed());
  s.planning_failures = planning_failures_;
  s.planning_time_p50_ms = quantile(planning_times_ms_.values(), 0.5);
  s.planning_time_p99_ms = quantile(planning_times_ms_.values(), 0.99);
  s.planning_time_max_ms = planning_time_max_ms_;
  s.target_visible_fraction = static_cast<double>(visible_) / n;
  s.target_longest_unseen_s =
      unseen_since_s_ ? std::max(longest_unseen_s_, sim_time_s - *unseen_since_s_) : longest_unseen_s_;
  s.target_estimate_error_rms =
      estimates_ > 0 ? std::sqrt(estimate_square_sum_ / static_cast<double>(estimates_)) : 0.0;
  if (vio_report_) s.vio = vioSummary(*vio_report_);
  if (has_faults_) s.faults = faultSummary(sim_time_s);
  s.events = events_;
  s.options = options_;
  return s;
}

VioSummary RunMetrics::vioSummary(const VioReport& report) const {
  VioSummary v;
  v.frames = report.frames;
  v.resets = report.resets;
  v.restarts = report.restarts;
  v.imu_spikes_rejected = report.imu_spikes_rejected;
  v.time_p50_ms = quantile(report.frame_times_ms.values(), 0.5);
  v.time_p99_ms = quantile(report.frame_times_ms.values(), 0.99);
  const double frames = std::max(1, report.frames);
  v.front_end_mean_ms = report.front_end_total_ms / frames;
  v.back_end_mean_ms = report.back_end_total_ms / frames;
  v.time_offset = report.time_offset_s;
  if (odometry_steps_ == 0) return v;
  const auto steps = static_cast<double>(odometry_steps_);
  v.position_error_rmse = std::sqrt(odometry_square_sum_ / steps);
  v.final_drift = odometry_final_error_m_;
  v.tracking_fraction = static_cast<double>(odometry_tracked_steps_) / steps;
  std::vector<vio::StampedPose> tracked_estimate, tracked_truth;
  tracked_estimate.reserve(tracked_odometry_.values().size());
  tracked_truth.reserve(tracked_odometry_.values().size());
  for (const OdometryStep& step : tracked_odometry_.values()) {
    tracked_estimate.push_back(step.estimate);
    tracked_truth.push_back(step.truth);
  }
  const vio::TrajectoryEvaluation evaluation = vio::evaluateTrajectory(tracked_estimate, tracked_truth);
  if (!evaluation.ok()) return v;  // too short to align: the unaligned figures stand
  v.ate_rmse = evaluation.ate_rmse_m;
  v.rotation_rmse_deg = evaluation.rotation_rmse_deg;
  v.path_length = tracked_path_length_m_;
  v.ate_percent_of_path = tracked_path_length_m_ > 0.0 ? 100.0 * evaluation.ate_rmse_m / tracked_path_length_m_ : 0.0;
  return v;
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
  j["nonfinite_setpoints"] = nonfinite_setpoints;
  j["min_clearance"] = min_clearance;
  j["max_velocity_axis"] = max_velocity_axis;
  j["max_acceleration_axis"] = max_acceleration_axis;
  j["setpoint"] = {{"max_velocity_axis", max_setpoint_velocity_axis},
                   {"max_acceleration_axis", max_setpoint_acceleration_axis}};
  j["planning"] = {{"replans", replans},
                   {"failures", planning_failures},
                   {"time_ms", {{"p50", planning_time_p50_ms}, {"p99", planning_time_p99_ms}, {"max", planning_time_max_ms}}}};
  j["target"] = {{"visible_fraction", target_visible_fraction},
                 {"longest_unseen_s", target_longest_unseen_s},
                 {"estimate_error_xy", {{"rms", target_estimate_error_rms}}}};
  if (vio) {
    j["vio"] = {{"ate_rmse", vio->ate_rmse},
                {"ate_percent_of_path", vio->ate_percent_of_path},
                {"path_length", vio->path_length},
                {"rotation_rmse_deg", vio->rotation_rmse_deg},
                {"position_error_rmse", vio->position_error_rmse},
                {"final_drift", vio->final_drift},
                {"frames", vio->frames},
                {"resets", vio->resets},
                {"restarts", vio->restarts},
                {"imu_spikes_rejected", vio->imu_spikes_rejected},
                {"tracking_fraction", vio->tracking_fraction},
                {"time_ms", {{"p50", vio->time_p50_ms}, {"p99", vio->time_p99_ms}}},
                {"front_end_ms", {{"mean", vio->front_end_mean_ms}}},
                {"back_end_ms", {{"mean", vio->back_end_mean_ms}}},
                {"time_offset", vio->time_offset}};
  }
  if (faults) {
    const FaultCounts& c = faults->counts;
    nlohmann::json windows = nlohmann::json::array();
    for (const FaultRecovery& w : faults->windows) {
      windows.push_back({{"kind", w.kind},
                         {"start", w.start_s},
                         {"end", w.end_s},
                         {"recovery_s", w.recovery_s ? nlohmann::json(*w.recovery_s) : nlohmann::json(nullptr)}});
    }
    j["faults"] = {{"stereo_pairs_lost", c.stereo_pairs_lost},
                   {"tag_frames_lost", c.tag_frames_lost},
                   {"imu_readings_lost", c.imu_readings_lost},
                   {"imu_outliers", c.imu_outliers},
                   {"tag_frames_occluded", c.tag_frames_occluded},
                   {"ghost_tags", c.ghost_tags},
                   {"ghost_tags_rejected", c.ghost_tags - c.ghost_tags_accepted},
                   {"ghost_tags_accepted", c.ghost_tags_accepted},
                   {"vio_resets", c.vio_resets},
                   {"windows", windows},
                   {"recovery_max_s", faults->recovery_max_s},
                   {"unrecovered", faults->unrecovered}};
  }
  j["events"] = events;
  if (!options.is_null()) j["options"] = options;
  return j;
}

}  // namespace quadtrack::system
