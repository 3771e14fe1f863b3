#include "apps/run_command.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "apps/dataset_input.hpp"
#include "apps/stop_on_signal.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/output_error.hpp"
#include "ros/run_bag_recorder.hpp"
#include "ros/run_ros_publisher.hpp"
#include "scenario/scenario.hpp"
#include "system/loop_options.hpp"
#include "system/camera_image_recorder.hpp"
#include "system/run_mcap.hpp"
#include "system/run_metrics.hpp"
#include "system/run_plots.hpp"
#include "system/run_recorder.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::apps {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}


// Keeps summary.json current (every 5 s of simulated time, written atomically), so that a
// killed run still has a summary of the part that ran, and shows progress on a terminal.
class SummaryAndProgress : public system::LoopObserver {
 public:
  SummaryAndProgress(const system::RunMetrics& metrics, std::string path, double duration_s)
      : metrics_(metrics), path_(std::move(path)), duration_s_(duration_s), terminal_(isatty(fileno(stdout)) != 0) {}

  void onSample(const system::LoopSample& sample) override {
    sim_time_s_ = sample.t_s;
    if (sample.t_s >= next_summary_s_) {
      write(false);
      next_summary_s_ += 5.0;
    }
    if (terminal_ && secondsSince(last_print_) > 0.25) {
      last_print_ = std::chrono::steady_clock::now();
      const double wall = secondsSince(start_);
      fmt::print("\rrun: {:6.1f} / {:.1f} s  real-time factor {:4.2f}  tracking error {:5.2f} m ", sample.t_s, duration_s_,
                 wall > 0.0 ? sample.t_s / wall : 0.0, sample.tracking_error_xy_m);
      std::fflush(stdout);
    }
  }
  void onEvent(const system::LoopEvent&) override {}
  void onReplan(const system::ReplanRecord&) override {}

  system::RunSummary write(bool interrupted) const {
    const system::RunSummary summary = metrics_.summary(sim_time_s_, secondsSince(start_), interrupted);
    common::writeFileAtomic(path_, summary.toJson().dump(2) + "\n");
    return summary;
  }
  void finishLine() const {
    if (terminal_) fmt::print("\n");
  }
  /// The simulated time of the last sample, s.
  double simTime() const { return sim_time_s_; }

 private:
  const system::RunMetrics& metrics_;
  std::string path_;
  double duration_s_;
  bool terminal_;
  double sim_time_s_ = 0.0;
  double next_summary_s_ = 5.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_print_{};
};

void printSummary(const system::RunSummary& s, const std::string& folder) {
  fmt::print("{}: {:.1f} s simulated in {:.1f} s (real-time factor {:.2f}){}\n", s.scenario, s.sim_time_s, s.wall_time_s,
             s.wall_time_s > 0.0 ? s.sim_time_s / s.wall_time_s : 0.0, s.interrupted ? ", interrupted" : "");
  fmt::print("tracking error xy: mean {:.3f} m, rms {:.3f} m, max {:.3f} m\n", s.tracking_error_mean, s.tracking_error_rms,
             s.tracking_error_max);
  fmt::print("collisions: {}, min clearance {:.3f} m; max |v| {:.2f} m/s, max |a| {:.2f} m/s² per axis\n", s.collisions,
             s.min_clearance, s.max_velocity_axis, s.max_acceleration_axis);
  fmt::print("planning: {} replans, {} failures, {:.2f} ms median, {:.2f} ms p99\n", s.replans, s.planning_failures,
             s.planning_time_p50_ms, s.planning_time_p99_ms);
  fmt::print("target: visible {:.0f} % of the time (longest unseen {:.1f} s), estimate error rms {:.3f} m\n",
             100.0 * s.target_visible_fraction, s.target_longest_unseen_s, s.target_estimate_error_rms);
  if (s.vio) {
    fmt::print("vio: ATE {:.3f} m ({:.2f} % of {:.1f} m), drift at the end {:.3f} m, {} resets, {:.1f} ms median, "
               "{:.1f} ms p99 per frame\n",
               s.vio->ate_rmse, s.vio->ate_percent_of_path, s.vio->path_length, s.vio->final_drift, s.vio->resets,
               s.vio->time_p50_ms, s.vio->time_p99_ms);
  }
  if (s.faults) {
    const system::FaultCounts& c = s.faults->counts;
    fmt::print("faults: {} stereo pairs and {} tag frames lost, {} IMU readings lost, {} spiked, {} ghost tags ({} "
               "rejected), {} VIO resets; recovery at most {:.2f} s, {} windows unrecovered\n",
               c.stereo_pairs_lost, c.tag_frames_lost, c.imu_readings_lost, c.imu_outliers, c.ghost_tags,
               c.ghost_tags - c.ghost_tags_accepted, c.vio_resets, s.faults->recovery_max_s, s.faults->unrecovered);
  }
  if (s.nonfinite_setpoints > 0) fmt::print("non-finite setpoints: {}\n", s.nonfinite_setpoints);
  fmt::print("output: {}\n", folder);
  fmt::print("replay: quadtrack view {}   (or --export replay.html for one file that opens from disk)\n", folder);
}

}  // namespace

CLI::App* addRunCommand(CLI::App& app, RunCommandOptions& options) {
  CLI::App* command = app.add_subcommand("run", "Fly the closed loop of a scenario: track the UGV with the simulated UAV");
  command->footer("Writes summary.json, timeseries.csv, events.csv, replans.csv, trajectories.jsonl, TUM trajectories "
                  "and SVG figures into the output folder, line by line, so Ctrl-C keeps everything so far. Exit codes: "
                  "0 run completed, 1 the simulation diverged, 2 bad input, 3 an output could not be written (a full "
                  "disk, a file-size limit): the run stopped there, its files keep what was written.");
  addRunOptions(*command, options);
  return command;
}

void addRunOptions(CLI::App& command, RunCommandOptions& options) {
  command.add_option("scenario", options.scenario, "Scenario file, or the name of a built-in scenario")
      ->capture_default_str();
  command.add_option("--out", options.out_folder, "Output folder (default runs/<scenario>-<UTC time>)");
  command.add_option("--odometry", options.odometry,
                      "Where the UAV's state comes from: vio (the stereo-inertial VIO on the rendered stereo pair and "
                      "the simulated IMU) or truth")
      ->capture_default_str();
  command.add_option("--odometry-noise", options.odometry_noise,
                      "White noise of the truth odometry per axis and control step: position (m), velocity (m/s)")
      ->expected(2)
      ->delimiter(',');
  command.add_option("--odometry-drift", options.odometry_drift, "Random-walk drift of the odometry's position, m/sqrt(s)");
  command.add_option("--target", options.target, "Target measurements: tag (detector on rendered images) or truth")
      ->capture_default_str();
  command.add_option("--duration", options.duration, "Simulated seconds (default: the scenario's duration)");
  command.add_option("--seed", options.seed, "Replaces the scenario's seed (sensor noise, textures)");
  command.add_option("--faults", options.faults_path,
                     "A YAML file whose `faults:` section (camera, imu, tag, vio, clock) replaces the scenario's");
  command.add_option("--threads", options.threads, "Tag-camera rendering threads")->capture_default_str();
  command.add_flag("!--no-plots", options.plots, "Do not draw the SVG figures");
  command.add_flag("!--no-mcap", options.mcap, "Do not write run.mcap (the replay for Foxglove or Lichtblick)");
  CLI::Option* record_images =
      command.add_flag("--record-images", options.record_images,
                       "Write the tag camera's images (JPEG, images/ and images.csv) for the replay page of `quadtrack view`");
  command.add_option("--image-rate", options.image_rate_hz, "With --record-images: images per simulated second")
      ->capture_default_str()
      ->needs(record_images);
  command.add_option("--bag", options.bag_path,
                     "Also record the sensors (stereo pair, IMU, tag camera) and the estimates as a ROS 1 bag, with "
                     "Kalibr's files beside it");
  command.add_flag("--ros", options.ros,
                   "Also publish the sensors live on a RealSense D435i's ROS 1 topics (/camera/infra1, infra2, imu, color, "
                   "their camera_info, /clock), no faster than real time, for quadtrack_node; writes the rig's Kalibr "
                   "files (camchain-imucam-ros.yaml, imu-ros.yaml) into the output folder. Needs a ROS master");
  command.add_option("--ros-rate", options.ros_rate, "With --ros: publish at most this factor of real time")
      ->capture_default_str();
  command.add_option("--ros-wait", options.ros_wait_s,
                     "With --ros: wait up to this many seconds for a subscriber to the stereo pair and the IMU first")
      ->capture_default_str();
}

int runRunCommand(const RunCommandOptions& options) { return runLoop(options, "", nullptr); }

int runLoop(const RunCommandOptions& options, const std::string& folder_suffix, const VehicleFactory& make_vehicle) {
  scenario::Scenario scenario = scenario::resolveScenario(options.scenario);
  if (options.seed) scenario.seed = *options.seed;
  if (options.faults_path) scenario.faults = scenario::loadFaultsFile(*options.faults_path);
  system::TrackingLoopOptions loop_options = system::loopOptionsFor(scenario);
  if (options.duration) loop_options.duration_s = *options.duration;
  const std::optional<system::OdometrySource> odometry = system::parseOdometrySource(options.odometry);
  if (!odometry) throw common::InputError(fmt::format("--odometry: expected vio or truth, got '{}'", options.odometry));
  loop_options.odometry = *odometry;
  const std::optional<system::TargetSource> target = system::parseTargetSource(options.target);
  if (!target) throw common::InputError(fmt::format("--target: expected tag or truth, got '{}'", options.target));
  loop_options.target = *target;
  loop_options.render_threads = options.threads;
  if (!options.odometry_noise.empty()) {
    loop_options.odometry_position_noise_m = options.odometry_noise[0];
    loop_options.odometry_velocity_noise_m_s = options.odometry_noise[1];
  }
  loop_options.odometry_drift_m_per_sqrt_s = options.odometry_drift;
  std::string error;
  if (!loop_options.isValid(&error)) {
    throw common::InputError(
        fmt::format("{}: loop options (the `loop:` section, --duration, --threads, --odometry-noise, --odometry-drift): {}",
                    scenario.source, error));
  }

  system::CameraImageRecorderOptions image_options;
  image_options.rate_hz = options.image_rate_hz;
  if (options.record_images && !image_options.isValid(&error)) {
    throw common::InputError(fmt::format("{} (got {})", error, options.image_rate_hz));
  }
  if (options.record_images && loop_options.target != system::TargetSource::kTag) {
    throw common::InputError("--record-images: the loop renders the tag camera only with --target tag");
  }

  const std::string folder = options.out_folder.value_or(defaultRunFolder(scenario.name + folder_suffix));
  system::RunRecorder recorder(folder, scenario.world.bounds.min.z() + scenario.target.height);
  system::writeWorldFile(folder, scenario, system::sensorRigFor(scenario).tag_camera);
  system::RunMetrics metrics(scenario.name, scenario.seed);
  std::optional<system::McapRecorder> mcap;
  if (options.mcap) mcap.emplace((std::filesystem::path(folder) / "run.mcap").string(), scenario);
  nlohmann::json effective_options = system::effectiveOptionsJson(loop_options);
  effective_options["simulation"] = system::simulationOptionsJson(scenario);
  effective_options["planner"] = system::plannerOptionsJson(scenario);
  if (scenario.faults.any()) effective_options["faults"] = system::faultsJson(scenario.faults);
  metrics.setOptions(effective_options);
  metrics.setFaults(scenario.faults);
  system::RunPlotData plot_data;
  SummaryAndProgress summary(metrics, (std::filesystem::path(folder) / "summary.json").string(), loop_options.duration_s);
  const StopOnSignal stop_on_signal;
  std::unique_ptr<system::Vehicle> vehicle =
      make_vehicle ? make_vehicle(scenario, loop_options, folder, stop_on_signal.flag()) : nullptr;
  std::vector<system::LoopObserver*> observers = {&recorder, &metrics, &plot_data, &summary};
  if (mcap) observers.push_back(&*mcap);
  // A folder that held an earlier run keeps no images of it: the replay page would show them.
  std::optional<system::CameraImageRecorder> images;
  if (options.record_images) {
    images.emplace(folder, image_options);
    observers.push_back(&*images);
  } else {
    system::removeCameraImages(folder);
  }
  std::optional<ros::RunBagRecorder> bag;
  if (options.bag_path) {
    if (!isBagPath(*options.bag_path)) throw common::InputError("--bag: expected a file name ending in .bag, got " + *options.bag_path);
    bag.emplace(*options.bag_path, scenario);
    observers.push_back(&*bag);
    if (loop_options.odometry != system::OdometrySource::kVio) {
      fmt::print(stderr, "note: --bag without the VIO: the loop simulates no stereo pair and IMU to record\n");
    }
    if (loop_options.target != system::TargetSource::kTag) {
      fmt::print(stderr, "note: --bag without the tag: the loop renders no tag camera to record\n");
    }
  }
  // roscpp's threads end with the run, also when it throws (after the publisher is gone).
  const std::shared_ptr<void> ros_shutdown(nullptr, [publishing = options.ros](void*) {
    if (publishing) ros::shutdownRos();
  });
  std::optional<ros::RunRosPublisher> ros_publisher;
  if (options.ros) {
    ros::RunRosOptions ros_options;
    ros_options.rate = options.ros_rate;
    ros_options.wait_for_subscribers_s = options.ros_wait_s;
    if (!(ros_options.rate > 0.0)) throw common::InputError(fmt::format("--ros-rate: expected a positive factor of real time, got {}", options.ros_rate));
    if (!(ros_options.wait_for_subscribers_s >= 0.0)) throw common::InputError(fmt::format("--ros-wait: expected 0 or more seconds, got {}", options.ros_wait_s));
    ros_publisher.emplace(folder, scenario, ros_options);
    observers.push_back(&*ros_publisher);
    fmt::print("ros: publishing on {}, {}, {}, {}; for the node: ~calib:={} ~imu_calib:={}\n", ros_options.topics.cam0_topic,
               ros_options.topics.cam1_topic, ros_options.topics.imu_topic, ros_options.topics.color_topic,
               ros_publisher->kalibrFiles().camchain, ros_publisher->kalibrFiles().imu);
    if (loop_options.odometry != system::OdometrySource::kVio) {
      fmt::print(stderr, "note: --ros without the VIO: the loop simulates no stereo pair and IMU to publish\n");
    }
  }
  system::LoopOutcome outcome;
  try {
    outcome = system::runTrackingLoop(scenario, loop_options, observers, stop_on_signal.flag(), nullptr, std::move(vehicle));
  } catch (const common::OutputError& error) {
    // A full disk or a file-size limit: stop here, keeping every line written so far.
    summary.finishLine();
    if (mcap) mcap->close();
    if (bag) bag->close();
    fmt::print(stderr, "quadtrack: error: {}\nquadtrack: the run stopped at {:.2f} s of {:.1f}; the files in {} hold it up to there",
               error.what(), summary.simTime(), loop_options.duration_s, folder);
    try {
      summary.write(true);
      fmt::print(stderr, " (summary.json: interrupted)\n");
    } catch (const common::OutputError& summary_error) {
      fmt::print(stderr, ", summary.json up to its last 5 s ({})\n", summary_error.what());
    }
    return 3;
  }
  if (ros_publisher) fmt::print("ros: published {} messages\n", ros_publisher->messagesPublished());
  ros_publisher.reset();
  if (mcap) mcap->close();  // before the summary, so that its wall time includes the file's completion
  const std::size_t bag_messages = bag ? bag->close() : 0;
  summary.finishLine();
  if (outcome.vio) metrics.setVioReport(*outcome.vio);
  metrics.setFaultCounts(outcome.faults);
  const system::RunSummary result = summary.write(outcome.interrupted);
  if (options.plots) system::writeRunPlots(folder, scenario, plot_data);
  printSummary(result, folder);
  if (mcap && mcap->error().empty()) {
    fmt::print("replay: {} ({:.1f} MB, {} messages, written in {:.2f} s: {:.1f} % of the run's wall time)\n", mcap->path(),
               static_cast<double>(mcap->bytesWritten()) / 1e6, mcap->messageCount(), mcap->busySeconds(),
               result.wall_time_s > 0.0 ? 100.0 * mcap->busySeconds() / result.wall_time_s : 0.0);
  } else if (mcap) {
    fmt::print("replay: incomplete, {}\n", mcap->error());
  }
  if (images && images->error().empty()) fmt::print("images: {} tag-camera images in {}/images\n", images->imagesWritten(), folder);
  if (images && !images->error().empty()) {
    fmt::print("images: incomplete after {} images, {}\n", images->imagesWritten(), images->error());
  }
  if (bag && bag->error().empty()) fmt::print("bag: {} ({} messages)\n", bag->path(), bag_messages);
  if (bag && !bag->error().empty()) fmt::print("bag: incomplete after {} messages, {}\n", bag_messages, bag->error());
  return outcome.diverged ? 1 : 0;
}

std::string defaultRunFolder(const std::string& scenario_name) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
  return (std::filesystem::path("runs") / fmt::format("{}-{}", scenario_name, stamp)).string();
}

}  // namespace quadtrack::apps
