// quadtrack_node: the tracking stack of `quadtrack run` (the VIO, the tag detector and the
// CTRV EKF, the planner at the replanning rate and the control step's reference, all in
// system::TrackingCore) on a vehicle's ROS 1 topics, a RealSense D435i's by default.
//
// Parameters (private, besides NodeIo's topics, queues and frames):
//   ~scenario    scenario file or built-in name: the map, the tag, the tracking offset, limits
//   ~calib       Kalibr camchain-imucam.yaml: cam0, cam1 the stereo pair, cam2 the tag camera
//   ~imu_calib   Kalibr imu.yaml (its noise densities; else the estimator's own)
//   ~mavlink     the flight controller's MAVLink link (udp://HOST:PORT or udpin://[HOST]:PORT;
//                unset or "": none): the control step's reference streamed as offboard
//                setpoints, the estimate as external vision, PX4's offboard handshake
//                (mavlink::OffboardCompanion), a hold when the node stops
//   ~mavlink_tlog where to log that link (.tlog; unset: no log)
//   ~mavlink_arm  arm the vehicle once it is in OFFBOARD (default false: a pilot arms)
//
// Clocks: every input and output is stamped in the sensors' time. The mission's clock
// starts warm-up seconds (loop.vio.warmup) after the first IMU reading, while the VIO
// initialises; the core runs on it at the control rate, stepped by the IMU's time.
// Threads: NodeIo's IMU thread only queues readings; everything else (the core, every
// publication) runs on its image thread, so the core is never entered twice. With ~mavlink,
// a third thread serves the flight controller's link (the companion, under its mutex).

#include <atomic>
#include <chrono>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "mavlink/connection.hpp"
#include "mavlink/offboard_companion.hpp"
#include "ros/bag_dataset.hpp"
#include "ros/message_fields.hpp"
#include "ros/node_io.hpp"
#include "scenario/scenario.hpp"
#include "system/loop_options.hpp"
#include "system/sim_setup.hpp"
#include "system/tracking_core.hpp"
#include "system/vio_odometry.hpp"
#include "vio/kalibr_calibration.hpp"

namespace quadtrack::ros {
namespace {

constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;

std::int64_t periodNs(double rate_hz) { return std::llround(1e9 / rate_hz); }

Pose poseOf(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) { return {arrayOf(p), arrayOf(q)}; }

MarkerBox markerBoxOf(const common::AxisBox& box, Rgba color) {
  return {arrayOf(box.min), arrayOf(box.max), color};
}

// The tag camera of a camchain's cam2, as the rig describes a camera.
system::RigCamera rigCameraOf(const vio::EurocCamera& camera) {
  system::RigCamera rig;
  rig.name = camera.name;
  rig.spec.intrinsics = camera.intrinsics;
  rig.spec.width = camera.width;
  rig.spec.height = camera.height;
  rig.T_body_cam = camera.T_body_cam;
  rig.rate_hz = camera.rate_hz > 0.0 ? camera.rate_hz : 30.0;
  return rig;
}

const char* pursuitName(system::PursuitMode mode) {
  switch (mode) {
    case system::PursuitMode::kSearch: return "search";
    case system::PursuitMode::kTrack: return "track";
    case system::PursuitMode::kHold: return "hold";
    case system::PursuitMode::kSweep: return "sweep";
  }
  return "unknown";
}

// What the node was told: the scenario, the calibration and the flight controller's link.
struct NodeSetup {
  scenario::Scenario scenario;
  vio::KalibrCameraChain chain;
  std::optional<vio::KalibrImu> imu;
  std::optional<mavlink::UdpEndpoint> mavlink;
  std::string mavlink_tlog;
  bool mavlink_arm = false;
};

// The mavlink library names its command-line option; the node names its parameter.
std::string parameterError(const std::string& parameter, std::string error) {
  const std::string option = "--mavlink: ";
  if (error.rfind(option, 0) == 0) error.erase(0, option.size());
  return parameter + ": " + error;
}

double wallSeconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

NodeSetup readSetup(const NodeIo& io) {
  std::optional<std::string> scenario_name = io.stringParameter("scenario");
  if (scenario_name && scenario_name->empty()) scenario_name.reset();
  const std::optional<std::string> calib = io.stringParameter("calib");
  if (!calib) throw common::InputError("~calib: expected the Kalibr camchain-imucam.yaml of the cameras");
  NodeSetup setup;
  setup.scenario = scenario::resolveScenario(scenario_name.value_or("paper_obstacles"));
  setup.chain = vio::readKalibrCameraChain(*calib);
  if (setup.chain.cameras.size() < 2) throw common::InputError(*calib + ": expected cam0 and cam1 (the stereo pair)");
  // A launch file passes an unset argument as "".
  const std::optional<std::string> imu_calib = io.stringParameter("imu_calib");
  if (imu_calib && !imu_calib->empty()) setup.imu = vio::readKalibrImu(*imu_calib);
  const std::optional<std::string> link = io.stringParameter("mavlink");
  setup.mavlink_tlog = io.stringParameter("mavlink_tlog").value_or("");
  setup.mavlink_arm = io.boolParameter("mavlink_arm").value_or(false);
  if (!link || link->empty()) {
    if (!setup.mavlink_tlog.empty()) std::fprintf(stderr, "[quadtrack_node] note: ~mavlink_tlog without ~mavlink: no link to log\n");
    return setup;
  }
  std::string error;
  setup.mavlink = mavlink::parseMavlinkUrl(*link, &error);
  if (!setup.mavlink) throw common::InputError(parameterError("~mavlink", error));
  return setup;
}

// The core, fed from NodeIo's callbacks, and the outputs it gives.
class TrackingNode final : public system::LoopObserver {
 public:
  TrackingNode(NodeIo& io, const NodeSetup& setup) : io_(io), setup_(setup) {
    options_ = system::loopOptionsFor(setup_.scenario);
    options_.odometry = system::OdometrySource::kVio;
    const bool has_tag_camera = setup_.chain.cameras.size() > 2;
    options_.target = has_tag_camera ? system::TargetSource::kTag : system::TargetSource::kTruth;
    system::VioOdometryOptions vio_options = options_.vio;
    vio_options.latency_s = 0.0;  // a vehicle's estimates arrive when they are computed
    vio_options.vio.imu_noise_from_dataset = setup_.imu.has_value();
    vio::EurocImu imu = setup_.imu ? setup_.imu->imu : vio::EurocImu{};
    const system::VioRig rig{setup_.chain.cameras[0].camera, setup_.chain.cameras[1].camera, imu};
    start_ = system::KnownStart{0, setup_.scenario.uav.start_position,
                                Eigen::Quaterniond(Eigen::AngleAxisd(setup_.scenario.uav.start_yaw, Eigen::Vector3d::UnitZ()))};
    vio_rig_ = rig;
    vio_options_ = vio_options;
    tag_camera_ = has_tag_camera ? rigCameraOf(setup_.chain.cameras[2].camera) : system::RigCamera{};
    control_ns_ = periodNs(options_.control_rate_hz);
    replan_ns_ = periodNs(options_.replan_rate_hz);
    if (setup_.mavlink) openFlightController();
  }

  ~TrackingNode() override { stopLinkThread(); }
  TrackingNode(const TrackingNode&) = delete;
  TrackingNode& operator=(const TrackingNode&) = delete;

  /// Asks the flight controller to hold when the node stops, if the node has it in OFFBOARD
  /// (or is taking it there): never over a mode a pilot or a failsafe chose. Nothing without
  /// ~mavlink.
  void holdFlightController() {
    if (!companion_) return;
    stopLinkThread();
    const mavlink::OffboardPhase phase = companion_->status().phase;
    if (phase == mavlink::OffboardPhase::kNoVehicle) {
      std::fprintf(stderr, "[quadtrack_node] mavlink: no vehicle was heard\n");
      return;
    }
    if (phase != mavlink::OffboardPhase::kOffboard && phase != mavlink::OffboardPhase::kArming &&
        phase != mavlink::OffboardPhase::kRequesting) {
      std::fprintf(stderr, "[quadtrack_node] mavlink: the vehicle is not the node's (%s): no hold asked\n", mavlink::toString(phase));
      return;
    }
    const bool held = companion_->hold(wallSeconds(), 2.0, wallSeconds);
    std::fprintf(stderr, "[quadtrack_node] mavlink: %s\n", held ? "the vehicle holds" : "the vehicle did not acknowledge the hold");
  }

  // IMU thread: queue the reading for the image thread.
  void queueImu(const common::ImuSample& sample) {
    const std::lock_guard<std::mutex> lock(imu_mutex_);
    imu_queue_.push_back(sample);
  }

  // Image thread: a stereo pair.
  void onStereo(const BagImage& cam0, const BagImage& cam1) {
    guarded([&] {
      drainImu();
      if (!core_) return;
      core_->addStereoPair(cam0.stamp_ns, grayImageOf(cam0, "cam0"), grayImageOf(cam1, "cam1"));
      stepTo(latest_imu_ns_);
      // The estimate is the odometry's at its last control step (the VIO's newest frame
      // propagated on the IMU): stamped with that step's time, which the IMU may not yet have
      // brought up to this pair's stamp. Once per pair that moved it.
      if (last_step_ns_ > last_odometry_ns_) {
        const control::VehicleState estimate = core_->odometry().estimate();
        io_.publishOdometry(odometryOf(last_step_ns_, estimate));
        last_odometry_ns_ = last_step_ns_;
        // External vision only from the VIO's own estimate: not its dead reckoning while it
        // initialises or after a reset.
        if (companion_ && started_ && core_->odometry().status() == system::OdometryStatus::kTracking) {
          const mavlink::EnuOdometry vision{estimate.p_world, estimate.q_world_body, estimate.v_world, estimate.omega_body};
          const std::lock_guard<std::mutex> lock(companion_mutex_);
          companion_->sendOdometry(vision, static_cast<std::uint64_t>(last_step_ns_ / 1000), wallSeconds());
        }
      }
    });
  }

  // Image thread: a tag-camera (colour) image, measured once the control clock reaches it.
  void onColor(const BagImage& image) {
    guarded([&] {
      if (options_.target != system::TargetSource::kTag) return;
      pending_tag_images_.push_back({image.stamp_ns, grayImageOf(image, "tag camera")});
      drainImu();
      if (core_) stepTo(latest_imu_ns_);
    });
  }

  void onSample(const system::LoopSample& /*sample*/) override {}
  void onEvent(const system::LoopEvent& event) override {
    std::fprintf(stderr, "[quadtrack_node] %.3f s %s: %s\n", event.t_s, event.kind.c_str(), event.detail.c_str());
    last_event_ = event.kind + ": " + event.detail;
  }
  void onReplan(const system::ReplanRecord& replan) override {
    last_plan_status_ = planning::toString(replan.result.status);
    const std::int64_t stamp_ns = sensorNs(std::llround(replan.t_s * 1e9));
    MarkerSet corridor{stamp_ns, "corridor", {}, {}};
    for (const planning::CorridorBox& box : replan.result.corridor.boxes) {
      corridor.boxes.push_back(markerBoxOf(box.box, Rgba{0.2F, 0.6F, 1.0F, 0.25F}));
    }
    io_.publishCorridor(corridor);
    std::vector<StampedPose> predicted;
    const planning::SampledPath& target_path = replan.target_path;
    for (std::size_t i = 0; i < target_path.times.size(); ++i) {
      predicted.push_back({sensorNs(std::llround(target_path.times[i] * 1e9)),
                           poseOf(target_path.positions[i], Eigen::Quaterniond::Identity())});
    }
    io_.publishPrediction(stamp_ns, predicted);
    if (!replan.adopted) return;
    std::vector<StampedPose> path;
    const planning::BezierTrajectory& trajectory = replan.result.trajectory;
    for (double t_s = trajectory.startTime(); t_s <= trajectory.endTime(); t_s += 0.05) {
      path.push_back({sensorNs(std::llround(t_s * 1e9)), poseOf(trajectory.evaluate(t_s, 0), Eigen::Quaterniond::Identity())});
    }
    io_.publishTrajectory(stamp_ns, path);
  }

  /// Why the node stopped tracking, or "" while it runs.
  const std::string& failure() const { return failure_; }

 private:
  struct TagImage {
    std::int64_t stamp_ns = 0;
    common::GrayImage image;
  };

  template <typename Action>
  void guarded(Action&& action) {
    if (!failure_.empty()) return;
    try {
      action();
    } catch (const std::exception& error) {
      failure_ = error.what();
      std::fprintf(stderr, "[quadtrack_node] stopped: %s\n", failure_.c_str());
      io_.requestShutdown();
    }
  }

  std::int64_t sensorNs(std::int64_t mission_ns) const { return mission_ns + mission_start_ns_; }
  std::int64_t missionNs(std::int64_t sensor_ns) const { return sensor_ns - mission_start_ns_; }

  // The IMU's queued readings into the core (which is built at the first one, the VIO's start).
  void drainImu() {
    std::deque<common::ImuSample> readings;
    {
      const std::lock_guard<std::mutex> lock(imu_mutex_);
      readings.swap(imu_queue_);
    }
    for (const common::ImuSample& sample : readings) {
      if (!core_) startCore(sample.t_ns);
      core_->addImu(sample);
      latest_imu_ns_ = sample.t_ns;
      // The estimate propagated to each reading, from the mission's start.
      if (!started_) continue;
      if (const std::optional<control::VehicleState> state = core_->odometry().estimateAt(sample.t_ns)) {
        io_.publishImuRateOdometry(odometryOf(sample.t_ns, *state));
      }
    }
  }

  void startCore(std::int64_t first_imu_ns) {
    system::KnownStart start = start_;
    start.t_ns = first_imu_ns;
    auto odometry = std::make_unique<system::VioOdometry>(vio_options_, vio_rig_, start,
                                                         system::quadrotorFor(setup_.scenario).gravity_m_s2);
    core_.emplace(setup_.scenario, options_, std::vector<system::LoopObserver*>{this}, std::move(odometry), tag_camera_);
    mission_start_ns_ = first_imu_ns + std::llround(options_.vio.warmup_s * 1e9);
    next_control_ns_ = first_imu_ns;
    publishMapAndFrames(first_imu_ns);
  }

  void publishMapAndFrames(std::int64_t stamp_ns) {
    MarkerSet map{stamp_ns, "obstacles", {}, {}};
    for (const common::AxisBox& box : setup_.scenario.world.obstacles) map.boxes.push_back(markerBoxOf(box, Rgba{0.6F, 0.6F, 0.6F, 0.8F}));
    io_.publishMap(map);
    std::vector<StampedTransform> mounts;
    const NodeIoOptions& frames = io_.options();
    const std::string camera_frames[3] = {frames.cam0_frame, frames.cam1_frame, frames.tag_camera_frame};
    for (std::size_t c = 0; c < setup_.chain.cameras.size() && c < 3; ++c) {
      const Eigen::Isometry3d& T = setup_.chain.cameras[c].camera.T_body_cam;
      mounts.push_back({stamp_ns, frames.body_frame, camera_frames[c],
                        poseOf(T.translation(), Eigen::Quaterniond(T.linear()))});
    }
    io_.publishStaticTransforms(mounts);
  }

  // The control steps up to `sensor_ns` (the IMU's time): before the mission only the
  // odometry moves (its warm-up); then tag images, replans and references, each published.
  void stepTo(std::int64_t sensor_ns) {
    for (; next_control_ns_ <= sensor_ns; next_control_ns_ += control_ns_) {
      const std::int64_t t_ns = missionNs(next_control_ns_);
      core_->advanceOdometry(t_ns, next_control_ns_, sim::QuadrotorState{});
      last_step_ns_ = next_control_ns_;
      if (t_ns < 0) continue;
      if (!started_) {
        core_->start(t_ns);
        started_ = true;
        next_replan_ns_ = t_ns;
      }
      measurePendingTags();
      if (t_ns >= next_replan_ns_) {
        core_->replan(t_ns);
        next_replan_ns_ += replan_ns_;
      }
      publishStep(next_control_ns_, core_->control(t_ns));
    }
  }

  void measurePendingTags() {
    while (!pending_tag_images_.empty() && pending_tag_images_.front().stamp_ns <= next_control_ns_) {
      const TagImage& tag = pending_tag_images_.front();
      if (missionNs(tag.stamp_ns) >= 0) core_->observeTagImage(missionNs(tag.stamp_ns), tag.image);
      pending_tag_images_.pop_front();
    }
  }

  OdometryMessage odometryOf(std::int64_t stamp_ns, const control::VehicleState& state) const {
    OdometryMessage odometry;
    odometry.stamp_ns = stamp_ns;
    odometry.pose = poseOf(state.p_world, state.q_world_body);
    odometry.linear_velocity_body = arrayOf(state.q_world_body.conjugate() * state.v_world);  // ROS: in the child frame
    odometry.angular_velocity_body = arrayOf(state.omega_body);
    return odometry;
  }

  void openFlightController() {
    mavlink::ConnectionOptions link;
    link.system_id = 1;
    link.component_id = mavlink::kCompIdOnboardComputer;
    link.tlog_path = setup_.mavlink_tlog;
    std::string error;
    std::unique_ptr<mavlink::Connection> connection = mavlink::Connection::open(*setup_.mavlink, link, &error);
    if (!connection) {
      const bool tlog = !setup_.mavlink_tlog.empty() && error.find(setup_.mavlink_tlog) != std::string::npos;
      throw common::InputError(parameterError(tlog ? "~mavlink_tlog" : "~mavlink", error));
    }
    mavlink::OffboardCompanionOptions companion;
    companion.arm = setup_.mavlink_arm;
    companion_.emplace(std::move(connection), companion);
    // The link has a thread of its own, so that the stream keeps its 50 Hz (and the
    // heartbeat its 1 Hz) whatever the cameras' callbacks do.
    link_thread_ = std::thread([this] { serveLink(); });
  }

  // The link's thread: an error ends the node (as the image thread's do), never the process.
  void serveLink() {
    mavlink::OffboardPhase last_phase = mavlink::OffboardPhase::kNoVehicle;
    try {
      while (!link_stop_) {
        mavlink::OffboardPhase phase;
        {
          const std::lock_guard<std::mutex> lock(companion_mutex_);
          companion_->update(wallSeconds());
          phase = companion_->status().phase;
        }
        if (phase != last_phase) std::fprintf(stderr, "[quadtrack_node] mavlink: %s\n", mavlink::toString(phase));
        last_phase = phase;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    } catch (const std::exception& error) {
      std::fprintf(stderr, "[quadtrack_node] stopped: the MAVLink link failed: %s\n", error.what());
      io_.requestShutdown();
    }
  }

  void stopLinkThread() {
    link_stop_ = true;
    if (link_thread_.joinable()) link_thread_.join();
  }

  // The control step's reference as the offboard setpoint (streamed by the link's thread),
  // while the VIO tracks: without an estimate the stream goes stale and PX4 holds by itself.
  void streamSetpoint(std::int64_t mission_ns, const control::FlatReference& reference) {
    if (core_->odometry().status() != system::OdometryStatus::kTracking) return;
    const mavlink::EnuSetpoint setpoint{reference.p_world, reference.v_world, reference.a_world, reference.yaw_rad,
                                        reference.yaw_rate_rad_s};
    const std::lock_guard<std::mutex> lock(companion_mutex_);
    companion_->setSetpoint(setpoint, static_cast<std::uint32_t>(mission_ns / 1'000'000), wallSeconds());
  }

  // The target's pose with the EKF's covariance in ROS's 6x6 (x y z, rotation about x y z):
  // x, y and the heading (rotation about z) from the filter; z (the tag's known height) and
  // the roll and pitch (a ground robot's, zero) are known, so their rows are zero.
  static PoseWithCovarianceMessage targetMessageOf(std::int64_t stamp_ns, const Pose& pose, const Eigen::Matrix3d& xy_theta) {
    PoseWithCovarianceMessage message;
    message.stamp_ns = stamp_ns;
    message.pose = pose;
    const std::array<int, 3> ros_index = {0, 1, 5};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) message.covariance[static_cast<std::size_t>(ros_index[i] * 6 + ros_index[j])] = xy_theta(i, j);
    }
    return message;
  }

  void publishStep(std::int64_t stamp_ns, const system::ControlStep& step) {
    if (companion_) streamSetpoint(missionNs(stamp_ns), step.reference);
    const NodeIoOptions& frames = io_.options();
    std::vector<StampedTransform> transforms = {
        {stamp_ns, frames.world_frame, frames.body_frame, poseOf(step.estimate.p_world, step.estimate.q_world_body)}};
    if (const std::optional<Eigen::Vector3d> target = core_->targetEstimate()) {
      const double z = setup_.scenario.world.bounds.min.z() + setup_.scenario.target.height;
      const Eigen::Quaterniond heading(Eigen::AngleAxisd(target->z(), Eigen::Vector3d::UnitZ()));
      const Pose pose = poseOf(Eigen::Vector3d(target->x(), target->y(), z), heading);
      transforms.push_back({stamp_ns, frames.world_frame, frames.target_frame, pose});
      io_.publishTarget(targetMessageOf(stamp_ns, pose, *core_->targetCovariance()));
    }
    io_.publishTransforms(transforms);
    if (stamp_ns >= next_status_ns_) {
      publishStatus(stamp_ns);
      next_status_ns_ = stamp_ns + kNanosecondsPerSecond;
    }
  }

  void publishStatus(std::int64_t stamp_ns) {
    const NodeIoCounts counts = io_.counts();
    const system::OdometryStatus vio_status = core_->odometry().status();
    DiagnosticStatus vio{"quadtrack/vio",
                         vio_status == system::OdometryStatus::kTracking ? DiagnosticLevel::kOk : DiagnosticLevel::kWarn,
                         system::toString(vio_status), "", {}};
    vio.values = {{"stereo_pairs", std::to_string(counts.stereo_pairs)},
                  {"images_lost", std::to_string(counts.imagesLost())},
                  {"imu_delivered", std::to_string(counts.imu_delivered)},
                  {"imu_rejected", std::to_string(counts.imu_rejected)}};
    DiagnosticStatus planner{"quadtrack/planner",
                             last_plan_status_ == "ok" || last_plan_status_.empty() ? DiagnosticLevel::kOk : DiagnosticLevel::kWarn,
                             last_plan_status_.empty() ? "no plan yet" : last_plan_status_, "", {}};
    planner.values = {{"pursuit", pursuitName(core_->pursuitMode())}, {"last_event", last_event_}};
    std::vector<DiagnosticStatus> statuses = {vio, planner};
    if (companion_) {
      mavlink::OffboardCompanionStatus link;
      {
        const std::lock_guard<std::mutex> lock(companion_mutex_);
        link = companion_->status();
      }
      DiagnosticStatus flight{"quadtrack/mavlink",
                              link.phase == mavlink::OffboardPhase::kOffboard ? DiagnosticLevel::kOk : DiagnosticLevel::kWarn,
                              mavlink::toString(link.phase), "", {}};
      flight.values = {{"vehicle_mode", link.vehicle_mode ? mavlink::px4ModeName(*link.vehicle_mode) : "none"},
                       {"armed", link.armed ? "true" : "false"},
                       {"setpoints_sent", std::to_string(link.setpoints_sent)},
                       {"odometry_sent", std::to_string(link.odometry_sent)},
                       {"last_refusal", link.last_refusal}};
      statuses.push_back(flight);
    }
    io_.publishStatus(stamp_ns, statuses);
  }

  NodeIo& io_;
  const NodeSetup& setup_;
  system::TrackingLoopOptions options_;
  system::VioOdometryOptions vio_options_;
  system::VioRig vio_rig_;
  system::KnownStart start_;
  system::RigCamera tag_camera_;
  std::optional<system::TrackingCore> core_;
  std::optional<mavlink::OffboardCompanion> companion_;  ///< with ~mavlink; under companion_mutex_
  std::mutex companion_mutex_;
  std::thread link_thread_;  ///< serves the companion's link
  std::atomic<bool> link_stop_{false};
  std::mutex imu_mutex_;
  std::deque<common::ImuSample> imu_queue_;
  std::deque<TagImage> pending_tag_images_;
  std::int64_t latest_imu_ns_ = 0;
  std::int64_t mission_start_ns_ = 0;
  std::int64_t control_ns_ = 0, replan_ns_ = 0;
  std::int64_t next_control_ns_ = 0, next_replan_ns_ = 0, next_status_ns_ = 0;
  std::int64_t last_step_ns_ = -1;      ///< the sensors' time of the last control step
  std::int64_t last_odometry_ns_ = -1;  ///< of the last camera-rate odometry
  bool started_ = false;
  std::string last_plan_status_;
  std::string last_event_;
  std::string failure_;
};

int runNode(int argc, char** argv) {
  NodeIo io(argc, argv, "quadtrack");
  const NodeIoOptions options = io.readOptions();
  const NodeSetup setup = readSetup(io);
  TrackingNode node(io, setup);
  io.setImuCallback([&](const common::ImuSample& sample) { node.queueImu(sample); });
  io.setStereoCallback([&](const BagImage& cam0, const BagImage& cam1) { node.onStereo(cam0, cam1); });
  io.setColorCallback([&](const BagImage& image) { node.onColor(image); });
  io.start(options);
  io.waitForShutdown();
  io.stop();
  node.holdFlightController();
  const NodeIoCounts counts = io.counts();
  std::fprintf(stderr, "[quadtrack_node] received %llu stereo pairs, %llu IMU readings; lost %llu images, rejected %llu IMU readings\n",
               static_cast<unsigned long long>(counts.stereo_pairs), static_cast<unsigned long long>(counts.imu_delivered),
               static_cast<unsigned long long>(counts.imagesLost()), static_cast<unsigned long long>(counts.imu_rejected));
  return node.failure().empty() ? 0 : 1;
}

}  // namespace
}  // namespace quadtrack::ros

int main(int argc, char** argv) {
  try {
    return quadtrack::ros::runNode(argc, argv);
  } catch (const quadtrack::common::InputError& error) {
    std::fprintf(stderr, "quadtrack_node: error: %s\n", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "quadtrack_node: error: %s\n", error.what());
    return 2;
  }
}
