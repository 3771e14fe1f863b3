#pragma once
// The ROS 1 node's inputs and outputs (roscpp, message_filters, tf2_ros from Debian 12's
// packages) behind plain value types. As for rosbag_io.hpp, the ROS message headers need
// C++17, so only node_io.cpp includes them; this header is C++17 and C++20 clean and never
// shows a ROS type.
//
// Threads (NodeIo::start starts them; every callback of one kind comes from one thread, in
// arrival order, never two at a time):
//   - the IMU thread (its own ros::CallbackQueue and spinner) calls the ImuCallback;
//   - the image thread (roscpp's global queue, one spinner thread) calls the StereoCallback,
//     the ColorCallback and the CameraInfoCallback.
// The two threads run concurrently, so a slow stereo callback never delays the IMU: state
// shared between an IMU callback and an image callback needs the caller's synchronisation.
// The publish functions may be called from any thread, concurrently (roscpp's publishers are
// thread-safe); the counts are atomic snapshots.
//
// Every message is stamped with the time the caller gives (the sensors' time, never the wall
// clock). ROS times cannot be negative: a stamp below 0 throws std::invalid_argument.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/imu_sample.hpp"
#include "ros/rosbag_io.hpp"

namespace quadtrack::ros {

/// How the IMU arrives: one sensor_msgs/Imu topic with both vectors (realsense2_camera's
/// unite_imu_method), or the accelerometer and the gyroscope on topics of their own.
enum class ImuInput { kUnited, kSeparate };

/// Topic names, queue sizes and frame ids of the node. The defaults are realsense2_camera's
/// D435i names; the output topics are in the node's private namespace (~).
struct NodeIoOptions {
  // Inputs.
  std::string cam0_topic = "/camera/infra1/image_rect_raw";
  std::string cam1_topic = "/camera/infra2/image_rect_raw";
  std::string cam0_info_topic = "/camera/infra1/camera_info";
  std::string cam1_info_topic = "/camera/infra2/camera_info";
  std::string color_topic = "/camera/color/image_raw";  ///< empty: not subscribed
  std::string color_info_topic = "/camera/color/camera_info";
  ImuInput imu_input = ImuInput::kUnited;
  std::string imu_topic = "/camera/imu";           ///< kUnited
  std::string accel_topic = "/camera/accel/sample";  ///< kSeparate
  std::string gyro_topic = "/camera/gyro/sample";    ///< kSeparate
  /// Subscriber queues (messages). Images: 20 is 2/3 s of a 30 Hz camera, a backlog the core
  /// works off faster than real time. Beside two busy processes (test_quadtrack_node's live
  /// test) the node lost 3 of 226 pairs in each of 3 runs with 5, 2 pairs in 1 of 5 runs with
  /// 10, none in 6 with 20. The IMU's holds 2 s at 200 Hz. A full queue drops its oldest
  /// message (counted by seq gaps).
  int image_queue = 20;
  int imu_queue = 400;
  /// Stereo pairs message_filters' ExactTime policy may hold waiting for their partner.
  int sync_queue = 10;
  // Frames.
  std::string world_frame = "world";
  std::string body_frame = "body";
  std::string cam0_frame = "cam0";
  std::string cam1_frame = "cam1";
  std::string tag_camera_frame = "tag_camera";
  std::string target_frame = "target";
  // Outputs.
  std::string odometry_topic = "~odometry";                ///< nav_msgs/Odometry at camera rate
  std::string imu_rate_odometry_topic = "~odometry/imu_rate";  ///< nav_msgs/Odometry at IMU rate
  std::string target_topic = "~target";                    ///< geometry_msgs/PoseWithCovarianceStamped
  std::string prediction_topic = "~target/prediction";     ///< nav_msgs/Path (latched)
  std::string trajectory_topic = "~trajectory";            ///< nav_msgs/Path (latched)
  std::string corridor_topic = "~corridor";                ///< visualization_msgs/MarkerArray (latched)
  std::string map_topic = "~map";                          ///< visualization_msgs/MarkerArray (latched)
  std::string status_topic = "~status";                    ///< diagnostic_msgs/DiagnosticArray
  int output_queue = 100;                                  ///< publisher queues (messages)

  /// False, with why in *error (naming the parameter), for an empty or malformed topic or
  /// frame name, equal frames, or a queue size below 1.
  bool isValid(std::string* error) const;
};

/// The ROS parameter names of NodeIoOptions (private, ~NAME), in declaration order: cam0_topic,
/// cam1_topic, cam0_info_topic, cam1_info_topic, color_topic, color_info_topic, imu_input
/// ("united" or "separate"), imu_topic, accel_topic, gyro_topic, image_queue, imu_queue,
/// sync_queue, world_frame, body_frame, cam0_frame, cam1_frame, tag_camera_frame,
/// target_frame, odometry_topic, imu_rate_odometry_topic, target_topic, prediction_topic,
/// trajectory_topic, corridor_topic, map_topic, status_topic, output_queue.
std::vector<std::string> nodeIoParameterNames();

/// sensor_msgs/CameraInfo (plumb_bob or another model, as published).
struct CameraInfo {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::string distortion_model;  ///< "plumb_bob": D = k1 k2 p1 p2 k3
  std::vector<double> d;
  std::array<double, 9> k{};   ///< row-major intrinsics
  std::array<double, 9> r{};   ///< rectification
  std::array<double, 12> p{};  ///< row-major projection (P[3] = -fx * baseline on a right camera)
};

/// A pinhole camera with radial-tangential distortion (Kalibr's pinhole-radtan).
struct PinholeIntrinsics {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
};

/// The CameraInfo of `intrinsics`: "plumb_bob", D = k1 k2 p1 p2 0, R = I, P = [K | (tx, 0, 0)].
/// `projection_tx` is P[3] (0 on the left camera, -fx * baseline on the right one, as
/// realsense2_camera publishes the infra2 camera).
CameraInfo cameraInfoOf(const PinholeIntrinsics& intrinsics, std::int64_t stamp_ns, const std::string& frame_id,
                        double projection_tx = 0.0);

/// Which camera a CameraInfo or an image belongs to.
enum class CameraId { kCam0, kCam1, kColor };

/// A pose: position (m) and unit quaternion (x, y, z, w).
struct Pose {
  std::array<double, 3> position{};
  std::array<double, 4> orientation_xyzw{0, 0, 0, 1};
};

struct StampedPose {
  std::int64_t stamp_ns = 0;
  Pose pose;
};

/// nav_msgs/Odometry: the pose of the body in the world frame, the velocity in the body frame
/// (ROS's convention: twist in child_frame_id). Frames from NodeIoOptions (world, body).
struct OdometryMessage {
  std::int64_t stamp_ns = 0;
  Pose pose;
  std::array<double, 3> linear_velocity_body{};   ///< m/s
  std::array<double, 3> angular_velocity_body{};  ///< rad/s
  /// Row-major 6x6 (x y z, rotation about x y z); absent: all zero (unknown).
  std::optional<std::array<double, 36>> pose_covariance;
  std::optional<std::array<double, 36>> twist_covariance;
};

/// geometry_msgs/PoseWithCovarianceStamped in the world frame (the target's estimate).
struct PoseWithCovarianceMessage {
  std::int64_t stamp_ns = 0;
  Pose pose;
  std::array<double, 36> covariance{};  ///< row-major 6x6 (x y z, rotation about x y z)
};

/// An RGBA colour, each 0..1.
struct Rgba {
  float r = 1, g = 1, b = 1, a = 1;
};

/// An axis-aligned box, as a CUBE marker.
struct MarkerBox {
  std::array<double, 3> min{};
  std::array<double, 3> max{};
  Rgba color;
};

/// A polyline, as a LINE_STRIP marker.
struct MarkerLineStrip {
  std::vector<std::array<double, 3>> points;
  double width = 0.02;  ///< m
  Rgba color;
};

/// A visualization_msgs/MarkerArray in the world frame: one DELETEALL (the previous set goes),
/// then the boxes (namespace `ns`, ids 0..) and the line strips (namespace `ns` + "_lines").
struct MarkerSet {
  std::int64_t stamp_ns = 0;
  std::string ns;
  std::vector<MarkerBox> boxes;
  std::vector<MarkerLineStrip> line_strips;
};

/// One TF transform: the pose of `child_frame` in `parent_frame` (T_parent_child).
struct StampedTransform {
  std::int64_t stamp_ns = 0;
  std::string parent_frame;
  std::string child_frame;
  Pose transform;
};

/// diagnostic_msgs/DiagnosticStatus.
enum class DiagnosticLevel : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };
struct DiagnosticStatus {
  std::string name;  ///< e.g. "quadtrack/vio"
  DiagnosticLevel level = DiagnosticLevel::kOk;
  std::string message;
  std::string hardware_id;
  std::vector<std::pair<std::string, std::string>> values;  ///< key, value
};

/// The output topics, for subscriberCount.
enum class OutputTopic { kOdometry, kImuRateOdometry, kTarget, kPrediction, kTrajectory, kCorridor, kMap, kStatus, kTf };

/// Counts of one input topic: messages received, and messages lost before us, found as gaps
/// in header.seq (a full subscriber queue, or a publisher's own drops). A live publisher's
/// roscpp numbers its messages 0, 1, ...; rosbag play republishes the bag's own seq, which
/// is 0 throughout in a bag that did not number its messages (then only the stereo sync's
/// drops and the counts against the bag's show a loss).
struct TopicCounts {
  std::string topic;
  std::uint64_t received = 0;
  std::uint64_t seq_gaps = 0;  ///< messages missing between received ones
};

/// What NodeIo has received and handed on since start().
struct NodeIoCounts {
  TopicCounts cam0, cam1, color, imu, accel, gyro;  ///< imu for kUnited; accel and gyro for kSeparate
  TopicCounts cam0_info, cam1_info, color_info;     ///< every message counted; only the first handed on
  std::uint64_t stereo_pairs = 0;   ///< pairs handed to the StereoCallback
  std::uint64_t sync_dropped = 0;   ///< images message_filters dropped without a partner of the same stamp
  std::uint64_t imu_delivered = 0;  ///< readings handed to the ImuCallback
  std::uint64_t imu_rejected = 0;   ///< readings not handed on: stamps that do not increase, merger drops
  /// Images lost or left unpaired: the seq gaps of both cameras plus sync_dropped.
  std::uint64_t imagesLost() const { return cam0.seq_gaps + cam1.seq_gaps + sync_dropped; }
};

/// Counts messages missing from a stream of header.seq numbers. A seq that does not follow
/// (equal or lower: a publisher restarted, a bag played again) restarts the count there.
class SequenceGapCounter {
 public:
  /// The messages missing before `seq` (0 for the first message and after a restart).
  std::uint64_t add(std::uint32_t seq) {
    std::uint64_t gap = 0;
    if (started_ && seq > last_) gap = static_cast<std::uint64_t>(seq - last_ - 1);
    started_ = true;
    last_ = seq;
    return gap;
  }

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
};

/// Shuts roscpp down (ros::shutdown): the process is no longer a node and cannot become one
/// again. Call once every NodeIo and SensorPublisher is gone, before the master stops (their
/// destructors leave the node up, so that a process may have several in turn).
void shutdownRos();

/// The node's ROS side: subscriptions, publishers and their threads.
///
/// Use: construct (ros::init), readOptions(), register the callbacks, start(options), then
/// waitForShutdown() (or poll ok()) while the callbacks run; publish from any thread.
/// One started NodeIo per process at a time (its image thread spins roscpp's global queue).
class NodeIo {
 public:
  using StereoCallback = std::function<void(const BagImage& cam0, const BagImage& cam1)>;
  using ImuCallback = std::function<void(const common::ImuSample& reading)>;
  using ImageCallback = std::function<void(const BagImage& image)>;
  using CameraInfoCallback = std::function<void(CameraId camera, const CameraInfo& info)>;

  /// Initialises roscpp (ros::init with argc/argv, which removes the name:=value remappings
  /// from them, and `node_name`; once per process: when roscpp is already initialised, as by
  /// a SensorPublisher of the same process, it is not initialised again) and starts the node.
  /// `sigint_handler`: roscpp's SIGINT handler ends waitForShutdown() (a node's main wants it).
  NodeIo(int& argc, char** argv, const std::string& node_name, bool sigint_handler = true);
  /// Stops the threads and drops the subscriptions and publishers (the process stays a node).
  ~NodeIo();
  NodeIo(const NodeIo&) = delete;
  NodeIo& operator=(const NodeIo&) = delete;

  /// `defaults` with every private parameter (~NAME, nodeIoParameterNames()) that is set;
  /// throws std::invalid_argument naming the parameter for one of the wrong type or value.
  NodeIoOptions readOptions(const NodeIoOptions& defaults = {}) const;

  /// Any other private parameter ~NAME (e.g. the launch file's ~calib and ~imu_calib):
  /// nothing when it is not set; throws std::invalid_argument naming it when it is of
  /// another type (an integer is also read as a double).
  std::optional<std::string> stringParameter(const std::string& name) const;
  std::optional<double> doubleParameter(const std::string& name) const;
  std::optional<int> intParameter(const std::string& name) const;
  std::optional<bool> boolParameter(const std::string& name) const;

  /// Callbacks, before start() (see the threads above). Unset ones are not called (the
  /// topics are still subscribed and counted; no colour topic when options.color_topic is empty).
  /// The CameraInfoCallback gets the first message of each camera_info topic only (the
  /// later ones are counted). The caller must not spin roscpp's queues itself.
  void setStereoCallback(StereoCallback callback);
  void setImuCallback(ImuCallback callback);
  void setColorCallback(ImageCallback callback);
  void setCameraInfoCallback(CameraInfoCallback callback);

  /// Advertises the outputs, subscribes to the inputs and starts the IMU and image threads.
  /// Throws std::invalid_argument when !options.isValid(), std::logic_error when started twice.
  void start(const NodeIoOptions& options);
  /// Stops both threads after their current callback and unsubscribes (the destructor does it).
  void stop();

  /// False once ROS is shutting down (SIGINT, requestShutdown(), the master's shutdown call).
  bool ok() const;
  /// Blocks until ok() is false.
  void waitForShutdown() const;
  /// Asks roscpp to shut down (ends waitForShutdown()).
  void requestShutdown();

  const NodeIoOptions& options() const;
  NodeIoCounts counts() const;
  /// Subscribers connected to an output (e.g. to wait for a recorder or RViz before publishing).
  std::size_t subscriberCount(OutputTopic topic) const;
  /// The resolved name of an output topic (e.g. "/quadtrack/odometry").
  std::string resolvedName(OutputTopic topic) const;

  /// Outputs (after start(); before it they throw std::logic_error).
  void publishOdometry(const OdometryMessage& odometry);         ///< ~odometry
  void publishImuRateOdometry(const OdometryMessage& odometry);  ///< ~odometry/imu_rate
  void publishTarget(const PoseWithCovarianceMessage& target);   ///< ~target
  /// nav_msgs/Path in the world frame, the header stamped `stamp_ns`.
  void publishPrediction(std::int64_t stamp_ns, const std::vector<StampedPose>& poses);  ///< ~target/prediction
  void publishTrajectory(std::int64_t stamp_ns, const std::vector<StampedPose>& poses);  ///< ~trajectory
  void publishCorridor(const MarkerSet& markers);  ///< ~corridor
  void publishMap(const MarkerSet& markers);       ///< ~map
  /// /tf (world -> body, world -> target, ...), and /tf_static (latched; body -> cameras).
  void publishTransforms(const std::vector<StampedTransform>& transforms);
  void publishStaticTransforms(const std::vector<StampedTransform>& transforms);
  /// ~status: one DiagnosticArray stamped `stamp_ns`.
  void publishStatus(std::int64_t stamp_ns, const std::vector<DiagnosticStatus>& statuses);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The simulator's side: publishes simulated sensors on the topics NodeIo subscribes to
/// (the same NodeIoOptions), so that the node runs on the simulator as on the vehicle.
/// Publish functions may be called from any thread; header.seq counts 0, 1, ... per topic.
class SensorPublisher {
 public:
  /// Initialises roscpp as NodeIo does (once per process) and advertises the topics of
  /// `topics` (the IMU as `topics.imu_input` says) and /clock when `publish_clock`. Throws
  /// std::runtime_error when no master answers (ROS_MASTER_URI), std::invalid_argument for
  /// invalid topics.
  SensorPublisher(int& argc, char** argv, const std::string& node_name, const NodeIoOptions& topics,
                  bool publish_clock = false, bool sigint_handler = true);
  ~SensorPublisher();
  SensorPublisher(const SensorPublisher&) = delete;
  SensorPublisher& operator=(const SensorPublisher&) = delete;

  /// sensor_msgs/Image: `image.encoding` "mono8" or "rgb8", width, height, step and data as
  /// they are; stamped image.stamp_ns, frame_id image.frame_id (or the camera's frame when empty).
  void publishImage(CameraId camera, const BagImage& image);
  /// Both stereo images of one exposure (the same stamp).
  void publishStereo(const BagImage& cam0, const BagImage& cam1);
  /// sensor_msgs/Imu, orientation unknown (covariance[0] = -1): with kUnited one message on
  /// the IMU topic; with kSeparate an accelerometer-only and a gyroscope-only message.
  void publishImu(const common::ImuSample& reading, const std::string& frame_id = "imu");
  /// kSeparate's topics one at a time (e.g. at their own rates).
  void publishAccel(std::int64_t t_ns, const Eigen::Vector3d& accel, const std::string& frame_id = "imu");
  void publishGyro(std::int64_t t_ns, const Eigen::Vector3d& gyro, const std::string& frame_id = "imu");
  void publishCameraInfo(CameraId camera, const CameraInfo& info);
  /// rosgraph_msgs/Clock on /clock (with use_sim_time, the nodes' ros::Time follows it).
  void publishClock(std::int64_t t_ns);

  /// Blocks until the stereo and IMU topics each have a connected subscriber or `timeout_s`
  /// passes; returns whether they all have one. Camera infos are latched: they need no wait.
  bool waitForSubscribers(double timeout_s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quadtrack::ros
