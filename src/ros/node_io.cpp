// Built as C++17: includes roscpp, message_filters and tf2_ros (see node_io.hpp).
#include "ros/node_io.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <mutex>
#include <set>
#include <stdexcept>
#include <utility>

#include <boost/make_shared.hpp>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include "ros/imu_merger.hpp"
#include "ros/message_fields.hpp"

namespace quadtrack::ros {
namespace {

// ros::init once per process; ros::start so that the node outlives its NodeHandles (roscpp
// shuts a node down with its last NodeHandle when a NodeHandle started it). With
// `require_master`, throws std::runtime_error when no master answers: ros::start would block
// (advertising /rosout), retrying in silence.
void initRos(int& argc, char** argv, const std::string& node_name, bool sigint_handler, bool require_master = false) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!::ros::isInitialized()) {
    const std::uint32_t flags = sigint_handler ? 0u : static_cast<std::uint32_t>(::ros::init_options::NoSigintHandler);
    ::ros::init(argc, argv, node_name, flags);
  }
  if (require_master && !::ros::master::check()) {
    throw std::runtime_error("no ROS master answers at " + ::ros::master::getURI() + " (start roscore)");
  }
  ::ros::start();
}

::ros::Time rosTimeOf(std::int64_t t_ns, const char* what) {
  if (t_ns < 0) {
    throw std::invalid_argument(std::string(what) + ": a ROS stamp cannot be negative, got " + std::to_string(t_ns) +
                                " ns");
  }
  ::ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(t_ns));
  return t;
}

std::int64_t nanosecondsOf(const ::ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }

BagImage bagImageOf(const sensor_msgs::Image& message) {
  BagImage image;
  image.stamp_ns = nanosecondsOf(message.header.stamp);
  image.frame_id = message.header.frame_id;
  image.encoding = message.encoding;
  image.width = message.width;
  image.height = message.height;
  image.step = message.step;
  image.big_endian = message.is_bigendian != 0;
  image.data = message.data;
  return image;
}

CameraInfo cameraInfoOfMessage(const sensor_msgs::CameraInfo& message) {
  CameraInfo info;
  info.stamp_ns = nanosecondsOf(message.header.stamp);
  info.frame_id = message.header.frame_id;
  info.width = message.width;
  info.height = message.height;
  info.distortion_model = message.distortion_model;
  info.d = message.D;
  std::copy(message.K.begin(), message.K.end(), info.k.begin());
  std::copy(message.R.begin(), message.R.end(), info.r.begin());
  std::copy(message.P.begin(), message.P.end(), info.p.begin());
  return info;
}

geometry_msgs::Pose poseMessageOf(const Pose& pose) {
  geometry_msgs::Pose out;
  assignXyz(out.position, pose.position);
  assignXyzw(out.orientation, pose.orientation_xyzw);
  return out;
}

std_msgs::ColorRGBA colorOf(const Rgba& c) {
  std_msgs::ColorRGBA out;
  out.r = c.r, out.g = c.g, out.b = c.b, out.a = c.a;
  return out;
}

geometry_msgs::TransformStamped transformMessageOf(const StampedTransform& t) {
  geometry_msgs::TransformStamped out;
  out.header.stamp = rosTimeOf(t.stamp_ns, "transform");
  out.header.frame_id = t.parent_frame;
  out.child_frame_id = t.child_frame;
  assignXyz(out.transform.translation, t.transform.position);
  assignXyzw(out.transform.rotation, t.transform.orientation_xyzw);
  return out;
}

// A topic name (graph resource name): a letter, '/' or '~' first, then letters, digits, '_' and '/'.
bool validTopic(const std::string& name) {
  if (name.empty()) return false;
  const unsigned char first = static_cast<unsigned char>(name[0]);
  if (!std::isalpha(first) && first != '/' && first != '~') return false;
  for (std::size_t i = 1; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c) && c != '_' && c != '/') return false;
    if (c == '/' && name[i - 1] == '/') return false;
  }
  return name.size() == 1 ? first == '/' : name.back() != '/';
}

// A tf2 frame id: no leading '/', letters, digits, '_' and '/'.
bool validFrame(const std::string& name) {
  if (name.empty() || name[0] == '/') return false;
  for (const char ch : name) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (!std::isalnum(c) && c != '_' && c != '/') return false;
  }
  return true;
}

void setError(std::string* error, const std::string& text) {
  if (error != nullptr) *error = text;
}

// NodeHandle methods refuse private (~) names: they are resolved first (with remappings).
std::string resolved(const std::string& topic) { return ::ros::names::resolve(topic); }

std::string imuInputName(ImuInput input) { return input == ImuInput::kUnited ? "united" : "separate"; }

}  // namespace

// ---------------------------------------------------------------------------------------
// Options

bool NodeIoOptions::isValid(std::string* error) const {
  const std::pair<const char*, const std::string*> topics[] = {
      {"cam0_topic", &cam0_topic},
      {"cam1_topic", &cam1_topic},
      {"cam0_info_topic", &cam0_info_topic},
      {"cam1_info_topic", &cam1_info_topic},
      {"color_info_topic", &color_info_topic},
      {"imu_topic", &imu_topic},
      {"accel_topic", &accel_topic},
      {"gyro_topic", &gyro_topic},
      {"odometry_topic", &odometry_topic},
      {"imu_rate_odometry_topic", &imu_rate_odometry_topic},
      {"target_topic", &target_topic},
      {"prediction_topic", &prediction_topic},
      {"trajectory_topic", &trajectory_topic},
      {"corridor_topic", &corridor_topic},
      {"map_topic", &map_topic},
      {"status_topic", &status_topic},
  };
  for (const auto& [name, value] : topics) {
    if (!validTopic(*value)) {
      setError(error, std::string("~") + name + ": '" + *value +
                          "' is not a topic name (a letter, '/' or '~' first, then letters, digits, '_' and '/')");
      return false;
    }
  }
  if (!color_topic.empty() && !validTopic(color_topic)) {
    setError(error, "~color_topic: '" + color_topic + "' is not a topic name (empty: no colour image)");
    return false;
  }
  if (cam0_topic == cam1_topic) {
    setError(error, "~cam1_topic: the same topic as ~cam0_topic (" + cam0_topic + ")");
    return false;
  }
  if (imu_input == ImuInput::kSeparate && accel_topic == gyro_topic) {
    setError(error, "~gyro_topic: the same topic as ~accel_topic (" + accel_topic + ")");
    return false;
  }
  const std::pair<const char*, int> queues[] = {
      {"image_queue", image_queue}, {"imu_queue", imu_queue}, {"sync_queue", sync_queue}, {"output_queue", output_queue}};
  for (const auto& [name, value] : queues) {
    if (value < 1) {
      setError(error, std::string("~") + name + ": a queue holds at least 1 message, got " + std::to_string(value));
      return false;
    }
  }
  const std::pair<const char*, const std::string*> frames[] = {
      {"world_frame", &world_frame}, {"body_frame", &body_frame},           {"cam0_frame", &cam0_frame},
      {"cam1_frame", &cam1_frame},   {"tag_camera_frame", &tag_camera_frame}, {"target_frame", &target_frame},
  };
  std::set<std::string> seen;
  for (const auto& [name, value] : frames) {
    if (!validFrame(*value)) {
      setError(error, std::string("~") + name + ": '" + *value +
                          "' is not a frame id (letters, digits, '_' and '/', no leading '/')");
      return false;
    }
    if (!seen.insert(*value).second) {
      setError(error, std::string("~") + name + ": '" + *value + "' is already another frame's id");
      return false;
    }
  }
  return true;
}

std::vector<std::string> nodeIoParameterNames() {
  return {"cam0_topic",       "cam1_topic",        "cam0_info_topic",
          "cam1_info_topic",  "color_topic",       "color_info_topic",
          "imu_input",        "imu_topic",         "accel_topic",
          "gyro_topic",       "image_queue",       "imu_queue",
          "sync_queue",       "world_frame",       "body_frame",
          "cam0_frame",       "cam1_frame",        "tag_camera_frame",
          "target_frame",     "odometry_topic",    "imu_rate_odometry_topic",
          "target_topic",     "prediction_topic",  "trajectory_topic",
          "corridor_topic",   "map_topic",         "status_topic",
          "output_queue"};
}

CameraInfo cameraInfoOf(const PinholeIntrinsics& intrinsics, std::int64_t stamp_ns, const std::string& frame_id,
                        double projection_tx) {
  CameraInfo info;
  info.stamp_ns = stamp_ns;
  info.frame_id = frame_id;
  info.width = intrinsics.width;
  info.height = intrinsics.height;
  info.distortion_model = "plumb_bob";
  info.d = {intrinsics.k1, intrinsics.k2, intrinsics.p1, intrinsics.p2, 0.0};
  info.k = {intrinsics.fx, 0, intrinsics.cx, 0, intrinsics.fy, intrinsics.cy, 0, 0, 1};
  info.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.p = {intrinsics.fx, 0, intrinsics.cx, projection_tx, 0, intrinsics.fy, intrinsics.cy, 0, 0, 0, 1, 0};
  return info;
}

// ---------------------------------------------------------------------------------------
// NodeIo

namespace {

using ExactPolicy = message_filters::sync_policies::ExactTime<sensor_msgs::Image, sensor_msgs::Image>;
using ImageEvent = ::ros::MessageEvent<sensor_msgs::Image const>;

template <typename T>
void readParameter(const ::ros::NodeHandle& private_handle, const std::string& name, const char* expected, T& value) {
  if (!private_handle.hasParam(name)) return;
  T read{};
  if (!private_handle.getParam(name, read)) {
    throw std::invalid_argument("~" + name + " (" + private_handle.resolveName(name) + "): expected " + expected);
  }
  value = read;
}

}  // namespace

struct NodeIo::Impl {
  NodeIoOptions options;
  bool started = false;
  StereoCallback stereo_callback;
  ImuCallback imu_callback;
  ImageCallback color_callback;
  CameraInfoCallback camera_info_callback;

  // Images, colour and camera infos on roscpp's global queue (the image thread); the IMU on
  // its own queue and thread.
  std::unique_ptr<::ros::NodeHandle> image_handle;
  ::ros::CallbackQueue imu_queue;
  std::unique_ptr<::ros::NodeHandle> imu_handle;
  std::unique_ptr<::ros::AsyncSpinner> image_spinner;
  std::unique_ptr<::ros::AsyncSpinner> imu_spinner;

  message_filters::Subscriber<sensor_msgs::Image> cam0_subscriber;
  message_filters::Subscriber<sensor_msgs::Image> cam1_subscriber;
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> synchronizer;
  ::ros::Subscriber color_subscriber, cam0_info_subscriber, cam1_info_subscriber, color_info_subscriber;
  ::ros::Subscriber imu_subscriber, accel_subscriber, gyro_subscriber;

  ::ros::Publisher odometry, imu_rate_odometry, target, prediction, trajectory, corridor, map, status, tf_probe;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> tf_static;
  std::mutex tf_static_mutex;

  // Counts: each stream's gap counter is used by its own thread only; the totals under the mutex.
  mutable std::mutex counts_mutex;
  NodeIoCounts counts;
  SequenceGapCounter cam0_seq, cam1_seq, color_seq, imu_seq, accel_seq, gyro_seq, cam0_info_seq, cam1_info_seq,
      color_info_seq;
  bool cam0_info_seen = false, cam1_info_seen = false, color_info_seen = false;

  // The IMU thread's state.
  ImuMerger merger;
  bool have_imu = false;
  std::int64_t last_imu_ns = 0;
  std::uint64_t merger_rejected_seen = 0;

  void count(TopicCounts NodeIoCounts::*field, SequenceGapCounter& gaps, std::uint32_t seq) {
    const std::uint64_t gap = gaps.add(seq);
    const std::lock_guard<std::mutex> lock(counts_mutex);
    TopicCounts& topic = counts.*field;
    ++topic.received;
    topic.seq_gaps += gap;
  }

  void onStereo(const sensor_msgs::ImageConstPtr& cam0, const sensor_msgs::ImageConstPtr& cam1) {
    {
      const std::lock_guard<std::mutex> lock(counts_mutex);
      ++counts.stereo_pairs;
    }
    if (stereo_callback) stereo_callback(bagImageOf(*cam0), bagImageOf(*cam1));
  }

  void onSyncDrop(const ImageEvent& cam0, const ImageEvent& cam1) {
    const std::uint64_t images = (cam0.getMessage() ? 1u : 0u) + (cam1.getMessage() ? 1u : 0u);
    const std::lock_guard<std::mutex> lock(counts_mutex);
    counts.sync_dropped += images;
  }

  void onCameraInfo(CameraId camera, const sensor_msgs::CameraInfoConstPtr& message) {
    bool* seen = camera == CameraId::kCam0 ? &cam0_info_seen : camera == CameraId::kCam1 ? &cam1_info_seen : &color_info_seen;
    if (camera == CameraId::kCam0) count(&NodeIoCounts::cam0_info, cam0_info_seq, message->header.seq);
    if (camera == CameraId::kCam1) count(&NodeIoCounts::cam1_info, cam1_info_seq, message->header.seq);
    if (camera == CameraId::kColor) count(&NodeIoCounts::color_info, color_info_seq, message->header.seq);
    if (*seen) return;
    *seen = true;
    if (camera_info_callback) camera_info_callback(camera, cameraInfoOfMessage(*message));
  }

  void deliverImu(const common::ImuSample& sample) {
    {
      const std::lock_guard<std::mutex> lock(counts_mutex);
      ++counts.imu_delivered;
    }
    if (imu_callback) imu_callback(sample);
  }

  void onUnitedImu(const sensor_msgs::ImuConstPtr& message) {
    count(&NodeIoCounts::imu, imu_seq, message->header.seq);
    common::ImuSample sample;
    sample.t_ns = nanosecondsOf(message->header.stamp);
    sample.accel_imu = {message->linear_acceleration.x, message->linear_acceleration.y, message->linear_acceleration.z};
    sample.gyro_imu = {message->angular_velocity.x, message->angular_velocity.y, message->angular_velocity.z};
    if (have_imu && sample.t_ns <= last_imu_ns) {
      const std::lock_guard<std::mutex> lock(counts_mutex);
      ++counts.imu_rejected;
      return;
    }
    have_imu = true;
    last_imu_ns = sample.t_ns;
    deliverImu(sample);
  }

  void deliverMerged(const std::vector<common::ImuSample>& samples) {
    const ImuMerger::Counts& c = merger.counts();
    const std::uint64_t rejected = c.gyro_before_accel + c.gyro_out_of_order + c.accel_out_of_order + c.gyro_overflow;
    if (rejected != merger_rejected_seen) {
      const std::lock_guard<std::mutex> lock(counts_mutex);
      counts.imu_rejected += rejected - merger_rejected_seen;
      merger_rejected_seen = rejected;
    }
    for (const common::ImuSample& sample : samples) deliverImu(sample);
  }

  void onAccel(const sensor_msgs::ImuConstPtr& message) {
    count(&NodeIoCounts::accel, accel_seq, message->header.seq);
    const auto& a = message->linear_acceleration;
    deliverMerged(merger.addAccel(nanosecondsOf(message->header.stamp), Eigen::Vector3d(a.x, a.y, a.z)));
  }

  void onGyro(const sensor_msgs::ImuConstPtr& message) {
    count(&NodeIoCounts::gyro, gyro_seq, message->header.seq);
    const auto& w = message->angular_velocity;
    deliverMerged(merger.addGyro(nanosecondsOf(message->header.stamp), Eigen::Vector3d(w.x, w.y, w.z)));
  }

  const ::ros::Publisher& publisher(OutputTopic topic) const {
    switch (topic) {
      case OutputTopic::kOdometry: return odometry;
      case OutputTopic::kImuRateOdometry: return imu_rate_odometry;
      case OutputTopic::kTarget: return target;
      case OutputTopic::kPrediction: return prediction;
      case OutputTopic::kTrajectory: return trajectory;
      case OutputTopic::kCorridor: return corridor;
      case OutputTopic::kMap: return map;
      case OutputTopic::kStatus: return status;
      case OutputTopic::kTf: return tf_probe;
    }
    return odometry;
  }

  void requireStarted(const char* what) const {
    if (!started) throw std::logic_error(std::string("NodeIo::") + what + " before start()");
  }

  nav_msgs::Odometry odometryMessageOf(const OdometryMessage& in) const {
    nav_msgs::Odometry out;
    out.header.stamp = rosTimeOf(in.stamp_ns, "odometry");
    out.header.frame_id = options.world_frame;
    out.child_frame_id = options.body_frame;
    out.pose.pose = poseMessageOf(in.pose);
    assignXyz(out.twist.twist.linear, in.linear_velocity_body);
    assignXyz(out.twist.twist.angular, in.angular_velocity_body);
    if (in.pose_covariance) std::copy(in.pose_covariance->begin(), in.pose_covariance->end(), out.pose.covariance.begin());
    if (in.twist_covariance) {
      std::copy(in.twist_covariance->begin(), in.twist_covariance->end(), out.twist.covariance.begin());
    }
    return out;
  }

  nav_msgs::PathPtr pathOf(std::int64_t stamp_ns, const std::vector<StampedPose>& poses) const {
    auto path = boost::make_shared<nav_msgs::Path>();
    path->header.stamp = rosTimeOf(stamp_ns, "path");
    path->header.frame_id = options.world_frame;
    path->poses.resize(poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      path->poses[i].header.stamp = rosTimeOf(poses[i].stamp_ns, "path pose");
      path->poses[i].header.frame_id = options.world_frame;
      path->poses[i].pose = poseMessageOf(poses[i].pose);
    }
    return path;
  }

  visualization_msgs::MarkerArrayPtr markersOf(const MarkerSet& in) const {
    auto array = boost::make_shared<visualization_msgs::MarkerArray>();
    const ::ros::Time stamp = rosTimeOf(in.stamp_ns, "markers");
    visualization_msgs::Marker clear;
    clear.header.stamp = stamp;
    clear.header.frame_id = options.world_frame;
    clear.ns = in.ns;
    clear.action = visualization_msgs::Marker::DELETEALL;
    array->markers.push_back(clear);
    for (std::size_t i = 0; i < in.boxes.size(); ++i) {
      const MarkerBox& box = in.boxes[i];
      visualization_msgs::Marker cube;
      cube.header.stamp = stamp;
      cube.header.frame_id = options.world_frame;
      cube.ns = in.ns;
      cube.id = static_cast<std::int32_t>(i);
      cube.type = visualization_msgs::Marker::CUBE;
      cube.action = visualization_msgs::Marker::ADD;
      cube.pose.position.x = 0.5 * (box.min[0] + box.max[0]);
      cube.pose.position.y = 0.5 * (box.min[1] + box.max[1]);
      cube.pose.position.z = 0.5 * (box.min[2] + box.max[2]);
      cube.pose.orientation.w = 1.0;
      // RViz does not draw a cube with a zero edge.
      cube.scale.x = std::max(box.max[0] - box.min[0], 1e-3);
      cube.scale.y = std::max(box.max[1] - box.min[1], 1e-3);
      cube.scale.z = std::max(box.max[2] - box.min[2], 1e-3);
      cube.color = colorOf(box.color);
      array->markers.push_back(cube);
    }
    for (std::size_t i = 0; i < in.line_strips.size(); ++i) {
      const MarkerLineStrip& strip = in.line_strips[i];
      visualization_msgs::Marker line;
      line.header.stamp = stamp;
      line.header.frame_id = options.world_frame;
      line.ns = in.ns + "_lines";
      line.id = static_cast<std::int32_t>(i);
      line.type = visualization_msgs::Marker::LINE_STRIP;
      line.action = visualization_msgs::Marker::ADD;
      line.pose.orientation.w = 1.0;
      line.scale.x = strip.width;
      line.color = colorOf(strip.color);
      line.points.resize(strip.points.size());
      for (std::size_t k = 0; k < strip.points.size(); ++k) assignXyz(line.points[k], strip.points[k]);
      array->markers.push_back(line);
    }
    return array;
  }
};

// roscpp first: Impl's message_filters::Subscribers hold NodeHandles from their construction.
NodeIo::NodeIo(int& argc, char** argv, const std::string& node_name, bool sigint_handler)
    : impl_((initRos(argc, argv, node_name, sigint_handler), std::make_unique<Impl>())) {}

NodeIo::~NodeIo() { stop(); }

NodeIoOptions NodeIo::readOptions(const NodeIoOptions& defaults) const {
  const ::ros::NodeHandle p("~");
  NodeIoOptions o = defaults;
  const char* kName = "a string";
  const char* kInt = "an integer";
  readParameter(p, "cam0_topic", kName, o.cam0_topic);
  readParameter(p, "cam1_topic", kName, o.cam1_topic);
  readParameter(p, "cam0_info_topic", kName, o.cam0_info_topic);
  readParameter(p, "cam1_info_topic", kName, o.cam1_info_topic);
  readParameter(p, "color_topic", kName, o.color_topic);
  readParameter(p, "color_info_topic", kName, o.color_info_topic);
  std::string imu_input = imuInputName(o.imu_input);
  readParameter(p, "imu_input", kName, imu_input);
  if (imu_input == "united") {
    o.imu_input = ImuInput::kUnited;
  } else if (imu_input == "separate") {
    o.imu_input = ImuInput::kSeparate;
  } else {
    throw std::invalid_argument("~imu_input: expected united or separate, got '" + imu_input + "'");
  }
  readParameter(p, "imu_topic", kName, o.imu_topic);
  readParameter(p, "accel_topic", kName, o.accel_topic);
  readParameter(p, "gyro_topic", kName, o.gyro_topic);
  readParameter(p, "image_queue", kInt, o.image_queue);
  readParameter(p, "imu_queue", kInt, o.imu_queue);
  readParameter(p, "sync_queue", kInt, o.sync_queue);
  readParameter(p, "world_frame", kName, o.world_frame);
  readParameter(p, "body_frame", kName, o.body_frame);
  readParameter(p, "cam0_frame", kName, o.cam0_frame);
  readParameter(p, "cam1_frame", kName, o.cam1_frame);
  readParameter(p, "tag_camera_frame", kName, o.tag_camera_frame);
  readParameter(p, "target_frame", kName, o.target_frame);
  readParameter(p, "odometry_topic", kName, o.odometry_topic);
  readParameter(p, "imu_rate_odometry_topic", kName, o.imu_rate_odometry_topic);
  readParameter(p, "target_topic", kName, o.target_topic);
  readParameter(p, "prediction_topic", kName, o.prediction_topic);
  readParameter(p, "trajectory_topic", kName, o.trajectory_topic);
  readParameter(p, "corridor_topic", kName, o.corridor_topic);
  readParameter(p, "map_topic", kName, o.map_topic);
  readParameter(p, "status_topic", kName, o.status_topic);
  readParameter(p, "output_queue", kInt, o.output_queue);
  return o;
}

namespace {

template <typename T>
std::optional<T> optionalParameter(const std::string& name, const char* expected) {
  const ::ros::NodeHandle p("~");
  if (!p.hasParam(name)) return std::nullopt;
  T value{};
  readParameter(p, name, expected, value);
  return value;
}

}  // namespace

std::optional<std::string> NodeIo::stringParameter(const std::string& name) const {
  return optionalParameter<std::string>(name, "a string");
}
std::optional<double> NodeIo::doubleParameter(const std::string& name) const {
  return optionalParameter<double>(name, "a number");
}
std::optional<int> NodeIo::intParameter(const std::string& name) const {
  return optionalParameter<int>(name, "an integer");
}
std::optional<bool> NodeIo::boolParameter(const std::string& name) const {
  return optionalParameter<bool>(name, "true or false");
}

void NodeIo::setStereoCallback(StereoCallback callback) { impl_->stereo_callback = std::move(callback); }
void NodeIo::setImuCallback(ImuCallback callback) { impl_->imu_callback = std::move(callback); }
void NodeIo::setColorCallback(ImageCallback callback) { impl_->color_callback = std::move(callback); }
void NodeIo::setCameraInfoCallback(CameraInfoCallback callback) { impl_->camera_info_callback = std::move(callback); }

void NodeIo::start(const NodeIoOptions& options) {
  Impl& m = *impl_;
  if (m.started) throw std::logic_error("NodeIo::start called twice");
  std::string error;
  if (!options.isValid(&error)) throw std::invalid_argument(error);
  m.options = options;
  m.counts = NodeIoCounts{};
  m.counts.cam0.topic = options.cam0_topic;
  m.counts.cam1.topic = options.cam1_topic;
  m.counts.color.topic = options.color_topic;
  m.counts.cam0_info.topic = options.cam0_info_topic;
  m.counts.cam1_info.topic = options.cam1_info_topic;
  m.counts.color_info.topic = options.color_info_topic;
  if (options.imu_input == ImuInput::kUnited) {
    m.counts.imu.topic = options.imu_topic;
  } else {
    m.counts.accel.topic = options.accel_topic;
    m.counts.gyro.topic = options.gyro_topic;
  }
  m.merger = ImuMerger(static_cast<std::size_t>(options.imu_queue));
  m.have_imu = false;
  m.merger_rejected_seen = 0;
  m.cam0_seq = m.cam1_seq = m.color_seq = m.imu_seq = m.accel_seq = m.gyro_seq = SequenceGapCounter();
  m.cam0_info_seq = m.cam1_info_seq = m.color_info_seq = SequenceGapCounter();
  m.cam0_info_seen = m.cam1_info_seen = m.color_info_seen = false;

  m.image_handle = std::make_unique<::ros::NodeHandle>();
  m.imu_handle = std::make_unique<::ros::NodeHandle>();
  m.imu_handle->setCallbackQueue(&m.imu_queue);
  ::ros::NodeHandle& nh = *m.image_handle;

  // Outputs first, so that nothing a callback publishes is lost.
  const auto queue = static_cast<std::uint32_t>(options.output_queue);
  m.odometry = nh.advertise<nav_msgs::Odometry>(resolved(options.odometry_topic), queue);
  m.imu_rate_odometry = nh.advertise<nav_msgs::Odometry>(resolved(options.imu_rate_odometry_topic), queue);
  m.target = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>(resolved(options.target_topic), queue);
  m.prediction = nh.advertise<nav_msgs::Path>(resolved(options.prediction_topic), queue, /*latch=*/true);
  m.trajectory = nh.advertise<nav_msgs::Path>(resolved(options.trajectory_topic), queue, /*latch=*/true);
  m.corridor = nh.advertise<visualization_msgs::MarkerArray>(resolved(options.corridor_topic), queue, /*latch=*/true);
  m.map = nh.advertise<visualization_msgs::MarkerArray>(resolved(options.map_topic), queue, /*latch=*/true);
  m.status = nh.advertise<diagnostic_msgs::DiagnosticArray>(resolved(options.status_topic), queue);
  m.tf = std::make_unique<tf2_ros::TransformBroadcaster>();
  m.tf_static = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  m.tf_probe = nh.advertise<tf2_msgs::TFMessage>("/tf", queue);  // the broadcaster's topic, for subscriberCount

  // Stereo: counted per camera (registered before the synchroniser, so counted first), then
  // paired by exact stamps.
  const auto image_queue = static_cast<std::uint32_t>(options.image_queue);
  const ::ros::TransportHints hints = ::ros::TransportHints().tcpNoDelay();
  m.cam0_subscriber.subscribe(nh, resolved(options.cam0_topic), image_queue, hints);
  m.cam1_subscriber.subscribe(nh, resolved(options.cam1_topic), image_queue, hints);
  Impl* self = impl_.get();
  m.cam0_subscriber.registerCallback([self](const sensor_msgs::ImageConstPtr& message) {
    self->count(&NodeIoCounts::cam0, self->cam0_seq, message->header.seq);
  });
  m.cam1_subscriber.registerCallback([self](const sensor_msgs::ImageConstPtr& message) {
    self->count(&NodeIoCounts::cam1, self->cam1_seq, message->header.seq);
  });
  m.synchronizer = std::make_unique<message_filters::Synchronizer<ExactPolicy>>(
      ExactPolicy(static_cast<std::uint32_t>(options.sync_queue)), m.cam0_subscriber, m.cam1_subscriber);
  m.synchronizer->registerCallback(&Impl::onStereo, self);
  m.synchronizer->registerDropCallback(&Impl::onSyncDrop, self);

  if (!options.color_topic.empty()) {
    m.color_subscriber = nh.subscribe<sensor_msgs::Image>(
        resolved(options.color_topic), image_queue,
        [self](const sensor_msgs::ImageConstPtr& message) {
          self->count(&NodeIoCounts::color, self->color_seq, message->header.seq);
          if (self->color_callback) self->color_callback(bagImageOf(*message));
        },
        ::ros::VoidConstPtr(), hints);
  }
  const auto info_subscriber = [&](const std::string& topic, CameraId camera) {
    return nh.subscribe<sensor_msgs::CameraInfo>(
        topic, 2, [self, camera](const sensor_msgs::CameraInfoConstPtr& message) { self->onCameraInfo(camera, message); });
  };
  m.cam0_info_subscriber = info_subscriber(resolved(options.cam0_info_topic), CameraId::kCam0);
  m.cam1_info_subscriber = info_subscriber(resolved(options.cam1_info_topic), CameraId::kCam1);
  if (!options.color_topic.empty()) m.color_info_subscriber = info_subscriber(resolved(options.color_info_topic), CameraId::kColor);

  // The IMU on its own queue.
  const auto imu_queue = static_cast<std::uint32_t>(options.imu_queue);
  if (options.imu_input == ImuInput::kUnited) {
    m.imu_subscriber = m.imu_handle->subscribe(resolved(options.imu_topic), imu_queue, &Impl::onUnitedImu, self, hints);
  } else {
    m.accel_subscriber = m.imu_handle->subscribe(resolved(options.accel_topic), imu_queue, &Impl::onAccel, self, hints);
    m.gyro_subscriber = m.imu_handle->subscribe(resolved(options.gyro_topic), imu_queue, &Impl::onGyro, self, hints);
  }

  m.imu_spinner = std::make_unique<::ros::AsyncSpinner>(1, &m.imu_queue);
  m.image_spinner = std::make_unique<::ros::AsyncSpinner>(1);
  m.imu_spinner->start();
  m.image_spinner->start();
  m.started = true;
}

void NodeIo::stop() {
  Impl& m = *impl_;
  if (!m.started) return;
  // The spinners first: AsyncSpinner::stop waits for the callback running on its thread.
  if (m.image_spinner) m.image_spinner->stop();
  if (m.imu_spinner) m.imu_spinner->stop();
  m.synchronizer.reset();
  m.cam0_subscriber.unsubscribe();
  m.cam1_subscriber.unsubscribe();
  for (::ros::Subscriber* s : {&m.color_subscriber, &m.cam0_info_subscriber, &m.cam1_info_subscriber,
                               &m.color_info_subscriber, &m.imu_subscriber, &m.accel_subscriber, &m.gyro_subscriber}) {
    s->shutdown();
  }
  for (::ros::Publisher* p : {&m.odometry, &m.imu_rate_odometry, &m.target, &m.prediction, &m.trajectory, &m.corridor,
                              &m.map, &m.status, &m.tf_probe}) {
    p->shutdown();
  }
  m.tf.reset();
  m.tf_static.reset();
  m.imu_queue.clear();
  m.image_spinner.reset();
  m.imu_spinner.reset();
  m.imu_handle.reset();
  m.image_handle.reset();
  m.started = false;
}

void shutdownRos() {
  if (::ros::isInitialized()) ::ros::shutdown();
}

bool NodeIo::ok() const { return ::ros::ok(); }
void NodeIo::waitForShutdown() const { ::ros::waitForShutdown(); }
void NodeIo::requestShutdown() { ::ros::requestShutdown(); }
const NodeIoOptions& NodeIo::options() const { return impl_->options; }

NodeIoCounts NodeIo::counts() const {
  const std::lock_guard<std::mutex> lock(impl_->counts_mutex);
  return impl_->counts;
}

std::size_t NodeIo::subscriberCount(OutputTopic topic) const {
  impl_->requireStarted("subscriberCount");
  return impl_->publisher(topic).getNumSubscribers();
}

std::string NodeIo::resolvedName(OutputTopic topic) const {
  impl_->requireStarted("resolvedName");
  return impl_->publisher(topic).getTopic();
}

void NodeIo::publishOdometry(const OdometryMessage& odometry) {
  impl_->requireStarted("publishOdometry");
  impl_->odometry.publish(impl_->odometryMessageOf(odometry));
}

void NodeIo::publishImuRateOdometry(const OdometryMessage& odometry) {
  impl_->requireStarted("publishImuRateOdometry");
  impl_->imu_rate_odometry.publish(impl_->odometryMessageOf(odometry));
}

void NodeIo::publishTarget(const PoseWithCovarianceMessage& target) {
  impl_->requireStarted("publishTarget");
  geometry_msgs::PoseWithCovarianceStamped out;
  out.header.stamp = rosTimeOf(target.stamp_ns, "target");
  out.header.frame_id = impl_->options.world_frame;
  out.pose.pose = poseMessageOf(target.pose);
  std::copy(target.covariance.begin(), target.covariance.end(), out.pose.covariance.begin());
  impl_->target.publish(out);
}

void NodeIo::publishPrediction(std::int64_t stamp_ns, const std::vector<StampedPose>& poses) {
  impl_->requireStarted("publishPrediction");
  impl_->prediction.publish(impl_->pathOf(stamp_ns, poses));
}

void NodeIo::publishTrajectory(std::int64_t stamp_ns, const std::vector<StampedPose>& poses) {
  impl_->requireStarted("publishTrajectory");
  impl_->trajectory.publish(impl_->pathOf(stamp_ns, poses));
}

void NodeIo::publishCorridor(const MarkerSet& markers) {
  impl_->requireStarted("publishCorridor");
  impl_->corridor.publish(impl_->markersOf(markers));
}

void NodeIo::publishMap(const MarkerSet& markers) {
  impl_->requireStarted("publishMap");
  impl_->map.publish(impl_->markersOf(markers));
}

void NodeIo::publishTransforms(const std::vector<StampedTransform>& transforms) {
  impl_->requireStarted("publishTransforms");
  std::vector<geometry_msgs::TransformStamped> out;
  out.reserve(transforms.size());
  for (const StampedTransform& t : transforms) out.push_back(transformMessageOf(t));
  impl_->tf->sendTransform(out);
}

void NodeIo::publishStaticTransforms(const std::vector<StampedTransform>& transforms) {
  impl_->requireStarted("publishStaticTransforms");
  std::vector<geometry_msgs::TransformStamped> out;
  out.reserve(transforms.size());
  for (const StampedTransform& t : transforms) out.push_back(transformMessageOf(t));
  const std::lock_guard<std::mutex> lock(impl_->tf_static_mutex);  // the broadcaster keeps its set unguarded
  impl_->tf_static->sendTransform(out);
}

void NodeIo::publishStatus(std::int64_t stamp_ns, const std::vector<DiagnosticStatus>& statuses) {
  impl_->requireStarted("publishStatus");
  diagnostic_msgs::DiagnosticArray out;
  out.header.stamp = rosTimeOf(stamp_ns, "status");
  out.status.reserve(statuses.size());
  for (const DiagnosticStatus& in : statuses) {
    diagnostic_msgs::DiagnosticStatus status;
    status.name = in.name;
    status.level = static_cast<std::uint8_t>(in.level);
    status.message = in.message;
    status.hardware_id = in.hardware_id;
    for (const auto& [key, value] : in.values) {
      diagnostic_msgs::KeyValue kv;
      kv.key = key;
      kv.value = value;
      status.values.push_back(kv);
    }
    out.status.push_back(std::move(status));
  }
  impl_->status.publish(out);
}

// ---------------------------------------------------------------------------------------
// SensorPublisher

struct SensorPublisher::Impl {
  NodeIoOptions topics;
  std::unique_ptr<::ros::NodeHandle> handle;
  ::ros::Publisher cam0, cam1, color, imu, accel, gyro, cam0_info, cam1_info, color_info, clock;
  std::atomic<std::uint32_t> cam0_seq{0}, cam1_seq{0}, color_seq{0}, imu_seq{0}, accel_seq{0}, gyro_seq{0},
      cam0_info_seq{0}, cam1_info_seq{0}, color_info_seq{0};

  const std::string& cameraFrame(CameraId camera) const {
    return camera == CameraId::kCam0 ? topics.cam0_frame : camera == CameraId::kCam1 ? topics.cam1_frame : topics.tag_camera_frame;
  }

  sensor_msgs::ImuPtr imuMessage(std::int64_t t_ns, const std::string& frame_id, std::atomic<std::uint32_t>& seq) const {
    auto message = boost::make_shared<sensor_msgs::Imu>();
    message->header.seq = seq++;
    message->header.stamp = rosTimeOf(t_ns, "IMU");
    message->header.frame_id = frame_id;
    message->orientation_covariance[0] = -1.0;  // orientation unknown (REP 145)
    return message;
  }
};

SensorPublisher::SensorPublisher(int& argc, char** argv, const std::string& node_name, const NodeIoOptions& topics,
                                 bool publish_clock, bool sigint_handler)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!topics.isValid(&error)) throw std::invalid_argument(error);
  initRos(argc, argv, node_name, sigint_handler, /*require_master=*/true);
  Impl& m = *impl_;  // (holds no NodeHandle until here)
  m.topics = topics;
  m.handle = std::make_unique<::ros::NodeHandle>();
  ::ros::NodeHandle& nh = *m.handle;
  const auto image_queue = static_cast<std::uint32_t>(topics.image_queue);
  const auto imu_queue = static_cast<std::uint32_t>(topics.imu_queue);
  m.cam0 = nh.advertise<sensor_msgs::Image>(resolved(topics.cam0_topic), image_queue);
  m.cam1 = nh.advertise<sensor_msgs::Image>(resolved(topics.cam1_topic), image_queue);
  m.cam0_info = nh.advertise<sensor_msgs::CameraInfo>(resolved(topics.cam0_info_topic), 2, /*latch=*/true);
  m.cam1_info = nh.advertise<sensor_msgs::CameraInfo>(resolved(topics.cam1_info_topic), 2, /*latch=*/true);
  if (!topics.color_topic.empty()) {
    m.color = nh.advertise<sensor_msgs::Image>(resolved(topics.color_topic), image_queue);
    m.color_info = nh.advertise<sensor_msgs::CameraInfo>(resolved(topics.color_info_topic), 2, /*latch=*/true);
  }
  if (topics.imu_input == ImuInput::kUnited) {
    m.imu = nh.advertise<sensor_msgs::Imu>(resolved(topics.imu_topic), imu_queue);
  } else {
    m.accel = nh.advertise<sensor_msgs::Imu>(resolved(topics.accel_topic), imu_queue);
    m.gyro = nh.advertise<sensor_msgs::Imu>(resolved(topics.gyro_topic), imu_queue);
  }
  if (publish_clock) m.clock = nh.advertise<rosgraph_msgs::Clock>("/clock", imu_queue);
}

SensorPublisher::~SensorPublisher() {
  Impl& m = *impl_;
  for (::ros::Publisher* p : {&m.cam0, &m.cam1, &m.color, &m.imu, &m.accel, &m.gyro, &m.cam0_info, &m.cam1_info,
                              &m.color_info, &m.clock}) {
    p->shutdown();
  }
}

void SensorPublisher::publishImage(CameraId camera, const BagImage& image) {
  Impl& m = *impl_;
  ::ros::Publisher& publisher = camera == CameraId::kCam0 ? m.cam0 : camera == CameraId::kCam1 ? m.cam1 : m.color;
  std::atomic<std::uint32_t>& seq = camera == CameraId::kCam0 ? m.cam0_seq : camera == CameraId::kCam1 ? m.cam1_seq : m.color_seq;
  if (!publisher) throw std::logic_error("SensorPublisher::publishImage: no colour topic (NodeIoOptions::color_topic is empty)");
  if (image.compressed) throw std::invalid_argument("SensorPublisher::publishImage: compressed images are not published");
  auto message = boost::make_shared<sensor_msgs::Image>();
  message->header.seq = seq++;
  message->header.stamp = rosTimeOf(image.stamp_ns, "image");
  message->header.frame_id = image.frame_id.empty() ? m.cameraFrame(camera) : image.frame_id;
  message->encoding = image.encoding;
  message->width = image.width;
  message->height = image.height;
  message->step = image.step;
  message->is_bigendian = image.big_endian ? 1 : 0;
  message->data = image.data;
  publisher.publish(message);
}

void SensorPublisher::publishStereo(const BagImage& cam0, const BagImage& cam1) {
  if (cam0.stamp_ns != cam1.stamp_ns) {
    throw std::invalid_argument("SensorPublisher::publishStereo: the images' stamps differ (" +
                                std::to_string(cam0.stamp_ns) + " and " + std::to_string(cam1.stamp_ns) + " ns)");
  }
  publishImage(CameraId::kCam0, cam0);
  publishImage(CameraId::kCam1, cam1);
}

void SensorPublisher::publishImu(const common::ImuSample& reading, const std::string& frame_id) {
  Impl& m = *impl_;
  if (m.topics.imu_input == ImuInput::kSeparate) {
    publishAccel(reading.t_ns, reading.accel_imu, frame_id);
    publishGyro(reading.t_ns, reading.gyro_imu, frame_id);
    return;
  }
  sensor_msgs::ImuPtr message = m.imuMessage(reading.t_ns, frame_id, m.imu_seq);
  message->linear_acceleration.x = reading.accel_imu.x();
  message->linear_acceleration.y = reading.accel_imu.y();
  message->linear_acceleration.z = reading.accel_imu.z();
  message->angular_velocity.x = reading.gyro_imu.x();
  message->angular_velocity.y = reading.gyro_imu.y();
  message->angular_velocity.z = reading.gyro_imu.z();
  m.imu.publish(message);
}

void SensorPublisher::publishAccel(std::int64_t t_ns, const Eigen::Vector3d& accel, const std::string& frame_id) {
  Impl& m = *impl_;
  if (!m.accel) throw std::logic_error("SensorPublisher::publishAccel: the IMU input is united");
  sensor_msgs::ImuPtr message = m.imuMessage(t_ns, frame_id, m.accel_seq);
  message->linear_acceleration.x = accel.x();
  message->linear_acceleration.y = accel.y();
  message->linear_acceleration.z = accel.z();
  message->angular_velocity_covariance[0] = -1.0;  // this message has no angular velocity
  m.accel.publish(message);
}

void SensorPublisher::publishGyro(std::int64_t t_ns, const Eigen::Vector3d& gyro, const std::string& frame_id) {
  Impl& m = *impl_;
  if (!m.gyro) throw std::logic_error("SensorPublisher::publishGyro: the IMU input is united");
  sensor_msgs::ImuPtr message = m.imuMessage(t_ns, frame_id, m.gyro_seq);
  message->angular_velocity.x = gyro.x();
  message->angular_velocity.y = gyro.y();
  message->angular_velocity.z = gyro.z();
  message->linear_acceleration_covariance[0] = -1.0;  // this message has no linear acceleration
  m.gyro.publish(message);
}

void SensorPublisher::publishCameraInfo(CameraId camera, const CameraInfo& info) {
  Impl& m = *impl_;
  ::ros::Publisher& publisher = camera == CameraId::kCam0 ? m.cam0_info : camera == CameraId::kCam1 ? m.cam1_info : m.color_info;
  std::atomic<std::uint32_t>& seq =
      camera == CameraId::kCam0 ? m.cam0_info_seq : camera == CameraId::kCam1 ? m.cam1_info_seq : m.color_info_seq;
  if (!publisher) throw std::logic_error("SensorPublisher::publishCameraInfo: no colour topic");
  auto message = boost::make_shared<sensor_msgs::CameraInfo>();
  message->header.seq = seq++;
  message->header.stamp = rosTimeOf(info.stamp_ns, "camera info");
  message->header.frame_id = info.frame_id.empty() ? m.cameraFrame(camera) : info.frame_id;
  message->width = info.width;
  message->height = info.height;
  message->distortion_model = info.distortion_model;
  message->D = info.d;
  std::copy(info.k.begin(), info.k.end(), message->K.begin());
  std::copy(info.r.begin(), info.r.end(), message->R.begin());
  std::copy(info.p.begin(), info.p.end(), message->P.begin());
  publisher.publish(message);
}

void SensorPublisher::publishClock(std::int64_t t_ns) {
  Impl& m = *impl_;
  if (!m.clock) throw std::logic_error("SensorPublisher::publishClock: constructed without publish_clock");
  rosgraph_msgs::Clock message;
  message.clock = rosTimeOf(t_ns, "clock");
  m.clock.publish(message);
}

bool SensorPublisher::waitForSubscribers(double timeout_s) const {
  const Impl& m = *impl_;
  const ::ros::WallTime end = ::ros::WallTime::now() + ::ros::WallDuration(timeout_s);
  for (;;) {
    bool all = true;
    for (const ::ros::Publisher* p : {&m.cam0, &m.cam1, &m.imu, &m.accel, &m.gyro}) {
      if (*p && p->getNumSubscribers() == 0) all = false;
    }
    if (all) return true;
    if (::ros::WallTime::now() >= end || !::ros::ok()) return false;
    ::ros::WallDuration(0.01).sleep();
  }
}

}  // namespace quadtrack::ros
