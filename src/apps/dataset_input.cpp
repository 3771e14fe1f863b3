#include "apps/dataset_input.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "vio/kalibr_calibration.hpp"

namespace quadtrack::apps {
namespace {

namespace fs = std::filesystem;

// The Kalibr files of a bag: the ones given, else Kalibr's names beside the bag.
std::optional<std::string> kalibrFile(const std::optional<std::string>& given, const std::string& beside,
                                      std::vector<std::string>* notes) {
  if (given) return given;
  if (!fs::exists(beside)) return std::nullopt;
  notes->push_back("calibration from " + beside);
  return beside;
}

std::vector<vio::EurocCamera> stereoCamerasOf(const vio::KalibrCameraChain& chain, const std::string& file) {
  if (chain.cameras.size() < 2) {
    throw common::InputError(fmt::format("{}: a stereo dataset needs cam0 and cam1, the file has {} camera(s)", file,
                                         chain.cameras.size()));
  }
  return {chain.cameras[0].camera, chain.cameras[1].camera};
}

DatasetInput readAslFolder(const DatasetInputOptions& options) {
  DatasetInput input;
  input.dataset = vio::readEurocDataset(options.path);
  if (options.topics) throw common::InputError("--topics: " + options.path + " is an ASL folder, not a bag");
  vio::EurocDataset& dataset = input.dataset;
  if (options.camchain_path) {
    const std::vector<vio::EurocCamera> cameras =
        stereoCamerasOf(vio::readKalibrCameraChain(*options.camchain_path), *options.camchain_path);
    if (dataset.cameras.size() < 2) throw common::InputError(options.path + ": a stereo dataset needs mav0/cam0 and mav0/cam1");
    // Kalibr's cameras are in the IMU's frame; the folder's body frame has the IMU at T_body_imu.
    for (std::size_t c = 0; c < 2; ++c) {
      dataset.cameras[c] = cameras[c];
      dataset.cameras[c].T_body_cam = dataset.imu.T_body_imu * cameras[c].T_body_cam;
    }
    input.notes.push_back("cameras from " + *options.camchain_path);
  }
  if (options.imu_path) {
    // The densities and the rate; the IMU stays where the folder's body frame has it.
    const Eigen::Isometry3d T_body_imu = dataset.imu.T_body_imu;
    dataset.imu = vio::readKalibrImu(*options.imu_path).imu;
    dataset.imu.T_body_imu = T_body_imu;
    input.notes.push_back("IMU noise from " + *options.imu_path);
  }
  return input;
}

DatasetInput readBag(const DatasetInputOptions& options) {
  DatasetInput input;
  input.is_bag = true;
  const ros::KalibrFileNames beside = ros::kalibrFileNamesFor(options.path);
  const std::optional<std::string> camchain_path = kalibrFile(options.camchain_path, beside.camchain, &input.notes);
  if (!camchain_path) {
    throw common::InputError(fmt::format("{}: a bag carries no calibration: give --calib camchain-imucam.yaml "
                                         "(Kalibr's), or put it beside the bag as {}",
                                         options.path, beside.camchain));
  }
  const vio::KalibrCameraChain chain = vio::readKalibrCameraChain(*camchain_path);
  const std::vector<vio::EurocCamera> cameras = stereoCamerasOf(chain, *camchain_path);
  ros::BagTopics topics = ros::eurocTopics();
  if (!chain.cameras[0].rostopic.empty()) topics.cam0 = chain.cameras[0].rostopic;
  if (!chain.cameras[1].rostopic.empty()) topics.cam1 = chain.cameras[1].rostopic;
  vio::EurocImu imu;
  if (const std::optional<std::string> imu_path = kalibrFile(options.imu_path, beside.imu, &input.notes)) {
    const vio::KalibrImu kalibr_imu = vio::readKalibrImu(*imu_path);
    imu = kalibr_imu.imu;
    if (!kalibr_imu.rostopic.empty()) topics.imu = kalibr_imu.rostopic;
  } else {
    input.imu_calibrated = false;
    input.notes.push_back("no imu.yaml (--imu): the estimator's own IMU noise densities");
  }
  if (options.topics) topics = ros::BagTopics::parse(*options.topics, topics);
  ros::BagDataset bag = ros::readBagDataset(options.path, cameras, imu, topics);
  if (bag.dataset.ground_truth.empty()) topics.ground_truth.clear();
  input.dataset = std::move(bag.dataset);
  input.topics = topics;
  input.out_of_order = bag.out_of_order;
  input.ground_truth_has_orientation = bag.ground_truth_has_orientation;
  return input;
}

}  // namespace

void addDatasetInputOptions(CLI::App& command, DatasetInputOptions& options) {
  command.add_option("--calib", options.camchain_path,
                     "Kalibr camchain-imucam.yaml (cam0, cam1: T_cam_imu, pinhole radtan or equidistant); a bag's "
                     "default is camchain-imucam-NAME.yaml beside it");
  command.add_option("--imu", options.imu_path,
                     "Kalibr imu.yaml (the four noise densities, update_rate, rostopic); a bag's default is "
                     "imu-NAME.yaml beside it");
  command.add_option("--topics", options.topics,
                     "A bag's topics, e.g. cam0=/cam0/image_raw,cam1=/cam1/image_raw,imu=/imu0,gt=/ground_truth/imu "
                     "(EuRoC's sensor topics and, when the bag has it, /ground_truth/imu by default, then the "
                     "calibration files' rostopic); gt= names the IMU frame's ground truth");
}

bool isBagPath(const std::string& path) { return fs::path(path).extension() == ".bag"; }

DatasetInput readDatasetInput(const DatasetInputOptions& options) {
  if (isBagPath(options.path)) {
    if (!fs::is_regular_file(options.path)) throw common::InputError(options.path + ": no such bag file");
    return readBag(options);
  }
  return readAslFolder(options);
}

}  // namespace quadtrack::apps
