#include "ros/run_bag_recorder.hpp"

#include <cmath>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "ros/message_fields.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::ros {
namespace {

// A bag cannot hold time 0, where the sensors' clock starts.
constexpr std::int64_t kBagEpochNs = 1'000'000'000;

BagPose poseOf(std::int64_t stamp_ns, const std::string& frame_id, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  BagPose pose;
  pose.stamp_ns = stamp_ns;
  pose.frame_id = frame_id;
  pose.position = arrayOf(p);
  pose.orientation_xyzw = arrayOf(q);
  return pose;
}

Eigen::Quaterniond yawQuaternion(double yaw_rad) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())); }

}  // namespace

RunBagRecorder::RunBagRecorder(const std::string& bag_path, const scenario::Scenario& scenario, RunBagTopics topics)
    : path_(bag_path),
      topics_(std::move(topics)),
      writer_(bag_path, topics_.sensors, {"cam0", "cam1"}, "imu0", "world", "imu0"),
      target_z_m_(scenario.world.bounds.min.z() + scenario.target.height) {
  const system::SensorRig rig = system::sensorRigFor(scenario);
  T_body_imu_ = rig.imu.T_body_imu;
  const system::SensorRig reported = system::calibratedRig(rig, scenario.seed);
  // The tag camera as cam2, so that a node on the bag measures the tag with it (its images
  // are stamped at their exposure: no time shift).
  const vio::KalibrCamera tag_camera{system::eurocCameraOf(reported.tag_camera), topics_.tag_camera};
  writeKalibrFilesFor(bag_path, system::reportedStereoCameras(rig, scenario.seed), system::eurocImuOf(reported.imu),
                      topics_.sensors, {tag_camera});
}

template <typename Action>
void RunBagRecorder::guarded(Action&& action) {
  if (!recording_) return;
  try {
    action();
  } catch (const common::InputError& e) {
    recording_ = false;
    error_ = e.what();
    fmt::print(stderr, "warning: {}; the bag ends here (rosbag reindex repairs it), the run goes on\n", error_);
  }
}

void RunBagRecorder::onSensorClock(std::int64_t mission_start_ns) { mission_start_ns_ = mission_start_ns + kBagEpochNs; }

std::int64_t RunBagRecorder::stampOfMission(double t_s) const { return mission_start_ns_ + std::llround(t_s * 1e9); }

void RunBagRecorder::onImu(const common::ImuSample& sample) {
  guarded([&] {
    common::ImuSample shifted = sample;
    shifted.t_ns += kBagEpochNs;
    writer_.addImu(shifted);
    ++messages_;
  });
}

void RunBagRecorder::onStereoPair(std::int64_t stamp_ns, const common::GrayImage& left, const common::GrayImage& right) {
  guarded([&] {
    writer_.addImage(0, stamp_ns + kBagEpochNs, left);
    writer_.addImage(1, stamp_ns + kBagEpochNs, right);
    messages_ += 2;
  });
}

void RunBagRecorder::onTagImage(std::int64_t t_ns, const common::GrayImage& image) {
  guarded([&] {
    writer_.bag().writeImage(topics_.tag_camera, bagImageOf(mission_start_ns_ + t_ns, "tag_camera", image));
    ++messages_;
  });
}

void RunBagRecorder::onSample(const system::LoopSample& sample) { guarded([&] { writeSample(sample); }); }

void RunBagRecorder::writeSample(const system::LoopSample& sample) {
  const std::int64_t stamp_ns = stampOfMission(sample.t_s);
  // The IMU frame's true pose: Kalibr's body, which the calibration files beside describe.
  vio::GroundTruthState truth;
  truth.t_ns = stamp_ns;
  truth.p_world_body = sample.uav_truth.p_world;
  truth.q_world_body = sample.uav_truth.q_world_body;
  writer_.addGroundTruth(imuFrameGroundTruth(truth, T_body_imu_));

  const control::VehicleState& estimate = sample.uav_estimate;
  BagOdometry odometry;
  odometry.pose = poseOf(stamp_ns, "world", estimate.p_world, estimate.q_world_body);
  odometry.pose.child_frame_id = "body";
  odometry.linear_velocity = arrayOf(estimate.q_world_body.conjugate() * estimate.v_world);  // ROS: in the child frame
  odometry.angular_velocity = arrayOf(estimate.omega_body);
  writer_.bag().writeOdometry(topics_.odometry, odometry);

  const Eigen::Vector3d p_target(sample.target_truth_xy.x(), sample.target_truth_xy.y(), target_z_m_);
  writer_.bag().writePose(topics_.target_truth, poseOf(stamp_ns, "world", p_target, yawQuaternion(sample.target_truth_heading_rad)));
  messages_ += 3;
  if (sample.target_estimate) {
    const Eigen::Vector3d& z = *sample.target_estimate;
    writer_.bag().writePose(topics_.target_estimate,
                            poseOf(stamp_ns, "world", Eigen::Vector3d(z.x(), z.y(), target_z_m_), yawQuaternion(z.z())));
    ++messages_;
  }
  const control::FlatReference& setpoint = sample.setpoint;
  writer_.bag().writePose(topics_.setpoint, poseOf(stamp_ns, "world", setpoint.p_world, yawQuaternion(setpoint.yaw_rad)));
  ++messages_;
}

std::size_t RunBagRecorder::close() {
  guarded([&] { writer_.close(); });
  recording_ = false;
  return messages_;
}

}  // namespace quadtrack::ros
