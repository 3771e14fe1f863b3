#pragma once
// ROS 1 bags through Debian's rosbag_storage library, behind plain value types: the ROS
// message headers need C++17 (their allocators use std::allocator<void>::rebind, removed in
// C++20), so only rosbag_io.cpp includes them, built as C++17; this header and everything
// above it stay C++20 and never see a ROS type.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace quadtrack::ros {

/// One topic of a bag: its message type (e.g. "sensor_msgs/Image") and how many messages.
struct BagTopic {
  std::string name;
  std::string datatype;
  std::size_t messages = 0;
};

/// One message in a bag, by its place: read its content with BagReader's decoders.
struct BagMessage {
  std::string topic;
  std::string datatype;
  std::int64_t record_time_ns = 0;  ///< the bag's time of the record (not the header's stamp)
  std::size_t index = 0;            ///< within the reader, for the decoders
};

/// sensor_msgs/Image (compressed = false) or sensor_msgs/CompressedImage (compressed = true).
struct BagImage {
  std::int64_t stamp_ns = 0;  ///< header.stamp
  std::string frame_id;
  bool compressed = false;
  std::string encoding;        ///< Image.encoding ("mono8", "mono16", "bgr8", ...); CompressedImage.format
  std::uint32_t width = 0;     ///< 0 for a compressed image (its codec knows)
  std::uint32_t height = 0;
  std::uint32_t step = 0;      ///< bytes per row
  bool big_endian = false;
  std::vector<std::uint8_t> data;
};

/// sensor_msgs/Imu: the rates and the specific force (orientation not used).
struct BagImu {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::array<double, 3> angular_velocity{};     ///< rad/s
  std::array<double, 3> linear_acceleration{};  ///< m/s²
};

/// A pose from geometry_msgs/TransformStamped, PoseStamped, PoseWithCovarianceStamped,
/// PointStamped or nav_msgs/Odometry.
struct BagPose {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::string child_frame_id;                       ///< TransformStamped's and Odometry's
  std::array<double, 3> position{};                 ///< m, in frame_id
  std::array<double, 4> orientation_xyzw{0, 0, 0, 1};
  bool has_orientation = true;                      ///< false for a PointStamped
};

/// nav_msgs/Odometry as quadtrack writes it: pose in frame_id, velocity in child_frame_id.
struct BagOdometry {
  BagPose pose;
  std::array<double, 3> linear_velocity{};   ///< m/s, in child_frame_id (ROS's convention)
  std::array<double, 3> angular_velocity{};  ///< rad/s, in child_frame_id
};

/// Reads a bag; every failure is a common::InputError naming the file and what is wrong.
class BagReader {
 public:
  /// Opens and indexes `path`; throws common::InputError for a missing, truncated or unindexed bag.
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  /// The bag's path, for messages.
  const std::string& path() const { return path_; }
  /// Every topic with its type and message count, by name.
  std::vector<BagTopic> topics() const;
  /// The messages on `topics`, in record-time order (the order rosbag plays them).
  std::vector<BagMessage> messages(const std::vector<std::string>& topics);

  /// The image of `message` (sensor_msgs/Image or CompressedImage); throws common::InputError
  /// for another type or a message that does not decode.
  BagImage readImage(const BagMessage& message) const;
  /// The IMU reading of `message` (sensor_msgs/Imu).
  BagImu readImu(const BagMessage& message) const;
  /// The pose of `message` (TransformStamped, PoseStamped, PoseWithCovarianceStamped,
  /// PointStamped or nav_msgs/Odometry).
  BagPose readPose(const BagMessage& message) const;

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

/// Writes an uncompressed bag (as EuRoC's are), message by message (rosbag keeps the index
/// until close). Every failure is a common::InputError naming the file.
class BagWriter {
 public:
  /// Creates (truncates) `path`.
  explicit BagWriter(const std::string& path);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// A sensor_msgs/Image (raw pixels with their encoding), recorded at its stamp.
  void writeImage(const std::string& topic, const BagImage& image);
  /// A sensor_msgs/Imu with the orientation marked unknown (covariance[0] = -1, REP 145).
  void writeImu(const std::string& topic, const BagImu& imu);
  /// A geometry_msgs/TransformStamped from frame_id to child_frame_id.
  void writeTransform(const std::string& topic, const BagPose& pose);
  /// A geometry_msgs/PoseStamped.
  void writePose(const std::string& topic, const BagPose& pose);
  /// A nav_msgs/Odometry.
  void writeOdometry(const std::string& topic, const BagOdometry& odometry);
  /// Writes the index and closes the file (also done by the destructor, which cannot report).
  void close();

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quadtrack::ros
