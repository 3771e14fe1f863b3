#pragma once
// Stereo-inertial datasets in ROS 1 bags, as the field distributes them (EuRoC, TUM-VI and
// most newer datasets): read into the same EurocDataset as an ASL folder, with the images
// decoded when the VIO asks for them, and written by `quadtrack render` and `quadtrack run`.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ros/rosbag_io.hpp"
#include "vio/dataset_io.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/kalibr_calibration.hpp"

namespace quadtrack::ros {

/// The topics of a stereo-inertial bag: EuRoC's sensor topics by default, and quadtrack's
/// ground truth of the IMU frame. (EuRoC's own bags carry the Vicon *marker*'s pose on
/// /vicon/firefly_sbx/firefly_sbx, 180° and 14 cm from the IMU: not a ground truth of the
/// VIO's frame without its extrinsics, so never a default.)
struct BagTopics {
  std::string cam0 = "/cam0/image_raw";
  std::string cam1 = "/cam1/image_raw";
  std::string imu = "/imu0";
  /// The ground truth's topic (TransformStamped, PoseStamped, PointStamped or Odometry) of
  /// the IMU frame; empty: none.
  std::string ground_truth = "/ground_truth/imu";
  /// Set by parse for a gt= entry: the bag must then have it; otherwise the ground truth is
  /// read only when the bag has the topic.
  bool ground_truth_named = false;

  /// `defaults` with the entries of "cam0=/a,cam1=/b,imu=/c,gt=/d" (any subset, any order);
  /// throws common::InputError naming the entry for an unknown key or an empty topic.
  static BagTopics parse(const std::string& text, BagTopics defaults);
};

/// EuRoC's sensor topics and quadtrack's ground-truth topic (BagTopics' defaults).
BagTopics eurocTopics();
/// realsense2_camera's topics of a D435i: the infrared pair and the united IMU.
BagTopics d435iTopics();

/// A bag read as a dataset, and what the reader left out.
struct BagDataset {
  vio::EurocDataset dataset;  ///< folder = the bag; images decoded on demand
  std::vector<BagTopic> topics;  ///< every topic of the bag
  /// Per stream (cam0, cam1, imu, ground truth), readings whose header stamp did not follow
  /// the previous one's (repeats and reorderings), dropped.
  std::vector<std::size_t> out_of_order = {0, 0, 0, 0};
  bool ground_truth_has_orientation = true;  ///< false for a PointStamped ground truth
};

/// Reads the stereo pair, the IMU and the ground truth (topics.ground_truth, when the bag has
/// it or it was named) of `bag_path`, stamped by their headers and put in time order, with
/// `cameras` (left, right) and `imu` as the calibration. Images are read once here for their
/// stamps and decoded again when loaded. Throws common::InputError naming the bag and the
/// topic for a missing topic, a topic of the wrong type, a non-finite reading or a bag that
/// does not read.
BagDataset readBagDataset(const std::string& bag_path, const std::vector<vio::EurocCamera>& cameras,
                          const vio::EurocImu& imu, const BagTopics& topics);

/// A bag's ground truth as body states (no velocity or biases).
struct BagGroundTruth {
  std::vector<vio::GroundTruthState> states;
  bool has_orientation = true;  ///< false when a PointStamped gave positions only (identity orientations)
  std::size_t out_of_order = 0;  ///< poses whose stamp did not follow the previous one's, dropped
};

/// The ground truth on `topic`; throws common::InputError naming the bag and the topic when
/// it is absent or of another type than TransformStamped, PoseStamped, PointStamped, Odometry.
BagGroundTruth readBagGroundTruth(BagReader& reader, const std::string& topic);

/// A mono8 sensor_msgs/Image of `image`, stamped t_ns in frame `frame_id`.
BagImage bagImageOf(std::int64_t t_ns, const std::string& frame_id, const common::GrayImage& image);

/// An 8-bit grey image of a bag's image: mono8 as is, mono16 scaled by 1/256, colour to
/// grey, CompressedImage decoded; throws common::InputError for other encodings or bad data.
common::GrayImage grayImageOf(const BagImage& image, const std::string& where);

/// Writes a dataset as a ROS 1 bag: mono8 images, IMU and ground truth (a TransformStamped
/// from `world_frame` to `body_frame`) on `topics`, stamped with their times. rosbag writes
/// the index when the bag is closed; a bag cut short by a crash is repaired by `rosbag reindex`.
class BagDatasetWriter final : public vio::DatasetWriter {
 public:
  /// Creates `bag_path`; throws common::InputError when it cannot. camera_frames name the
  /// cameras' frame_id (one per camera, e.g. "cam0", "cam1").
  BagDatasetWriter(const std::string& bag_path, const BagTopics& topics, std::vector<std::string> camera_frames,
                   std::string imu_frame = "imu0", std::string world_frame = "world", std::string body_frame = "body");

  void addImage(std::size_t camera, std::int64_t t_ns, const common::GrayImage& image) override;
  void addImu(const common::ImuSample& sample) override;
  void addGroundTruth(const vio::GroundTruthState& state) override;
  std::size_t imagesWritten(std::size_t camera) const override;

  /// The underlying writer, for further topics (a run's estimates).
  BagWriter& bag() { return writer_; }
  /// Finishes the bag (its index); throws common::InputError when it cannot.
  void close() { writer_.close(); }

 private:
  BagWriter writer_;
  BagTopics topics_;
  std::vector<std::string> camera_frames_;
  std::string imu_frame_;
  std::string world_frame_;
  std::string body_frame_;
  std::vector<std::size_t> images_written_;
};

/// The ground truth of the IMU frame from the body's: Kalibr's files have no body frame, so a
/// bag calibrated by them carries the IMU's pose (no velocity: a TransformStamped has none).
vio::GroundTruthState imuFrameGroundTruth(const vio::GroundTruthState& body, const Eigen::Isometry3d& T_body_imu);

/// Kalibr's names for the calibration files of `bag_path` (camchain-imucam-NAME.yaml and
/// imu-NAME.yaml beside it, NAME the bag's stem), as Kalibr itself names its results.
struct KalibrFileNames {
  std::string camchain;
  std::string imu;
};
/// The Kalibr file names that belong to `bag_path`.
KalibrFileNames kalibrFileNamesFor(const std::string& bag_path);

/// Writes the Kalibr files of a bag beside it (kalibrFileNamesFor): the stereo cameras
/// (EuRoC-style, in a body frame where the IMU is at imu.T_body_imu) with their topics, then
/// `more_cameras` (cam2, ...: e.g. the tag camera, with its topic), and the IMU. Throws
/// common::InputError when they cannot be written.
KalibrFileNames writeKalibrFilesFor(const std::string& bag_path, const std::vector<vio::EurocCamera>& cameras,
                                    const vio::EurocImu& imu, const BagTopics& topics,
                                    const std::vector<vio::KalibrCamera>& more_cameras = {});

}  // namespace quadtrack::ros
