#include "apps/render_command.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "system/rig_cameras.hpp"
#include "system/sim_setup.hpp"
#include "common/input_error.hpp"
#include "sim/excitation_trajectory.hpp"
#include "sim/quadrotor.hpp"
#include "apps/dataset_input.hpp"
#include "ros/bag_dataset.hpp"
#include "vio/euroc_dataset.hpp"

namespace quadtrack::apps {
namespace {

constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;

std::int64_t toNanoseconds(double t_s) { return std::llround(t_s * 1e9); }

// One state of the flight: pose from the flat outputs, rates from flatness.
struct FlightState {
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  sim::BodyKinematics kinematics;
};

FlightState flightState(const sim::ExcitationTrajectory& trajectory, double t_s, double mass_kg, double gravity) {
  const sim::FlatOutput flat = trajectory.evaluate(t_s);
  const sim::FlatAttitude attitude = sim::flatnessToAttitude(flat, mass_kg, gravity);
  if (!attitude.ok) throw std::runtime_error(fmt::format("the excitation trajectory is singular at t = {:.3f} s", t_s));
  FlightState state;
  state.T_world_body.linear() = attitude.kinematics.q_world_body.toRotationMatrix();
  state.T_world_body.translation() = flat.p_world;
  state.v_world = flat.v_world;
  state.kinematics = attitude.kinematics;
  return state;
}

// The rotor speeds of a drag-free quadrotor flying the state: the collective thrust shared
// equally (the flat flight gives no torques' split; the vibration needs only the speeds).
Eigen::Vector4d rotorSpeedsOf(const FlightState& state, const sim::QuadrotorParameters& quadrotor) {
  const double thrust_per_rotor = 0.25 * quadrotor.mass_kg * state.kinematics.specific_force_body.norm();
  return Eigen::Vector4d::Constant(std::sqrt(thrust_per_rotor / quadrotor.thrust_coefficient));
}

Eigen::Isometry3d ugvPose(const sim::UgvPath& path, double t_s, double floor_z) {
  const sim::UgvState ugv = path.sample(t_s);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(ugv.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(ugv.p_world_xy.x(), ugv.p_world_xy.y(), floor_z);
  return T;
}

// A one-line progress report on a terminal; nothing when stdout is a file or a pipe.
class Progress {
 public:
  Progress() : enabled_(isatty(fileno(stdout)) != 0) {}
  void update(double fraction) {
    const int percent = static_cast<int>(100.0 * fraction);
    if (!enabled_ || percent == last_) return;
    last_ = percent;
    fmt::print("\rrender: {:3d} %", percent);
    std::fflush(stdout);
  }
  void finish() {
    if (enabled_) fmt::print("\r");
  }

 private:
  bool enabled_;
  int last_ = -1;
};

// The rendered flight as a bag, and Kalibr's camchain and imu files beside it.
std::unique_ptr<ros::BagDatasetWriter> bagWriterFor(const std::string& bag_path, const std::optional<std::string>& topics_text,
                                                    const std::vector<vio::EurocCamera>& cameras, const vio::EurocImu& imu) {
  ros::BagTopics topics = ros::eurocTopics();
  if (topics_text) topics = ros::BagTopics::parse(*topics_text, topics);
  ros::writeKalibrFilesFor(bag_path, cameras, imu, topics);
  return std::make_unique<ros::BagDatasetWriter>(bag_path, topics, std::vector<std::string>{"cam0", "cam1"}, "imu0",
                                                 "world", "imu0");
}

}  // namespace

CLI::App* addRenderCommand(CLI::App& app, RenderCommandOptions& options) {
  CLI::App* command = app.add_subcommand(
      "render", "Simulate an excitation flight through a scenario and write stereo images, IMU and ground truth as a "
                "EuRoC ASL dataset");
  command->footer("The UAV flies a smooth sum-of-sinusoids trajectory inside the free cube around its start while "
                  "the UGV drives its path. Exit codes: 0 written, 2 bad input.");
  command->add_option("scenario", options.scenario, "Scenario file, or the name of a built-in scenario")->required();
  command->add_option("--out", options.out_folder, "Dataset folder to write (mav0/... inside), or a .bag file")->required();
  command->add_option("--topics", options.topics,
                      "A bag's topics: cam0=...,cam1=...,imu=...,gt=... (EuRoC's by default, with the ground truth of "
                      "the IMU frame on /ground_truth/imu)");
  command->add_option("--duration", options.duration, "Simulated seconds (default: the scenario's duration)");
  command->add_option("--threads", options.threads, "Rendering threads")->capture_default_str();
  return command;
}

int runRenderCommand(const RenderCommandOptions& options) {
  const scenario::Scenario scenario = scenario::resolveScenario(options.scenario);
  const double duration = options.duration.value_or(scenario.duration);
  if (!(duration > 0.0) || !std::isfinite(duration) || duration > 3600.0) {
    throw common::InputError("--duration: expected a time in (0, 3600] s");
  }
  if (options.threads < 1 || options.threads > 64) throw common::InputError("--threads: expected 1..64");

  const system::SensorRig rig = system::sensorRigFor(scenario);
  sim::ExcitationOptions excitation;
  excitation.bounds_world = system::freeBoxAroundStart(scenario, 4.0);
  excitation.margin_m = 0.05;  // the free cube already keeps the UAV radius from obstacles
  excitation.initial_yaw_rad = scenario.uav.start_yaw;
  excitation.max_speed_m_s = std::min(excitation.max_speed_m_s, scenario.uav.max_velocity);
  excitation.max_acceleration_m_s2 = std::min(excitation.max_acceleration_m_s2, scenario.uav.max_acceleration);
  std::string error;
  const std::optional<sim::ExcitationTrajectory> trajectory = sim::ExcitationTrajectory::create(excitation, &error);
  if (!trajectory) throw common::InputError(fmt::format("{}: excitation flight: {}", scenario.source, error));
  const sim::QuadrotorParameters quadrotor = system::quadrotorFor(scenario);
  const sim::UgvPath ugv_path = system::ugvPathFor(scenario);

  const system::StereoCameras stereo(scenario, rig, options.threads);
  // The dataset's files describe the rig as its calibration reports it.
  const system::SensorRig reported = system::calibratedRig(rig, scenario.seed);
  const std::vector<vio::EurocCamera> cameras = system::reportedStereoCameras(rig, scenario.seed);
  const vio::EurocImu reported_imu = system::eurocImuOf(reported.imu);
  const bool to_bag = isBagPath(options.out_folder);
  if (options.topics && !to_bag) throw common::InputError("--topics: " + options.out_folder + " is not a .bag file");
  std::unique_ptr<ros::BagDatasetWriter> bag;
  std::unique_ptr<vio::EurocWriter> folder;
  if (to_bag) {
    bag = bagWriterFor(options.out_folder, options.topics, cameras, reported_imu);
  } else {
    folder = std::make_unique<vio::EurocWriter>(options.out_folder, cameras, reported_imu);
  }
  vio::DatasetWriter& writer = to_bag ? static_cast<vio::DatasetWriter&>(*bag) : *folder;
  sim::ImuSimulator imu(rig.imu, scenario.seed);

  // Dataset time starts at 1 s, so that every stamp is a positive nanosecond count.
  const std::int64_t t0_ns = kNanosecondsPerSecond;
  const auto imu_period_ns = static_cast<std::int64_t>(std::llround(1e9 / rig.imu.rate_hz));
  const std::int64_t end_ns = toNanoseconds(duration);
  const double floor_z = scenario.world.bounds.min.z();
  Progress progress;
  const auto wall_start = std::chrono::steady_clock::now();
  std::int64_t next_frame_ns = 0;
  std::uint64_t frame = 0;
  const std::int64_t offset_ns = toNanoseconds(rig.exposure.time_offset_s);
  for (std::int64_t t_ns = 0; t_ns <= end_ns; t_ns += imu_period_ns) {
    const double t_s = static_cast<double>(t_ns) * 1e-9;
    const FlightState state = flightState(*trajectory, t_s, quadrotor.mass_kg, quadrotor.gravity_m_s2);
    writer.addImu(imu.sample(t0_ns + t_ns, state.kinematics, rotorSpeedsOf(state, quadrotor)));
    vio::GroundTruthState truth;
    truth.t_ns = t0_ns + t_ns;
    truth.p_world_body = state.T_world_body.translation();
    truth.q_world_body = state.kinematics.q_world_body;
    truth.v_world = state.v_world;
    truth.gyroscope_bias = imu.gyroscopeBias();
    truth.accelerometer_bias = imu.accelerometerBias();
    writer.addGroundTruth(to_bag ? ros::imuFrameGroundTruth(truth, rig.imu.T_body_imu) : truth);
    // Frames at their own exact times (the flight is analytic, so any time can be drawn),
    // rendered once the IMU has passed them so that the streams stay in time order, and
    // stamped as the cameras stamp them: time_offset late on the IMU's clock.
    while (next_frame_ns + offset_ns <= t_ns) {
      const double frame_t_s = static_cast<double>(next_frame_ns) * 1e-9;
      const FlightState at_frame = flightState(*trajectory, frame_t_s, quadrotor.mass_kg, quadrotor.gravity_m_s2);
      const system::BodyMotion body{at_frame.T_world_body, at_frame.v_world, at_frame.kinematics.omega_body};
      std::array<common::GrayImage, 2> pair = stereo.take(ugvPose(ugv_path, frame_t_s, floor_z), body, frame);
      for (std::size_t c = 0; c < pair.size(); ++c) writer.addImage(c, t0_ns + next_frame_ns + offset_ns, pair[c]);
      ++frame;
      next_frame_ns = toNanoseconds(static_cast<double>(frame) / rig.stereo.front().rate_hz);
    }
    progress.update(static_cast<double>(t_ns) / static_cast<double>(end_ns));
  }
  progress.finish();
  if (bag) bag->close();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  fmt::print("{}: {:.1f} s simulated in {:.1f} s: {} stereo frames, {} IMU samples -> {}\n", scenario.name, duration,
             wall_s, writer.imagesWritten(0), static_cast<long long>(end_ns / imu_period_ns) + 1, options.out_folder);
  return 0;
}

}  // namespace quadtrack::apps
