#pragma once
// `quadtrack run --ros`: the simulator's sensors published live on a RealSense D435i's topics
// (realsense2_camera's names, NodeIoOptions' defaults), so that quadtrack_node, or any other
// ROS 1 estimator, runs on the simulator as on the vehicle:
//   /camera/infra1/image_rect_raw, /camera/infra2/image_rect_raw  sensor_msgs/Image mono8, the stereo pair
//   /camera/imu                                                   sensor_msgs/Imu (united)
//   /camera/color/image_raw                                       sensor_msgs/Image mono8, the tag camera
//   /camera/{infra1,infra2,color}/camera_info                     latched, the rig as calibrated
//   /clock                                                        the sensors' clock (for use_sim_time)
// Stamps are the sensors' clock plus 1 s, as in `run --bag` (a ROS time of 0 means unset).
// The Kalibr files of the rig as calibrated (cam0, cam1 the stereo pair, cam2 the tag camera),
// the node's ~calib and ~imu_calib, are written to the run's folder first. The sensors are
// published no faster than real time (times `rate`), so that a node's queues are not flooded
// when the simulator runs ahead; a simulator slower than real time publishes as it goes.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "ros/bag_dataset.hpp"
#include "ros/node_io.hpp"
#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::ros {

/// How the run publishes.
struct RunRosOptions {
  NodeIoOptions topics;            ///< the input topics of the node (D435i's names)
  double rate = 1.0;               ///< times real time, at most
  double wait_for_subscribers_s = 0.0;  ///< wait this long for the stereo and IMU subscribers before the first message

  /// False, with why, for a rate or wait that is not positive (wait: negative), or bad topics.
  bool isValid(std::string* error) const;
};

/// Publishes a run's sensors as the loop simulates them.
class RunRosPublisher final : public system::LoopObserver {
 public:
  /// Writes the Kalibr files into `folder` (camchain-imucam-ros.yaml, imu-ros.yaml) and
  /// advertises the topics. Throws common::InputError when the files cannot be written or no
  /// ROS master answers at ROS_MASTER_URI, std::invalid_argument for invalid options.
  RunRosPublisher(const std::string& folder, const scenario::Scenario& scenario, RunRosOptions options = {});
  ~RunRosPublisher() override;

  void onSensorClock(std::int64_t mission_start_ns) override;
  void onImu(const common::ImuSample& sample) override;
  void onStereoPair(std::int64_t stamp_ns, const common::GrayImage& left, const common::GrayImage& right) override;
  void onTagImage(std::int64_t t_ns, const common::GrayImage& image) override;
  void onSample(const system::LoopSample& /*sample*/) override {}
  void onEvent(const system::LoopEvent& /*event*/) override {}
  void onReplan(const system::ReplanRecord& /*replan*/) override {}

  /// The Kalibr files written (the node's ~calib and ~imu_calib).
  const KalibrFileNames& kalibrFiles() const { return kalibr_; }
  /// Messages published so far (images, IMU readings; not /clock).
  std::size_t messagesPublished() const { return messages_; }

 private:
  // Sleeps until the wall clock reaches sensor time stamp_ns (scaled by the rate) and
  // publishes /clock there.
  void pace(std::int64_t stamp_ns);

  RunRosOptions options_;
  KalibrFileNames kalibr_;
  std::unique_ptr<SensorPublisher> publisher_;
  std::int64_t mission_start_ns_ = 0;  ///< on the published clock (the sensors' plus 1 s)
  bool started_ = false;
  std::int64_t first_stamp_ns_ = 0;
  std::chrono::steady_clock::time_point first_wall_;
  std::int64_t last_clock_ns_ = -1;
  std::size_t messages_ = 0;
};

}  // namespace quadtrack::ros
