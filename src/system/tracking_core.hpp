#pragma once
// What a real vehicle runs of the closed loop (paper Fig. 2), apart from the simulator: the
// odometry, the tag measurement of eq. (3) from the tag camera's image on the current
// estimate, the CTRV EKF (eq. 1-3) and the last sighting, the pursuit (search, track, hold,
// sweep) with its climb, the target's prediction, the planner at the replanning rate
// (eq. 8-19) over its adapted horizon, and the control step's reference and yaw reference.
// It never reads the simulator's truth (the truth odometry sources and the truth target
// measurement, computed by the caller, are the only ways in). The simulator's loop
// (tracking_loop.cpp) drives it on its clock; a ROS node drives it on a vehicle's topics.
// Single-threaded and deterministic: the same calls give the same numbers.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/gray_image.hpp"
#include "common/imu_sample.hpp"
#include "control/flat_reference.hpp"
#include "map/voxel_grid.hpp"
#include "planning/reference_fit.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"
#include "sim/quadrotor.hpp"
#include "system/odometry.hpp"
#include "system/pursuit_state_machine.hpp"
#include "system/search_sweep.hpp"
#include "system/sim_setup.hpp"
#include "system/tracking_horizon.hpp"
#include "system/tracking_loop.hpp"
#include "target/tag_detector.hpp"
#include "target/tag_measurement.hpp"
#include "target/target_ekf.hpp"
#include "target/target_predictor.hpp"

namespace quadtrack::system {

/// One control step's output: the estimate the reference is flown on, and the reference.
struct ControlStep {
  control::VehicleState estimate;
  control::FlatReference reference;  ///< the trajectory at t (or rest), with the yaw wanted
};

/// The estimation, planning and reference generation of the loop. Times t_ns are on the
/// loop's clock (0 at the mission's start) and come in order; events carry them.
class TrackingCore {
 public:
  /// The parts for the scenario (its map, planner, route; it must outlive the core) and the
  /// options (valid), flying on `odometry` (not null), measuring the tag with `tag_camera`'s
  /// calibration (the detector is built when options.target is kTag). Events and replans go
  /// to every observer. Throws common::InputError for a scenario whose map or route cannot be
  /// built.
  TrackingCore(const scenario::Scenario& scenario, const TrackingLoopOptions& options,
               const std::vector<LoopObserver*>& observers, std::unique_ptr<Odometry> odometry,
               const RigCamera& tag_camera);

  /// The mission starts at t_ns: the target's nominal route is followed until the first
  /// detection (an event).
  void start(std::int64_t t_ns);

  /// An IMU reading for the odometry, on the sensors' clock.
  void addImu(const common::ImuSample& sample);
  /// A stereo pair for the odometry, stamped stamp_ns on the sensors' clock.
  void addStereoPair(std::int64_t stamp_ns, common::GrayImage left, common::GrayImage right);
  /// Moves the odometry to the control step at t_ns (t_sensor_ns on the sensors' clock;
  /// `truth` is read by the truth sources only), takes its events, and holds on the
  /// propagated estimate while it cannot be flown on.
  void advanceOdometry(std::int64_t t_ns, std::int64_t t_sensor_ns, const sim::QuadrotorState& truth);

  /// Restarts the odometry's estimator (Odometry::restart) at t_ns (t_sensor_ns on the
  /// sensors' clock) and takes its events; nothing happens for a source without one.
  void restartOdometry(std::int64_t t_ns, std::int64_t t_sensor_ns);

  /// The tag camera's image taken at t_ns: the tag found in it becomes a measurement (eq. 3,
  /// on the current estimate) for observeTargetMeasurement. Needs options.target = kTag.
  void observeTagImage(std::int64_t t_ns, const common::GrayImage& image);
  /// The target's measurements in the tag camera's image: z = [px, py, θ] of each detection
  /// of the configured tag (eq. 3, on the current estimate). Needs options.target = kTag.
  std::vector<Eigen::Vector3d> measureTags(const common::GrayImage& image);
  /// One frame's candidate measurements (a detector may report the id more than once) into
  /// the EKF: the one its gate accepts with the smallest NIS, else the first (none: not
  /// seen). Returns the index of the candidate the EKF accepted on a confirmed track (or that
  /// confirmed it), nullopt when none was.
  std::optional<std::size_t> observeTargetCandidates(std::int64_t t_ns, const std::vector<Eigen::Vector3d>& candidates);
  /// The target's measurement z = [px, py, θ] at t_ns (nullopt: not seen) into the EKF, and
  /// the pursuit's transitions it causes (events).
  void observeTargetMeasurement(std::int64_t t_ns, const std::optional<Eigen::Vector3d>& z);

  /// Replans at t_ns from the trajectory being flown, unless the odometry cannot be flown
  /// on; the record goes to the observers and a usable plan is adopted. The target's loss
  /// and the pursuit's timers are checked first, frames or not.
  void replan(std::int64_t t_ns);
  /// The estimate at t_ns and the reference there; called once per control period (the
  /// yaw's search turn advances by one period).
  ControlStep control(std::int64_t t_ns);

  /// The EKF's [px, py, θ] while it tracks the target (or has just lost it), else nullopt.
  std::optional<Eigen::Vector3d> targetEstimate() const;
  /// The covariance of targetEstimate()'s [px, py, θ] (m², rad²), when it has a value.
  std::optional<Eigen::Matrix3d> targetCovariance() const;
  /// Whether the last measurement was accepted by the EKF.
  bool targetVisible() const { return target_visible_; }
  /// The odometry flown on (its status, whether it reads the sensors).
  const Odometry& odometry() const { return *odometry_; }
  /// What the planner follows now.
  PursuitMode pursuitMode() const { return pursuit_.mode(); }
  /// The trajectory being flown (none before the first plan or after an odometry hold).
  const std::optional<planning::BezierTrajectory>& trajectory() const { return trajectory_; }
  /// The UAV's desired position relative to the target, world axes, m (tracking.offset).
  const Eigen::Vector3d& trackingOffset() const { return planner_.options().offset; }

 private:
  // Below this horizontal distance the direction to the target is too uncertain to yaw to.
  static constexpr double kMinYawDistance_m = 0.3;
  /// How far mostOpenYaw looks, m: beyond it, more room adds no texture within stereo range.
  static constexpr double kOpenViewRange_m = 4.0;

  control::VehicleState estimate() const { return odometry_->estimate(); }
  void emit(const std::string& kind, const std::string& detail);
  void watchOdometry();
  void growDriftMargin(double lost_s);
  void applyDriftMargin(double t_s, const Eigen::Vector3d& start_world);
  std::size_t chooseCandidate(std::int64_t t_ns, const std::vector<Eigen::Vector3d>& candidates) const;
  void trackTransitions(std::int64_t t_ns);
  void watchTarget(std::int64_t t_ns);
  std::string eventDetail(PursuitEvent event) const;
  void startSweep(std::int64_t t_ns);
  void keepSweepOutOfObstacles();
  Eigen::Vector3d lastPredictedTarget();
  bool predictsFromLastSighting() const;
  const planning::SampledPath& lostPath(std::int64_t t_ns, double horizon_s);
  target::TargetPrediction lostTargetPrediction(std::int64_t t_ns, double horizon_s) const;
  planning::SampledPath pathOf(const target::TargetPrediction& predicted) const;
  planning::SampledPath holdPath(double t_s, double duration_s) const;
  planning::SampledPath prediction(std::int64_t t_ns);
  planning::PlannerState replanStart(double t_s) const;
  void adopt(const ReplanRecord& record);
  double climb();
  double roomForClimb() const;
  double horizon() const;
  std::pair<double, double> yawReference(const control::VehicleState& vehicle, double dt_s);

  const scenario::Scenario& scenario_;
  TrackingLoopOptions options_;
  std::vector<LoopObserver*> observers_;
  RigCamera tag_camera_;  ///< the tag camera's calibration
  map::VoxelGrid grid_;
  double tag_z_;  ///< the tag's height in the world: the floor plus target.height
  planning::TrackingPlanner planner_;
  HorizonOptions horizon_options_;
  planning::SampledPath nominal_route_;
  target::TagMeasurementOptions measurement_options_;
  std::optional<target::TagDetector> detector_;  ///< when the target comes from the tag
  target::TargetEkf ekf_;
  std::optional<target::TargetEkf> last_seen_;  ///< the filter right after its last accepted detection
  planning::SampledPath lost_path_;             ///< lostPath's roll-out
  std::int64_t lost_path_sighting_ns_ = -1;     ///< the sighting it was rolled out from
  PursuitStateMachine pursuit_;
  std::unique_ptr<Odometry> odometry_;
  bool odometry_usable_ = true;  ///< the estimate can be flown on (else hold at rest_position_)
  std::int64_t odometry_held_since_ns_ = 0;  ///< when the estimate stopped being usable
  double drift_margin_m_ = 0.0;              ///< the drift the losses may have left, m
  double grid_margin_m_ = 0.0;               ///< grid_'s inflation beyond the UAV's radius, m
  double next_margin_try_s_ = 0.0;           ///< when applyDriftMargin may try again
  bool held_on_lost_odometry_ = false;       ///< the hold is a loss (not the first initialisation)
  std::optional<double> open_yaw_;           ///< where the stereo pair turns in a long odometry hold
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
  std::int64_t now_ns_ = 0;
};

}  // namespace quadtrack::system
