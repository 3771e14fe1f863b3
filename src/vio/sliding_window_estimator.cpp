#include "vio/sliding_window_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <fmt/format.h>

#include "common/rotation.hpp"
#include "common/validation.hpp"
#include "vio/imu_factor.hpp"
#include "vio/reprojection_factor.hpp"
#include "vio/stereo_triangulation.hpp"

namespace quadtrack::vio {

namespace {

// Anchors a keyframe's position and yaw, the four directions that no measurement observes
// (the gauge of VIO), at their initial values.
struct GaugeResidual {
  Eigen::Vector3d p0_world;
  double yaw0_rad = 0.0;
  static constexpr double kSigmaPosition_m = 1e-4;
  static constexpr double kSigmaYaw_rad = 1e-4;

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::atan2, std::cos, std::sin;
    for (int k = 0; k < 3; ++k) residual[k] = (pose[k] - T(p0_world[k])) / T(kSigmaPosition_m);
    const T &x = pose[3], &y = pose[4], &z = pose[5], &w = pose[6];
    const T yaw = atan2(T(2) * (w * z + x * y), T(1) - T(2) * (y * y + z * z));
    const T difference = yaw - T(yaw0_rad);
    residual[3] = atan2(sin(difference), cos(difference)) / T(kSigmaYaw_rad);
    return true;
  }

  static ceres::CostFunction* create(const double* pose) {
    auto* gauge = new GaugeResidual{posePosition(pose), common::yawOf(Eigen::Quaterniond(poseRotation(pose)))};
    return new ceres::AutoDiffCostFunction<GaugeResidual, 4, kPoseSize>(gauge);
  }
};

bool allFinite(const NavState& state) {
  return state.p_world_body.allFinite() && state.q_world_body.coeffs().allFinite() && state.v_world.allFinite() &&
         state.bias.gyroscope.allFinite() && state.bias.accelerometer.allFinite();
}

}  // namespace

struct SlidingWindowEstimator::Observation {
  Eigen::Vector2d xy_left = Eigen::Vector2d::Zero();
  bool has_right = false;
  Eigen::Vector2d xy_right = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_left = Eigen::Vector2d::Zero();   ///< normalised units per s
  Eigen::Vector2d velocity_right = Eigen::Vector2d::Zero();
};

struct SlidingWindowEstimator::Frame {
  std::int64_t t_ns = 0;
  double pose[kPoseSize] = {0, 0, 0, 0, 0, 0, 1};
  double speed_bias[kSpeedBiasSize] = {};
  std::unique_ptr<ImuPreintegration> imu;  ///< from the previous frame of the window; null for the oldest
  std::unordered_map<std::int64_t, Observation> observations;
  bool keyframe = false;

  NavState state() const { return navStateFromBlocks(pose, speed_bias); }
};

struct SlidingWindowEstimator::Landmark {
  Frame* host = nullptr;
  double inverse_depth = 0.0;  ///< 1 / z in the host's left camera
};

// A residual term with its cost (owned) and its parameter blocks; visual terms also say
// which observation they are, for outlier removal.
struct SlidingWindowEstimator::Term {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<double*> blocks;
  bool robust = false;
  std::int64_t landmark_id = -1;
  Frame* observing_frame = nullptr;
  bool right_camera = false;
};

struct SlidingWindowEstimator::Problem {
  explicit Problem(const ceres::Problem::Options& options) : problem(options) {}
  ceres::Problem problem;
  std::vector<Term> terms;
};

const char* toString(EstimatorStatus status) {
  switch (status) {
    case EstimatorStatus::kInitializing: return "initializing";
    case EstimatorStatus::kTracking: return "tracking";
    case EstimatorStatus::kReset: return "reset";
  }
  return "unknown";
}

bool SlidingWindowOptions::isValid(std::string* error) const {
  const auto positive = [](double value) { return std::isfinite(value) && value > 0.0; };
  if (window_size < 2) return common::reportInvalid(error, "window_size must be >= 2");
  if (!positive(pixel_sigma_px)) return common::reportInvalid(error, "pixel_sigma_px must be > 0");
  if (!positive(huber_threshold)) return common::reportInvalid(error, "huber_threshold must be > 0");
  if (max_iterations < 1) return common::reportInvalid(error, "max_iterations must be >= 1");
  if (!positive(max_solver_time_s)) return common::reportInvalid(error, "max_solver_time_s must be > 0");
  if (num_threads < 1) return common::reportInvalid(error, "num_threads must be >= 1");
  if (!positive(keyframe_parallax_px)) return common::reportInvalid(error, "keyframe_parallax_px must be > 0");
  if (!positive(max_keyframe_interval_s)) return common::reportInvalid(error, "max_keyframe_interval_s must be > 0");
  if (!(min_keyframe_tracked_ratio >= 0.0 && min_keyframe_tracked_ratio <= 1.0)) {
    return common::reportInvalid(error, "min_keyframe_tracked_ratio must be in [0, 1]");
  }
  if (!positive(min_depth_m) || !(max_depth_m > min_depth_m)) {
    return common::reportInvalid(error, "min_depth_m must be > 0 and max_depth_m > min_depth_m");
  }
  if (!positive(outlier_threshold)) return common::reportInvalid(error, "outlier_threshold must be > 0");
  if (!positive(max_time_offset_correction_s)) {
    return common::reportInvalid(error, "max_time_offset_correction_s must be > 0");
  }
  if (!positive(gravity_m_s2)) return common::reportInvalid(error, "gravity_m_s2 must be > 0");
  std::string inner;
  if (!imu_noise.isValid(&inner)) return common::reportInvalid(error, "imu_noise." + inner);
  // The inertial residual is whitened by the inverse covariance: every density must be > 0.
  if (!(imu_noise.gyroscope_noise_density > 0.0 && imu_noise.accelerometer_noise_density > 0.0 &&
        imu_noise.gyroscope_random_walk > 0.0 && imu_noise.accelerometer_random_walk > 0.0)) {
    return common::reportInvalid(error, "imu_noise densities and random walks must be > 0");
  }
  if (!initializer.isValid(&inner)) return common::reportInvalid(error, "initializer." + inner);
  if (!moving_initializer.isValid(&inner)) return common::reportInvalid(error, "moving_initializer." + inner);
  if (min_tracked_landmarks < 0) return common::reportInvalid(error, "min_tracked_landmarks must be >= 0");
  if (min_restart_landmarks < 0) return common::reportInvalid(error, "min_restart_landmarks must be >= 0");
  if (!positive(max_gyro_bias_rad_s)) return common::reportInvalid(error, "max_gyro_bias_rad_s must be > 0");
  if (!positive(max_accel_bias_m_s2)) return common::reportInvalid(error, "max_accel_bias_m_s2 must be > 0");
  if (!positive(max_speed_m_s)) return common::reportInvalid(error, "max_speed_m_s must be > 0");
  if (!positive(max_prediction_jump_m)) return common::reportInvalid(error, "max_prediction_jump_m must be > 0");
  return true;
}

SlidingWindowEstimator::SlidingWindowEstimator(const SlidingWindowOptions& options, const EurocCamera& left,
                                               const EurocCamera& right)
    : options_(options), left_(left), right_(right), huber_(new ceres::HuberLoss(options.huber_threshold)) {
  std::string error;
  if (!options_.isValid(&error)) throw std::invalid_argument("sliding window options: " + error);
  if (!left_.isValid(&error) || !right_.isValid(&error)) throw std::invalid_argument("stereo camera: " + error);
}

SlidingWindowEstimator::~SlidingWindowEstimator() = default;

bool SlidingWindowEstimator::addImu(const common::ImuSample& sample) {
  if (!sample.accel_imu.allFinite() || !sample.gyro_imu.allFinite()) return false;
  if (!imu_.empty() && sample.t_ns <= imu_.back().t_ns) return false;
  imu_.push_back(sample);
  return true;
}

void SlidingWindowEstimator::reset() {
  frames_.clear();
  landmarks_.clear();
  rest_anchor_.reset();
  init_frames_.clear();
  prior_.reset();
  gauge_frame_ = nullptr;
}

void SlidingWindowEstimator::restart() {
  reset();
  last_good_state_.reset();
  last_good_t_ns_ = 0;
}

SlidingWindowEstimator::Frame* SlidingWindowEstimator::lastKeyframe() const {
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) {
    if ((*it)->keyframe) return it->get();
  }
  return nullptr;
}

std::unique_ptr<SlidingWindowEstimator::Frame> SlidingWindowEstimator::makeFrame(const TrackedFrame& tracked) const {
  auto frame = std::make_unique<Frame>();
  frame->t_ns = tracked.t_ns;
  for (const TrackedFeature& feature : tracked.features) {
    Observation observation;
    observation.xy_left = feature.xy_left_norm;
    observation.has_right = feature.has_right;
    observation.xy_right = feature.xy_right_norm;
    observation.velocity_left = feature.velocity_left_norm_s;
    observation.velocity_right = feature.velocity_right_norm_s;
    frame->observations.emplace(feature.id, observation);
  }
  return frame;
}

std::unique_ptr<ImuPreintegration> SlidingWindowEstimator::preintegrateSince(const Frame& from,
                                                                              std::int64_t t_ns) const {
  std::optional<ImuPreintegration> preintegration =
      preintegrate(imu_, from.t_ns, t_ns, from.state().bias, options_.imu_noise);
  if (!preintegration) return nullptr;
  return std::make_unique<ImuPreintegration>(std::move(*preintegration));
}

// The state at the end of `preintegration` from `from`'s state (eq. 6 with zero residual).
NavState SlidingWindowEstimator::predict(const Frame& from, const ImuPreintegration& preintegration) const {
  const NavState start = from.state();
  const Eigen::Vector3d g_world(0.0, 0.0, -options_.gravity_m_s2);
  const Eigen::Matrix3d R_i = start.q_world_body.toRotationMatrix();
  const double dt = preintegration.deltaTime();
  NavState predicted = start;
  predicted.p_world_body = start.p_world_body + start.v_world * dt + 0.5 * g_world * dt * dt +
                           R_i * preintegration.correctedDeltaPosition(start.bias);
  predicted.v_world = start.v_world + g_world * dt + R_i * preintegration.correctedDeltaVelocity(start.bias);
  predicted.q_world_body =
      Eigen::Quaterniond(R_i * preintegration.correctedDeltaRotation(start.bias)).normalized();
  return predicted;
}

EstimatorOutput SlidingWindowEstimator::initialize(const TrackedFrame& tracked) {
  EstimatorOutput output;
  output.t_ns = tracked.t_ns;
  NavState state;
  bool have_state = false;
  if (last_good_state_) {
    const int steady = restartableLandmarks(tracked);
    if (steady < options_.min_restart_landmarks) {
      output.status = EstimatorStatus::kInitializing;
      output.message = fmt::format("waiting to restart: {} stereo features tracked over {} frames (< {})", steady,
                                   kRestartTrackLength, options_.min_restart_landmarks);
      return output;
    }
    // Restart after a reset: carry the last good state forward with the IMU.
    Frame previous;
    previous.t_ns = last_good_t_ns_;
    navStateToBlocks(*last_good_state_, previous.pose, previous.speed_bias);
    if (const auto preintegration = preintegrateSince(previous, tracked.t_ns)) {
      state = predict(previous, *preintegration);
      have_state = true;
    }
  }
  if (!have_state) {
    init_frames_.push_back(tracked);
    while (static_cast<int>(init_frames_.size()) > options_.moving_initializer.window_frames) init_frames_.pop_front();
    std::string why;
    const RestState rest = checkRest(tracked, &why);
    if (rest == RestState::kAtRest) {
      const StationaryInitialization stationary = initializeStationary(imu_, tracked.t_ns, options_.initializer);
      if (stationary.ok) state = stationary.state;
      have_state = stationary.ok;
      why = stationary.reason;
    } else if (rest == RestState::kMoving) {
      const StereoInertialInitialization moving = initializeStereoInertial(init_frames_, imu_, left_, right_,
                                                                           options_.imu_noise, options_.moving_initializer);
      if (moving.ok) state = moving.state;
      have_state = moving.ok;
      why += "; moving start: " + moving.reason;
    }
    if (!have_state) {
      output.status = EstimatorStatus::kInitializing;
      output.message = why;
      return output;
    }
    init_frames_.clear();
    rest_anchor_.reset();
  }
  auto frame = makeFrame(tracked);
  navStateToBlocks(state, frame->pose, frame->speed_bias);
  frame->keyframe = true;
  gauge_frame_ = frame.get();
  frames_.push_back(std::move(frame));
  addLandmarksHostedBy(frames_.back().get());
  output.status = EstimatorStatus::kTracking;
  output.state = state;
  output.time_offset_correction_s = time_offset_correction_s_;
  output.keyframe = true;
  output.keyframes = 1;
  output.landmarks = static_cast<int>(landmarks_.size());
  output.tracked_landmarks = output.landmarks;
  last_good_state_ = state;
  last_good_t_ns_ = tracked.t_ns;
  return output;
}

// The images are at rest when the features have not moved over the initializer's window.
SlidingWindowEstimator::RestState SlidingWindowEstimator::checkRest(const TrackedFrame& tracked, std::string* message) {
  const StationaryInitializerOptions& o = options_.initializer;
  if (!rest_anchor_) rest_anchor_ = tracked;
  int common = 0;
  const auto motion_px = medianFeatureMotionPx(*rest_anchor_, tracked, left_.intrinsics.fx, &common);
  if (!motion_px || common < o.min_common_features || *motion_px > o.max_feature_motion_px) {
    *message = fmt::format("images moving: median feature motion {:.2f} px over {} features", motion_px.value_or(0.0),
                           common);
    rest_anchor_ = tracked;
    return RestState::kMoving;
  }
  if (1e-9 * static_cast<double>(tracked.t_ns - rest_anchor_->t_ns) < o.window_s) {
    *message = fmt::format("waiting for {:.2f} s at rest", o.window_s);
    return RestState::kWaiting;
  }
  return RestState::kAtRest;
}

std::optional<double> SlidingWindowEstimator::stereoInverseDepth(const Eigen::Vector2d& xy_left,
                                                                 const Eigen::Vector2d& xy_right) const {
  const Eigen::Isometry3d T_left_right = left_.T_body_cam.inverse() * right_.T_body_cam;
  const auto p_left = triangulateStereo(xy_left, xy_right, T_left_right);
  if (!p_left || p_left->z() < options_.min_depth_m || p_left->z() > options_.max_depth_m) return std::nullopt;
  return 1.0 / p_left->z();
}

int SlidingWindowEstimator::restartableLandmarks(const TrackedFrame& tracked) const {
  int count = 0;
  for (const TrackedFeature& feature : tracked.features) {
    const bool steady = feature.has_right && feature.track_length >= kRestartTrackLength;
    count += steady && stereoInverseDepth(feature.xy_left_norm, feature.xy_right_norm) ? 1 : 0;
  }
  return count;
}

void SlidingWindowEstimator::addLandmarksHostedBy(Frame* frame) {
  for (const auto& [id, observation] : frame->observations) {
    if (!observation.has_right || landmarks_.count(id) > 0) continue;
    if (const auto inverse_depth = stereoInverseDepth(observation.xy_left, observation.xy_right)) {
      landmarks_.emplace(id, Landmark{frame, *inverse_depth});
    }
  }
}

EstimatorOutput SlidingWindowEstimator::addFrame(const TrackedFrame& tracked) {
  if (frames_.empty()) return initialize(tracked);
  EstimatorOutput output;
  output.t_ns = tracked.t_ns;
  const auto fail = [&](const std::string& why) {
    reset();
    ++reset_count_;
    output.status = EstimatorStatus::kReset;
    output.message = why;
    return output;
  };
  Frame& newest = *frames_.back();
  if (tracked.t_ns <= newest.t_ns) return fail("frame time does not increase");
  const auto from_newest = preintegrateSince(newest, tracked.t_ns);
  if (!from_newest) return fail(fmt::format("no IMU readings up to the frame at {} ns", tracked.t_ns));
  const NavState predicted = predict(newest, *from_newest);
  if (!newest.keyframe) frames_.pop_back();  // the tentative frame gives way (see header)

  Frame& keyframe = *frames_.back();
  auto frame = makeFrame(tracked);
  frame->imu = preintegrateSince(keyframe, tracked.t_ns);
  if (!frame->imu) return fail("no IMU readings since the last keyframe");
  navStateToBlocks(predicted, frame->pose, frame->speed_bias);
  frames_.push_back(std::move(frame));

  for (std::size_t k = 1; k < frames_.size(); ++k) {
    const ImuBias bias = frames_[k - 1]->state().bias;
    if (frames_[k]->imu->needsRepropagation(bias)) frames_[k]->imu->repropagate(bias);
  }
  auto problem = buildProblem();
  output.solver_iterations = solve(problem.get());
  output.landmarks = static_cast<int>(problem->problem.NumParameterBlocks()) - 2 * static_cast<int>(frames_.size()) -
                     (options_.estimate_time_offset ? 1 : 0);
  problem.reset();
  removeOutliers();

  Frame& current = *frames_.back();
  const NavState state = current.state();
  output.tracked_landmarks = trackedLandmarks(current);
  if (const auto failure = detectFailure(current, predicted, output.tracked_landmarks)) return fail(*failure);
  last_good_state_ = state;
  last_good_t_ns_ = current.t_ns;

  if (isKeyframe(current)) {
    current.keyframe = true;
    output.keyframe = true;
    addLandmarksHostedBy(&current);
    const auto keyframes = std::count_if(frames_.begin(), frames_.end(), [](const auto& f) { return f->keyframe; });
    std::string error;
    if (keyframes > options_.window_size && !marginalizeOldest(&error)) return fail("marginalization: " + error);
  }
  trimImuBuffer();
  output.status = EstimatorStatus::kTracking;
  output.state = state;
  output.time_offset_correction_s = time_offset_correction_s_;
  output.keyframes = static_cast<int>(
      std::count_if(frames_.begin(), frames_.end(), [](const auto& f) { return f->keyframe; }));
  return output;
}

int SlidingWindowEstimator::trackedLandmarks(const Frame& frame) const {
  int tracked = 0;
  for (const auto& entry : frame.observations) tracked += landmarks_.count(entry.first) > 0 ? 1 : 0;
  return tracked;
}

std::unique_ptr<SlidingWindowEstimator::Problem> SlidingWindowEstimator::buildProblem() {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  auto problem = std::make_unique<Problem>(problem_options);
  ceres::Problem& p = problem->problem;
  for (const auto& frame : frames_) {
    p.AddParameterBlock(frame->pose, kPoseSize, &pose_manifold_);
    p.AddParameterBlock(frame->speed_bias, kSpeedBiasSize);
  }
  const Eigen::Vector3d g_world(0.0, 0.0, -options_.gravity_m_s2);
  const auto add = [&](Term term) {
    p.AddResidualBlock(term.cost.get(), term.robust ? huber_.get() : nullptr, term.blocks);
    problem->terms.push_back(std::move(term));
  };
  for (std::size_t k = 1; k < frames_.size(); ++k) {
    Frame& from = *frames_[k - 1];
    Frame& to = *frames_[k];
    add(Term{std::make_unique<ImuFactor>(to.imu.get(), g_world), {from.pose, from.speed_bias, to.pose, to.speed_bias}});
  }
  if (gauge_frame_ != nullptr) {
    for (const auto& frame : frames_) {
      if (frame.get() == gauge_frame_) add(Term{std::unique_ptr<ceres::CostFunction>(GaugeResidual::create(frame->pose)), {frame->pose}});
    }
  }
  if (options_.estimate_time_offset) {
    p.AddParameterBlock(&time_offset_correction_s_, 1);
    p.SetParameterLowerBound(&time_offset_correction_s_, 0, -options_.max_time_offset_correction_s);
    p.SetParameterUpperBound(&time_offset_correction_s_, 0, options_.max_time_offset_correction_s);
  }
  if (prior_) add(Term{std::make_unique<MarginalizationFactor>(prior_), prior_->addresses()});
  for (auto& [id, landmark] : landmarks_) {
    std::vector<Term> visual = visualTerms(id, &landmark);
    if (visual.size() < 2) continue;  // one observation does not constrain the motion
    p.AddParameterBlock(&landmark.inverse_depth, 1);
    p.SetParameterLowerBound(&landmark.inverse_depth, 0, 1e-3);
    p.SetParameterUpperBound(&landmark.inverse_depth, 0, 1.0 / options_.min_depth_m);
    for (Term& term : visual) add(std::move(term));
  }
  return problem;
}

// The visual terms of eq. (7) of one landmark: the host's right camera, and both cameras of
// every other frame of the window that sees it.
std::vector<SlidingWindowEstimator::Term> SlidingWindowEstimator::visualTerms(std::int64_t id, Landmark* landmark) {
  std::vector<Term> terms;
  Frame* host = landmark->host;
  const Observation& at_host = host->observations.at(id);
  const auto geometry = [&](const Eigen::Vector2d& xy_observed, bool right_camera) {
    ReprojectionGeometry g;
    g.xy_host_norm = at_host.xy_left;
    g.xy_observed_norm = xy_observed;
    g.T_body_host_cam = left_.T_body_cam;
    g.T_body_target_cam = right_camera ? right_.T_body_cam : left_.T_body_cam;
    g.scale = (right_camera ? right_.intrinsics.fx : left_.intrinsics.fx) / options_.pixel_sigma_px;
    return g;
  };
  // With the time offset estimated, every term also moves its points by δt along their
  // image velocities (the fourth, or second, parameter block).
  double* const dt = options_.estimate_time_offset ? &time_offset_correction_s_ : nullptr;
  const auto twoView = [&](const Observation& seen, bool right_camera, Frame* frame) {
    const ReprojectionGeometry g = geometry(right_camera ? seen.xy_right : seen.xy_left, right_camera);
    std::vector<double*> blocks{host->pose, frame->pose, &landmark->inverse_depth};
    if (dt == nullptr) return Term{std::make_unique<ReprojectionFactor>(g), blocks, true, id, frame, right_camera};
    blocks.push_back(dt);
    const ObservationVelocity velocity{at_host.velocity_left, right_camera ? seen.velocity_right : seen.velocity_left};
    return Term{std::make_unique<TimeOffsetReprojectionFactor>(g, velocity), blocks, true, id, frame, right_camera};
  };
  if (at_host.has_right) {
    const ReprojectionGeometry g = geometry(at_host.xy_right, true);
    if (dt == nullptr) {
      terms.push_back(
          Term{std::make_unique<StereoReprojectionFactor>(g), {&landmark->inverse_depth}, true, id, host, true});
    } else {
      const ObservationVelocity velocity{at_host.velocity_left, at_host.velocity_right};
      terms.push_back(Term{std::make_unique<TimeOffsetStereoReprojectionFactor>(g, velocity),
                           {&landmark->inverse_depth, dt}, true, id, host, true});
    }
  }
  for (const auto& frame : frames_) {
    if (frame.get() == host) continue;
    const auto seen = frame->observations.find(id);
    if (seen == frame->observations.end()) continue;
    terms.push_back(twoView(seen->second, false, frame.get()));
    if (!seen->second.has_right || !options_.use_right_camera_in_other_frames) continue;
    terms.push_back(twoView(seen->second, true, frame.get()));
  }
  return terms;
}

int SlidingWindowEstimator::solve(Problem* problem) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.max_num_iterations = options_.max_iterations;
  options.max_solver_time_in_seconds = options_.max_solver_time_s;
  options.num_threads = options_.num_threads;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem->problem, &summary);
  // Outliers are removed with the solved values (the Problem still holds the terms).
  for (const Term& term : problem->terms) {
    if (term.landmark_id < 0) continue;
    Eigen::Vector2d residual;
    if (!term.cost->Evaluate(term.blocks.data(), residual.data(), nullptr)) continue;
    if (residual.allFinite() && residual.norm() <= options_.outlier_threshold) continue;
    outliers_.push_back({term.landmark_id, term.observing_frame, term.right_camera});
  }
  return summary.num_successful_steps + summary.num_unsuccessful_steps;
}

// Drops the observations that the solution does not explain, and landmarks that ended up
// nearer than min_depth_m or lost their host observation.
void SlidingWindowEstimator::removeOutliers() {
  for (const Outlier& outlier : outliers_) {
    const auto landmark = landmarks_.find(outlier.landmark_id);
    if (landmark == landmarks_.end()) continue;
    auto& observations = outlier.frame->observations;
    const auto observation = observations.find(outlier.landmark_id);
    if (observation == observations.end()) continue;
    if (outlier.right_camera) {
      observation->second.has_right = false;
    } else if (outlier.frame != landmark->second.host) {
      observations.erase(observation);
    }
  }
  outliers_.clear();
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    const bool too_near = it->second.inverse_depth > 1.0 / options_.min_depth_m || !std::isfinite(it->second.inverse_depth);
    it = too_near ? landmarks_.erase(it) : std::next(it);
  }
}

bool SlidingWindowEstimator::isKeyframe(const Frame& frame) const {
  const Frame* keyframe = nullptr;
  for (const auto& f : frames_) {
    if (f->keyframe && f.get() != &frame) keyframe = f.get();
  }
  if (keyframe == nullptr) return true;
  if (1e-9 * static_cast<double>(frame.t_ns - keyframe->t_ns) >= options_.max_keyframe_interval_s) return true;
  int common = 0, at_keyframe = 0;
  double parallax_sum_px = 0.0;
  for (const auto& [id, observation] : keyframe->observations) {
    if (landmarks_.count(id) == 0) continue;
    ++at_keyframe;
    const auto seen = frame.observations.find(id);
    if (seen == frame.observations.end()) continue;
    ++common;
    parallax_sum_px += left_.intrinsics.fx * (seen->second.xy_left - observation.xy_left).norm();
  }
  if (common == 0) return true;
  if (common < options_.min_keyframe_tracked_ratio * at_keyframe) return true;
  return parallax_sum_px / common >= options_.keyframe_parallax_px;
}

// Marginalises the oldest keyframe, its speed and biases, and the landmarks it hosts into the
// prior of eq. (5); the next keyframe's IMU factor and the old prior go in with them.
bool SlidingWindowEstimator::marginalizeOldest(std::string* error) {
  Frame* oldest = frames_.front().get();
  Frame* second = frames_[1].get();
  std::vector<Term> owned;
  std::set<const double*> marginalised{oldest->pose, oldest->speed_bias};
  std::set<const double*> poses;
  for (const auto& frame : frames_) poses.insert(frame->pose);
  const Eigen::Vector3d g_world(0.0, 0.0, -options_.gravity_m_s2);
  owned.push_back(Term{std::make_unique<ImuFactor>(second->imu.get(), g_world),
                       {oldest->pose, oldest->speed_bias, second->pose, second->speed_bias}});
  if (prior_) owned.push_back(Term{std::make_unique<MarginalizationFactor>(prior_), prior_->addresses()});
  if (gauge_frame_ == oldest) {
    owned.push_back(Term{std::unique_ptr<ceres::CostFunction>(GaugeResidual::create(oldest->pose)), {oldest->pose}});
  }
  for (auto& [id, landmark] : landmarks_) {
    if (landmark.host != oldest) continue;
    std::vector<Term> visual = visualTerms(id, &landmark);
    if (visual.size() < 2) continue;
    marginalised.insert(&landmark.inverse_depth);
    for (Term& term : visual) owned.push_back(std::move(term));
  }
  std::vector<MarginalizationTerm> terms;
  for (const Term& term : owned) terms.push_back({term.cost.get(), term.robust ? huber_.get() : nullptr, term.blocks});
  std::shared_ptr<const MarginalizationPrior> prior = MarginalizationPrior::build(terms, marginalised, poses, error);
  if (!prior) return false;
  prior_ = std::move(prior);
  if (gauge_frame_ == oldest) gauge_frame_ = nullptr;
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    it = it->second.host == oldest ? landmarks_.erase(it) : std::next(it);
  }
  frames_.pop_front();
  frames_.front()->imu.reset();
  return true;
}

std::optional<std::string> SlidingWindowEstimator::detectFailure(const Frame& frame, const NavState& predicted,
                                                                 int tracked) const {
  const NavState state = frame.state();
  if (!allFinite(state)) return "the solution is not finite";
  if (tracked < options_.min_tracked_landmarks) {
    return fmt::format("only {} landmarks tracked (< {})", tracked, options_.min_tracked_landmarks);
  }
  if (state.bias.gyroscope.norm() > options_.max_gyro_bias_rad_s) {
    return fmt::format("gyroscope bias {:.3f} rad/s is implausible", state.bias.gyroscope.norm());
  }
  if (state.bias.accelerometer.norm() > options_.max_accel_bias_m_s2) {
    return fmt::format("accelerometer bias {:.3f} m/s² is implausible", state.bias.accelerometer.norm());
  }
  if (state.v_world.norm() > options_.max_speed_m_s) return fmt::format("speed {:.2f} m/s is implausible", state.v_world.norm());
  const double jump = (state.p_world_body - predicted.p_world_body).norm();
  if (jump > options_.max_prediction_jump_m) return fmt::format("position jumped {:.3f} m from the IMU prediction", jump);
  return std::nullopt;
}

// Keeps the IMU readings that a preintegration or a restart may still need.
void SlidingWindowEstimator::trimImuBuffer() {
  if (frames_.empty() || imu_.empty()) return;
  const std::int64_t keep_from_ns =
      std::min(frames_.front()->t_ns, last_good_t_ns_) - std::llround((options_.initializer.window_s + 0.1) * 1e9);
  const auto first_kept = std::lower_bound(imu_.begin(), imu_.end(), keep_from_ns,
                                           [](const common::ImuSample& s, std::int64_t t) { return s.t_ns < t; });
  // Erase in chunks, so that the buffer is not shifted at every frame.
  if (first_kept - imu_.begin() > 1000) imu_.erase(imu_.begin(), first_kept);
}

}  // namespace quadtrack::vio
