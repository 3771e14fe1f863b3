// Built as C++17: the only translation unit that includes ROS headers (see rosbag_io.hpp).
#include "ros/rosbag_io.hpp"

#include <deque>
#include <map>
#include <utility>

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include "common/input_error.hpp"
#include "ros/message_fields.hpp"

namespace quadtrack::ros {
namespace {

std::int64_t nanosecondsOf(const ::ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }

// ROS times are unsigned seconds and nanoseconds, and rosbag refuses a record at time 0.
::ros::Time rosTimeOf(std::int64_t t_ns, const std::string& path, const std::string& topic) {
  if (t_ns <= 0) {
    throw common::InputError(path + ": " + topic + ": a bag's stamps must be after 0 s, got " + std::to_string(t_ns) +
                             " ns");
  }
  ::ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(t_ns));
  return t;
}

std_msgs::Header headerOf(std::int64_t stamp_ns, const std::string& frame_id, const std::string& path,
                          const std::string& topic) {
  std_msgs::Header header;
  header.stamp = rosTimeOf(stamp_ns, path, topic);
  header.frame_id = frame_id;
  return header;
}

}  // namespace

struct BagReader::Impl {
  rosbag::Bag bag;
  // The messages handed out, by BagMessage::index (a deque: instances are not assignable).
  std::deque<rosbag::MessageInstance> instances;

  // The message `message` as T; throws when it is another type or does not deserialise.
  template <typename T>
  boost::shared_ptr<T> instantiate(const std::string& path, const BagMessage& message) const {
    if (message.index >= instances.size()) throw common::InputError(path + ": no such message");
    const rosbag::MessageInstance& instance = instances[message.index];
    try {
      boost::shared_ptr<T> value = instance.instantiate<T>();
      if (value) return value;
    } catch (const std::exception& error) {
      throw common::InputError(path + ": " + message.topic + " at " + std::to_string(message.record_time_ns) +
                               " ns: the message does not decode (" + error.what() + ")");
    }
    throw common::InputError(path + ": " + message.topic + ": expected " +
                             ::ros::message_traits::DataType<T>::value() + ", the bag has " + instance.getDataType());
  }
};

BagReader::BagReader(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& error) {
    throw common::InputError(path + ": not a readable ROS 1 bag (" + error.what() + ")");
  }
}

BagReader::~BagReader() = default;

std::vector<BagTopic> BagReader::topics() const {
  std::map<std::string, BagTopic> by_name;
  try {
    rosbag::View view(impl_->bag);
    for (const rosbag::ConnectionInfo* connection : view.getConnections()) {
      BagTopic& topic = by_name[connection->topic];
      topic.name = connection->topic;
      topic.datatype = connection->datatype;
    }
    for (auto& [name, topic] : by_name) topic.messages = rosbag::View(impl_->bag, rosbag::TopicQuery(name)).size();
  } catch (const std::exception& error) {
    throw common::InputError(path_ + ": the bag's index does not read (" + error.what() + ")");
  }
  std::vector<BagTopic> topics;
  for (auto& [name, topic] : by_name) topics.push_back(std::move(topic));
  return topics;
}

std::vector<BagMessage> BagReader::messages(const std::vector<std::string>& topics) {
  std::vector<BagMessage> messages;
  try {
    rosbag::View view(impl_->bag, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& instance : view) {
      messages.push_back({instance.getTopic(), instance.getDataType(), nanosecondsOf(instance.getTime()),
                          impl_->instances.size()});
      impl_->instances.push_back(instance);
    }
  } catch (const std::exception& error) {
    throw common::InputError(path_ + ": the bag's messages do not read (" + error.what() + ")");
  }
  return messages;
}

BagImage BagReader::readImage(const BagMessage& message) const {
  BagImage image;
  if (message.datatype == "sensor_msgs/CompressedImage") {
    const auto compressed = impl_->instantiate<sensor_msgs::CompressedImage>(path_, message);
    image.stamp_ns = nanosecondsOf(compressed->header.stamp);
    image.frame_id = compressed->header.frame_id;
    image.compressed = true;
    image.encoding = compressed->format;
    image.data = compressed->data;
    return image;
  }
  const auto raw = impl_->instantiate<sensor_msgs::Image>(path_, message);
  image.stamp_ns = nanosecondsOf(raw->header.stamp);
  image.frame_id = raw->header.frame_id;
  image.encoding = raw->encoding;
  image.width = raw->width;
  image.height = raw->height;
  image.step = raw->step;
  image.big_endian = raw->is_bigendian != 0;
  image.data = raw->data;
  return image;
}

BagImu BagReader::readImu(const BagMessage& message) const {
  const auto imu = impl_->instantiate<sensor_msgs::Imu>(path_, message);
  BagImu reading;
  reading.stamp_ns = nanosecondsOf(imu->header.stamp);
  reading.frame_id = imu->header.frame_id;
  reading.angular_velocity = xyzOf(imu->angular_velocity);
  reading.linear_acceleration = xyzOf(imu->linear_acceleration);
  return reading;
}

namespace {

// The header's stamp and frame, which every pose message carries.
template <typename Header>
void assignHeader(BagPose& pose, const Header& header) {
  pose.stamp_ns = nanosecondsOf(header.stamp);
  pose.frame_id = header.frame_id;
}

// A geometry_msgs/Pose's position and orientation.
template <typename Pose>
void assignPose(BagPose& pose, const Pose& in) {
  pose.position = xyzOf(in.position);
  pose.orientation_xyzw = xyzwOf(in.orientation);
}

}  // namespace

BagPose BagReader::readPose(const BagMessage& message) const {
  BagPose pose;
  if (message.datatype == "geometry_msgs/TransformStamped") {
    const auto transform = impl_->instantiate<geometry_msgs::TransformStamped>(path_, message);
    assignHeader(pose, transform->header);
    pose.child_frame_id = transform->child_frame_id;
    pose.position = xyzOf(transform->transform.translation);
    pose.orientation_xyzw = xyzwOf(transform->transform.rotation);
  } else if (message.datatype == "geometry_msgs/PoseStamped") {
    const auto stamped = impl_->instantiate<geometry_msgs::PoseStamped>(path_, message);
    assignHeader(pose, stamped->header);
    assignPose(pose, stamped->pose);
  } else if (message.datatype == "geometry_msgs/PoseWithCovarianceStamped") {
    const auto stamped = impl_->instantiate<geometry_msgs::PoseWithCovarianceStamped>(path_, message);
    assignHeader(pose, stamped->header);
    assignPose(pose, stamped->pose.pose);
  } else if (message.datatype == "geometry_msgs/PointStamped") {
    const auto point = impl_->instantiate<geometry_msgs::PointStamped>(path_, message);
    assignHeader(pose, point->header);
    pose.position = xyzOf(point->point);
    pose.has_orientation = false;
  } else if (message.datatype == "nav_msgs/Odometry") {
    const auto odometry = impl_->instantiate<nav_msgs::Odometry>(path_, message);
    assignHeader(pose, odometry->header);
    pose.child_frame_id = odometry->child_frame_id;
    assignPose(pose, odometry->pose.pose);
  } else {
    throw common::InputError(path_ + ": " + message.topic + ": expected geometry_msgs/TransformStamped, PoseStamped, "
                             "PoseWithCovarianceStamped, PointStamped or nav_msgs/Odometry, the bag has " +
                             message.datatype);
  }
  return pose;
}

struct BagWriter::Impl {
  rosbag::Bag bag;
  bool open = false;
  // Each topic's header.seq counts 0, 1, ... as a live publisher's does, so that a subscriber
  // to the bag played back can find the messages it lost as gaps.
  std::map<std::string, std::uint32_t> next_seq;

  std::uint32_t sequence(const std::string& topic) { return next_seq[topic]++; }

  template <typename T>
  void write(const std::string& path, const std::string& topic, const ::ros::Time& t, const T& message) {
    if (!open) throw common::InputError(path + ": the bag is closed");
    try {
      bag.write(topic, t, message);
    } catch (const std::exception& error) {
      throw common::InputError(path + ": " + topic + ": cannot write (" + error.what() + ")");
    }
  }
};

BagWriter::BagWriter(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
  } catch (const std::exception& error) {
    throw common::InputError(path + ": cannot create the bag (" + error.what() + ")");
  }
  impl_->open = true;
  impl_->bag.setCompression(rosbag::compression::Uncompressed);
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor cannot report; close() explicitly to see the error.
  }
}

void BagWriter::close() {
  if (!impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& error) {
    throw common::InputError(path_ + ": cannot finish the bag (" + error.what() + ")");
  }
}

void BagWriter::writeImage(const std::string& topic, const BagImage& image) {
  sensor_msgs::Image message;
  message.header = headerOf(image.stamp_ns, image.frame_id, path_, topic);
  message.header.seq = impl_->sequence(topic);
  message.height = image.height;
  message.width = image.width;
  message.encoding = image.encoding;
  message.is_bigendian = image.big_endian ? 1 : 0;
  message.step = image.step;
  message.data = image.data;
  impl_->write(path_, topic, message.header.stamp, message);
}

void BagWriter::writeImu(const std::string& topic, const BagImu& imu) {
  sensor_msgs::Imu message;
  message.header = headerOf(imu.stamp_ns, imu.frame_id, path_, topic);
  message.header.seq = impl_->sequence(topic);
  message.orientation_covariance[0] = -1.0;  // REP 145: no orientation estimate
  assignXyz(message.angular_velocity, imu.angular_velocity);
  assignXyz(message.linear_acceleration, imu.linear_acceleration);
  impl_->write(path_, topic, message.header.stamp, message);
}

void BagWriter::writeTransform(const std::string& topic, const BagPose& pose) {
  geometry_msgs::TransformStamped message;
  message.header = headerOf(pose.stamp_ns, pose.frame_id, path_, topic);
  message.header.seq = impl_->sequence(topic);
  message.child_frame_id = pose.child_frame_id;
  assignXyz(message.transform.translation, pose.position);
  assignXyzw(message.transform.rotation, pose.orientation_xyzw);
  impl_->write(path_, topic, message.header.stamp, message);
}

void BagWriter::writePose(const std::string& topic, const BagPose& pose) {
  geometry_msgs::PoseStamped message;
  message.header = headerOf(pose.stamp_ns, pose.frame_id, path_, topic);
  message.header.seq = impl_->sequence(topic);
  assignXyz(message.pose.position, pose.position);
  assignXyzw(message.pose.orientation, pose.orientation_xyzw);
  impl_->write(path_, topic, message.header.stamp, message);
}

void BagWriter::writeOdometry(const std::string& topic, const BagOdometry& odometry) {
  nav_msgs::Odometry message;
  message.header = headerOf(odometry.pose.stamp_ns, odometry.pose.frame_id, path_, topic);
  message.header.seq = impl_->sequence(topic);
  message.child_frame_id = odometry.pose.child_frame_id;
  assignXyz(message.pose.pose.position, odometry.pose.position);
  assignXyzw(message.pose.pose.orientation, odometry.pose.orientation_xyzw);
  assignXyz(message.twist.twist.linear, odometry.linear_velocity);
  assignXyz(message.twist.twist.angular, odometry.angular_velocity);
  impl_->write(path_, topic, message.header.stamp, message);
}

}  // namespace quadtrack::ros
