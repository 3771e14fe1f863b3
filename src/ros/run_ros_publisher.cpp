#include "ros/run_ros_publisher.hpp"

#include <thread>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::ros {
namespace {

// ROS reads a time of 0 as unset: the published clock is the sensors' plus 1 s (as a run's bag).
constexpr std::int64_t kRosEpochNs = 1'000'000'000;

// The camera_info of a calibrated camera: plumb_bob (radial-tangential) or equidistant (Kalibr's
// name, as image_pipeline reads it), R = I, P = [K | (tx, 0, 0)].
CameraInfo cameraInfoOfCamera(const vio::EurocCamera& camera, const std::string& frame_id, double projection_tx) {
  const common::PinholeCamera& k = camera.intrinsics;
  PinholeIntrinsics intrinsics;
  intrinsics.width = static_cast<std::uint32_t>(camera.width);
  intrinsics.height = static_cast<std::uint32_t>(camera.height);
  intrinsics.fx = k.fx, intrinsics.fy = k.fy, intrinsics.cx = k.cx, intrinsics.cy = k.cy;
  intrinsics.k1 = k.k1, intrinsics.k2 = k.k2, intrinsics.p1 = k.p1, intrinsics.p2 = k.p2;
  CameraInfo info = cameraInfoOf(intrinsics, kRosEpochNs, frame_id, projection_tx);
  if (k.distortion_model == common::DistortionModel::kEquidistant) {
    info.distortion_model = "equidistant";
    info.d = {k.k1, k.k2, k.k3, k.k4};
  }
  return info;
}

}  // namespace

bool RunRosOptions::isValid(std::string* error) const {
  if (!(rate > 0.0)) {
    *error = fmt::format("rate: expected a positive factor of real time, got {}", rate);
    return false;
  }
  if (!(wait_for_subscribers_s >= 0.0)) {
    *error = fmt::format("wait_for_subscribers_s: expected 0 or more seconds, got {}", wait_for_subscribers_s);
    return false;
  }
  return topics.isValid(error);
}

RunRosPublisher::RunRosPublisher(const std::string& folder, const scenario::Scenario& scenario, RunRosOptions options)
    : options_(std::move(options)) {
  std::string error;
  if (!options_.isValid(&error)) throw std::invalid_argument("--ros: " + error);
  const system::SensorRig rig = system::sensorRigFor(scenario);
  const system::SensorRig reported = system::calibratedRig(rig, scenario.seed);
  const std::vector<vio::EurocCamera> stereo = system::reportedStereoCameras(rig, scenario.seed);
  const vio::EurocCamera tag_camera = system::eurocCameraOf(reported.tag_camera);
  BagTopics kalibr_topics = d435iTopics();
  kalibr_topics.cam0 = options_.topics.cam0_topic;
  kalibr_topics.cam1 = options_.topics.cam1_topic;
  kalibr_topics.imu = options_.topics.imu_topic;
  // A name like a bag's in the run's folder: its Kalibr files are camchain-imucam-ros.yaml, imu-ros.yaml.
  kalibr_ = writeKalibrFilesFor(folder + "/ros.bag", stereo, system::eurocImuOf(reported.imu), kalibr_topics,
                                {vio::KalibrCamera{tag_camera, options_.topics.color_topic}});
  int argc = 1;
  char name[] = "quadtrack";
  char* argv[] = {name, nullptr};
  try {
    publisher_ = std::make_unique<SensorPublisher>(argc, argv, "quadtrack_sim", options_.topics, /*publish_clock=*/true);
  } catch (const std::runtime_error& error) {
    throw common::InputError(std::string("--ros: ") + error.what());
  }
  const double baseline_m = (stereo[1].T_body_cam.translation() - stereo[0].T_body_cam.translation()).norm();
  publisher_->publishCameraInfo(CameraId::kCam0, cameraInfoOfCamera(stereo[0], options_.topics.cam0_frame, 0.0));
  publisher_->publishCameraInfo(CameraId::kCam1, cameraInfoOfCamera(stereo[1], options_.topics.cam1_frame,
                                                                    -stereo[1].intrinsics.fx * baseline_m));
  if (!options_.topics.color_topic.empty()) {
    publisher_->publishCameraInfo(CameraId::kColor, cameraInfoOfCamera(tag_camera, options_.topics.tag_camera_frame, 0.0));
  }
  if (options_.wait_for_subscribers_s > 0.0 && !publisher_->waitForSubscribers(options_.wait_for_subscribers_s)) {
    fmt::print(stderr, "note: --ros: no subscriber to the stereo pair and the IMU after {} s; publishing anyway\n",
               options_.wait_for_subscribers_s);
  }
}

RunRosPublisher::~RunRosPublisher() = default;

void RunRosPublisher::pace(std::int64_t stamp_ns) {
  if (!started_) {
    started_ = true;
    first_stamp_ns_ = stamp_ns;
    first_wall_ = std::chrono::steady_clock::now();
  }
  const auto ahead = std::chrono::nanoseconds(std::llround(static_cast<double>(stamp_ns - first_stamp_ns_) / options_.rate));
  std::this_thread::sleep_until(first_wall_ + ahead);
  if (stamp_ns > last_clock_ns_) {
    publisher_->publishClock(stamp_ns);
    last_clock_ns_ = stamp_ns;
  }
}

void RunRosPublisher::onSensorClock(std::int64_t mission_start_ns) { mission_start_ns_ = mission_start_ns + kRosEpochNs; }

void RunRosPublisher::onImu(const common::ImuSample& sample) {
  common::ImuSample shifted = sample;
  shifted.t_ns += kRosEpochNs;
  pace(shifted.t_ns);
  publisher_->publishImu(shifted, "imu");
  ++messages_;
}

void RunRosPublisher::onStereoPair(std::int64_t stamp_ns, const common::GrayImage& left, const common::GrayImage& right) {
  const std::int64_t stamp = stamp_ns + kRosEpochNs;
  pace(stamp);
  publisher_->publishStereo(bagImageOf(stamp, options_.topics.cam0_frame, left), bagImageOf(stamp, options_.topics.cam1_frame, right));
  messages_ += 2;
}

void RunRosPublisher::onTagImage(std::int64_t t_ns, const common::GrayImage& image) {
  if (options_.topics.color_topic.empty()) return;
  const std::int64_t stamp = mission_start_ns_ + t_ns;
  pace(stamp);
  publisher_->publishImage(CameraId::kColor, bagImageOf(stamp, options_.topics.tag_camera_frame, image));
  ++messages_;
}

}  // namespace quadtrack::ros
