#include "system/tracking_loop.hpp"

#include <chrono>
#include <cmath>
#include <random>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "common/angles.hpp"
#include "common/input_error.hpp"
#include "common/rotation.hpp"
#include "common/validation.hpp"
#include "control/geometric_controller.hpp"
#include "control/yaw_controller.hpp"
#include "sim/attitude_controller.hpp"
#include "sim/collision.hpp"
#include "sim/imu_model.hpp"
#include "system/odometry.hpp"
#include "system/planning_map.hpp"
#include "system/pursuit_state_machine.hpp"
#include "system/rig_cameras.hpp"
#include "system/search_sweep.hpp"
#include "system/simulated_vehicle.hpp"
#include "system/sim_setup.hpp"
#include "system/target_path.hpp"
#include "target/tag_detector.hpp"
#include "target/tag_measurement.hpp"
#include "target/tag_pose.hpp"
#include "target/target_predictor.hpp"

namespace quadtrack::system {
namespace {

std::int64_t periodNs(double rate_hz) { return std::llround(1e9 / rate_hz); }

// Adds the wall time of its scope to a stage's total.
class StageTimer {
 public:
  explicit StageTimer(double* total_ms) : total_ms_(total_ms), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    *total_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double* total_ms_;
  std::chrono::steady_clock::time_point start_;
};
double seconds(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }

Eigen::Isometry3d poseOf(const sim::QuadrotorState& state) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = state.q_world_body.toRotationMatrix();
  T.translation() = state.p_world;
  return T;
}

// The vehicle's pose and velocities, from which the cameras' shutter poses follow.
BodyMotion bodyMotionOf(const sim::QuadrotorState& state) { return {poseOf(state), state.v_world, state.omega_body}; }

Eigen::Isometry3d ugvPose(const sim::UgvState& ugv, double floor_z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(ugv.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(ugv.p_world_xy.x(), ugv.p_world_xy.y(), floor_z);
  return T;
}

// The UGV measurement z = [px, py, θ] of eq. (3), from the tag camera or from truth.
class TargetSensor {
 public:
  TargetSensor(const scenario::Scenario& scenario, const SensorRig& rig, const TrackingLoopOptions& options,
               StageTimes* times, const std::vector<LoopObserver*>* observers)
      : times_(times),
        observers_(observers),
        source_(options.target),
        camera_(rig.tag_camera),
        tag_id_(scenario.target.tag.id),
        tag_size_m_(scenario.target.tag.size),
        floor_z_(scenario.world.bounds.min.z()),
        truth_position_noise_m_(options.truth_position_noise_m),
        truth_heading_noise_rad_(options.truth_heading_noise_rad),
        rng_(scenario.seed * 7919 + 17) {
    measurement_options_.T_ugv_tag = target::flatTagMount(scenario.target.height);
    if (source_ != TargetSource::kTag) return;
    tag_camera_.emplace(scenario, rig, options.render_threads);
    target::TagDetectorOptions detector_options;
    detector_options.family = scenario.target.tag.family;
    detector_.emplace(detector_options);
  }

  // z for the frame at t_ns (frame number `frame`), or nullopt when the target is not seen.
  std::optional<Eigen::Vector3d> measure(std::int64_t t_ns, std::uint64_t frame, const sim::QuadrotorState& uav_truth,
                                         const Eigen::Isometry3d& T_world_body_estimate, const sim::UgvState& ugv) {
    const Eigen::Isometry3d T_world_ugv = ugvPose(ugv, floor_z_);
    if (source_ == TargetSource::kTruth) return measureTruth(uav_truth, T_world_ugv, ugv);
    return measureTag(t_ns, frame, uav_truth, T_world_body_estimate, T_world_ugv);
  }

 private:
  std::optional<Eigen::Vector3d> measureTruth(const sim::QuadrotorState& uav_truth, const Eigen::Isometry3d& T_world_ugv,
                                              const sim::UgvState& ugv) {
    const Eigen::Isometry3d T_world_cam = poseOf(uav_truth) * camera_.T_body_cam;
    const Eigen::Vector3d p_tag_world = T_world_ugv * measurement_options_.T_ugv_tag.translation();
    const std::optional<Eigen::Vector2d> pixel = camera_.spec.intrinsics.project(T_world_cam.inverse() * p_tag_world);
    if (!pixel || pixel->x() < 0.0 || pixel->y() < 0.0 || pixel->x() > camera_.spec.width ||
        pixel->y() > camera_.spec.height) {
      return std::nullopt;
    }
    std::normal_distribution<double> normal;
    return Eigen::Vector3d(ugv.p_world_xy.x() + truth_position_noise_m_ * normal(rng_),
                           ugv.p_world_xy.y() + truth_position_noise_m_ * normal(rng_),
                           common::wrapAngle(ugv.heading_rad + truth_heading_noise_rad_ * normal(rng_)));
  }

  std::optional<Eigen::Vector3d> measureTag(std::int64_t t_ns, std::uint64_t frame, const sim::QuadrotorState& uav_truth,
                                            const Eigen::Isometry3d& T_world_body_estimate,
                                            const Eigen::Isometry3d& T_world_ugv) {
    // The image comes from the true pose; its interpretation uses the estimate.
    common::GrayImage image;
    {
      const StageTimer timer(&times_->render_tag_camera_ms);
      image = tag_camera_->take(T_world_ugv, bodyMotionOf(uav_truth), frame);
    }
    for (LoopObserver* observer : *observers_) observer->onTagImage(t_ns, image);
    const StageTimer timer(&times_->detect_tag_ms);
    const cv::Mat view(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data()));
    const target::TagDetectionResult detected = detector_->detect(view);
    if (!detected.ok) return std::nullopt;
    for (const target::TagDetection& detection : detected.detections) {
      if (detection.id != tag_id_) continue;
      const Eigen::Vector3d expected_normal_cam = target::expectedTagNormalCam(
          T_world_body_estimate, camera_.T_body_cam, measurement_options_.T_ugv_tag);
      const target::TagPose pose = target::estimateTagPose(detection.corners_px, camera_.spec.intrinsics, tag_size_m_,
                                                           target::TagPoseOptions{}, expected_normal_cam);
      if (!pose.ok()) return std::nullopt;
      const target::TagMeasurement measurement =
          target::measurementFromTag(T_world_body_estimate, camera_.T_body_cam, pose.T_cam_tag, measurement_options_);
      if (measurement.ok) return measurement.z;
    }
    return std::nullopt;
  }

  StageTimes* times_;
  const std::vector<LoopObserver*>* observers_;  ///< the loop's, which see every tag image
  TargetSource source_;
  RigCamera camera_;
  int tag_id_;
  double tag_size_m_;
  double floor_z_;
  double truth_position_noise_m_;
  double truth_heading_noise_rad_;
  std::mt19937_64 rng_;
  target::TagMeasurementOptions measurement_options_;
  std::optional<TagCamera> tag_camera_;
  std::optional<target::TagDetector> detector_;
};

// The flat reference of a trajectory at t; after its end, rest at its last point.
control::FlatReference referenceAt(const planning::BezierTrajectory& trajectory, double t_s) {
  control::FlatReference reference;
  const double t = std::min(t_s, trajectory.endTime());
  reference.p_world = trajectory.evaluate(t, 0);
  if (t_s >= trajectory.endTime()) return reference;
  reference.v_world = trajectory.evaluate(t, 1);
  reference.a_world = trajectory.evaluate(t, 2);
  reference.j_world = trajectory.evaluate(t, 3);
  return reference;
}

// The closed loop's state and its steps; runTrackingLoop drives it.
class TrackingLoop final : private ImuTicks {
 public:
  TrackingLoop(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
               const std::vector<LoopObserver*>& observers, std::unique_ptr<Odometry> odometry,
               std::unique_ptr<Vehicle> vehicle)
      : scenario_(scenario),
        options_(options),
        observers_(observers),
        rig_(sensorRigFor(scenario)),
        parameters_(quadrotorFor(scenario)),
        ugv_path_(ugvPathFor(scenario)),
        grid_(buildPlanningMap(scenario)),
        tag_z_(scenario.world.bounds.min.z() + scenario.target.height),
        planner_(trackingPlannerOptions(scenario)),
        horizon_options_(horizonOptions(scenario)),
        nominal_route_(scenarioTargetPath(scenario)),
        sensor_(scenario, rig_, options, &times_, &observers_),
        ekf_(options.targetEkfOptions()),
        pursuit_(options.pursuitOptions()),
        odometry_(odometry ? std::move(odometry) : makeOdometry()),
        vehicle_(vehicle ? std::move(vehicle) : std::make_unique<SimulatedVehicle>(scenario, options)) {
    lost_climb_m_ = roomForClimb();
    narrow_half_fov_rad_ = std::atan(tanNarrowHalfFov(rig_.tag_camera));
    hold_position_ = scenario.uav.start_position;
    rest_position_ = scenario.uav.start_position;
    hold_yaw_ = scenario.uav.start_yaw;
    if (odometry_->usesSensors()) {
      // Streams of their own, so that the truth-odometry runs keep their numbers.
      imu_.emplace(rig_.imu, scenario.seed * 6151 + 11);
      stereo_cameras_.emplace(scenario, rig_, options.render_threads);
    }
  }

  LoopOutcome run(const std::atomic<bool>* stop) {
    const std::int64_t control_ns = periodNs(options_.control_rate_hz);
    const std::int64_t replan_ns = periodNs(options_.replan_rate_hz);
    const auto end_ns = static_cast<std::int64_t>(std::llround(options_.duration_s * 1e9));
    std::int64_t next_frame_ns = 0;
    std::int64_t next_replan_ns = 0;
    LoopOutcome outcome;
    // The sensors' clock starts with the warm-up, when there is one.
    if (imu_) sensor_offset_ns_ = control_ns * std::llround(options_.vio.warmup_s * 1e9 / static_cast<double>(control_ns));
    for (LoopObserver* observer : observers_) observer->onSensorClock(sensor_offset_ns_);
    if (imu_) warmUp(control_ns);
    now_ns_ = 0;
    emit("search", "following the target's nominal route until the first detection");
    if (imu_ && next_imu_ns_ <= 0) addImuSample(0);
    for (std::int64_t t_ns = 0; t_ns <= end_ns; t_ns += control_ns) {
      outcome.sim_time_s = seconds(t_ns);
      now_ns_ = t_ns;
      {
        const StageTimer timer(&times_.vio_wait_ms);
        odometry_->advance(t_ns + sensor_offset_ns_, vehicle_->state());
      }
      watchOdometry();
      if (stop != nullptr && stop->load()) {
        outcome.interrupted = true;
        emit("interrupted", "stopped before the end of the run");
        break;
      }
      // A frame is taken at the first control step at or after its nominal time, so that
      // the UAV and the UGV are rendered where they are at its time stamp (within 10 ms
      // of the exact 30 Hz grid).
      if (next_frame_ns <= t_ns) {
        sense(t_ns);
        if (stereo_cameras_) renderStereo(t_ns, frame_);
        while (next_frame_ns <= t_ns) next_frame_ns = frameTimeNs(++frame_);
      }
      if (t_ns >= next_replan_ns) {
        const StageTimer timer(&times_.planning_ms);
        if (flyingOnOdometry()) replan(t_ns);
        next_replan_ns += replan_ns;
      }
      const auto [estimate, reference] = control(t_ns);
      const StageTimer timer(&times_.dynamics_ms);
      vehicle_->fly(t_ns, control_ns, estimate, reference, imu_ ? this : nullptr);
      if (const std::string lost = vehicle_->lostReason(); !lost.empty()) {
        outcome.interrupted = true;
        emit("vehicle_lost", lost);
        break;
      }
      if (!sim::isFinite(vehicle_->state())) {
        outcome.diverged = true;
        emit("diverged", "the vehicle state became non-finite");
        break;
      }
    }
    if (vio_ != nullptr) outcome.vio = vio_->report();
    outcome.stages = times_;
    return outcome;
  }

 private:
  std::int64_t frameTimeNs(std::uint64_t frame) const {
    return std::llround(static_cast<double>(frame) * 1e9 / rig_.tag_camera.rate_hz);
  }

  std::unique_ptr<Odometry> makeOdometry() {
    // The truth odometry's random stream is its own, so that noise-free runs keep their numbers.
    if (options_.odometry == OdometrySource::kTruth) {
      return makeTruthOdometry(options_.odometryNoiseOptions(), scenario_.seed * 104729 + 3);
    }
    if (rig_.stereo.size() < 2) throw common::InputError(scenario_.source + ": the VIO needs a stereo pair");
    // The VIO knows the rig as its calibration reports it, not as the renderer draws it.
    const SensorRig reported = calibratedRig(rig_, scenario_.seed);
    const VioRig vio_rig{eurocCameraOf(reported.stereo[0]), eurocCameraOf(reported.stereo[1]), eurocImuOf(reported.imu)};
    const KnownStart start{0, scenario_.uav.start_position, common::yawQuaternion(scenario_.uav.start_yaw)};
    VioOdometryOptions vio_options = options_.vio;
    // A calibrated rig tells the VIO its camera-IMU offset; otherwise the VIO takes the stamps as they come.
    vio_options.vio.camera_time_offset_s = rig_.exposure.time_offset_told ? rig_.exposure.time_offset_s : 0.0;
    vio_options.vio.estimator.estimate_time_offset = rig_.exposure.time_offset_estimated;
    auto vio = std::make_unique<VioOdometry>(vio_options, vio_rig, start, parameters_.gravity_m_s2);
    vio_ = vio.get();
    return vio;
  }

  // ImuTicks: the IMU's reading of the vehicle at t (its tick), and the next tick. The
  // sensors' clock starts at the warm-up's start, sensor_offset_ns_ before the mission's.
  std::int64_t nextTickNs() const override { return next_imu_ns_; }
  void tick(std::int64_t t_ns, const sim::QuadrotorState& state, const sim::BodyKinematics& kinematics) override {
    const common::ImuSample sample = imu_->sample(t_ns + sensor_offset_ns_, kinematics, state.rotor_speeds);
    for (LoopObserver* observer : observers_) observer->onImu(sample);
    odometry_->addImu(sample);
    next_imu_ns_ = std::llround(static_cast<double>(++imu_tick_) * 1e9 / rig_.imu.rate_hz) - sensor_offset_ns_;
  }
  void addImuSample(std::int64_t t_ns) { tick(t_ns, vehicle_->state(), vehicle_->kinematics()); }

  // The stereo pair exposed around the true pose at t, for the VIO (frame: the noise and
  // gain key), stamped on the cameras' clock: time_offset late on the IMU's.
  void renderStereo(std::int64_t t_ns, std::uint64_t frame) {
    const StageTimer timer(&times_.render_stereo_ms);
    const double ugv_t_s = std::max(0.0, seconds(t_ns));  // the UGV waits out the warm-up
    const Eigen::Isometry3d T_world_ugv = ugvPose(ugv_path_.sample(ugv_t_s), scenario_.world.bounds.min.z());
    std::array<common::GrayImage, 2> pair = stereo_cameras_->take(T_world_ugv, bodyMotionOf(vehicle_->state()), frame);
    const std::int64_t stamp_ns = t_ns + sensor_offset_ns_ + std::llround(rig_.exposure.time_offset_s * 1e9);
    for (LoopObserver* observer : observers_) observer->onStereoPair(stamp_ns, pair[0], pair[1]);
    odometry_->addStereoPair(stamp_ns, std::move(pair[0]), std::move(pair[1]));
  }

  // Before the mission (t < 0): the UAV hovers at its start, its state held, while the VIO
  // reads the IMU and the stereo pair and initialises; nothing is controlled or recorded.
  void warmUp(std::int64_t control_ns) {
    const std::int64_t warmup_ns = sensor_offset_ns_;
    next_imu_ns_ = -warmup_ns;
    // Noise keys of their own, so that the mission's frames keep theirs.
    constexpr std::uint64_t kWarmUpFrames = std::uint64_t{1} << 40;
    std::uint64_t pair = 0;
    std::int64_t next_pair_ns = -warmup_ns;
    for (std::int64_t t_ns = -warmup_ns; t_ns < 0; t_ns += control_ns) {
      now_ns_ = t_ns;
      vehicle_->holdDuringWarmUp();
      odometry_->advance(t_ns + sensor_offset_ns_, vehicle_->state());
      watchOdometry();
      if (next_pair_ns <= t_ns) {
        renderStereo(t_ns, kWarmUpFrames + pair);
        next_pair_ns = -warmup_ns + std::llround(static_cast<double>(++pair) * 1e9 / rig_.stereo[0].rate_hz);
      }
      while (next_imu_ns_ <= t_ns + control_ns) addImuSample(next_imu_ns_);
    }
  }

  // The odometry's events, and a hold on its propagated state while it cannot be flown on.
  void watchOdometry() {
    for (const OdometryEvent& event : odometry_->takeEvents()) emit(event.kind, event.detail);
    const bool usable = odometry_->status() == OdometryStatus::kTracking;
    if (usable == odometry_usable_) return;
    odometry_usable_ = usable;
    if (usable) {
      // Plan afresh from where the UAV held.
      trajectory_.reset();
      return;
    }
    rest_position_ = estimate().p_world;
    trajectory_.reset();
    emit("odometry_hold", fmt::format("odometry {}: holding at ({:.2f}, {:.2f}, {:.2f}) until it tracks again",
                                      toString(odometry_->status()), rest_position_.x(), rest_position_.y(),
                                      rest_position_.z()));
  }

  // Whether the planner may use the estimate (the VIO tracks, or the truth).
  bool flyingOnOdometry() const { return odometry_usable_; }


  // The odometry the controller and the measurement use.
  control::VehicleState estimate() const { return odometry_->estimate(); }

  void emit(const std::string& kind, const std::string& detail) {
    const LoopEvent event{seconds(now_ns_), kind, detail};
    for (LoopObserver* observer : observers_) observer->onEvent(event);
  }

  // One tag-camera frame at t: a measurement into the EKF and the track's transitions.
  void sense(std::int64_t t_ns) {
    now_ns_ = t_ns;
    const control::VehicleState vehicle = estimate();
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.linear() = vehicle.q_world_body.toRotationMatrix();
    T_world_body.translation() = vehicle.p_world;
    const std::optional<Eigen::Vector3d> z =
        sensor_.measure(t_ns, frame_, vehicle_->state(), T_world_body, ugv_path_.sample(seconds(t_ns)));
    target_visible_ = false;
    if (z) {
      target::UpdateStatus status = ekf_.update(t_ns, *z);
      // Regained far from where the prediction drifted to: start the track afresh.
      if (status == target::UpdateStatus::kRejectedOutlier && ekf_.trackStatus() == target::TrackStatus::kLost) {
        ekf_.reset();
        status = ekf_.update(t_ns, *z);
      }
      target_visible_ = status == target::UpdateStatus::kAccepted || status == target::UpdateStatus::kInitialised;
      if (target_visible_) last_seen_ = ekf_;
    } else {
      ekf_.propagateTo(t_ns);
    }
    trackTransitions(t_ns);
  }

  // The pursuit's transitions at this frame, each as an event (a hold also fixes where).
  void trackTransitions(std::int64_t t_ns) {
    for (const PursuitEvent event : pursuit_.update(ekf_.trackStatus(), t_ns, ekf_.lastAcceptedTimeNs())) {
      if (event == PursuitEvent::kHold) hold_position_ = lastPredictedTarget() + planner_.options().offset;
      if (event == PursuitEvent::kSweep) startSweep(t_ns);
      emit(toString(event), eventDetail(event));
    }
  }

  std::string eventDetail(PursuitEvent event) const {
    switch (event) {
      case PursuitEvent::kTargetAcquired:
      case PursuitEvent::kTargetRegained:
        return fmt::format("at ({:.2f}, {:.2f})", ekf_.positionXy().x(), ekf_.positionXy().y());
      case PursuitEvent::kTargetLost: return fmt::format("no accepted detection for {:.2f} s", options_.lost_after_s);
      case PursuitEvent::kHold:
        return fmt::format("lost for {:.1f} s: holding at ({:.2f}, {:.2f}, {:.2f}) and turning to search",
                           options_.hold_after_s, hold_position_.x(), hold_position_.y(), hold_position_.z());
      case PursuitEvent::kSweep: {
        const Eigen::Vector3d centre = sweep_path_.at(seconds(now_ns_));
        return fmt::format("held for {:.1f} s: sweeping a spiral from ({:.2f}, {:.2f}), arms {:.2f} m apart, at {:.2f} m/s",
                           options_.sweep_after_hold_s, centre.x(), centre.y(), sweep_options_.spacing_m,
                           sweep_options_.speed_m_s);
      }
      case PursuitEvent::kSearchAgain: return "not found around the last prediction: following the target's nominal route";
    }
    return "";
  }

  // The spiral the sweep follows from t_ns to the search, as a target path at the tag's
  // height, within the room less the UAV's radius and a voxel. Its centre drifts with the
  // decaying prediction from the last sighting, the target's expected position if it may
  // stop at any moment (the hold point when there is no sighting to roll out). Measured
  // against a fixed centre at the hold point: walls_015 of generated_100 1.38 m of mean
  // error against 1.53 m, paper_obstacles held 1 s after the loss 0.71 against 0.62 m.
  void startSweep(std::int64_t t_ns) {
    // Arms one footprint width apart: no point of the swept disc lies farther than half a
    // width from the path.
    const double height_m = planner_.options().offset.z() + lost_climb_m_;
    const double spacing_m =
        2.0 * tagFootprintRadius(height_m, std::tan(narrow_half_fov_rad_), scenario_.target.tag.size);
    sweep_options_.spacing_m = std::max(spacing_m, scenario_.world.resolution);
    sweep_options_.speed_m_s = std::min(options_.sweep_speed_m_s, planner_.options().qp.max_velocity);
    const double duration_s = options_.search_after_hold_s - options_.sweep_after_hold_s;
    planning::SampledPath centre;
    if (last_seen_) centre = lostPath(t_ns, duration_s);
    if (centre.times.empty()) centre = holdPath(seconds(t_ns), duration_s);
    sweep_path_ = sweepSpiral(centre, seconds(t_ns), duration_s, flyableRoom(scenario_), sweep_options_);
    keepSweepOutOfObstacles();
  }

  // Moves each point of the sweep whose viewpoint (at the climbed height) is blocked to the
  // nearest free voxel at that height within a spacing (a free voxel above or below would
  // leave the point where it is): a spiral drawn through a wall pulled the UAV's
  // trajectory against the corridor's face, and the tracking error then touched the wall
  // (paper_obstacles, held 1 s after the loss, truth measurements: 0.7 mm).
  void keepSweepOutOfObstacles() {
    const Eigen::Vector3d lift = planner_.options().offset + Eigen::Vector3d(0.0, 0.0, lost_climb_m_);
    for (Eigen::Vector3d& point : sweep_path_.positions) {
      const std::optional<map::VoxelIndex> voxel = grid_.indexOf(point + lift);
      if (!voxel || grid_.isFree(*voxel)) continue;
      const auto atHeight = [&](const map::VoxelIndex& candidate) { return candidate.z() == voxel->z(); };
      const std::optional<map::VoxelIndex> free = grid_.nearestFreeWhere(*voxel, sweep_options_.spacing_m, atHeight);
      if (free) point.head<2>() = grid_.voxelCenter(*free).head<2>();
    }
  }

  // Where the target is believed to be now: the EKF's estimate, or once it is lost, where
  // the decaying roll-out from the last sighting has it.
  Eigen::Vector3d lastPredictedTarget() {
    Eigen::Vector2d p_xy = ekf_.positionXy();
    if (predictsFromLastSighting()) {
      const planning::SampledPath& path = lostPath(now_ns_, options_.prediction_dt_s);
      if (!path.times.empty()) p_xy = path.at(seconds(now_ns_)).head<2>();
    }
    return Eigen::Vector3d(p_xy.x(), p_xy.y(), tag_z_);
  }

  bool predictsFromLastSighting() const {
    return ekf_.trackStatus() == target::TrackStatus::kLost && last_seen_.has_value();
  }

  // The lost target's path (lostTargetPrediction) to at least horizon_s after t_ns, rolled
  // out again only for a new sighting or a later end: the yaw reference asks at the control
  // rate, within what the last replan rolled out. The samples lie on a grid anchored at the
  // sighting whose steps do not depend on the horizon (only the last one is shortened to
  // end on it), so a longer roll-out gives the same path up to the shorter one's last step.
  const planning::SampledPath& lostPath(std::int64_t t_ns, double horizon_s) {
    const std::int64_t sighting_ns = last_seen_->stateTimeNs();
    const double end_s = seconds(t_ns) + horizon_s;
    if (lost_path_sighting_ns_ != sighting_ns || lost_path_.times.empty() || lost_path_.times.back() < end_s - 1e-9) {
      lost_path_ = pathOf(lostTargetPrediction(t_ns, std::max(horizon_s, planner_.options().longestDuration())));
      lost_path_sighting_ns_ = sighting_ns;
    }
    return lost_path_;
  }

  // The lost target's path from its last sighting to horizon_s after t, its turn rate and
  // speed decaying (TrackingLoopOptions::lost_turn_rate_decay_s).
  target::TargetPrediction lostTargetPrediction(std::int64_t t_ns, double horizon_s) const {
    target::TargetPredictionOptions options;
    options.dt_s = options_.prediction_dt_s;
    options.horizon_s = std::max(options.dt_s, seconds(t_ns - last_seen_->stateTimeNs()) + horizon_s);
    options.turn_rate_decay_s = options_.lost_turn_rate_decay_s;
    options.speed_decay_s = options_.lost_speed_decay_s;
    return target::predictTarget(*last_seen_, options);
  }

  planning::SampledPath pathOf(const target::TargetPrediction& predicted) const {
    planning::SampledPath path;
    if (!predicted.ok()) return path;
    for (std::size_t k = 0; k < predicted.times_s.size(); ++k) {
      path.times.push_back(predicted.times_s[k]);
      path.positions.emplace_back(predicted.p_world_xy[k].x(), predicted.p_world_xy[k].y(), tag_z_);
      path.sigmas_m.push_back(predicted.largestSigma(k));
    }
    return path;
  }

  // A target standing still below the hold point from t_s for duration_s: what the planner
  // follows while holding.
  planning::SampledPath holdPath(double t_s, double duration_s) const {
    const Eigen::Vector3d point = hold_position_ - planner_.options().offset;
    planning::SampledPath path;
    path.times = {t_s, t_s + duration_s};
    path.positions = {point, point};
    return path;
  }

  // The target path the planner follows now.
  planning::SampledPath prediction(std::int64_t t_ns) {
    if (pursuit_.mode() == PursuitMode::kSearch) return nominal_route_;
    if (pursuit_.mode() == PursuitMode::kSweep) return sweep_path_;
    if (pursuit_.mode() == PursuitMode::kHold) return holdPath(seconds(t_ns), planner_.options().longestDuration());
    ekf_.propagateTo(t_ns);
    if (predictsFromLastSighting()) return lostPath(t_ns, planner_.options().longestDuration());
    target::TargetPredictionOptions prediction_options;
    prediction_options.horizon_s = planner_.options().longestDuration();
    prediction_options.dt_s = options_.prediction_dt_s;
    return pathOf(target::predictTarget(ekf_, prediction_options));
  }

  void replan(std::int64_t t_ns) {
    now_ns_ = t_ns;
    const double t_s = seconds(t_ns);
    const planning::SampledPath path = prediction(t_ns);
    if (path.times.empty()) return;
    planning::PlannerState start;
    start.time = t_s;
    if (trajectory_ && t_s < trajectory_->endTime()) {
      // From the trajectory being flown, so that the setpoints stay continuous.
      start.position = trajectory_->evaluate(t_s, 0);
      start.velocity = trajectory_->evaluate(t_s, 1);
      start.acceleration = trajectory_->evaluate(t_s, 2);
    } else {
      start.position = trajectory_ ? trajectory_->evaluate(trajectory_->endTime(), 0) : rest_position_;
    }
    ReplanRecord record;
    record.t_s = t_s;
    record.horizon_s = horizon();
    record.result = planner_.plan(start, path, grid_, record.horizon_s, climb());
    const planning::PlanStatus status = record.result.status;
    record.adopted = status == planning::PlanStatus::kOk || status == planning::PlanStatus::kFallback;
    if (record.adopted) trajectory_ = record.result.trajectory;
    if (status != last_plan_status_) {
      if (status != planning::PlanStatus::kOk) {
        emit(std::string("plan_") + planning::toString(status),
             record.adopted ? record.result.message : record.result.message + "; keeping the previous trajectory");
      } else if (last_plan_status_ != planning::PlanStatus::kInvalidInput) {
        emit("plan_ok", "tracking trajectories again");
      }
      last_plan_status_ = status;
    }
    for (LoopObserver* observer : observers_) observer->onReplan(record);
  }

  // How much higher than the offset the UAV flies: lost_climb_m (within the room) while it
  // looks for a target it has lost, else 0. Starting to climb is an event.
  double climb() {
    const bool searching = pursuit_.everTracked() && (predictsFromLastSighting() || pursuit_.mode() != PursuitMode::kTrack);
    const bool climbing = searching && lost_climb_m_ > 0.0;
    if (climbing && !climbing_) {
      emit("search_climb", fmt::format("climbing {:.2f} m to widen the camera's view", lost_climb_m_));
    }
    climbing_ = climbing;
    return climbing ? lost_climb_m_ : 0.0;
  }

  // lost_climb_m, less what the room's ceiling does not leave above the tracking height.
  double roomForClimb() const {
    const double ceiling_z = flyableRoom(scenario_).max.z();
    const double tracking_z = tag_z_ + planner_.options().offset.z();
    return std::clamp(ceiling_z - tracking_z, 0.0, options_.lost_climb_m);
  }

  // The horizon planned over: adapted to the track while tracking, at most
  // planner.lost_horizon while the target is predicted from its last sighting; the longest
  // while searching the nominal route or holding, which do not depend on the estimate.
  double horizon() const {
    const double longest = planner_.options().horizon;
    if (pursuit_.mode() != PursuitMode::kTrack) return longest;
    HorizonInputs inputs;
    inputs.max_s = longest;
    inputs.target_speed_m_s = ekf_.speedMps();
    inputs.target_turn_rate_rad_s = ekf_.state()[target::ctrv::kThetaDot];
    inputs.tracking_height_m = planner_.options().offset.z();
    inputs.narrow_half_fov_rad = narrow_half_fov_rad_;
    inputs.target_lost = predictsFromLastSighting();
    return trustedHorizon(inputs, horizon_options_);
  }

  // Yaw reference: the tag camera (body x) towards the target, or a turn while holding or
  // sweeping.
  std::pair<double, double> yawReference(const control::VehicleState& vehicle, double dt_s) {
    if (pursuit_.mode() == PursuitMode::kHold || pursuit_.mode() == PursuitMode::kSweep) {
      hold_yaw_ = common::wrapAngle(hold_yaw_ + options_.search_yaw_rate_rad_s * dt_s);
      return {hold_yaw_, options_.search_yaw_rate_rad_s};
    }
    const Eigen::Vector3d target =
        pursuit_.mode() == PursuitMode::kSearch ? nominal_route_.at(seconds(now_ns_)) : lastPredictedTarget();
    // Right above the target the bearing is undefined: keep the last reference. (Falling
    // back to the target's heading made the reference jump by up to π, and the saturated
    // yaw demand cost the mixer enough thrust for a 3.7 m/s² dip.)
    hold_yaw_ = control::yawTowards(vehicle.p_world, target, hold_yaw_, kMinYawDistance_m);
    return {hold_yaw_, 0.0};
  }

  // The reference at t and the estimate it is flown on, recorded (the recording timed
  // apart from the control; the vehicle's own loops follow the reference).
  std::pair<control::VehicleState, control::FlatReference> control(std::int64_t t_ns) {
    control::VehicleState vehicle;
    control::FlatReference reference;
    {
      const StageTimer timer(&times_.control_ms);
      now_ns_ = t_ns;
      vehicle = estimate();
      reference.p_world = rest_position_;
      if (trajectory_) reference = referenceAt(*trajectory_, seconds(t_ns));
      const auto [yaw_ref, yaw_rate_ref] = yawReference(vehicle, 1.0 / options_.control_rate_hz);
      reference.yaw_rad = yaw_ref;
      reference.yaw_rate_rad_s = yaw_rate_ref;
    }
    record(seconds(t_ns), vehicle, reference);
    return {vehicle, reference};
  }

  void record(double t_s, const control::VehicleState& vehicle, const control::FlatReference& reference) {
    LoopSample sample;
    sample.t_s = t_s;
    const sim::QuadrotorState& state = vehicle_->state();
    sample.uav_truth = state;
    sample.a_world_truth = vehicle_->accelerationWorld();
    sample.uav_estimate = vehicle;
    sample.setpoint = reference;
    const sim::UgvState ugv = ugv_path_.sample(t_s);
    sample.target_truth_xy = ugv.p_world_xy;
    sample.target_truth_heading_rad = ugv.heading_rad;
    if (ekf_.trackStatus() == target::TrackStatus::kTracking || ekf_.trackStatus() == target::TrackStatus::kLost) {
      sample.target_estimate = Eigen::Vector3d(ekf_.positionXy().x(), ekf_.positionXy().y(), ekf_.headingRad());
    }
    const Eigen::Vector2d desired_xy = ugv.p_world_xy + planner_.options().offset.head<2>();
    sample.tracking_error_xy_m = (state.p_world.head<2>() - desired_xy).norm();
    const sim::CollisionResult collision =
        sim::checkSphereCollision(state.p_world, scenario_.uav.radius, scenario_.world.obstacles, scenario_.world.bounds);
    sample.clearance_m = collision.clearance_m;
    sample.collision = collision.collision;
    sample.target_visible = target_visible_;
    sample.odometry_status = odometry_->status();
    const StageTimer timer(&times_.observers_ms);
    for (LoopObserver* observer : observers_) observer->onSample(sample);
  }

  // Below this horizontal distance the direction to the target is too uncertain to yaw to.
  static constexpr double kMinYawDistance_m = 0.3;

  const scenario::Scenario& scenario_;
  TrackingLoopOptions options_;
  StageTimes times_;  ///< before the parts that add to it
  std::vector<LoopObserver*> observers_;
  SensorRig rig_;
  sim::QuadrotorParameters parameters_;
  sim::UgvPath ugv_path_;
  map::VoxelGrid grid_;
  double tag_z_;  ///< the tag's height in the world: the floor plus target.height
  planning::TrackingPlanner planner_;
  HorizonOptions horizon_options_;
  planning::SampledPath nominal_route_;
  TargetSensor sensor_;
  target::TargetEkf ekf_;
  std::optional<target::TargetEkf> last_seen_;  ///< the filter right after its last accepted detection
  planning::SampledPath lost_path_;             ///< lostPath's roll-out
  std::int64_t lost_path_sighting_ns_ = -1;     ///< the sighting it was rolled out from
  PursuitStateMachine pursuit_;
  VioOdometry* vio_ = nullptr;  ///< odometry_, when it is the VIO (for its report)
  std::unique_ptr<Odometry> odometry_;
  std::optional<sim::ImuSimulator> imu_;        ///< when the odometry reads the IMU
  std::optional<StereoCameras> stereo_cameras_;  ///< when it reads the stereo pair
  std::int64_t next_imu_ns_ = 0;  ///< loop time of the IMU's next tick
  std::uint64_t imu_tick_ = 0;
  std::int64_t sensor_offset_ns_ = 0;  ///< the sensors' clock minus the loop's: the warm-up
  bool odometry_usable_ = true;  ///< the estimate can be flown on (else hold at rest_position_)
  std::unique_ptr<Vehicle> vehicle_;
  std::optional<planning::BezierTrajectory> trajectory_;
  planning::PlanStatus last_plan_status_ = planning::PlanStatus::kInvalidInput;
  bool target_visible_ = false;
  Eigen::Vector3d hold_position_;  ///< the pursuit's hold point (target plus offset)
  SweepOptions sweep_options_;      ///< the sweep's spacing and speed (startSweep)
  planning::SampledPath sweep_path_;  ///< the sweep's spiral, as a target path
  double lost_climb_m_ = 0.0;  ///< the climb the room leaves (roomForClimb)
  double narrow_half_fov_rad_ = 0.0;  ///< the tag camera's smaller half field of view
  bool climbing_ = false;      ///< the last replan climbed to search
  Eigen::Vector3d rest_position_;  ///< flown to without a trajectory: the start, or where the odometry failed
  double hold_yaw_ = 0.0;
  std::uint64_t frame_ = 0;
  std::int64_t now_ns_ = 0;
};

}  // namespace

std::optional<TargetSource> parseTargetSource(const std::string& text) {
  if (text == "truth") return TargetSource::kTruth;
  if (text == "tag") return TargetSource::kTag;
  return std::nullopt;
}

std::optional<OdometrySource> parseOdometrySource(const std::string& text) {
  if (text == "truth") return OdometrySource::kTruth;
  if (text == "vio") return OdometrySource::kVio;
  return std::nullopt;
}

const char* toString(OdometrySource source) { return source == OdometrySource::kVio ? "vio" : "truth"; }

target::TargetEkfOptions TrackingLoopOptions::defaultLoopEkfOptions() {
  target::TargetEkfOptions ekf;
  ekf.initialisation = target::EkfInitialisation::kTwoDetections;
  return ekf;
}

target::TargetEkfOptions TrackingLoopOptions::targetEkfOptions() const {
  target::TargetEkfOptions used = ekf;
  used.lost_timeout_s = lost_after_s;
  return used;
}

bool TrackingLoopOptions::isValid(std::string* error) const {
  auto positive = [](double value) { return value > 0.0 && std::isfinite(value); };
  if (!positive(duration_s) || duration_s > 3600.0) return common::reportInvalid(error, "duration must lie in (0, 3600] s");
  if (!positive(control_rate_hz) || control_rate_hz < 100.0 || control_rate_hz > 1000.0) {
    return common::reportInvalid(error, "control rate must lie in [100, 1000] Hz");
  }
  if (!positive(inner_loop_rate_hz) || inner_loop_rate_hz < control_rate_hz || inner_loop_rate_hz > 2000.0) {
    return common::reportInvalid(error, "inner loop rate must lie in [control rate, 2000] Hz");
  }
  if (std::llround(1e9 / control_rate_hz) % std::llround(1e9 / inner_loop_rate_hz) != 0) {
    return common::reportInvalid(error, "the control period must be a multiple of the inner loop's");
  }
  if (!positive(replan_rate_hz) || replan_rate_hz > control_rate_hz) {
    return common::reportInvalid(error, "replan rate must lie in (0, control rate]");
  }
  if (!positive(prediction_dt_s)) return common::reportInvalid(error, "prediction dt must be > 0");
  if (!positive(lost_after_s) || !positive(hold_after_s) || hold_after_s < lost_after_s) {
    return common::reportInvalid(error, "need 0 < lost_after_s <= hold_after_s");
  }
  if (!std::isfinite(search_yaw_rate_rad_s)) return common::reportInvalid(error, "search yaw rate must be finite");
  if (!(lost_turn_rate_decay_s > 0.0) || !(lost_speed_decay_s > 0.0)) {
    return common::reportInvalid(error, "the lost target's decay times must be > 0");
  }
  if (!(lost_climb_m >= 0.0) || !std::isfinite(lost_climb_m)) return common::reportInvalid(error, "lost climb must be >= 0");
  if (!positive(sweep_speed_m_s)) return common::reportInvalid(error, "sweep speed must be > 0");
  if (!pursuitOptions().isValid(error)) return false;
  if (!(truth_position_noise_m >= 0.0) || !(truth_heading_noise_rad >= 0.0) ||
      !std::isfinite(truth_position_noise_m + truth_heading_noise_rad)) {
    return common::reportInvalid(error, "truth noise must be finite and >= 0");
  }
  if (!odometryNoiseOptions().isValid(error)) return false;
  if (odometry == OdometrySource::kVio && !odometryNoiseOptions().exact()) {
    return common::reportInvalid(error, "odometry noise and drift apply to the truth odometry only");
  }
  if (!vio.isValid(error)) return false;
  if (render_threads < 1 || render_threads > 64) return common::reportInvalid(error, "render threads must be 1..64");
  if (!(min_thrust_fraction > 0.0 && max_thrust_fraction > min_thrust_fraction && max_thrust_fraction <= 1.0)) {
    return common::reportInvalid(error, "thrust range must satisfy 0 < min < max <= 1 (fractions of full thrust)");
  }
  std::string ekf_error;
  if (!targetEkfOptions().isValid(&ekf_error)) return common::reportInvalid(error, "ekf: " + ekf_error);
  return true;
}

LoopOutcome runTrackingLoop(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
                            const std::vector<LoopObserver*>& observers, const std::atomic<bool>* stop) {
  return runTrackingLoop(scenario, options, observers, stop, nullptr);
}

LoopOutcome runTrackingLoop(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
                            const std::vector<LoopObserver*>& observers, const std::atomic<bool>* stop,
                            std::unique_ptr<Odometry> odometry) {
  return runTrackingLoop(scenario, options, observers, stop, std::move(odometry), nullptr);
}

LoopOutcome runTrackingLoop(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
                            const std::vector<LoopObserver*>& observers, const std::atomic<bool>* stop,
                            std::unique_ptr<Odometry> odometry, std::unique_ptr<Vehicle> vehicle) {
  std::string error;
  if (!options.isValid(&error)) throw common::InputError(error);
  if (!horizonOptions(scenario).isValid(&error)) throw common::InputError(scenario.source + ": " + error);
  TrackingLoop loop(scenario, options, observers, std::move(odometry), std::move(vehicle));
  return loop.run(stop);
}

}  // namespace quadtrack::system
