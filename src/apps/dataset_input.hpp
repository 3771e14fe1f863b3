#pragma once
// The datasets the commands read, whatever their container: a EuRoC ASL folder (with its
// sensor.yaml files) or a ROS 1 bag (with Kalibr's calibration files), calibrated by its own
// files or by Kalibr files given on the command line.

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "ros/bag_dataset.hpp"
#include "vio/euroc_dataset.hpp"

namespace quadtrack::apps {

/// Where a dataset comes from and how it is calibrated (command-line values).
struct DatasetInputOptions {
  std::string path;                         ///< ASL folder or .bag file
  std::optional<std::string> camchain_path; ///< --calib: Kalibr camchain-imucam.yaml
  std::optional<std::string> imu_path;      ///< --imu: Kalibr imu.yaml
  std::optional<std::string> topics;        ///< --topics: cam0=...,cam1=...,imu=...,gt=...
};

/// Adds --calib, --imu and --topics to `command` (the path is the command's own positional).
void addDatasetInputOptions(CLI::App& command, DatasetInputOptions& options);

/// A dataset as read, with what the reader noticed.
struct DatasetInput {
  vio::EurocDataset dataset;
  bool is_bag = false;
  ros::BagTopics topics;                 ///< the topics read, for a bag
  std::vector<std::size_t> out_of_order;  ///< a bag's dropped readings per stream (cam0, cam1, imu, gt)
  bool ground_truth_has_orientation = true;
  /// Whether the IMU's noise densities come from a calibration (sensor.yaml, imu.yaml); a
  /// bag without imu.yaml has none, and the estimator then uses its own.
  bool imu_calibrated = true;
  std::vector<std::string> notes;         ///< how the calibration and topics were chosen
};

/// Whether `path` names a bag (a file ending in .bag) rather than an ASL folder.
bool isBagPath(const std::string& path);

/// Reads the dataset of `options`: an ASL folder with its sensor.yaml files (or the Kalibr
/// files given), or a bag with the Kalibr files given or found beside it under Kalibr's
/// names (camchain-imucam-NAME.yaml, imu-NAME.yaml). A bag's topics: EuRoC's, then the
/// calibration files' rostopic entries, then --topics. Throws common::InputError naming the
/// file and what is missing.
DatasetInput readDatasetInput(const DatasetInputOptions& options);

}  // namespace quadtrack::apps
