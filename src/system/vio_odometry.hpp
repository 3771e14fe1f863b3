#pragma once
// The paper's odometry in the loop (section III, Fig. 2): the stereo-inertial VIO of
// `quadtrack vio` (vio::StereoInertialOdometry, one code path) fed the simulated IMU and
// stereo pairs, its estimate propagated with the IMU to each control step (as VINS-Fusion
// publishes its IMU-rate odometry).
//
// Latency: the estimate of the pair exposed at t reaches the loop at the first control step
// at or after t + latency_s (and after t: the loop reads the odometry before it renders), a fixed
// configurable time rather than the time the computation took, so that a run gives the same
// numbers on every machine (the measured times are reported beside it, and the loop
// benchmark shows whether this machine keeps within it). Until then the loop flies on the
// previous estimate propagated with the IMU. With `threaded`, the VIO computes on a worker
// thread while the simulation goes on, and the loop waits for a result only when its
// latency has passed: the numbers do not depend on the thread's speed.
//
// Frames: the VIO estimates the IMU's pose in its own gravity-aligned world. Its world is
// registered to the map once, when it first tracks, by the yaw and translation that put its
// pose on the dead-reckoned one (the IMU integrated from the known start, as a vehicle knows
// where it took off); the truth is never read.

#include <cstdint>
#include <deque>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/decimating_series.hpp"
#include "common/serial_worker.hpp"
#include "control/flat_reference.hpp"
#include "system/odometry.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/imu_propagator.hpp"
#include "vio/imu_spike_filter.hpp"
#include "vio/stereo_inertial_odometry.hpp"

namespace quadtrack::system {

/// How the VIO runs in the loop.
struct VioOdometryOptions {
  vio::VioOptions vio;     ///< front end, back end and the IMU noise taken from the rig
  double latency_s = 0.05;  ///< from a pair's exposure to its estimate reaching the loop, s
  /// Time the VIO gets before the mission, the UAV hovering at its start and the UGV
  /// waiting, as a vehicle's estimator initialises before take-off (0: none; the loop then
  /// holds at the start until the VIO tracks, while the UGV already drives).
  double warmup_s = 1.5;
  bool threaded = true;     ///< compute on a worker thread (same numbers either way)
  /// Longest a pair waits for the IMU to reach its time, s: through a gap in the IMU's
  /// readings the pairs queue, so that the window (and its landmarks, which hold the yaw)
  /// bridges the gap instead of restarting after it. An older pair goes on as it is (the
  /// estimator resets on it).
  double max_imu_wait_s = 1.0;
  /// The VIO's newest tracked pair older than this (s: the cameras stopped, every pair
  /// fails, or the pairs wait through an IMU gap), the odometry is lost: the loop then holds
  /// instead of flying a dead-reckoned estimate towards the obstacles. 0.3 s from a pair's
  /// exposure is the 50 ms latency and 7 more pairs at 30 Hz, beyond the drops of single pairs.
  double max_estimate_age_s = 0.3;
  /// Isolated spikes in the IMU stream are dropped before the VIO and the propagation see them.
  vio::ImuSpikeFilterOptions imu_spike_filter;

  /// Options for the loop: the back end without its wall-clock solver limit (a limit that
  /// depends on the machine would break determinism; max_iterations bounds the work).
  static VioOdometryOptions loopDefaults();
  /// False, with a message naming the option, for a value out of range.
  bool isValid(std::string* error) const;
};

/// The rig as the VIO sees it: the stereo cameras and the IMU (body = IMU frame inside the
/// VIO, as in EuRoC), and where the IMU sits on the vehicle's body.
struct VioRig {
  vio::EurocCamera left;   ///< T_body_cam relative to the vehicle body
  vio::EurocCamera right;
  vio::EurocImu imu;       ///< densities; T_body_imu: the IMU on the vehicle body
};

/// The vehicle's state when the odometry starts (at rest at the take-off pose).
struct KnownStart {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
};

/// What the VIO did over a run.
struct VioReport {
  int frames = 0;          ///< stereo pairs processed
  int tracking_frames = 0; ///< of them with a tracked estimate
  /// s the VIO last took the image stamps to be late on the IMU's clock: what it was told
  /// plus what it estimated (VioOdometryOptions' vio.estimator.estimate_time_offset).
  double time_offset_s = 0.0;
  int resets = 0;          ///< failures detected by the estimator
  int restarts = 0;        ///< restarts from nothing (Odometry::restart)
  int imu_spikes_rejected = 0;  ///< IMU readings dropped by the spike filter
  double front_end_total_ms = 0.0;  ///< summed over the pairs
  double back_end_total_ms = 0.0;   ///< summed over the pairs
  /// Front plus back end per pair, for every pair up to kMaxTimingSamples, then for a
  /// uniform subsample of them (bounded memory over hours of flight).
  common::DecimatingSeries<double> frame_times_ms{kMaxTimingSamples};

  static constexpr std::size_t kMaxTimingSamples = 1 << 14;  ///< 9 min of pairs at 30 Hz
};

/// The VIO as the loop's odometry.
class VioOdometry final : public Odometry {
 public:
  /// Throws std::invalid_argument naming the option for invalid options or cameras.
  VioOdometry(const VioOdometryOptions& options, const VioRig& rig, const KnownStart& start, double gravity_m_s2);
  VioOdometry(const VioOdometry&) = delete;
  VioOdometry& operator=(const VioOdometry&) = delete;

  void advance(std::int64_t t_ns, const sim::QuadrotorState& truth) override;
  control::VehicleState estimate() const override { return estimate_; }
  /// The IMU-propagated state at t_ns, from the last VIO estimate (or the known start).
  std::optional<control::VehicleState> estimateAt(std::int64_t t_ns) const override;
  OdometryStatus status() const override { return status_; }
  bool usesSensors() const override { return true; }
  void addImu(const common::ImuSample& sample) override;
  /// Moves the stamp onto the IMU's clock by the offset options.vio.camera_time_offset_s it
  /// was told, then processes the pair once the IMU has reached it.
  void addStereoPair(std::int64_t stamp_ns, common::GrayImage left, common::GrayImage right) override;
  std::vector<OdometryEvent> takeEvents() override;
  /// Restarts the estimator from nothing; the estimates in flight are dropped, and its new
  /// world is registered to the map again, on the IMU-propagated state, when it tracks.
  bool restart(std::int64_t t_ns) override;

  /// The pairs whose estimates have reached the loop so far.
  const VioReport& report() const { return report_; }
  /// The map-from-VIO-world transform, once registered.
  const std::optional<Eigen::Isometry3d>& T_map_vio() const { return T_map_vio_; }

 private:
  /// A pair on its way through the VIO, due at t_ns + latency.
  struct Pending {
    std::int64_t t_ns = 0;
    std::future<vio::VioFrameResult> result;
  };
  /// A pair waiting for the IMU to reach its time.
  struct WaitingPair {
    std::int64_t t_ns = 0;
    common::GrayImage left;
    common::GrayImage right;
  };

  void submitPair(WaitingPair pair);
  void addFilteredImu(const common::ImuSample& sample);
  // The vehicle's body state of a propagated state of the VIO's body (the IMU).
  control::VehicleState vehicleStateOf(const vio::PropagatedState& propagated) const;
  void apply(std::int64_t now_ns, const vio::VioFrameResult& result);
  void onTracking(std::int64_t now_ns, const vio::EstimatorOutput& output);
  void registerWorld(const vio::NavState& state_vio, std::int64_t t_ns);
  void emit(std::int64_t t_ns, const std::string& kind, const std::string& detail);

  VioOdometryOptions options_;
  Eigen::Isometry3d T_body_imu_;
  vio::StereoInertialOdometry vio_;  ///< touched by the worker's jobs only
  vio::ImuPropagator propagator_;
  vio::ImuSpikeFilter imu_spike_filter_;
  std::int64_t latency_ns_;
  std::deque<Pending> pending_;
  std::deque<WaitingPair> waiting_pairs_;  ///< in time order, waiting for the IMU
  std::int64_t last_imu_ns_ = 0;
  std::optional<Eigen::Isometry3d> T_map_vio_;
  bool reregister_ = false;  ///< after a restart, until the new world is registered
  control::VehicleState estimate_;
  OdometryStatus status_ = OdometryStatus::kInitialising;
  std::vector<OdometryEvent> events_;
  VioReport report_;
  std::int64_t lost_since_ns_ = 0;
  std::int64_t last_tracked_pair_ns_ = 0;  ///< the newest tracked pair's time
  /// The VIO's jobs (IMU readings and pairs, in the order they came). Last, so that it is
  /// destroyed, and its running job finished, before the state the jobs use.
  common::SerialWorker worker_;
};

}  // namespace quadtrack::system
