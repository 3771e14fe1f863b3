#pragma once
// The scenario file, format version 1 (design.md, "Scenario format"): the world, the UAV,
// the target UGV and the tracking task, as plain values. Loading validates every key.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/axis_box.hpp"

namespace quadtrack::common {
class YamlValue;
}

namespace quadtrack::scenario {

/// The static world: bounds (outside is occupied), planning-map resolution, obstacles.
struct WorldSpec {
  common::AxisBox bounds;                  ///< m, ENU
  double resolution = 0.1;                 ///< voxel edge of the planning map, m
  std::vector<common::AxisBox> obstacles;  ///< the pre-built map as boxes
  /// Optional point-cloud map (PCD), absolute or relative to the scenario file's folder.
  std::optional<std::string> pointcloud_path;
};

/// The quadrotor: start state, collision radius and the per-axis limits of eq. (18).
struct UavSpec {
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();  ///< m, world
  double start_yaw = 0.0;                                     ///< rad
  double radius = 0.2;                                        ///< m; the map is inflated by it
  double max_velocity = 2.0;                                  ///< m/s per axis
  double max_acceleration = 3.0;                              ///< m/s² per axis
};

/// The AprilTag carried by the UGV.
struct TagSpec {
  std::string family = "tag36h11";
  int id = 0;
  double size = 0.218;  ///< edge of the black square, m
};

/// The target UGV: its tag and the floor path it drives.
struct TargetSpec {
  TagSpec tag;
  double height = 0.2;                    ///< tag centre above the floor (world.bounds.min.z), m
  double speed = 0.17;                    ///< m/s along the path
  /// Floor points driven through in order, m (`path.laps` unrolled: the route repeated).
  std::vector<Eigen::Vector2d> waypoints;
  /// Optional `path.max_turn_rate`, rad/s: corners are driven as arcs of radius speed/rate
  /// (unset: the UGV's default of 1 rad/s).
  std::optional<double> max_turn_rate;
  /// Optional `path.max_acceleration`, m/s²: speed changes on the straights at this rate
  /// (unset: instant, as a kinematic UGV).
  std::optional<double> max_acceleration;
};

/// The tracking task: desired offset and the weights λ1, λ2 of eq. (10).
struct TrackingSpec {
  Eigen::Vector3d offset = Eigen::Vector3d(0.0, 0.0, 0.8);  ///< UAV relative to target, world axes, m
  double weight_tracking = 0.1;                              ///< λ1
  double weight_length = 0.01;                               ///< λ2
};

/// Optional planner settings (section `planner`); unset fields keep TrackingPlanner's defaults.
struct PlannerSpec {
  std::optional<double> horizon;  ///< s ahead on the target's prediction, the longest (default 3 s)
  std::optional<double> min_horizon;         ///< s, the shortest the loop adapts it to (default 1 s)
  std::optional<double> max_heading_change;  ///< rad of a turn in progress the horizon follows
  std::optional<double> view_fraction;       ///< of the camera footprint's half-width travelled in it
  std::optional<double> lost_horizon;        ///< s, the longest while the target is lost (default 1.5 s)
  bool operator==(const PlannerSpec&) const = default;
};

/// Optional settings of the closed loop (section `loop`); unset fields keep the defaults of
/// system::TrackingLoopOptions. The keys are those of summary.json's "loop" block, so a
/// run's effective options can be pasted back into its scenario.
struct LoopSpec {
  std::optional<double> control_rate;       ///< Hz, position controller and metrics
  std::optional<double> inner_loop_rate;    ///< Hz, attitude loop and mixer
  std::optional<double> replan_rate;        ///< Hz
  std::optional<double> prediction_dt;      ///< s, spacing of the target prediction's samples
  std::optional<double> lost_after;         ///< s without an accepted measurement: lost
  std::optional<double> hold_after;         ///< s lost: hold at the last prediction
  std::optional<double> search_after_hold;  ///< s held: search the nominal route again
  std::optional<double> sweep_after_hold;   ///< s held: sweep a spiral where the target is expected
  std::optional<double> sweep_speed;        ///< m/s along the sweep's spiral
  std::optional<double> search_yaw_rate;    ///< rad/s, the turn while holding
  std::optional<double> lost_turn_rate_decay;  ///< s, e-folding time of a lost target's predicted turn rate
  std::optional<double> lost_speed_decay;      ///< s, e-folding time of a lost target's predicted speed
  std::optional<double> lost_climb;            ///< m, how much higher the UAV searches for a lost target
  std::optional<Eigen::Vector2d> thrust_range;  ///< [min, max] collective thrust, fractions of full thrust
  std::optional<double> truth_position_noise;   ///< m, the `--target truth` measurement
  std::optional<double> truth_heading_noise;    ///< rad, the `--target truth` measurement
  std::optional<double> odometry_turn_after;    ///< s of odometry loss before the cameras turn to the open view
  std::optional<double> drift_speed;            ///< m/s, the drift margin's speed term per loss
  std::optional<double> drift_acceleration;     ///< m/s², the drift margin's acceleration term per loss
  std::optional<double> max_drift_margin;       ///< m, the most the obstacles grow after losses
  /// The target EKF (eq. 1-3): process noise densities and measurement standard deviations.
  struct Ekf {
    std::optional<double> q_a;               ///< m²/s³
    std::optional<double> q_alpha;           ///< rad²/s⁵
    std::optional<double> sigma_px;          ///< m
    std::optional<double> sigma_py;          ///< m
    std::optional<double> sigma_theta;       ///< rad
    std::optional<double> gate_probability;  ///< in (0, 1)
    bool operator==(const Ekf&) const = default;
  } ekf;
  /// The VIO in the loop (`--odometry vio`).
  struct Vio {
    std::optional<double> latency;              ///< s from a pair's exposure to its estimate in the loop
    std::optional<double> warmup;               ///< s the VIO gets at the start before the mission
    std::optional<bool> threaded;               ///< compute on a worker thread (same numbers)
    std::optional<double> imu_noise_inflation;  ///< factor on the rig's white-noise densities
    std::optional<int> window_size;             ///< keyframes
    std::optional<int> max_iterations;          ///< solver iterations per frame
    std::optional<int> max_features;            ///< per frame
    std::optional<double> max_imu_wait;         ///< s a pair waits for the IMU to reach it
    std::optional<double> max_estimate_age;     ///< s without a tracked pair before the VIO is lost
    std::optional<int> min_restart_landmarks;   ///< steady stereo features a restart needs
    bool operator==(const Vio&) const = default;
  } vio;
  bool operator==(const LoopSpec&) const = default;
};

/// Optional overrides of the simulator's defaults (section `simulation`); unset fields keep
/// the defaults of the simulator's parameter structs.
struct SimulationSpec {
  struct Quadrotor {
    std::optional<double> mass;                     ///< kg
    std::optional<Eigen::Vector3d> inertia;         ///< diagonal, kg m²
    std::optional<double> arm_length;               ///< m
    std::optional<double> thrust_coefficient;       ///< N s²/rad²
    std::optional<double> drag_torque_coefficient;  ///< N m s²/rad²
    std::optional<double> motor_time_constant;      ///< s
    std::optional<Eigen::Vector2d> rotor_speed;     ///< [min, max], rad/s
    std::optional<Eigen::Vector3d> linear_drag;     ///< N s/m per body axis
    bool operator==(const Quadrotor&) const = default;
  };
  struct Imu {
    std::optional<double> gyroscope_noise_density;      ///< rad/s/√Hz
    std::optional<double> gyroscope_random_walk;        ///< rad/s²/√Hz
    std::optional<double> accelerometer_noise_density;  ///< m/s²/√Hz
    std::optional<double> accelerometer_random_walk;    ///< m/s³/√Hz
    std::optional<double> rate;                         ///< Hz
    std::optional<double> vibration_acceleration;       ///< m/s², RMS of the rotor vibration at hover
    std::optional<double> vibration_angular_rate;       ///< rad/s, RMS of the rotor vibration at hover
    bool operator==(const Imu&) const = default;
  };
  struct Cameras {
    std::optional<double> rate;            ///< Hz, every camera
    std::optional<double> noise;           ///< sensor noise, grey levels (std. dev.)
    std::optional<double> exposure;        ///< s the shutter is open (motion blur); 0: sharp
    std::optional<double> gain_variation;  ///< std. dev. of the log of the per-frame gain
    std::optional<double> time_offset;     ///< s, image stamps minus the exposure's middle, IMU clock
    std::optional<bool> time_offset_told;  ///< whether the VIO is told time_offset (else it ignores it)
    std::optional<bool> time_offset_estimated;  ///< whether the VIO estimates (the rest of) it online
    std::optional<double> stereo_baseline;          ///< m between the infrared pair's centres
    std::optional<Eigen::Vector2d> stereo_resolution;  ///< [848, 480] or [640, 480], px
    bool operator==(const Cameras&) const = default;
  };
  /// Appearance: which surfaces are plain (a low-texture scene).
  struct Scene {
    /// Of: floor, ceiling, walls, wall_x_min, wall_x_max, wall_y_min, wall_y_max, obstacles.
    std::vector<std::string> plain;
    std::optional<double> plain_albedo;  ///< reflectance of the plain surfaces, [0, 1]
    bool operator==(const Scene&) const = default;
  };
  /// The residual errors of the rig's calibration: the IMU's axes as they are against the
  /// ideal the VIO assumes, and the cameras as a calibration reports them against the truth.
  struct Calibration {
    std::optional<double> imu_scale;              ///< std. dev. of each axis's scale-factor error
    std::optional<double> imu_misalignment;       ///< rad, std. dev. of each cross-axis coupling
    std::optional<double> intrinsics;             ///< px, std. dev. of fx, fy, cx, cy as reported
    std::optional<double> extrinsic_rotation;     ///< rad, std. dev. per axis of T_body_cam's rotation as reported
    std::optional<double> extrinsic_translation;  ///< m, std. dev. per axis of T_body_cam's translation as reported
    bool operator==(const Calibration&) const = default;
  };
  Quadrotor quadrotor;
  Imu imu;
  Cameras cameras;
  Scene scene;
  Calibration calibration;
  bool operator==(const SimulationSpec&) const = default;
};

/// A stretch of mission time, s: [start, end].
struct TimeWindow {
  double start_s = 0.0;
  double end_s = 0.0;
  /// Whether t lies in [start, end).
  bool contains(double t_s) const { return t_s >= start_s && t_s < end_s; }
  bool operator==(const TimeWindow&) const = default;
};

/// The faults injected into a run (optional section `faults`; issue 23): each drawn from the
/// scenario's seed, each an event when it strikes. Empty: none.
struct FaultSpec {
  struct Camera {
    double drop_probability = 0.0;     ///< of each stereo pair and each tag-camera frame, alone
    std::vector<TimeWindow> blackouts;  ///< every camera's frames lost
    bool operator==(const Camera&) const = default;
  };
  struct Imu {
    std::vector<TimeWindow> gaps;      ///< no IMU readings
    double outlier_probability = 0.0;  ///< of each reading: a spike on every axis
    bool operator==(const Imu&) const = default;
  };
  struct Tag {
    double false_detection_rate = 0.0;   ///< ghost tags with the target's id, per tag-camera frame
    std::vector<TimeWindow> occlusions;  ///< the tag covered in the image
    bool operator==(const Tag&) const = default;
  };
  struct Vio {
    std::vector<double> resets;  ///< s of mission time: the estimator is restarted from nothing
    bool operator==(const Vio&) const = default;
  };
  struct Clock {
    double jitter_ms = 0.0;  ///< std. dev. of the IMU's and the stereo pairs' stamps, ms
    bool operator==(const Clock&) const = default;
  };
  Camera camera;
  Imu imu;
  Tag tag;
  Vio vio;
  Clock clock;
  /// Whether any fault is set.
  bool any() const { return !(*this == FaultSpec{}); }
  bool operator==(const FaultSpec&) const = default;
};

/// A whole scenario, version 1.
struct Scenario {
  std::string name;
  double duration = 0.0;  ///< s of simulated time
  std::uint64_t seed = 0; ///< every random draw derives from it
  WorldSpec world;
  UavSpec uav;
  TargetSpec target;
  TrackingSpec tracking;
  PlannerSpec planner;        ///< optional section
  LoopSpec loop;              ///< optional section
  SimulationSpec simulation;  ///< optional section
  FaultSpec faults;           ///< optional section
  std::string source;     ///< the file it came from, or "builtin:NAME"
};

/// Parses and validates scenario text; `source` names it in errors. Throws common::InputError.
Scenario parseScenario(const std::string& text, const std::string& source);

/// Where the UAV should be when the target reaches its last waypoint: the tag there (the
/// floor is world.bounds.min.z) plus the tracking offset.
Eigen::Vector3d trackingGoal(const Scenario& scenario);

/// Parses the `faults` section's value (a map of camera, imu, tag, vio, clock), as in a
/// scenario or a `run --faults` file. Throws common::InputError naming the line and key.
FaultSpec readFaults(const common::YamlValue& value);

/// Loads a file holding a `faults:` section and nothing else (`run --faults`, a campaign's
/// fault sets). Throws common::InputError naming the file, line and key.
FaultSpec loadFaultsFile(const std::string& path);

/// Loads a scenario file. Throws common::InputError naming the file, line and key.
Scenario loadScenarioFile(const std::string& path);

/// Names of the scenarios compiled into the binary (the paper's experiments).
std::vector<std::string> builtinScenarioNames();

/// A built-in scenario by name. Throws common::InputError for an unknown name.
Scenario loadBuiltinScenario(const std::string& name);

/// A scenario from a command-line argument: an existing file path, else a built-in name.
Scenario resolveScenario(const std::string& path_or_name);

/// Number of codes in an AprilTag family, or nullopt for a family apriltag 3 lacks.
std::optional<int> tagFamilySize(const std::string& family);

}  // namespace quadtrack::scenario
