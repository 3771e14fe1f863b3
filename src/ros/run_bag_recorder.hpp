#pragma once
// `quadtrack run --bag FILE.bag`: a closed-loop run's sensors and estimates as a ROS 1 bag,
// so that other estimators (VINS-Fusion, OpenVINS) can run on our renders and ROS tools can
// replay the run. Topics (EuRoC's for the sensors):
//   /cam0/image_raw, /cam1/image_raw   sensor_msgs/Image mono8, the VIO's stereo pair
//   /imu0                              sensor_msgs/Imu
//   /tag_camera/image_raw              sensor_msgs/Image mono8, the tag camera's frames
//   /ground_truth/imu                  geometry_msgs/TransformStamped world -> imu0 (Kalibr's body)
//   /ground_truth/target               geometry_msgs/PoseStamped, the tag's centre and heading
//   /quadtrack/odometry                nav_msgs/Odometry world -> body, the estimate flown on
//   /quadtrack/target                  geometry_msgs/PoseStamped, the EKF's estimate while tracking
//   /quadtrack/setpoint                geometry_msgs/PoseStamped, the trajectory's position and yaw
// Stamps are the sensors' clock (which starts with the VIO's warm-up) plus 1 s, since a bag
// cannot hold time 0; the control-rate topics are at their mission time on that clock.
// Kalibr's camchain-imucam-NAME.yaml (cam0, cam1 the stereo pair, cam2 the tag camera) and
// imu-NAME.yaml of the rig as calibrated are written beside the bag. A write that fails mid-run (a full disk) ends the recording with a warning
// naming the bag; the run and its other files go on, as with run.mcap. The sensors are in
// the bag only when the loop simulates them: the stereo pair and the IMU with the VIO as the
// odometry, the tag camera with the tag as the target's source.

#include <cstdint>
#include <string>

#include "ros/bag_dataset.hpp"
#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::ros {

/// The topics of a run's bag beyond the dataset's (BagTopics).
struct RunBagTopics {
  BagTopics sensors = eurocTopics();  ///< ground_truth: the IMU frame's pose
  std::string tag_camera = "/tag_camera/image_raw";
  std::string target_truth = "/ground_truth/target";
  std::string odometry = "/quadtrack/odometry";
  std::string target_estimate = "/quadtrack/target";
  std::string setpoint = "/quadtrack/setpoint";
};

/// Records a run into a bag as the loop produces it.
class RunBagRecorder final : public system::LoopObserver {
 public:
  /// Creates the bag and the Kalibr files beside it; throws common::InputError when it cannot.
  RunBagRecorder(const std::string& bag_path, const scenario::Scenario& scenario, RunBagTopics topics = {});

  void onSensorClock(std::int64_t mission_start_ns) override;
  void onImu(const common::ImuSample& sample) override;
  void onStereoPair(std::int64_t stamp_ns, const common::GrayImage& left, const common::GrayImage& right) override;
  void onTagImage(std::int64_t t_ns, const common::GrayImage& image) override;
  void onSample(const system::LoopSample& sample) override;
  void onEvent(const system::LoopEvent& /*event*/) override {}
  void onReplan(const system::ReplanRecord& /*replan*/) override {}

  /// Finishes the bag (idempotent); a failure goes to error(). Returns the messages written.
  std::size_t close();
  /// Messages written so far.
  std::size_t messagesWritten() const { return messages_; }
  /// The bag's path.
  const std::string& path() const { return path_; }
  /// Why the recording stopped (names the bag), or "" while all is well.
  const std::string& error() const { return error_; }

 private:
  std::int64_t stampOfMission(double t_s) const;
  void writeSample(const system::LoopSample& sample);
  template <typename Action>
  void guarded(Action&& action);

  std::string path_;
  RunBagTopics topics_;
  BagDatasetWriter writer_;
  Eigen::Isometry3d T_body_imu_;
  double target_z_m_;
  std::int64_t mission_start_ns_ = 0;  ///< on the bag's clock (the sensors' plus 1 s)
  std::size_t messages_ = 0;
  bool recording_ = true;
  std::string error_;
};

}  // namespace quadtrack::ros
