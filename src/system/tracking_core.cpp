#include "system/tracking_core.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "common/angles.hpp"
#include "common/rotation.hpp"
#include "control/yaw_controller.hpp"
#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "target/tag_pose.hpp"

namespace quadtrack::system {
namespace {

double coreSeconds(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }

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

std::optional<target::TagDetector> tagDetectorFor(const scenario::Scenario& scenario, TargetSource source) {
  if (source != TargetSource::kTag) return std::nullopt;
  target::TagDetectorOptions detector_options;
  detector_options.family = scenario.target.tag.family;
  return std::optional<target::TagDetector>(std::in_place, detector_options);
}

}  // namespace

TrackingCore::TrackingCore(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
                           const std::vector<LoopObserver*>& observers, std::unique_ptr<Odometry> odometry,
                           const RigCamera& tag_camera)
    : scenario_(scenario),
      options_(options),
      observers_(observers),
      tag_camera_(tag_camera),
      grid_(buildPlanningMap(scenario)),
      tag_z_(scenario.world.bounds.min.z() + scenario.target.height),
      planner_(trackingPlannerOptions(scenario)),
      horizon_options_(horizonOptions(scenario)),
      nominal_route_(scenarioTargetPath(scenario)),
      detector_(tagDetectorFor(scenario, options.target)),
      ekf_(options.targetEkfOptions()),
      pursuit_(options.pursuitOptions()),
      odometry_(std::move(odometry)) {
  assert(odometry_ != nullptr);
  measurement_options_.T_ugv_tag = target::flatTagMount(scenario.target.height);
  lost_climb_m_ = roomForClimb();
  narrow_half_fov_rad_ = std::atan(tanNarrowHalfFov(tag_camera_));
  hold_position_ = scenario.uav.start_position;
  rest_position_ = scenario.uav.start_position;
  hold_yaw_ = scenario.uav.start_yaw;
}

void TrackingCore::start(std::int64_t t_ns) {
  now_ns_ = t_ns;
  emit("search", "following the target's nominal route until the first detection");
}

void TrackingCore::addImu(const common::ImuSample& sample) { odometry_->addImu(sample); }

void TrackingCore::addStereoPair(std::int64_t stamp_ns, common::GrayImage left, common::GrayImage right) {
  odometry_->addStereoPair(stamp_ns, std::move(left), std::move(right));
}

void TrackingCore::advanceOdometry(std::int64_t t_ns, std::int64_t t_sensor_ns, const sim::QuadrotorState& truth) {
  now_ns_ = t_ns;
  odometry_->advance(t_sensor_ns, truth);
  watchOdometry();
}

void TrackingCore::restartOdometry(std::int64_t t_ns, std::int64_t t_sensor_ns) {
  now_ns_ = t_ns;
  odometry_->restart(t_sensor_ns);  // the truth sources have nothing to restart
  watchOdometry();
}

void TrackingCore::emit(const std::string& kind, const std::string& detail) {
  const LoopEvent event{coreSeconds(now_ns_), kind, detail};
  for (LoopObserver* observer : observers_) observer->onEvent(event);
}

// The odometry's events, and a hold on its propagated state while it cannot be flown on.
void TrackingCore::watchOdometry() {
  for (const OdometryEvent& event : odometry_->takeEvents()) emit(event.kind, event.detail);
  const OdometryStatus status = odometry_->status();
  const bool usable = status == OdometryStatus::kTracking;
  if (!usable && !odometry_usable_ && status == OdometryStatus::kLost && !held_on_lost_odometry_) {
    // Lost before it first tracked (restarted while initialising): a loss from now on.
    held_on_lost_odometry_ = true;
    odometry_held_since_ns_ = now_ns_;
    open_yaw_.reset();
  }
  if (usable == odometry_usable_) return;
  odometry_usable_ = usable;
  if (usable) {
    // Plan afresh from where the UAV held, on a map grown by what the loss may have drifted.
    if (held_on_lost_odometry_) growDriftMargin(coreSeconds(now_ns_ - odometry_held_since_ns_));
    trajectory_.reset();
    return;
  }
  held_on_lost_odometry_ = status == OdometryStatus::kLost;
  rest_position_ = estimate().p_world;
  odometry_held_since_ns_ = now_ns_;
  open_yaw_.reset();
  trajectory_.reset();
  emit("odometry_hold", fmt::format("odometry {}: holding at ({:.2f}, {:.2f}, {:.2f}) until it tracks again",
                                    toString(odometry_->status()), rest_position_.x(), rest_position_.y(),
                                    rest_position_.z()));
}

// TrackingLoopOptions::drift_speed_m_s: the drift a loss of lost_s may have left in the
// estimate, which the map's obstacles grow by (applyDriftMargin).
void TrackingCore::growDriftMargin(double lost_s) {
  const double drift_m = options_.drift_speed_m_s * lost_s + 0.5 * options_.drift_acceleration_m_s2 * lost_s * lost_s;
  drift_margin_m_ = std::min(options_.max_drift_margin_m, std::hypot(drift_margin_m_, drift_m));
}

// Grows the map's obstacles towards the drift margin, as far as leaves the plan's start free:
// a start inside the grown obstacles has no corridor, and the UAV would stay where it is,
// which is near an obstacle. Tried again each second as the UAV moves away (re-inflating the
// map costs a pass over it), in half-voxel steps.
void TrackingCore::applyDriftMargin(double t_s, const Eigen::Vector3d& start_world) {
  const double step_m = 0.5 * grid_.resolution();
  if (drift_margin_m_ - grid_margin_m_ < step_m || t_s < next_margin_try_s_) return;
  next_margin_try_s_ = t_s + 1.0;
  for (double margin_m = drift_margin_m_; margin_m >= grid_margin_m_ + step_m; margin_m -= step_m) {
    grid_.inflate(scenario_.uav.radius + margin_m);
    const std::optional<map::VoxelIndex> start = grid_.indexOf(start_world);
    if (!start || !grid_.isFree(*start)) continue;
    grid_margin_m_ = margin_m;
    emit("drift_margin", fmt::format("obstacles grown by {:.2f} m (of {:.2f}) for the estimate's drift over its odometry losses",
                                     grid_margin_m_, drift_margin_m_));
    return;
  }
  grid_.inflate(scenario_.uav.radius + grid_margin_m_);
}

void TrackingCore::observeTagImage(std::int64_t t_ns, const common::GrayImage& image) {
  assert(detector_.has_value());
  observeTargetCandidates(t_ns, measureTags(image));
}

// z of each detection of the configured tag in the image, interpreted on the current estimate.
std::vector<Eigen::Vector3d> TrackingCore::measureTags(const common::GrayImage& image) {
  assert(detector_.has_value());
  const control::VehicleState vehicle = estimate();
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.linear() = vehicle.q_world_body.toRotationMatrix();
  T_world_body.translation() = vehicle.p_world;
  const cv::Mat view(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data()));
  const target::TagDetectionResult detected = detector_->detect(view);
  std::vector<Eigen::Vector3d> measurements;
  if (!detected.ok) return measurements;
  const Eigen::Vector3d expected_normal_cam =
      target::expectedTagNormalCam(T_world_body, tag_camera_.T_body_cam, measurement_options_.T_ugv_tag);
  for (const target::TagDetection& detection : detected.detections) {
    if (detection.id != scenario_.target.tag.id) continue;
    const target::TagPose pose = target::estimateTagPose(detection.corners_px, tag_camera_.spec.intrinsics,
                                                         scenario_.target.tag.size, target::TagPoseOptions{},
                                                         expected_normal_cam);
    if (!pose.ok()) continue;
    const target::TagMeasurement measurement =
        target::measurementFromTag(T_world_body, tag_camera_.T_body_cam, pose.T_cam_tag, measurement_options_);
    if (measurement.ok) measurements.push_back(measurement.z);
  }
  return measurements;
}

// Which of a frame's candidates to give the EKF: the one it accepts (or that confirms its
// track) with the smallest NIS, each tried on a copy of the filter; else the first. A
// ghost tag beside the real one is then gated out instead of displacing it.
std::size_t TrackingCore::chooseCandidate(std::int64_t t_ns, const std::vector<Eigen::Vector3d>& candidates) const {
  std::size_t best = 0;
  double best_nis = INFINITY;
  for (std::size_t k = 0; k < candidates.size() && candidates.size() > 1; ++k) {
    target::TargetEkf trial = ekf_;
    const target::UpdateStatus status = trial.update(t_ns, candidates[k]);
    const bool confirms = status == target::UpdateStatus::kAccepted ||
                          (status == target::UpdateStatus::kInitialised && trial.trackStatus() == target::TrackStatus::kTracking);
    const double nis = trial.lastNis().value_or(0.0);
    if (confirms && nis < best_nis) {
      best = k;
      best_nis = nis;
    }
  }
  return best;
}

std::optional<std::size_t> TrackingCore::observeTargetCandidates(std::int64_t t_ns,
                                                                 const std::vector<Eigen::Vector3d>& candidates) {
  if (candidates.empty()) {
    observeTargetMeasurement(t_ns, std::nullopt);
    return std::nullopt;
  }
  const std::size_t chosen = chooseCandidate(t_ns, candidates);
  observeTargetMeasurement(t_ns, candidates[chosen]);
  if (!target_visible_ || ekf_.trackStatus() != target::TrackStatus::kTracking) return std::nullopt;
  return chosen;
}

void TrackingCore::observeTargetMeasurement(std::int64_t t_ns, const std::optional<Eigen::Vector3d>& z) {
  now_ns_ = t_ns;
  target_visible_ = false;
  if (z) {
    target::UpdateStatus status = ekf_.update(t_ns, *z);
    // Regained far from where the prediction drifted to: start the track afresh.
    if (status == target::UpdateStatus::kRejectedOutlier && ekf_.trackStatus() == target::TrackStatus::kLost) {
      ekf_.reset();
      status = ekf_.update(t_ns, *z);
    }
    target_visible_ = status == target::UpdateStatus::kAccepted || status == target::UpdateStatus::kInitialised;
    // Only a confirmed track is a sighting: a single detection far from the prediction (a
    // ghost tag) would otherwise move the lost target's roll-out and the hold point to it.
    if (target_visible_ && ekf_.trackStatus() == target::TrackStatus::kTracking) last_seen_ = ekf_;
  } else {
    ekf_.propagateTo(t_ns);
  }
  trackTransitions(t_ns);
}

// The track's loss and the pursuit's timers on the clock, between frames: with no frames
// coming (a camera that stopped), nothing else would tell the pursuit that the target is lost.
void TrackingCore::watchTarget(std::int64_t t_ns) {
  if (ekf_.trackStatus() == target::TrackStatus::kUninitialised || t_ns < ekf_.stateTimeNs()) return;
  ekf_.propagateTo(t_ns);
  trackTransitions(t_ns);
}

// The pursuit's transitions at this frame, each as an event (a hold also fixes where).
void TrackingCore::trackTransitions(std::int64_t t_ns) {
  // A track started afresh after a loss is still lost until a second detection confirms it.
  const bool unconfirmed = ekf_.trackStatus() == target::TrackStatus::kTentative && last_seen_.has_value();
  const target::TrackStatus status = unconfirmed ? target::TrackStatus::kLost : ekf_.trackStatus();
  const std::int64_t last_accepted_ns = unconfirmed ? last_seen_->lastAcceptedTimeNs() : ekf_.lastAcceptedTimeNs();
  for (const PursuitEvent event : pursuit_.update(status, t_ns, last_accepted_ns)) {
    if (event == PursuitEvent::kHold) hold_position_ = lastPredictedTarget() + planner_.options().offset;
    if (event == PursuitEvent::kSweep) startSweep(t_ns);
    emit(toString(event), eventDetail(event));
  }
}

std::string TrackingCore::eventDetail(PursuitEvent event) const {
  switch (event) {
    case PursuitEvent::kTargetAcquired:
    case PursuitEvent::kTargetRegained:
      return fmt::format("at ({:.2f}, {:.2f})", ekf_.positionXy().x(), ekf_.positionXy().y());
    case PursuitEvent::kTargetLost: return fmt::format("no accepted detection for {:.2f} s", options_.lost_after_s);
    case PursuitEvent::kHold:
      return fmt::format("lost for {:.1f} s: holding at ({:.2f}, {:.2f}, {:.2f}) and turning to search",
                         options_.hold_after_s, hold_position_.x(), hold_position_.y(), hold_position_.z());
    case PursuitEvent::kSweep: {
      const Eigen::Vector3d centre = sweep_path_.at(coreSeconds(now_ns_));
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
void TrackingCore::startSweep(std::int64_t t_ns) {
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
  if (centre.times.empty()) centre = holdPath(coreSeconds(t_ns), duration_s);
  sweep_path_ = sweepSpiral(centre, coreSeconds(t_ns), duration_s, flyableRoom(scenario_), sweep_options_);
  keepSweepOutOfObstacles();
}

// Moves each point of the sweep whose viewpoint (at the climbed height) is blocked to the
// nearest free voxel at that height within a spacing (a free voxel above or below would
// leave the point where it is): a spiral drawn through a wall pulled the UAV's
// trajectory against the corridor's face, and the tracking error then touched the wall
// (paper_obstacles, held 1 s after the loss, truth measurements: 0.7 mm).
void TrackingCore::keepSweepOutOfObstacles() {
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
Eigen::Vector3d TrackingCore::lastPredictedTarget() {
  Eigen::Vector2d p_xy = ekf_.positionXy();
  if (predictsFromLastSighting()) {
    const planning::SampledPath& path = lostPath(now_ns_, options_.prediction_dt_s);
    if (!path.times.empty()) p_xy = path.at(coreSeconds(now_ns_)).head<2>();
  }
  return Eigen::Vector3d(p_xy.x(), p_xy.y(), tag_z_);
}

bool TrackingCore::predictsFromLastSighting() const {
  const target::TrackStatus status = ekf_.trackStatus();
  return (status == target::TrackStatus::kLost || status == target::TrackStatus::kTentative) && last_seen_.has_value();
}

// The lost target's path (lostTargetPrediction) to at least horizon_s after t_ns, rolled
// out again only for a new sighting or a later end: the yaw reference asks at the control
// rate, within what the last replan rolled out. The samples lie on a grid anchored at the
// sighting whose steps do not depend on the horizon (only the last one is shortened to
// end on it), so a longer roll-out gives the same path up to the shorter one's last step.
const planning::SampledPath& TrackingCore::lostPath(std::int64_t t_ns, double horizon_s) {
  const std::int64_t sighting_ns = last_seen_->stateTimeNs();
  const double end_s = coreSeconds(t_ns) + horizon_s;
  if (lost_path_sighting_ns_ != sighting_ns || lost_path_.times.empty() || lost_path_.times.back() < end_s - 1e-9) {
    lost_path_ = pathOf(lostTargetPrediction(t_ns, std::max(horizon_s, planner_.options().longestDuration())));
    lost_path_sighting_ns_ = sighting_ns;
  }
  return lost_path_;
}

// The lost target's path from its last sighting to horizon_s after t, its turn rate and
// speed decaying (TrackingLoopOptions::lost_turn_rate_decay_s).
target::TargetPrediction TrackingCore::lostTargetPrediction(std::int64_t t_ns, double horizon_s) const {
  target::TargetPredictionOptions options;
  options.dt_s = options_.prediction_dt_s;
  options.horizon_s = std::max(options.dt_s, coreSeconds(t_ns - last_seen_->stateTimeNs()) + horizon_s);
  options.turn_rate_decay_s = options_.lost_turn_rate_decay_s;
  options.speed_decay_s = options_.lost_speed_decay_s;
  return target::predictTarget(*last_seen_, options);
}

planning::SampledPath TrackingCore::pathOf(const target::TargetPrediction& predicted) const {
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
planning::SampledPath TrackingCore::holdPath(double t_s, double duration_s) const {
  const Eigen::Vector3d point = hold_position_ - planner_.options().offset;
  planning::SampledPath path;
  path.times = {t_s, t_s + duration_s};
  path.positions = {point, point};
  return path;
}

// The target path the planner follows now.
planning::SampledPath TrackingCore::prediction(std::int64_t t_ns) {
  if (pursuit_.mode() == PursuitMode::kSearch) return nominal_route_;
  if (pursuit_.mode() == PursuitMode::kSweep) return sweep_path_;
  if (pursuit_.mode() == PursuitMode::kHold) return holdPath(coreSeconds(t_ns), planner_.options().longestDuration());
  ekf_.propagateTo(t_ns);
  if (predictsFromLastSighting()) return lostPath(t_ns, planner_.options().longestDuration());
  target::TargetPredictionOptions prediction_options;
  prediction_options.horizon_s = planner_.options().longestDuration();
  prediction_options.dt_s = options_.prediction_dt_s;
  return pathOf(target::predictTarget(ekf_, prediction_options));
}

void TrackingCore::replan(std::int64_t t_ns) {
  now_ns_ = t_ns;
  watchTarget(t_ns);
  // Whether the planner may use the estimate (the VIO tracks, or the truth).
  if (!odometry_usable_) return;
  const double t_s = coreSeconds(t_ns);
  const planning::SampledPath path = prediction(t_ns);
  if (path.times.empty()) return;
  const planning::PlannerState start = replanStart(t_s);
  applyDriftMargin(t_s, start.position);
  ReplanRecord record;
  record.t_s = t_s;
  record.horizon_s = horizon();
  record.result = planner_.plan(start, path, grid_, record.horizon_s, climb());
  record.target_path = path;
  const planning::PlanStatus status = record.result.status;
  record.adopted = status == planning::PlanStatus::kOk || status == planning::PlanStatus::kFallback;
  adopt(record);
  for (LoopObserver* observer : observers_) observer->onReplan(record);
}

// Where a plan at t_s starts: on the trajectory being flown, else where it ended or the rest.
planning::PlannerState TrackingCore::replanStart(double t_s) const {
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
  return start;
}

// Swaps an adopted plan in; a change of the plans' status is an event.
void TrackingCore::adopt(const ReplanRecord& record) {
  const planning::PlanStatus status = record.result.status;
  if (record.adopted) trajectory_ = record.result.trajectory;
  if (status == last_plan_status_) return;
  if (status != planning::PlanStatus::kOk) {
    emit(std::string("plan_") + planning::toString(status),
         record.adopted ? record.result.message : record.result.message + "; keeping the previous trajectory");
  } else if (last_plan_status_ != planning::PlanStatus::kInvalidInput) {
    emit("plan_ok", "tracking trajectories again");
  }
  last_plan_status_ = status;
}

// How much higher than the offset the UAV flies: lost_climb_m (within the room) while it
// looks for a target it has lost, else 0. Starting to climb is an event.
double TrackingCore::climb() {
  const bool searching = pursuit_.everTracked() && (predictsFromLastSighting() || pursuit_.mode() != PursuitMode::kTrack);
  const bool climbing = searching && lost_climb_m_ > 0.0;
  if (climbing && !climbing_) {
    emit("search_climb", fmt::format("climbing {:.2f} m to widen the camera's view", lost_climb_m_));
  }
  climbing_ = climbing;
  return climbing ? lost_climb_m_ : 0.0;
}

// lost_climb_m, less what the room's ceiling does not leave above the tracking height.
double TrackingCore::roomForClimb() const {
  const double ceiling_z = flyableRoom(scenario_).max.z();
  const double tracking_z = tag_z_ + planner_.options().offset.z();
  return std::clamp(ceiling_z - tracking_z, 0.0, options_.lost_climb_m);
}

// The horizon planned over: adapted to the track while tracking, at most
// planner.lost_horizon while the target is predicted from its last sighting; the longest
// while searching the nominal route or holding, which do not depend on the estimate.
double TrackingCore::horizon() const {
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
// sweeping; in a long odometry loss, the stereo pair to the most open view (odometry_turn_after_s).
std::pair<double, double> TrackingCore::yawReference(const control::VehicleState& vehicle, double dt_s) {
  const bool long_loss = !odometry_usable_ && odometry_->status() == OdometryStatus::kLost &&
                         coreSeconds(now_ns_ - odometry_held_since_ns_) >= options_.odometry_turn_after_s;
  if (long_loss) {
    if (!open_yaw_) open_yaw_ = mostOpenYaw(grid_, rest_position_, common::yawOf(vehicle.q_world_body), kOpenViewRange_m);
    hold_yaw_ = *open_yaw_;
    return {hold_yaw_, 0.0};
  }
  if (pursuit_.mode() == PursuitMode::kHold || pursuit_.mode() == PursuitMode::kSweep) {
    hold_yaw_ = common::wrapAngle(hold_yaw_ + options_.search_yaw_rate_rad_s * dt_s);
    return {hold_yaw_, options_.search_yaw_rate_rad_s};
  }
  const Eigen::Vector3d target =
      pursuit_.mode() == PursuitMode::kSearch ? nominal_route_.at(coreSeconds(now_ns_)) : lastPredictedTarget();
  // Right above the target the bearing is undefined: keep the last reference. (Falling
  // back to the target's heading made the reference jump by up to π, and the saturated
  // yaw demand cost the mixer enough thrust for a 3.7 m/s² dip.)
  hold_yaw_ = control::yawTowards(vehicle.p_world, target, hold_yaw_, kMinYawDistance_m);
  return {hold_yaw_, 0.0};
}

ControlStep TrackingCore::control(std::int64_t t_ns) {
  now_ns_ = t_ns;
  ControlStep step;
  step.estimate = estimate();
  step.reference.p_world = rest_position_;
  if (trajectory_) step.reference = referenceAt(*trajectory_, coreSeconds(t_ns));
  const auto [yaw_ref, yaw_rate_ref] = yawReference(step.estimate, 1.0 / options_.control_rate_hz);
  step.reference.yaw_rad = yaw_ref;
  step.reference.yaw_rate_rad_s = yaw_rate_ref;
  return step;
}

std::optional<Eigen::Vector3d> TrackingCore::targetEstimate() const {
  if (ekf_.trackStatus() != target::TrackStatus::kTracking && ekf_.trackStatus() != target::TrackStatus::kLost) {
    return std::nullopt;
  }
  return Eigen::Vector3d(ekf_.positionXy().x(), ekf_.positionXy().y(), ekf_.headingRad());
}

std::optional<Eigen::Matrix3d> TrackingCore::targetCovariance() const {
  if (!targetEstimate()) return std::nullopt;
  const std::array<Eigen::Index, 3> rows = {target::ctrv::kPx, target::ctrv::kPy, target::ctrv::kTheta};
  Eigen::Matrix3d covariance;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) covariance(i, j) = ekf_.covariance()(rows[i], rows[j]);
  }
  return covariance;
}

}  // namespace quadtrack::system
