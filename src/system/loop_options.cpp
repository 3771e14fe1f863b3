#include "system/loop_options.hpp"

#include <algorithm>

#include "system/planning_map.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::system {
namespace {

template <typename T>
void overrideWith(const std::optional<T>& value, T* field) {
  if (value) *field = *value;
}

}  // namespace

TrackingLoopOptions loopOptionsFor(const scenario::Scenario& scenario) {
  const scenario::LoopSpec& loop = scenario.loop;
  TrackingLoopOptions options;
  options.duration_s = scenario.duration;
  overrideWith(loop.control_rate, &options.control_rate_hz);
  overrideWith(loop.inner_loop_rate, &options.inner_loop_rate_hz);
  overrideWith(loop.replan_rate, &options.replan_rate_hz);
  overrideWith(loop.prediction_dt, &options.prediction_dt_s);
  overrideWith(loop.lost_after, &options.lost_after_s);
  overrideWith(loop.hold_after, &options.hold_after_s);
  overrideWith(loop.search_after_hold, &options.search_after_hold_s);
  overrideWith(loop.sweep_after_hold, &options.sweep_after_hold_s);
  overrideWith(loop.sweep_speed, &options.sweep_speed_m_s);
  overrideWith(loop.search_yaw_rate, &options.search_yaw_rate_rad_s);
  overrideWith(loop.lost_turn_rate_decay, &options.lost_turn_rate_decay_s);
  overrideWith(loop.lost_speed_decay, &options.lost_speed_decay_s);
  overrideWith(loop.lost_climb, &options.lost_climb_m);
  if (loop.thrust_range) {
    options.min_thrust_fraction = loop.thrust_range->x();
    options.max_thrust_fraction = loop.thrust_range->y();
  }
  overrideWith(loop.truth_position_noise, &options.truth_position_noise_m);
  overrideWith(loop.truth_heading_noise, &options.truth_heading_noise_rad);
  overrideWith(loop.odometry_turn_after, &options.odometry_turn_after_s);
  overrideWith(loop.drift_speed, &options.drift_speed_m_s);
  overrideWith(loop.drift_acceleration, &options.drift_acceleration_m_s2);
  overrideWith(loop.max_drift_margin, &options.max_drift_margin_m);
  overrideWith(loop.ekf.q_a, &options.ekf.process_noise.q_a);
  overrideWith(loop.ekf.q_alpha, &options.ekf.process_noise.q_alpha);
  overrideWith(loop.ekf.sigma_px, &options.ekf.sigma_px);
  overrideWith(loop.ekf.sigma_py, &options.ekf.sigma_py);
  overrideWith(loop.ekf.sigma_theta, &options.ekf.sigma_theta);
  overrideWith(loop.ekf.gate_probability, &options.ekf.gate_probability);
  overrideWith(loop.vio.latency, &options.vio.latency_s);
  overrideWith(loop.vio.warmup, &options.vio.warmup_s);
  overrideWith(loop.vio.threaded, &options.vio.threaded);
  overrideWith(loop.vio.imu_noise_inflation, &options.vio.vio.dataset_noise_inflation);
  overrideWith(loop.vio.window_size, &options.vio.vio.estimator.window_size);
  overrideWith(loop.vio.max_iterations, &options.vio.vio.estimator.max_iterations);
  overrideWith(loop.vio.max_features, &options.vio.vio.tracker.max_features);
  overrideWith(loop.vio.max_imu_wait, &options.vio.max_imu_wait_s);
  overrideWith(loop.vio.max_estimate_age, &options.vio.max_estimate_age_s);
  overrideWith(loop.vio.min_restart_landmarks, &options.vio.vio.estimator.min_restart_landmarks);
  return options;
}

nlohmann::json effectiveOptionsJson(const TrackingLoopOptions& options) {
  const target::TargetEkfOptions& ekf = options.ekf;
  nlohmann::json loop = {{"control_rate", options.control_rate_hz},
                         {"inner_loop_rate", options.inner_loop_rate_hz},
                         {"replan_rate", options.replan_rate_hz},
                         {"prediction_dt", options.prediction_dt_s},
                         {"lost_after", options.lost_after_s},
                         {"hold_after", options.hold_after_s},
                         {"search_after_hold", options.search_after_hold_s},
                         {"sweep_after_hold", options.sweep_after_hold_s},
                         {"sweep_speed", options.sweep_speed_m_s},
                         {"search_yaw_rate", options.search_yaw_rate_rad_s},
                         {"lost_turn_rate_decay", options.lost_turn_rate_decay_s},
                         {"lost_speed_decay", options.lost_speed_decay_s},
                         {"lost_climb", options.lost_climb_m},
                         {"thrust_range", {options.min_thrust_fraction, options.max_thrust_fraction}},
                         {"truth_position_noise", options.truth_position_noise_m},
                         {"truth_heading_noise", options.truth_heading_noise_rad},
                         {"odometry_turn_after", options.odometry_turn_after_s},
                         {"drift_speed", options.drift_speed_m_s},
                         {"drift_acceleration", options.drift_acceleration_m_s2},
                         {"max_drift_margin", options.max_drift_margin_m},
                         {"ekf",
                          {{"q_a", ekf.process_noise.q_a},
                           {"q_alpha", ekf.process_noise.q_alpha},
                           {"sigma_px", ekf.sigma_px},
                           {"sigma_py", ekf.sigma_py},
                           {"sigma_theta", ekf.sigma_theta},
                           {"gate_probability", ekf.gate_probability}}},
                         {"vio",
                          {{"latency", options.vio.latency_s},
                           {"warmup", options.vio.warmup_s},
                           {"threaded", options.vio.threaded},
                           {"imu_noise_inflation", options.vio.vio.dataset_noise_inflation},
                           {"window_size", options.vio.vio.estimator.window_size},
                           {"max_iterations", options.vio.vio.estimator.max_iterations},
                           {"max_features", options.vio.vio.tracker.max_features},
                           {"max_imu_wait", options.vio.max_imu_wait_s},
                           {"max_estimate_age", options.vio.max_estimate_age_s},
                           {"min_restart_landmarks", options.vio.vio.estimator.min_restart_landmarks}}}};
  return {{"duration", options.duration_s},
          {"render_threads", options.render_threads},
          {"target", options.target == TargetSource::kTag ? "tag" : "truth"},
          {"odometry",
           {{"source", toString(options.odometry)},
            {"position_noise", options.odometry_position_noise_m},
            {"velocity_noise", options.odometry_velocity_noise_m_s},
            {"drift", options.odometry_drift_m_per_sqrt_s}}},
          {"loop", loop}};
}

nlohmann::json simulationOptionsJson(const scenario::Scenario& scenario) {
  const SensorRig rig = sensorRigFor(scenario);
  const sim::ImuParameters& imu = rig.imu;
  const RigCamera& left = rig.stereo.at(0);
  const RigCamera& right = rig.stereo.at(1);
  const sim::RenderOptions render = renderOptionsFor(scenario, 1);
  const scenario::SimulationSpec::Scene& scene = scenario.simulation.scene;
  return {{"imu",
           {{"gyroscope_noise_density", imu.gyroscope_noise_density},
            {"gyroscope_random_walk", imu.gyroscope_random_walk},
            {"accelerometer_noise_density", imu.accelerometer_noise_density},
            {"accelerometer_random_walk", imu.accelerometer_random_walk},
            {"rate", imu.rate_hz},
            {"vibration_acceleration", imu.vibration.acceleration_rms},
            {"vibration_angular_rate", imu.vibration.angular_rate_rms}}},
          {"cameras",
           {{"rate", left.rate_hz},
            {"noise", render.noise_sigma},
            {"exposure", rig.exposure.exposure_s},
            {"gain_variation", rig.exposure.gain_variation},
            {"time_offset", rig.exposure.time_offset_s},
            {"time_offset_told", rig.exposure.time_offset_told},
            {"time_offset_estimated", rig.exposure.time_offset_estimated},
            {"stereo_baseline", (left.T_body_cam.translation() - right.T_body_cam.translation()).norm()},
            {"stereo_resolution", {left.spec.width, left.spec.height}}}},
          {"scene", {{"plain", scene.plain}, {"plain_albedo", renderWorldFor(scenario).plain_albedo}}},
          {"calibration",
           {{"imu_scale", rig.calibration.imu_scale},
            {"imu_misalignment", rig.calibration.imu_misalignment_rad},
            {"intrinsics", rig.calibration.intrinsics_px},
            {"extrinsic_rotation", rig.calibration.extrinsic_rotation_rad},
            {"extrinsic_translation", rig.calibration.extrinsic_translation_m}}}};
}

nlohmann::json plannerOptionsJson(const scenario::Scenario& scenario) {
  const HorizonOptions horizon = horizonOptions(scenario);
  const double longest_s = trackingPlannerOptions(scenario).horizon;
  return {{"horizon", longest_s},
          {"min_horizon", std::min(horizon.min_s, longest_s)},
          {"max_heading_change", horizon.max_heading_change_rad},
          {"view_fraction", horizon.view_fraction},
          {"lost_horizon", horizon.lost_max_s}};
}

nlohmann::json faultsJson(const scenario::FaultSpec& faults) {
  const auto windows = [](const std::vector<scenario::TimeWindow>& list) {
    nlohmann::json array = nlohmann::json::array();
    for (const scenario::TimeWindow& w : list) array.push_back({w.start_s, w.end_s});
    return array;
  };
  return {{"camera", {{"drop_probability", faults.camera.drop_probability}, {"blackouts", windows(faults.camera.blackouts)}}},
          {"imu", {{"gaps", windows(faults.imu.gaps)}, {"outlier_probability", faults.imu.outlier_probability}}},
          {"tag",
           {{"false_detection_rate", faults.tag.false_detection_rate}, {"occlusions", windows(faults.tag.occlusions)}}},
          {"vio", {{"resets", faults.vio.resets}}},
          {"clock", {{"jitter_ms", faults.clock.jitter_ms}}}};
}

}  // namespace quadtrack::system
