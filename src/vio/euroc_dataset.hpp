#pragma once
// EuRoC's ASL dataset layout (mav0/cam*/, imu0/, state_groundtruth_estimate0/) with
// Kalibr-style sensor.yaml files: written by `quadtrack render`, read by the VIO, and
// readable by OpenVINS, VINS-Fusion and Basalt.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/gray_image.hpp"
#include "common/imu_sample.hpp"
#include "common/pinhole_camera.hpp"
#include "vio/dataset_io.hpp"

namespace quadtrack::vio {

/// One camera's calibration as in camN/sensor.yaml.
struct EurocCamera {
  std::string name = "cam0";  ///< folder under mav0
  common::PinholeCamera intrinsics;
  int width = 0;
  int height = 0;
  double rate_hz = 0.0;
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();  ///< EuRoC's T_BS
  /// s, Kalibr's timeshift_cam_imu: t_imu = t_cam + timeshift (optional key; 0 when absent).
  double timeshift_cam_imu_s = 0.0;
  std::string comment;

  /// False, with the reason, for a bad name, size, rate, camera, transform or time shift.
  bool isValid(std::string* error) const;
};

/// The IMU's calibration as in imu0/sensor.yaml (Kalibr's continuous densities).
struct EurocImu {
  double gyroscope_noise_density = 0.0;      ///< rad/s/√Hz
  double gyroscope_random_walk = 0.0;        ///< rad/s²/√Hz
  double accelerometer_noise_density = 0.0;  ///< m/s²/√Hz
  double accelerometer_random_walk = 0.0;    ///< m/s³/√Hz
  double rate_hz = 200.0;
  Eigen::Isometry3d T_body_imu = Eigen::Isometry3d::Identity();  ///< EuRoC's T_BS
  std::string comment;

  /// False, with the reason, for negative densities, a bad rate or transform.
  bool isValid(std::string* error) const;
};

/// One row of state_groundtruth_estimate0/data.csv: the body in the world frame.
struct GroundTruthState {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyroscope_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accelerometer_bias = Eigen::Vector3d::Zero();
};

/// One image of a camera stream.
struct EurocImage {
  std::int64_t t_ns = 0;
  std::filesystem::path path;  ///< the file of an ASL folder; a bag's images have the bag's
};

/// A whole dataset as read from disk (images by path or from image_source; load them as
/// needed with loadDatasetImage).
struct EurocDataset {
  std::filesystem::path folder;  ///< the ASL folder, or the bag file
  /// Where the images come from when they are not files (a bag's messages); null for files.
  std::shared_ptr<const ImageSource> image_source;
  std::vector<EurocCamera> cameras;
  std::vector<std::vector<EurocImage>> images;  ///< per camera, in time order, files that exist
  std::vector<std::size_t> missing_images;      ///< per camera, rows whose file is absent
  EurocImu imu;
  std::vector<common::ImuSample> imu_samples;
  std::vector<GroundTruthState> ground_truth;   ///< empty when the folder has none
};

/// Reads folder/mav0 (cameras cam0, cam1, ... as present, none for an IMU-only recording such
/// as the IMU and ground truth of a flight). Throws common::InputError naming
/// the file, line and field for anything malformed; rows of missing image files are
/// counted in missing_images, not returned.
EurocDataset readEurocDataset(const std::filesystem::path& folder);

/// Reads a state_groundtruth_estimate0/data.csv (17 columns, increasing ns timestamps);
/// throws common::InputError naming the file, line and field for anything malformed.
std::vector<GroundTruthState> readEurocGroundTruth(const std::filesystem::path& file);

/// Loads one image of the dataset as 8-bit grey; throws common::InputError when unreadable.
common::GrayImage loadEurocImage(const EurocImage& image);

/// Camera `camera`'s image number `index` of `dataset`, from its image source or its file;
/// throws common::InputError when it cannot be read.
common::GrayImage loadDatasetImage(const EurocDataset& dataset, std::size_t camera, std::size_t index);

/// Writes a dataset incrementally: sensor.yaml files at construction, then one row (and
/// image file) per call, flushed as written so that an interrupted run leaves valid data.
class EurocWriter final : public DatasetWriter {
 public:
  /// Creates folder/mav0 with one folder per camera, imu0 and state_groundtruth_estimate0.
  /// Throws common::InputError for invalid calibrations or an unwritable folder.
  EurocWriter(const std::filesystem::path& folder, std::vector<EurocCamera> cameras, EurocImu imu);
  ~EurocWriter();
  EurocWriter(const EurocWriter&) = delete;
  EurocWriter& operator=(const EurocWriter&) = delete;

  /// Writes camera `camera`'s image at t_ns as PNG. Times must increase per camera.
  void addImage(std::size_t camera, std::int64_t t_ns, const common::GrayImage& image) override;
  /// Appends an IMU sample; times must increase.
  void addImu(const common::ImuSample& sample) override;
  /// Appends a ground-truth state; times must increase.
  void addGroundTruth(const GroundTruthState& state) override;
  /// Images written so far by camera `camera`.
  std::size_t imagesWritten(std::size_t camera) const override;

 private:
  struct Stream;
  std::filesystem::path mav0_;
  std::vector<EurocCamera> cameras_;
  std::vector<std::unique_ptr<Stream>> camera_streams_;
  std::unique_ptr<Stream> imu_stream_;
  std::unique_ptr<Stream> ground_truth_stream_;
};

}  // namespace quadtrack::vio
