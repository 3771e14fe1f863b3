#pragma once
// The closed loop of paper Fig. 2 on the simulator's clock: the quadrotor and the UGV move,
// the tag camera's image is rendered and searched for the tag at the camera rate, the
// detection becomes a measurement of the UGV for the CTRV EKF (eq. 1-3), the planner
// replans from the current trajectory's state at the replanning rate (eq. 8-19), and the
// geometric controller with PD yaw tracks the trajectory at the control rate through the
// simulator's attitude loop and mixer. Single-threaded and deterministic: the same
// scenario, seed and options give the same numbers. What a vehicle also runs (odometry,
// target estimation, pursuit, planning, reference) is system::TrackingCore
// (tracking_core.hpp); the loop simulates around it and measures.

#include <atomic>
#include <memory>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/gray_image.hpp"
#include "common/imu_sample.hpp"
#include "control/flat_reference.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"
#include "sim/quadrotor.hpp"
#include "system/odometry.hpp"
#include "system/vehicle.hpp"
#include "system/pursuit_state_machine.hpp"
#include "system/vio_odometry.hpp"
#include "target/target_ekf.hpp"

namespace quadtrack::system {

/// Where the target's measurements come from (`--target`).
enum class TargetSource {
  kTruth,  ///< the UGV's true pose plus noise, whenever the tag centre lies in the camera's view
  kTag,    ///< the AprilTag detector on the rendered tag-camera image
};

/// Parses "truth" or "tag"; nullopt for anything else.
std::optional<TargetSource> parseTargetSource(const std::string& text);

/// Where the UAV's state estimate comes from (`--odometry`).
enum class OdometrySource {
  kTruth,  ///< the simulator's state, with the odometry noise below when set
  kVio,    ///< the stereo-inertial VIO on the rendered stereo pair and the simulated IMU
};

/// Parses "truth" or "vio"; nullopt for anything else.
std::optional<OdometrySource> parseOdometrySource(const std::string& text);

/// Stable lower-case name ("truth", "vio").
const char* toString(OdometrySource source);

/// Options of the closed loop; rates in Hz, times in s.
struct TrackingLoopOptions {
  double duration_s = 45.0;
  TargetSource target = TargetSource::kTag;
  OdometrySource odometry = OdometrySource::kVio;
  /// The VIO's options, its latency and thread (odometry = kVio).
  VioOdometryOptions vio = VioOdometryOptions::loopDefaults();
  double control_rate_hz = 100.0;     ///< position controller and metrics (issue: ≥ 100 Hz)
  double inner_loop_rate_hz = 500.0;  ///< attitude/rate loop and mixer, as PX4 runs them
  double replan_rate_hz = 10.0;
  double prediction_dt_s = 0.1;       ///< sample spacing of the target prediction
  /// No accepted measurement for this long: the target counts as lost (an event); the
  /// planner keeps following the EKF's prediction.
  double lost_after_s = 0.5;
  /// Lost for this long: stop following the prediction and hold at its last position
  /// (plus the offset), turning on the spot to look for the target.
  double hold_after_s = 4.0;
  double search_yaw_rate_rad_s = 0.6;
  /// While the target is lost, its predicted turn rate and speed decay with these e-folding
  /// times from the last sighting (target::TargetPredictionOptions): the EKF's constant
  /// turn through a loss is a circle that led the UAV away from targets that had turned and
  /// gone straight on. The estimate's turn rate lags the truth's at the end of a turn, which
  /// a loss often follows: 0.5 s adds half a second's worth of it (1 s: up to 0.4 m more
  /// mean error on generated_tuning's forest_001, 0.25 s: about as 0.5 s). The speed, which
  /// a target keeps more often, 4 s.
  double lost_turn_rate_decay_s = 0.5;
  double lost_speed_decay_s = 4.0;
  /// While the target is lost (and while holding or searching for it after a loss), the
  /// UAV flies this much higher than the tracking offset, within the room (its ceiling less
  /// the UAV's radius and a voxel): the camera's footprint grows with the height, 0.6 m
  /// more widens it by 40 % at the 1.5 m of the obstacle course. Regained, it descends
  /// along the planner's smooth trajectories.
  double lost_climb_m = 0.6;
  /// The odometry lost for longer than this (the VIO reset and not restarted, s): the stereo
  /// pair (body x) turns to the map's most open direction and holds it there until the VIO
  /// tracks again. Facing a wall 0.3 m away, the cameras see too few landmarks to restart:
  /// in issue 23's fault campaign the UAV then held on dead reckoning for 10 s and drifted
  /// 3 m. A second leaves the short losses (an IMU gap of 0.3 s, a reset) facing the target.
  double odometry_turn_after_s = 1.0;
  /// The map's obstacles grow by the drift the estimate may have taken from each loss of the
  /// odometry, m: a loss of T s (the VIO reset or restarted, the UAV held on dead reckoning)
  /// adds v·T + a·T²/2 (root sum of squares over the losses) up to the largest margin. A VIO
  /// has no map to correct that error against: it stays when the VIO tracks again. In
  /// issue 23's fault campaign the estimate was 9 cm off after a 1.5 s blackout beside the
  /// wall, which the planner keeps only 2 cm more than the UAV's radius from. None before
  /// the first loss; grown only as far as leaves the plan's start free (tried each second).
  double drift_speed_m_s = 0.05;
  double drift_acceleration_m_s2 = 0.1;
  double max_drift_margin_m = 0.2;
  /// Held (and swept) this long without finding the target: follow its nominal route again
  /// (the mission's waypoints at the planned speed), where it will be if it kept to its plan.
  double search_after_hold_s = 10.0;
  /// Held this long (turning on the spot while it climbs): sweep a spiral around the hold
  /// point (search_sweep.hpp), its arms one camera footprint apart at the climbed height, at
  /// sweep_speed_m_s (at most the planner's speed limit); none when >= search_after_hold_s.
  double sweep_after_hold_s = 1.0;
  double sweep_speed_m_s = 1.0;
  /// Noise of the `truth` target measurement, per axis (m) and on the heading (rad).
  double truth_position_noise_m = 0.02;
  double truth_heading_noise_rad = 0.02;
  /// Noise of the `truth` odometry (0: exact; odometry = kTruth only): white noise per control step on position
  /// (m) and velocity (m/s), per axis, plus a position bias drifting as a random walk
  /// (m/√s per axis), as a visual-inertial estimate drifts.
  double odometry_position_noise_m = 0.0;
  double odometry_velocity_noise_m_s = 0.0;
  double odometry_drift_m_per_sqrt_s = 0.0;
  int render_threads = 1;  ///< threads of the tag-camera renderer (results do not depend on it)
  /// The controller's collective thrust range, fractions of the rotors' full thrust.
  double min_thrust_fraction = 0.1;
  double max_thrust_fraction = 0.9;
  /// The target EKF; its lost timeout is lost_after_s. The speed comes from the first two
  /// detections (one frame apart): a zero-speed prior put a 2 m/s target 4σ away and the
  /// gate then rejected every later detection.
  target::TargetEkfOptions ekf = defaultLoopEkfOptions();

  /// The EKF options the loop uses by default (two-detection initialisation).
  static target::TargetEkfOptions defaultLoopEkfOptions();

  /// The options of the loop's parts, derived from the fields above (for the loop and for
  /// isValid alike): the EKF with lost_after_s as its timeout, the pursuit's times, and the
  /// truth odometry's noise walking at the control period.
  target::TargetEkfOptions targetEkfOptions() const;
  PursuitOptions pursuitOptions() const { return {hold_after_s, search_after_hold_s, sweep_after_hold_s}; }
  NoisyTruthOptions odometryNoiseOptions() const {
    return {odometry_position_noise_m, odometry_velocity_noise_m_s, odometry_drift_m_per_sqrt_s, 1.0 / control_rate_hz};
  }

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// The loop's state at one control step, for recording and metrics.
struct LoopSample {
  double t_s = 0.0;
  sim::QuadrotorState uav_truth;
  Eigen::Vector3d a_world_truth = Eigen::Vector3d::Zero();  ///< true acceleration, m/s²
  control::VehicleState uav_estimate;                        ///< what the controller used
  control::FlatReference setpoint;                           ///< the trajectory at t
  Eigen::Vector2d target_truth_xy = Eigen::Vector2d::Zero();  ///< UGV position, m
  double target_truth_heading_rad = 0.0;
  std::optional<Eigen::Vector3d> target_estimate;  ///< EKF [px, py, θ] at t, when tracking
  /// Horizontal distance from the UAV to the target plus offset (design: tracking_error_xy).
  double tracking_error_xy_m = 0.0;
  double clearance_m = 0.0;  ///< of the UAV sphere to the nearest obstacle or bound
  bool collision = false;
  bool target_visible = false;  ///< the last frame gave an accepted measurement
  OdometryStatus odometry_status = OdometryStatus::kTracking;  ///< of the estimate used
};

/// Something that happened, with its time (`events.csv`).
struct LoopEvent {
  double t_s = 0.0;
  std::string kind;    ///< e.g. "target_acquired", "target_lost", "hold", "plan_fallback"
  std::string detail;  ///< human-readable
};

/// One replan and what came of it.
struct ReplanRecord {
  double t_s = 0.0;
  planning::PlanResult result;
  bool adopted = false;  ///< the trajectory was swapped in
  double horizon_s = 0.0;  ///< the horizon planned over (system/tracking_horizon.hpp)
  /// The target's path planned against: its prediction while tracked, the roll-out from the
  /// last sighting, the sweep's spiral or the hold point (times on the loop's clock, s).
  planning::SampledPath target_path;
};

/// Receives the loop's output as it is produced; implementations record or measure.
class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  virtual void onSample(const LoopSample& sample) = 0;
  virtual void onEvent(const LoopEvent& event) = 0;
  virtual void onReplan(const ReplanRecord& replan) = 0;
  // The sensors' data as the estimators receive it, for recorders of bags and replays;
  // ignored by default. The loop simulates the IMU and the stereo pair only when the odometry
  // reads them, and renders the tag camera only when the target comes from the tag.
  /// Once before anything else: the sensors' clock reads mission_start_ns at the mission's
  /// start (t = 0); it starts with the VIO's warm-up, so it is 0 without one.
  virtual void onSensorClock(std::int64_t /*mission_start_ns*/) {}
  /// An IMU reading on the sensors' clock (which starts at the warm-up, before the mission).
  virtual void onImu(const common::ImuSample& /*sample*/) {}
  /// A stereo pair as stamped by the cameras, on the sensors' clock.
  virtual void onStereoPair(std::int64_t /*stamp_ns*/, const common::GrayImage& /*left*/,
                            const common::GrayImage& /*right*/) {}
  /// A tag-camera image taken at mission time t_ns (the loop's clock, 0 at the mission's start).
  virtual void onTagImage(std::int64_t /*t_ns*/, const common::GrayImage& /*image*/) {}
};

/// Wall-clock time the loop spent per stage over a run, ms (measured, never used to decide
/// anything: the numbers of a run do not depend on them). The VIO's own front- and back-end
/// times are in VioReport; vio_wait is how long the loop waited for its results.
struct StageTimes {
  double render_tag_camera_ms = 0.0;
  double detect_tag_ms = 0.0;  ///< the tag's detection and measurement, with the EKF update it feeds
  double render_stereo_ms = 0.0;
  double vio_wait_ms = 0.0;
  double planning_ms = 0.0;
  double control_ms = 0.0;    ///< the reference and its heading
  double dynamics_ms = 0.0;   ///< the vehicle's period: its position and yaw loops, inner loop, dynamics, IMU
  double observers_ms = 0.0;  ///< recording and metrics
};

/// What the injected faults (scenario `faults:`) did over a run.
struct FaultCounts {
  int stereo_pairs_lost = 0;    ///< dropped or blacked out
  int tag_frames_lost = 0;      ///< dropped or blacked out
  int imu_readings_lost = 0;    ///< in gaps
  int imu_outliers = 0;         ///< readings spiked
  int tag_frames_occluded = 0;  ///< tag-camera frames with the tag covered
  int ghost_tags = 0;           ///< false detections with the target's id
  int ghost_tags_accepted = 0;  ///< of them, taken by the EKF on a confirmed track (inside its gate)
  int vio_resets = 0;           ///< estimator restarts injected
};

/// How a run ended.
struct LoopOutcome {
  double sim_time_s = 0.0;  ///< simulated time covered
  bool interrupted = false;  ///< stopped early through the stop flag
  bool diverged = false;     ///< the vehicle state became non-finite (the loop stops)
  std::optional<VioReport> vio;  ///< what the VIO did, when it was the odometry
  FaultCounts faults;            ///< what the scenario's faults did
  StageTimes stages;
};

/// Runs the scenario's closed loop for options.duration_s, reporting to every observer.
/// `stop`, when given, is polled every control step (e.g. set by SIGINT). Throws
/// common::InputError for invalid options or a scenario the simulator cannot build.
LoopOutcome runTrackingLoop(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
                            const std::vector<LoopObserver*>& observers, const std::atomic<bool>* stop = nullptr);

/// As above, flying on `odometry` instead of the source options.odometry names (for tests,
/// and for adapters that bring their own estimate).
LoopOutcome runTrackingLoop(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
                            const std::vector<LoopObserver*>& observers, const std::atomic<bool>* stop,
                            std::unique_ptr<Odometry> odometry);

/// As above, also flying `vehicle` instead of the simulator (null: the simulator), as a
/// companion computer flies a vehicle over a link; `odometry` null: options.odometry.
LoopOutcome runTrackingLoop(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
                            const std::vector<LoopObserver*>& observers, const std::atomic<bool>* stop,
                            std::unique_ptr<Odometry> odometry, std::unique_ptr<Vehicle> vehicle);

}  // namespace quadtrack::system
