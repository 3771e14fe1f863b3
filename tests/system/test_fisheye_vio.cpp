// The VIO on fisheye cameras: the rig's stereo pair drawn through an equidistant lens
// (Kalibr's model, as TUM-VI's cameras), flown as `quadtrack render` flies it, estimates the
// flight as well as the same pair through a radial-tangential lens does.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "sim/excitation_trajectory.hpp"
#include "sim/imu_model.hpp"
#include "sim/ugv.hpp"
#include "system/rig_cameras.hpp"
#include "system/sim_setup.hpp"
#include "support/sanitizer.hpp"
#include "vio/stereo_inertial_odometry.hpp"
#include "vio/trajectory_evaluation.hpp"

namespace quadtrack::system {
namespace {

// The sanitizers run the renderer and the VIO about 10× slower.
constexpr double kFisheyeFlight_s = test::kUnderSanitizer ? 2.0 : 4.0;

/// What a flight's VIO estimate amounts to.
struct FisheyeFlightResult {
  vio::TrajectoryEvaluation evaluation;
  int frames = 0;
  int tracked = 0;
  int resets = 0;
};

/// The rig's stereo pair with the given intrinsics (both cameras), everything else the default's.
SensorRig rigWithLens(const scenario::Scenario& scenario, const common::PinholeCamera& intrinsics) {
  SensorRig rig = sensorRigFor(scenario);
  for (RigCamera& camera : rig.stereo) camera.spec.intrinsics = intrinsics;
  return rig;
}

/// The pose and kinematics of the excitation flight at t_s (as `quadtrack render` flies it).
sim::FlatAttitude fisheyeFlightAttitude(const sim::ExcitationTrajectory& trajectory, double t_s,
                                        const sim::QuadrotorParameters& quadrotor, Eigen::Vector3d* p_world,
                                        Eigen::Vector3d* v_world) {
  const sim::FlatOutput flat = trajectory.evaluate(t_s);
  *p_world = flat.p_world;
  *v_world = flat.v_world;
  return sim::flatnessToAttitude(flat, quadrotor.mass_kg, quadrotor.gravity_m_s2);
}

/// Renders the excitation flight through `rig` and runs the VIO on it, pair by pair, as
/// `quadtrack render` then `quadtrack vio` would; the estimate is evaluated posyaw-aligned.
FisheyeFlightResult flyAndEstimate(const scenario::Scenario& scenario, const SensorRig& rig, double duration_s) {
  sim::ExcitationOptions excitation;
  excitation.bounds_world = freeBoxAroundStart(scenario, 4.0);
  excitation.margin_m = 0.05;
  excitation.initial_yaw_rad = scenario.uav.start_yaw;
  excitation.max_speed_m_s = std::min(excitation.max_speed_m_s, scenario.uav.max_velocity);
  excitation.max_acceleration_m_s2 = std::min(excitation.max_acceleration_m_s2, scenario.uav.max_acceleration);
  std::string error;
  const std::optional<sim::ExcitationTrajectory> trajectory = sim::ExcitationTrajectory::create(excitation, &error);
  EXPECT_TRUE(trajectory.has_value()) << error;
  const sim::QuadrotorParameters quadrotor = quadrotorFor(scenario);
  const StereoCameras stereo(scenario, rig, 2);
  const SensorRig reported = calibratedRig(rig, scenario.seed);
  vio::EurocCamera left = eurocCameraOf(reported.stereo[0]);
  vio::EurocCamera right = eurocCameraOf(reported.stereo[1]);
  vio::VioOptions options;
  vio::StereoInertialOdometry odometry(options.tracker, vio::estimatorOptionsFor(options, eurocImuOf(reported.imu)), left,
                                       right);
  sim::ImuSimulator imu(rig.imu, scenario.seed);
  const std::int64_t imu_period_ns = std::llround(1e9 / rig.imu.rate_hz);
  const std::int64_t offset_ns = std::llround(rig.exposure.time_offset_s * 1e9);
  const sim::UgvPath ugv_path = ugvPathFor(scenario);
  FisheyeFlightResult result;
  std::vector<vio::StampedPose> estimate, truth;
  std::int64_t next_frame_ns = 0;
  const std::int64_t end_ns = std::llround(duration_s * 1e9);
  for (std::int64_t t_ns = 0; t_ns <= end_ns; t_ns += imu_period_ns) {
    Eigen::Vector3d p_world, v_world;
    const sim::FlatAttitude state = fisheyeFlightAttitude(*trajectory, t_ns * 1e-9, quadrotor, &p_world, &v_world);
    // The rotors' speeds for the vibration: the collective thrust shared equally.
    const double thrust_per_rotor_n = 0.25 * quadrotor.mass_kg * state.kinematics.specific_force_body.norm();
    const double rotor_speed = std::sqrt(thrust_per_rotor_n / quadrotor.thrust_coefficient);
    odometry.addImu(imu.sample(t_ns, state.kinematics, Eigen::Vector4d::Constant(rotor_speed)));
    truth.push_back({t_ns, p_world, state.kinematics.q_world_body});
    // A pair is stamped time_offset late on the IMU's clock, and taken once the IMU is past
    // its stamp (the VIO's calibration says the offset: timeshift_cam_imu).
    while (next_frame_ns + offset_ns < t_ns) {
      const sim::FlatAttitude at_frame = fisheyeFlightAttitude(*trajectory, next_frame_ns * 1e-9, quadrotor, &p_world, &v_world);
      BodyMotion body;
      body.T_world_body.linear() = at_frame.kinematics.q_world_body.toRotationMatrix();
      body.T_world_body.translation() = p_world;
      body.v_world = v_world;
      body.omega_body = at_frame.kinematics.omega_body;
      const sim::UgvState ugv = ugv_path.sample(next_frame_ns * 1e-9);
      Eigen::Isometry3d T_world_ugv = Eigen::Isometry3d::Identity();
      T_world_ugv.linear() = Eigen::AngleAxisd(ugv.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T_world_ugv.translation() = Eigen::Vector3d(ugv.p_world_xy.x(), ugv.p_world_xy.y(), scenario.world.bounds.min.z());
      const std::array<common::GrayImage, 2> pair = stereo.take(T_world_ugv, body, static_cast<std::uint64_t>(result.frames));
      const vio::VioFrameResult frame = odometry.addStereoPair(next_frame_ns, pair[0], pair[1]);
      EXPECT_TRUE(frame.ok()) << frame.message;
      if (frame.estimate.status == vio::EstimatorStatus::kTracking) {
        ++result.tracked;
        estimate.push_back({next_frame_ns, frame.estimate.state.p_world_body, frame.estimate.state.q_world_body});
      }
      ++result.frames;
      next_frame_ns = std::llround(result.frames * 1e9 / rig.stereo.front().rate_hz);
    }
  }
  result.resets = odometry.resetCount();
  result.evaluation = vio::evaluateTrajectory(estimate, truth);
  return result;
}

// The same 4 s flight of the open room through two lenses on the D435i-like pair (640 × 480):
// radial-tangential barrel distortion at 382 px (about 80° × 64°), and an equidistant
// fisheye at 300 px (122° × 92°, its corners 76° off the axis). The fisheye's VIO tracks
// every frame from its start, never resets, and its ATE is within 1.5 × of the radtan's
// scaled by their focal lengths (a feature's angular noise, hence the error, grows as 1/f:
// 382/300; a 382 px fisheye gave 4.2 mm against the radtan's 3.3 mm), both under 1 % of the path.
TEST(FisheyeVio, TracksAnEquidistantStereoPairAsWellAsARadtanOne) {
  const scenario::Scenario scenario = scenario::resolveScenario("paper_open_room");
  common::PinholeCamera radtan;
  radtan.fx = radtan.fy = 382.0;
  radtan.cx = 319.5, radtan.cy = 239.5;
  radtan.k1 = -0.12, radtan.k2 = 0.02;
  common::PinholeCamera fisheye;
  fisheye.distortion_model = common::DistortionModel::kEquidistant;
  fisheye.fx = fisheye.fy = 300.0;
  fisheye.cx = 319.5, fisheye.cy = 239.5;
  fisheye.k1 = 0.0034823894022493434, fisheye.k2 = 0.0007150348452162257;  // TUM-VI cam0's
  fisheye.k3 = -0.0020532361418706202, fisheye.k4 = 0.00020293673591811182;
  const FisheyeFlightResult with_radtan = flyAndEstimate(scenario, rigWithLens(scenario, radtan), kFisheyeFlight_s);
  const FisheyeFlightResult with_fisheye = flyAndEstimate(scenario, rigWithLens(scenario, fisheye), kFisheyeFlight_s);
  for (const FisheyeFlightResult* result : {&with_radtan, &with_fisheye}) {
    ASSERT_TRUE(result->evaluation.ok()) << result->evaluation.message;
    EXPECT_EQ(result->resets, 0);
    EXPECT_GT(result->tracked, result->frames - 30);  // initialised within a second
    EXPECT_LT(result->evaluation.ate_rmse_m, 0.01 * result->evaluation.path_length_m);
  }
  const double radtan_ate = with_radtan.evaluation.ate_rmse_m;
  const double fisheye_ate = with_fisheye.evaluation.ate_rmse_m;
  RecordProperty("radtan_ate_m", std::to_string(radtan_ate));
  RecordProperty("fisheye_ate_m", std::to_string(fisheye_ate));
  RecordProperty("path_m", std::to_string(with_fisheye.evaluation.path_length_m));
  EXPECT_LT(fisheye_ate, 1.5 * (radtan.fx / fisheye.fx) * radtan_ate);
}

}  // namespace
}  // namespace quadtrack::system
