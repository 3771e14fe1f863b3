#include "ros/bag_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/input_error.hpp"
#include "vio/kalibr_calibration.hpp"

namespace quadtrack::ros {
namespace {

// The image messages of one camera, decoded when the VIO asks for them.
class BagImageSource final : public vio::ImageSource {
 public:
  BagImageSource(std::shared_ptr<BagReader> reader, std::vector<std::vector<BagMessage>> messages)
      : reader_(std::move(reader)), messages_(std::move(messages)) {}

  common::GrayImage load(std::size_t camera, std::size_t index) const override {
    const BagMessage& message = messages_.at(camera).at(index);
    return grayImageOf(reader_->readImage(message),
                       fmt::format("{}: {} at {} ns", reader_->path(), message.topic, message.record_time_ns));
  }

 private:
  std::shared_ptr<BagReader> reader_;
  std::vector<std::vector<BagMessage>> messages_;
};

const BagTopic& requireTopic(const std::vector<BagTopic>& topics, const std::string& name,
                             const std::vector<std::string>& datatypes, const std::string& bag_path,
                             const std::string& role) {
  const auto found = std::find_if(topics.begin(), topics.end(), [&](const BagTopic& t) { return t.name == name; });
  if (found == topics.end()) {
    std::string present;
    for (const BagTopic& topic : topics) present += (present.empty() ? "" : ", ") + topic.name + " (" + topic.datatype + ")";
    throw common::InputError(fmt::format("{}: no topic {} for the {} (the bag has {}; name it with --topics)", bag_path,
                                         name, role, present.empty() ? "no topics" : present));
  }
  if (std::find(datatypes.begin(), datatypes.end(), found->datatype) == datatypes.end()) {
    throw common::InputError(fmt::format("{}: topic {} ({}) is a {}, expected {}", bag_path, name, role,
                                         found->datatype, fmt::join(datatypes, " or ")));
  }
  return *found;
}

// An 8-bit single-channel matrix as a GrayImage (rows may be padded in the matrix).
common::GrayImage grayImageOfMat(const cv::Mat& grey_mat) {
  common::GrayImage grey(grey_mat.cols, grey_mat.rows);
  for (int r = 0; r < grey_mat.rows; ++r) {
    std::copy_n(grey_mat.ptr<std::uint8_t>(r), grey_mat.cols, grey.data() + static_cast<std::size_t>(r) * grey_mat.cols);
  }
  return grey;
}

const std::vector<std::string> kImageTypes = {"sensor_msgs/Image", "sensor_msgs/CompressedImage"};
const std::vector<std::string> kPoseTypes = {"geometry_msgs/TransformStamped", "geometry_msgs/PoseStamped",
                                             "geometry_msgs/PoseWithCovarianceStamped", "geometry_msgs/PointStamped",
                                             "nav_msgs/Odometry"};

// The time-ordered stream of one topic's messages, by header stamp; a stamp that does not
// follow the previous one is dropped and counted.
using StampedMessage = std::pair<std::int64_t, BagMessage>;

template <typename Stamp>
std::vector<StampedMessage> orderedByStamp(const std::vector<BagMessage>& messages, const std::string& topic,
                                           Stamp stampOf, std::size_t* dropped) {
  std::vector<std::pair<std::int64_t, BagMessage>> stamped;
  for (const BagMessage& message : messages) {
    if (message.topic == topic) stamped.emplace_back(stampOf(message), message);
  }
  std::stable_sort(stamped.begin(), stamped.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<StampedMessage> ordered;
  for (StampedMessage& message : stamped) {
    if (!ordered.empty() && message.first <= ordered.back().first) {
      ++*dropped;
      continue;
    }
    ordered.push_back(std::move(message));
  }
  return ordered;
}

// A pose or reading that is not finite, or a quaternion far from unit length, is bad input:
// no NaN leaves the reader.
void requireFinitePose(const BagPose& pose, const std::string& where) {
  const auto& p = pose.position;
  const auto& q = pose.orientation_xyzw;
  const double q_norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(q_norm);
  if (!finite || (pose.has_orientation && std::abs(q_norm - 1.0) > 0.1)) {
    throw common::InputError(fmt::format("{} at {} ns: expected a finite position and a unit quaternion (|q| = {})", where,
                                         pose.stamp_ns, q_norm));
  }
}

vio::GroundTruthState groundTruthOf(const BagPose& pose) {
  vio::GroundTruthState state;
  state.t_ns = pose.stamp_ns;
  state.p_world_body = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  const auto& q = pose.orientation_xyzw;
  state.q_world_body = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();  // as the ASL reader
  return state;
}

}  // namespace

BagImage bagImageOf(std::int64_t t_ns, const std::string& frame_id, const common::GrayImage& image) {
  BagImage message;
  message.stamp_ns = t_ns;
  message.frame_id = frame_id;
  message.encoding = "mono8";
  message.width = static_cast<std::uint32_t>(image.width);
  message.height = static_cast<std::uint32_t>(image.height);
  message.step = static_cast<std::uint32_t>(image.width);
  message.data = image.pixels;
  return message;
}

BagTopics BagTopics::parse(const std::string& text, BagTopics defaults) {
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string entry = text.substr(begin, end - begin);
    begin = end + 1;
    if (entry.empty()) continue;
    const std::size_t equals = entry.find('=');
    if (equals == std::string::npos || equals + 1 == entry.size()) {
      throw common::InputError(fmt::format("--topics: '{}': expected KEY=TOPIC (keys cam0, cam1, imu, gt)", entry));
    }
    const std::string key = entry.substr(0, equals);
    const std::string topic = entry.substr(equals + 1);
    if (key == "cam0") {
      defaults.cam0 = topic;
    } else if (key == "cam1") {
      defaults.cam1 = topic;
    } else if (key == "imu") {
      defaults.imu = topic;
    } else if (key == "gt") {
      defaults.ground_truth = topic;
      defaults.ground_truth_named = true;
    } else {
      throw common::InputError(fmt::format("--topics: unknown key '{}' (expected cam0, cam1, imu or gt)", key));
    }
  }
  return defaults;
}

BagTopics eurocTopics() { return BagTopics{}; }

BagTopics d435iTopics() {
  BagTopics topics;
  topics.cam0 = "/camera/infra1/image_rect_raw";
  topics.cam1 = "/camera/infra2/image_rect_raw";
  topics.imu = "/camera/imu";
  return topics;
}

common::GrayImage grayImageOf(const BagImage& image, const std::string& where) {
  if (image.compressed) {
    const cv::Mat encoded(1, static_cast<int>(image.data.size()), CV_8UC1, const_cast<std::uint8_t*>(image.data.data()));
    cv::Mat decoded;
    try {
      if (!image.data.empty()) decoded = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      decoded.release();  // reported below as any undecodable image
    }
    if (decoded.empty()) throw common::InputError(where + ": the compressed image (" + image.encoding + ") does not decode");
    return grayImageOfMat(decoded);
  }
  struct Layout {
    int cv_type;
    std::size_t bytes_per_pixel;
  };
  static const std::map<std::string, Layout> kLayouts = {
      {"mono8", {CV_8UC1, 1}}, {"8UC1", {CV_8UC1, 1}}, {"mono16", {CV_16UC1, 2}}, {"16UC1", {CV_16UC1, 2}},
      {"bgr8", {CV_8UC3, 3}},  {"rgb8", {CV_8UC3, 3}}, {"bgra8", {CV_8UC4, 4}},   {"rgba8", {CV_8UC4, 4}}};
  const auto layout = kLayouts.find(image.encoding);
  if (layout == kLayouts.end()) {
    throw common::InputError(where + ": image encoding '" + image.encoding +
                             "' is not supported (mono8, mono16, bgr8, rgb8, bgra8, rgba8, or a CompressedImage)");
  }
  // OpenCV takes int sizes and a step that is a whole number of channel values.
  constexpr std::uint32_t kMaxSide = 16384;
  const std::size_t channel_bytes = layout->second.cv_type == CV_16UC1 ? 2 : 1;
  if (image.width > kMaxSide || image.height > kMaxSide || image.step % channel_bytes != 0) {
    throw common::InputError(fmt::format("{}: a {}x{} {} image with step {}: expected sides up to {} px and a step "
                                         "of whole {}-byte values",
                                         where, image.width, image.height, image.encoding, image.step, kMaxSide,
                                         channel_bytes));
  }
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * layout->second.bytes_per_pixel;
  if (image.width == 0 || image.height == 0 || image.step < row_bytes ||
      image.data.size() < static_cast<std::size_t>(image.step) * image.height) {
    throw common::InputError(fmt::format("{}: a {}x{} {} image needs step >= {} and {} bytes, has step {} and {} bytes",
                                         where, image.width, image.height, image.encoding, row_bytes,
                                         static_cast<std::size_t>(image.step) * image.height, image.step,
                                         image.data.size()));
  }
  cv::Mat source(static_cast<int>(image.height), static_cast<int>(image.width), layout->second.cv_type,
                 const_cast<std::uint8_t*>(image.data.data()), image.step);
  cv::Mat grey_mat;
  if (layout->second.cv_type == CV_16UC1) {
    cv::Mat native = source;
    if (image.big_endian) {
      native = source.clone();
      for (int r = 0; r < native.rows; ++r) {
        auto* row = native.ptr<std::uint16_t>(r);
        for (int c = 0; c < native.cols; ++c) row[c] = static_cast<std::uint16_t>((row[c] >> 8) | (row[c] << 8));
      }
    }
    native.convertTo(grey_mat, CV_8UC1, 1.0 / 256.0);
  } else if (layout->second.cv_type == CV_8UC3) {
    cv::cvtColor(source, grey_mat, image.encoding == "rgb8" ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
  } else if (layout->second.cv_type == CV_8UC4) {
    cv::cvtColor(source, grey_mat, image.encoding == "rgba8" ? cv::COLOR_RGBA2GRAY : cv::COLOR_BGRA2GRAY);
  } else {
    grey_mat = source;
  }
  return grayImageOfMat(grey_mat);
}

BagGroundTruth readBagGroundTruth(BagReader& reader, const std::string& topic) {
  requireTopic(reader.topics(), topic, kPoseTypes, reader.path(), "ground truth");
  std::vector<BagPose> poses;
  for (const BagMessage& message : reader.messages({topic})) {
    poses.push_back(reader.readPose(message));
    requireFinitePose(poses.back(), reader.path() + ": " + topic);
  }
  std::stable_sort(poses.begin(), poses.end(), [](const BagPose& a, const BagPose& b) { return a.stamp_ns < b.stamp_ns; });
  BagGroundTruth truth;
  for (const BagPose& pose : poses) {
    if (!truth.states.empty() && pose.stamp_ns <= truth.states.back().t_ns) {
      ++truth.out_of_order;
      continue;
    }
    truth.has_orientation = truth.has_orientation && pose.has_orientation;
    truth.states.push_back(groundTruthOf(pose));
  }
  return truth;
}

BagDataset readBagDataset(const std::string& bag_path, const std::vector<vio::EurocCamera>& cameras,
                          const vio::EurocImu& imu, const BagTopics& topics) {
  if (cameras.size() != 2) throw common::InputError(bag_path + ": a stereo dataset needs two cameras' calibration");
  auto reader = std::make_shared<BagReader>(bag_path);
  BagDataset result;
  result.topics = reader->topics();
  requireTopic(result.topics, topics.cam0, kImageTypes, bag_path, "left camera (cam0)");
  requireTopic(result.topics, topics.cam1, kImageTypes, bag_path, "right camera (cam1)");
  requireTopic(result.topics, topics.imu, {"sensor_msgs/Imu"}, bag_path, "IMU");
  const std::vector<BagMessage> messages = reader->messages({topics.cam0, topics.cam1, topics.imu});

  vio::EurocDataset& dataset = result.dataset;
  dataset.folder = bag_path;
  dataset.cameras = cameras;
  dataset.imu = imu;
  std::vector<std::vector<BagMessage>> image_messages;
  const std::string camera_topics[2] = {topics.cam0, topics.cam1};
  for (std::size_t c = 0; c < 2; ++c) {
    // Each image is decoded once here for its header's stamp (a bag indexes record times only).
    const std::vector<StampedMessage> ordered = orderedByStamp(
        messages, camera_topics[c], [&](const BagMessage& m) { return reader->readImage(m).stamp_ns; },
        &result.out_of_order[c]);
    std::vector<vio::EurocImage>& images = dataset.images.emplace_back();
    std::vector<BagMessage>& camera_messages = image_messages.emplace_back();
    for (const auto& [stamp_ns, message] : ordered) {
      images.push_back({stamp_ns, bag_path});
      camera_messages.push_back(message);
    }
    dataset.missing_images.push_back(0);
  }
  const std::vector<StampedMessage> imu_messages = orderedByStamp(
      messages, topics.imu, [&](const BagMessage& m) { return reader->readImu(m).stamp_ns; }, &result.out_of_order[2]);
  for (const auto& [stamp_ns, message] : imu_messages) {
    const BagImu reading = reader->readImu(message);
    const auto finite = [](const std::array<double, 3>& v) { return std::isfinite(v[0] + v[1] + v[2]); };
    if (!finite(reading.angular_velocity) || !finite(reading.linear_acceleration)) {
      throw common::InputError(fmt::format("{}: {} at {} ns: the IMU reading is not finite", bag_path, topics.imu, stamp_ns));
    }
    common::ImuSample sample;
    sample.t_ns = reading.stamp_ns;
    sample.gyro_imu = Eigen::Vector3d(reading.angular_velocity[0], reading.angular_velocity[1], reading.angular_velocity[2]);
    sample.accel_imu = Eigen::Vector3d(reading.linear_acceleration[0], reading.linear_acceleration[1],
                                       reading.linear_acceleration[2]);
    dataset.imu_samples.push_back(sample);
  }
  const bool has_ground_truth = std::any_of(result.topics.begin(), result.topics.end(),
                                           [&](const BagTopic& topic) { return topic.name == topics.ground_truth; });
  if (!topics.ground_truth.empty() && (has_ground_truth || topics.ground_truth_named)) {
    BagGroundTruth truth = readBagGroundTruth(*reader, topics.ground_truth);
    dataset.ground_truth = std::move(truth.states);
    result.out_of_order[3] = truth.out_of_order;
    result.ground_truth_has_orientation = truth.has_orientation;
  }
  dataset.image_source = std::make_shared<BagImageSource>(reader, std::move(image_messages));
  return result;
}

BagDatasetWriter::BagDatasetWriter(const std::string& bag_path, const BagTopics& topics,
                                   std::vector<std::string> camera_frames, std::string imu_frame,
                                   std::string world_frame, std::string body_frame)
    : writer_(bag_path),
      topics_(topics),
      camera_frames_(std::move(camera_frames)),
      imu_frame_(std::move(imu_frame)),
      world_frame_(std::move(world_frame)),
      body_frame_(std::move(body_frame)),
      images_written_(camera_frames_.size(), 0) {
  if (camera_frames_.size() > 2) throw common::InputError(bag_path + ": the bag's topics name two cameras");
}

void BagDatasetWriter::addImage(std::size_t camera, std::int64_t t_ns, const common::GrayImage& image) {
  const std::string& topic = camera == 0 ? topics_.cam0 : topics_.cam1;
  writer_.writeImage(topic, bagImageOf(t_ns, camera_frames_.at(camera), image));
  ++images_written_.at(camera);
}

void BagDatasetWriter::addImu(const common::ImuSample& sample) {
  BagImu reading;
  reading.stamp_ns = sample.t_ns;
  reading.frame_id = imu_frame_;
  reading.angular_velocity = {sample.gyro_imu.x(), sample.gyro_imu.y(), sample.gyro_imu.z()};
  reading.linear_acceleration = {sample.accel_imu.x(), sample.accel_imu.y(), sample.accel_imu.z()};
  writer_.writeImu(topics_.imu, reading);
}

void BagDatasetWriter::addGroundTruth(const vio::GroundTruthState& state) {
  if (topics_.ground_truth.empty()) return;
  BagPose pose;
  pose.stamp_ns = state.t_ns;
  pose.frame_id = world_frame_;
  pose.child_frame_id = body_frame_;
  pose.position = {state.p_world_body.x(), state.p_world_body.y(), state.p_world_body.z()};
  const Eigen::Quaterniond& q = state.q_world_body;
  pose.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  writer_.writeTransform(topics_.ground_truth, pose);
}

std::size_t BagDatasetWriter::imagesWritten(std::size_t camera) const { return images_written_.at(camera); }

KalibrFileNames kalibrFileNamesFor(const std::string& bag_path) {
  const std::filesystem::path path(bag_path);
  const std::string stem = path.stem().string();
  return {(path.parent_path() / ("camchain-imucam-" + stem + ".yaml")).string(),
          (path.parent_path() / ("imu-" + stem + ".yaml")).string()};
}

vio::GroundTruthState imuFrameGroundTruth(const vio::GroundTruthState& body, const Eigen::Isometry3d& T_body_imu) {
  vio::GroundTruthState imu = body;
  imu.p_world_body = body.p_world_body + body.q_world_body * T_body_imu.translation();
  imu.q_world_body = (body.q_world_body * Eigen::Quaterniond(T_body_imu.linear())).normalized();
  imu.v_world = Eigen::Vector3d::Zero();
  return imu;
}

KalibrFileNames writeKalibrFilesFor(const std::string& bag_path, const std::vector<vio::EurocCamera>& cameras,
                                    const vio::EurocImu& imu, const BagTopics& topics,
                                    const std::vector<vio::KalibrCamera>& more_cameras) {
  const KalibrFileNames names = kalibrFileNamesFor(bag_path);
  vio::KalibrCameraChain chain;
  const std::string camera_topics[2] = {topics.cam0, topics.cam1};
  for (std::size_t c = 0; c < cameras.size() && c < 2; ++c) chain.cameras.push_back({cameras[c], camera_topics[c]});
  for (vio::KalibrCamera camera : more_cameras) {
    camera.camera.name = "cam" + std::to_string(chain.cameras.size());
    chain.cameras.push_back(std::move(camera));
  }
  vio::writeKalibrCameraChain(names.camchain, chain, imu.T_body_imu);
  // Kalibr's body frame is the IMU's: its mounting went into the cameras' T_cam_imu.
  vio::KalibrImu kalibr_imu{imu, topics.imu};
  kalibr_imu.imu.T_body_imu = Eigen::Isometry3d::Identity();
  vio::writeKalibrImu(names.imu, kalibr_imu);
  return names;
}

}  // namespace quadtrack::ros
