#include "apps/convert_command.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/input_error.hpp"
#include "mcap/mcap_reader.hpp"
#include "ros/bag_dataset.hpp"
#include "vio/stereo_inertial_odometry.hpp"
#include "vio/trajectory_file.hpp"

namespace quadtrack::apps {
namespace {

namespace fs = std::filesystem;

bool isTumPath(const std::string& path) {
  const std::string extension = fs::path(path).extension().string();
  return extension == ".tum" || extension == ".txt";
}

// A camera's rate from its images' stamps (the median interval) when its calibration has
// none, as a Kalibr camchain has none and an ASL sensor.yaml needs one.
void fillCameraRates(vio::EurocDataset& dataset) {
  for (std::size_t c = 0; c < dataset.cameras.size() && c < dataset.images.size(); ++c) {
    const std::vector<vio::EurocImage>& images = dataset.images[c];
    if (dataset.cameras[c].rate_hz > 0.0 || images.size() < 2) continue;
    std::vector<std::int64_t> intervals_ns;
    for (std::size_t k = 1; k < images.size(); ++k) intervals_ns.push_back(images[k].t_ns - images[k - 1].t_ns);
    std::nth_element(intervals_ns.begin(), intervals_ns.begin() + intervals_ns.size() / 2, intervals_ns.end());
    dataset.cameras[c].rate_hz = 1e9 / static_cast<double>(intervals_ns[intervals_ns.size() / 2]);
  }
}

// Every stream of `dataset` into `writer`, each in time order.
void copyStreams(const vio::EurocDataset& dataset, vio::DatasetWriter& writer, bool imu_frame_truth) {
  for (std::size_t c = 0; c < 2; ++c) {
    for (std::size_t k = 0; k < dataset.images[c].size(); ++k) {
      writer.addImage(c, dataset.images[c][k].t_ns, vio::loadDatasetImage(dataset, c, k));
    }
  }
  for (const common::ImuSample& sample : dataset.imu_samples) writer.addImu(sample);
  for (const vio::GroundTruthState& state : dataset.ground_truth) {
    writer.addGroundTruth(imu_frame_truth ? ros::imuFrameGroundTruth(state, dataset.imu.T_body_imu) : state);
  }
}

bool isMcapPath(const std::string& path) { return fs::path(path).extension() == ".mcap"; }

// One FrameTransform of a /tf message as a pose, when it is world -> frame; its time on the
// mission's clock. Throws nlohmann::json::exception for a malformed transform.
std::optional<vio::StampedPose> poseOfTransform(const nlohmann::json& transform, const std::string& frame,
                                                std::int64_t mission_start_ns) {
  if (transform.at("parent_frame_id").get<std::string>() != "world") return std::nullopt;
  if (transform.at("child_frame_id").get<std::string>() != frame) return std::nullopt;
  const auto sec = transform.at("timestamp").at("sec").get<std::int64_t>();
  const auto nsec = transform.at("timestamp").at("nsec").get<std::int64_t>();
  constexpr std::int64_t kMaxSeconds = std::numeric_limits<std::int64_t>::max() / 1'000'000'000 - 1;
  if (sec < 0 || sec > kMaxSeconds || nsec < 0 || nsec >= 1'000'000'000) {
    throw nlohmann::json::other_error::create(501, "timestamp out of range", &transform);
  }
  const nlohmann::json& t = transform.at("translation");
  const nlohmann::json& q = transform.at("rotation");
  return vio::StampedPose{sec * 1'000'000'000 + nsec - mission_start_ns,
                          Eigen::Vector3d(t.at("x").get<double>(), t.at("y").get<double>(), t.at("z").get<double>()),
                          Eigen::Quaterniond(q.at("w").get<double>(), q.at("x").get<double>(), q.at("y").get<double>(),
                                             q.at("z").get<double>())};
}

// Where the mission starts on a run.mcap's log clock (the /tf channel's metadata; 0 for a
// file without it, whose clock is then the mission's).
std::int64_t missionStartOf(const mcap::McapChannel& channel, const std::string& path) {
  const auto found = channel.metadata.find("mission_start_ns");
  if (found == channel.metadata.end()) return 0;
  try {
    return std::stoll(found->second);
  } catch (const std::exception&) {
    throw common::InputError(path + ": /tf's mission_start_ns is not a number: '" + found->second + "'");
  }
}

// The poses of `frame` under `world` in a run.mcap's /tf (foxglove.FrameTransforms, JSON),
// stamped on the mission's clock as the run's TUM files are.
std::vector<vio::StampedPose> posesOfMcapFrame(const std::string& path, const std::string& frame) {
  const mcap::McapFile file = mcap::readMcapFile(path);
  const mcap::McapChannel* tf = nullptr;
  for (const mcap::McapChannel& channel : file.channels) {
    const mcap::McapSchema* schema = file.schema(channel.schema_id);
    if (channel.topic == "/tf" && schema != nullptr && schema->name == "foxglove.FrameTransforms" &&
        channel.message_encoding == "json") {
      tf = &channel;
    }
  }
  if (tf == nullptr) throw common::InputError(path + ": no /tf channel of foxglove.FrameTransforms in JSON");
  const std::int64_t mission_start_ns = missionStartOf(*tf, path);
  std::vector<vio::StampedPose> poses;
  for (const mcap::McapMessage& message : file.messages) {
    if (message.channel_id != tf->id) continue;
    try {
      const nlohmann::json transforms = nlohmann::json::parse(message.data);
      for (const nlohmann::json& transform : transforms.at("transforms")) {
        if (std::optional<vio::StampedPose> pose = poseOfTransform(transform, frame, mission_start_ns)) poses.push_back(*pose);
      }
    } catch (const nlohmann::json::exception& error) {
      throw common::InputError(
          fmt::format("{}: the /tf message at {} ns is not a FrameTransforms: {}", path, message.log_time_ns, error.what()));
    }
  }
  if (poses.empty()) throw common::InputError(path + ": /tf has no transform from world to " + frame + " (see --frame)");
  return poses;
}

int convertTrajectory(const ConvertCommandOptions& options) {
  std::vector<vio::StampedPose> poses;
  if (isMcapPath(options.input.path)) {
    poses = posesOfMcapFrame(options.input.path, options.frame);
  } else if (isBagPath(options.input.path)) {
    ros::BagReader reader(options.input.path);
    const ros::BagTopics topics = ros::BagTopics::parse(options.input.topics.value_or(""), ros::eurocTopics());
    const ros::BagGroundTruth truth = ros::readBagGroundTruth(reader, topics.ground_truth);
    if (!truth.has_orientation) {
      fmt::print(stderr, "quadtrack convert: {} has positions only: the TUM file's orientations are the identity\n",
                 topics.ground_truth);
    }
    for (const vio::GroundTruthState& state : truth.states) poses.push_back({state.t_ns, state.p_world_body, state.q_world_body});
  } else {
    poses = vio::readTrajectory(options.input.path);
  }
  if (poses.empty()) throw common::InputError(options.input.path + ": no poses to convert");
  vio::writeTumTrajectory(options.output, poses);
  fmt::print("{} poses -> {}\n", poses.size(), options.output);
  return 0;
}

int convertDataset(const ConvertCommandOptions& options) {
  DatasetInput input = readDatasetInput(options.input);
  if (!input.imu_calibrated) {
    throw common::InputError(options.input.path + ": the IMU's noise densities are not known: give its imu.yaml (--imu)");
  }
  vio::EurocDataset& dataset = input.dataset;
  if (dataset.cameras.size() < 2 || dataset.images.size() < 2) {
    throw common::InputError(options.input.path + ": a stereo dataset needs cam0 and cam1");
  }
  fillCameraRates(dataset);
  const std::vector<vio::EurocCamera> cameras = {dataset.cameras[0], dataset.cameras[1]};
  if (isBagPath(options.output)) {
    const ros::BagTopics topics = ros::eurocTopics();  // EuRoC's layout, whatever the input's
    ros::writeKalibrFilesFor(options.output, cameras, dataset.imu, topics);
    ros::BagDatasetWriter writer(options.output, topics, {"cam0", "cam1"}, "imu0", "world", "imu0");
    copyStreams(dataset, writer, true);
    writer.close();
  } else {
    vio::EurocWriter writer(options.output, cameras, dataset.imu);
    copyStreams(dataset, writer, false);
  }
  fmt::print("{}: {} stereo images, {} IMU samples, {} ground-truth states -> {}\n", options.input.path,
             dataset.images[0].size() + dataset.images[1].size(), dataset.imu_samples.size(), dataset.ground_truth.size(),
             options.output);
  return 0;
}

}  // namespace

CLI::App* addConvertCommand(CLI::App& app, ConvertCommandOptions& options) {
  CLI::App* command = app.add_subcommand("convert", "Convert a dataset between ASL folders and ROS 1 bags, or a trajectory to TUM");
  command->footer(
      "IN: an ASL folder, a .bag, a run.mcap, a TUM file or a EuRoC ground-truth .csv. OUT: a .bag (with Kalibr's "
      "camchain-imucam-NAME.yaml and imu-NAME.yaml beside it), a .tum (the trajectory: a TUM or CSV file's, an ASL "
      "folder's ground truth, a bag's pose topic (gt= of --topics, EuRoC's Vicon by default) or a run.mcap's /tf frame "
      "(--frame)) or else an ASL folder. "
      "Exit codes: 0 written, 2 bad input.");
  command->add_option("in", options.input.path, "ASL folder, .bag, .mcap, TUM or EuRoC .csv")->required();
  command->add_option("out", options.output, "Bag, TUM file or ASL folder to write")->required();
  addDatasetInputOptions(*command, options.input);
  command->add_option("--frame", options.frame,
                      "From a run.mcap: the /tf frame to write as TUM (body, body_estimate, target, target_estimate)")
      ->capture_default_str();
  return command;
}

int runConvertCommand(const ConvertCommandOptions& options) {
  if (fs::absolute(options.input.path).lexically_normal() == fs::absolute(options.output).lexically_normal()) {
    throw common::InputError(options.output + ": the output would overwrite the input");
  }
  if (isTumPath(options.output)) return convertTrajectory(options);
  if (isMcapPath(options.input.path)) throw common::InputError(options.output + ": a run.mcap converts to a trajectory (.tum) only");
  return convertDataset(options);
}

}  // namespace quadtrack::apps
