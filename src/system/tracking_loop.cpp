#include "system/tracking_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "common/angles.hpp"
#include "common/input_error.hpp"
#include "common/rotation.hpp"
#include "common/validation.hpp"
#include "sim/collision.hpp"
#include "sim/imu_model.hpp"
#include "system/odometry.hpp"
#include "system/fault_injector.hpp"
#include "system/planning_map.hpp"
#include "system/rig_cameras.hpp"
#include "system/simulated_vehicle.hpp"
#include "system/sim_setup.hpp"
#include "system/tracking_core.hpp"
#include "target/tag_measurement.hpp"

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

// The UGV measurement z = [px, py, θ] of eq. (3) from truth (`--target truth`): the UGV's
// true pose plus noise, whenever the tag centre lies in the camera's view.
class TruthTargetSensor {
 public:
  TruthTargetSensor(const scenario::Scenario& scenario, const RigCamera& camera, const TrackingLoopOptions& options)
      : camera_(camera),
        T_ugv_tag_(target::flatTagMount(scenario.target.height)),
        truth_position_noise_m_(options.truth_position_noise_m),
        truth_heading_noise_rad_(options.truth_heading_noise_rad),
        rng_(scenario.seed * 7919 + 17) {}

  // z for the UAV and the UGV (at T_world_ugv) where they truly are, or nullopt when the
  // target is not seen.
  std::optional<Eigen::Vector3d> measure(const sim::QuadrotorState& uav_truth, const Eigen::Isometry3d& T_world_ugv,
                                         const sim::UgvState& ugv) {
    const Eigen::Isometry3d T_world_cam = poseOf(uav_truth) * camera_.T_body_cam;
    const Eigen::Vector3d p_tag_world = T_world_ugv * T_ugv_tag_.translation();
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

 private:
  RigCamera camera_;
  Eigen::Isometry3d T_ugv_tag_;
  double truth_position_noise_m_;
  double truth_heading_noise_rad_;
  std::mt19937_64 rng_;
};

// The simulation around the tracking core: the vehicle, the UGV, the sensors rendered and
// simulated from the truth, the warm-up, the metrics and the schedule; runTrackingLoop
// drives it.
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
        truth_sensor_(scenario, rig_.tag_camera, options),
        faults_(scenario.faults, scenario.seed),
        core_(scenario, options, observers, odometry ? std::move(odometry) : makeOdometry(), rig_.tag_camera),
        vehicle_(vehicle ? std::move(vehicle) : std::make_unique<SimulatedVehicle>(scenario, options)) {
    if (options.target == TargetSource::kTag) tag_camera_.emplace(scenario, rig_, options.render_threads);
    if (core_.odometry().usesSensors()) {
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
    core_.start(0);
    if (imu_ && next_imu_ns_ <= 0) addImuSample(0);
    if (faults_.spec().clock.jitter_ms > 0.0) {
      emit(0, "fault_clock_jitter",
           fmt::format("the IMU's and the stereo pairs' stamps jitter by {:.2f} ms (std. dev.)", faults_.spec().clock.jitter_ms));
    }
    for (std::int64_t t_ns = 0; t_ns <= end_ns; t_ns += control_ns) {
      outcome.sim_time_s = seconds(t_ns);
      injectFaults(t_ns, control_ns);
      {
        const StageTimer timer(&times_.vio_wait_ms);
        core_.advanceOdometry(t_ns, t_ns + sensor_offset_ns_, vehicle_->state());
      }
      if (stop != nullptr && stop->load()) {
        outcome.interrupted = true;
        emit(t_ns, "interrupted", "stopped before the end of the run");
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
        core_.replan(t_ns);
        next_replan_ns += replan_ns;
      }
      const auto [estimate, reference] = control(t_ns);
      const StageTimer timer(&times_.dynamics_ms);
      vehicle_->fly(t_ns, control_ns, estimate, reference, imu_ ? this : nullptr);
      if (const std::string lost = vehicle_->lostReason(); !lost.empty()) {
        outcome.interrupted = true;
        emit(t_ns, "vehicle_lost", lost);
        break;
      }
      if (!sim::isFinite(vehicle_->state())) {
        outcome.diverged = true;
        emit(t_ns, "diverged", "the vehicle state became non-finite");
        break;
      }
    }
    if (vio_ != nullptr) outcome.vio = vio_->report();
    outcome.faults = fault_counts_;
    outcome.stages = times_;
    return outcome;
  }

 private:
  std::int64_t frameTimeNs(std::uint64_t frame) const {
    return std::llround(static_cast<double>(frame) * 1e9 / rig_.tag_camera.rate_hz);
  }

  // The fault windows that open or close by t (events) and the VIO resets due by t.
  void injectFaults(std::int64_t t_ns, std::int64_t control_ns) {
    const double after_s = t_ns == 0 ? -1.0 : seconds(t_ns - control_ns);
    for (const FaultTransition& transition : faults_.transitions(after_s, seconds(t_ns))) {
      emit(t_ns, transition.kind, transition.detail);
    }
    if (!faults_.vioResetDue(after_s, seconds(t_ns))) return;
    ++fault_counts_.vio_resets;
    const bool restartable = core_.odometry().usesSensors();
    emit(t_ns, "fault_vio_reset",
         restartable ? "the estimator is restarted from nothing" : "the odometry has no estimator to restart (truth)");
    core_.restartOdometry(t_ns, t_ns + sensor_offset_ns_);
  }

  // Whether the frame of `stream` at t arrives (mission frames only; the warm-up has no
  // faults); a lost one is counted, and a dropped one is an event.
  bool frameArrives(CameraStream stream, std::uint64_t frame, std::int64_t t_ns) {
    if (t_ns < 0) return true;
    const FrameLoss loss = faults_.cameraFrame(stream, frame, seconds(t_ns));
    if (loss == FrameLoss::kNone) return true;
    ++(stream == CameraStream::kStereo ? fault_counts_.stereo_pairs_lost : fault_counts_.tag_frames_lost);
    if (loss == FrameLoss::kDropped) {
      emit(t_ns, "fault_camera_drop", stream == CameraStream::kStereo ? "stereo pair dropped" : "tag-camera frame dropped");
    }
    return false;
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
    // Sampled at every tick, delivered or not, so that the IMU's noise stream stays the same.
    const common::ImuSample sample = imu_->sample(t_ns + sensor_offset_ns_, kinematics, state.rotor_speeds);
    const std::uint64_t index = imu_tick_;
    next_imu_ns_ = std::llround(static_cast<double>(++imu_tick_) * 1e9 / rig_.imu.rate_hz) - sensor_offset_ns_;
    if (t_ns >= 0 && faults_.imuGap(seconds(t_ns))) {
      ++fault_counts_.imu_readings_lost;
      return;
    }
    bool spiked = false;
    common::ImuSample reading = t_ns >= 0 ? faults_.imuReading(sample, index, &spiked) : sample;
    if (spiked) {
      ++fault_counts_.imu_outliers;
      emit(t_ns, "fault_imu_outlier", "an IMU reading spiked on every axis");
    }
    if (t_ns >= 0) reading.t_ns += faults_.imuStampJitterNs(index);
    for (LoopObserver* observer : observers_) observer->onImu(reading);
    core_.addImu(reading);
  }
  void addImuSample(std::int64_t t_ns) { tick(t_ns, vehicle_->state(), vehicle_->kinematics()); }

  // The stereo pair exposed around the true pose at t, for the VIO (frame: the noise and
  // gain key), stamped on the cameras' clock: time_offset late on the IMU's.
  void renderStereo(std::int64_t t_ns, std::uint64_t frame) {
    if (!frameArrives(CameraStream::kStereo, frame, t_ns)) return;
    const StageTimer timer(&times_.render_stereo_ms);
    const double ugv_t_s = std::max(0.0, seconds(t_ns));  // the UGV waits out the warm-up
    const Eigen::Isometry3d T_world_ugv = ugvPose(ugv_path_.sample(ugv_t_s), scenario_.world.bounds.min.z());
    std::array<common::GrayImage, 2> pair = stereo_cameras_->take(T_world_ugv, bodyMotionOf(vehicle_->state()), frame);
    const std::int64_t jitter_ns = t_ns >= 0 ? faults_.stereoStampJitterNs(frame) : 0;
    const std::int64_t stamp_ns = t_ns + sensor_offset_ns_ + std::llround(rig_.exposure.time_offset_s * 1e9) + jitter_ns;
    for (LoopObserver* observer : observers_) observer->onStereoPair(stamp_ns, pair[0], pair[1]);
    core_.addStereoPair(stamp_ns, std::move(pair[0]), std::move(pair[1]));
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
      vehicle_->holdDuringWarmUp();
      core_.advanceOdometry(t_ns, t_ns + sensor_offset_ns_, vehicle_->state());
      if (next_pair_ns <= t_ns) {
        renderStereo(t_ns, kWarmUpFrames + pair);
        next_pair_ns = -warmup_ns + std::llround(static_cast<double>(++pair) * 1e9 / rig_.stereo[0].rate_hz);
      }
      while (next_imu_ns_ <= t_ns + control_ns) addImuSample(next_imu_ns_);
    }
  }

  // An event of the simulation (the core reports its own).
  void emit(std::int64_t t_ns, const std::string& kind, const std::string& detail) {
    const LoopEvent event{seconds(t_ns), kind, detail};
    for (LoopObserver* observer : observers_) observer->onEvent(event);
  }

  // One tag-camera frame at t: the target's measurement into the core.
  void sense(std::int64_t t_ns) {
    if (!frameArrives(CameraStream::kTag, frame_, t_ns)) {
      // No image: no measurement at the frame's time (the EKF propagates, the target is not seen).
      core_.observeTargetCandidates(t_ns, {});
      return;
    }
    const sim::UgvState ugv = ugv_path_.sample(seconds(t_ns));
    const Eigen::Isometry3d T_world_ugv = ugvPose(ugv, scenario_.world.bounds.min.z());
    const bool occluded = faults_.tagOccluded(seconds(t_ns));
    if (occluded) ++fault_counts_.tag_frames_occluded;
    if (options_.target == TargetSource::kTruth) {
      std::vector<Eigen::Vector3d> candidates;
      if (!occluded) {
        if (auto z = truth_sensor_.measure(vehicle_->state(), T_world_ugv, ugv)) candidates.push_back(*z);
      }
      observeWithGhost(t_ns, std::move(candidates));
      return;
    }
    // The image comes from the true pose; its interpretation (the core's) uses the estimate.
    common::GrayImage image;
    {
      const StageTimer timer(&times_.render_tag_camera_ms);
      image = tag_camera_->take(T_world_ugv, bodyMotionOf(vehicle_->state()), frame_);
      if (occluded) coverTag(T_world_ugv, &image);
    }
    for (LoopObserver* observer : observers_) observer->onTagImage(t_ns, image);
    const StageTimer timer(&times_.detect_tag_ms);
    observeWithGhost(t_ns, core_.measureTags(image));
  }

  // The frame's measurements into the core, with a ghost tag among them when one strikes
  // (placed first: the core must not take the first candidate for the real one).
  void observeWithGhost(std::int64_t t_ns, std::vector<Eigen::Vector3d> candidates) {
    const std::optional<Eigen::Vector3d> ghost = ghostMeasurement(faults_.ghostTag(frame_));
    if (ghost) candidates.insert(candidates.begin(), *ghost);
    const std::optional<std::size_t> accepted = core_.observeTargetCandidates(t_ns, candidates);
    if (!ghost) return;
    ++fault_counts_.ghost_tags;
    const bool ghost_accepted = accepted == std::size_t{0};
    if (ghost_accepted) ++fault_counts_.ghost_tags_accepted;
    emit(t_ns, "fault_tag_ghost",
         fmt::format("a false detection at ({:.2f}, {:.2f}): {}", ghost->x(), ghost->y(),
                     ghost_accepted ? "accepted inside the EKF's gate" : "rejected"));
  }

  // The measurement a ghost tag at image fractions (u, v) gives: the floor point of the tag's
  // height on that pixel's ray, with the drawn heading (nullopt: no ghost, or a ray that
  // misses the tag's plane).
  std::optional<Eigen::Vector3d> ghostMeasurement(const std::optional<Eigen::Vector3d>& draw) const {
    if (!draw) return std::nullopt;
    const RigCamera& camera = rig_.tag_camera;
    const Eigen::Vector2d pixel(draw->x() * camera.spec.width, draw->y() * camera.spec.height);
    const std::optional<Eigen::Vector2d> xy = camera.spec.intrinsics.undistortPixel(pixel);
    if (!xy) return std::nullopt;
    const Eigen::Isometry3d T_world_cam = poseOf(vehicle_->state()) * camera.T_body_cam;
    const Eigen::Vector3d ray_world = T_world_cam.linear() * Eigen::Vector3d(xy->x(), xy->y(), 1.0);
    const double tag_z = scenario_.world.bounds.min.z() + scenario_.target.height;
    const double depth = (tag_z - T_world_cam.translation().z()) / ray_world.z();
    if (!(depth > 0.0)) return std::nullopt;
    const Eigen::Vector3d p_world = T_world_cam.translation() + depth * ray_world;
    return Eigen::Vector3d(p_world.x(), p_world.y(), common::wrapAngle(2.0 * std::numbers::pi * draw->z()));
  }

  // Covers the tag's image with a mid-grey patch a quarter wider than the tag's outline,
  // as a hand or a branch in front of it would (the detector then finds nothing there).
  void coverTag(const Eigen::Isometry3d& T_world_ugv, common::GrayImage* image) const {
    const RigCamera& camera = rig_.tag_camera;
    const Eigen::Isometry3d T_cam_tag =
        (poseOf(vehicle_->state()) * camera.T_body_cam).inverse() * T_world_ugv * target::flatTagMount(scenario_.target.height);
    const double half = 0.625 * scenario_.target.tag.size;
    Eigen::AlignedBox2d outline;
    for (const double x : {-half, half}) {
      for (const double y : {-half, half}) {
        if (const auto pixel = camera.spec.intrinsics.project(T_cam_tag * Eigen::Vector3d(x, y, 0.0))) outline.extend(*pixel);
      }
    }
    if (outline.isEmpty()) return;
    const int x0 = std::clamp(static_cast<int>(std::floor(outline.min().x())), 0, image->width);
    const int x1 = std::clamp(static_cast<int>(std::ceil(outline.max().x())), 0, image->width);
    const int y0 = std::clamp(static_cast<int>(std::floor(outline.min().y())), 0, image->height);
    const int y1 = std::clamp(static_cast<int>(std::ceil(outline.max().y())), 0, image->height);
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) image->at(x, y) = 128;
    }
  }

  // The reference at t and the estimate it is flown on, recorded (the recording timed
  // apart from the control; the vehicle's own loops follow the reference).
  ControlStep control(std::int64_t t_ns) {
    ControlStep step;
    {
      const StageTimer timer(&times_.control_ms);
      step = core_.control(t_ns);
    }
    record(seconds(t_ns), step.estimate, step.reference);
    return step;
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
    sample.target_estimate = core_.targetEstimate();
    const Eigen::Vector2d desired_xy = ugv.p_world_xy + core_.trackingOffset().head<2>();
    sample.tracking_error_xy_m = (state.p_world.head<2>() - desired_xy).norm();
    const sim::CollisionResult collision =
        sim::checkSphereCollision(state.p_world, scenario_.uav.radius, scenario_.world.obstacles, scenario_.world.bounds);
    sample.clearance_m = collision.clearance_m;
    sample.collision = collision.collision;
    sample.target_visible = core_.targetVisible();
    sample.odometry_status = core_.odometry().status();
    const StageTimer timer(&times_.observers_ms);
    for (LoopObserver* observer : observers_) observer->onSample(sample);
  }

  const scenario::Scenario& scenario_;
  TrackingLoopOptions options_;
  StageTimes times_;  ///< before the parts that add to it
  std::vector<LoopObserver*> observers_;
  SensorRig rig_;
  sim::QuadrotorParameters parameters_;
  sim::UgvPath ugv_path_;
  TruthTargetSensor truth_sensor_;               ///< when the target comes from truth
  FaultInjector faults_;                         ///< the scenario's faults
  FaultCounts fault_counts_;
  std::optional<TagCamera> tag_camera_;          ///< when it comes from the tag
  /// The core's odometry, when it is the VIO (for its report); declared before core_, as
  /// makeOdometry sets it while core_ is made.
  VioOdometry* vio_ = nullptr;
  TrackingCore core_;
  std::optional<sim::ImuSimulator> imu_;        ///< when the odometry reads the IMU
  std::optional<StereoCameras> stereo_cameras_;  ///< when it reads the stereo pair
  std::int64_t next_imu_ns_ = 0;  ///< loop time of the IMU's next tick
  std::uint64_t imu_tick_ = 0;
  std::int64_t sensor_offset_ns_ = 0;  ///< the sensors' clock minus the loop's: the warm-up
  std::unique_ptr<Vehicle> vehicle_;
  std::uint64_t frame_ = 0;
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
  if (!(odometry_turn_after_s >= 0.0) || !std::isfinite(odometry_turn_after_s)) {
    return common::reportInvalid(error, "odometry_turn_after_s must be finite and >= 0");
  }
  for (const double value : {drift_speed_m_s, drift_acceleration_m_s2, max_drift_margin_m}) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return common::reportInvalid(error, "drift_speed_m_s, drift_acceleration_m_s2 and max_drift_margin_m must be finite and >= 0");
    }
  }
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
