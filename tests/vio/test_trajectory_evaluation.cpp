#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "support/recorded_data.hpp"
#include "common/input_error.hpp"
#include "vio/trajectory_evaluation.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;
constexpr std::int64_t kNsPerS = 1'000'000'000;

// A non-planar ground truth at 20 Hz: a helix with a turning attitude.
std::vector<StampedPose> helix(int count) {
  std::vector<StampedPose> poses;
  for (int k = 0; k < count; ++k) {
    const double t = 0.05 * k;
    StampedPose pose;
    pose.t_ns = static_cast<std::int64_t>(k) * kNsPerS / 20;
    pose.p_world_body = Eigen::Vector3d(2.0 * std::cos(t), 1.5 * std::sin(t), 0.3 * t);
    pose.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()) *
                                           Eigen::AngleAxisd(0.2 * std::sin(3 * t), Eigen::Vector3d::UnitX()));
    poses.push_back(pose);
  }
  return poses;
}

// The same motion seen from another world frame: T_est_gt · pose, positions scaled.
std::vector<StampedPose> transformed(const std::vector<StampedPose>& poses, const Eigen::Quaterniond& q_est_gt,
                                     const Eigen::Vector3d& t_est_gt, double scale) {
  std::vector<StampedPose> out = poses;
  for (StampedPose& pose : out) {
    pose.p_world_body = scale * (q_est_gt * pose.p_world_body) + t_est_gt;
    pose.q_world_body = q_est_gt * pose.q_world_body;
  }
  return out;
}

TEST(TrajectoryAlignment, RecoversAKnownRigidTransform) {
  const std::vector<StampedPose> gt = helix(200);
  const Eigen::Quaterniond q_est_gt(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d t_est_gt(0.4, -1.2, 2.0);
  EvaluationOptions options;
  options.align = AlignmentKind::kSe3;
  const TrajectoryEvaluation e = evaluateTrajectory(transformed(gt, q_est_gt, t_est_gt, 1.0), gt, options);
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_EQ(e.matched, 200);
  // The alignment is T_gt_est = T_est_gt⁻¹, and the errors vanish to rounding.
  EXPECT_LT((e.alignment.R_gt_est - q_est_gt.inverse().toRotationMatrix()).norm(), 1e-12);
  EXPECT_LT((e.alignment.t_gt_est + q_est_gt.inverse() * t_est_gt).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(e.alignment.scale, 1.0);
  EXPECT_LT(e.ate_rmse_m, 1e-12);
  EXPECT_LT(e.rotation_rmse_deg, 1e-5);
  for (const RelativeError& r : e.relative) EXPECT_LT(r.translation_rmse_m, 1e-12);
}

TEST(TrajectoryAlignment, Sim3FindsTheScaleAndSe3LeavesIt) {
  const std::vector<StampedPose> gt = helix(200);
  const Eigen::Quaterniond q_est_gt(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()));
  const std::vector<StampedPose> est = transformed(gt, q_est_gt, Eigen::Vector3d(1, 0, 0), 0.5);
  EvaluationOptions options;
  options.align = AlignmentKind::kSim3;
  const TrajectoryEvaluation sim3 = evaluateTrajectory(est, gt, options);
  ASSERT_TRUE(sim3.ok()) << sim3.message;
  EXPECT_NEAR(sim3.alignment.scale, 2.0, 1e-12);
  EXPECT_LT(sim3.ate_rmse_m, 1e-12);
  for (const RelativeError& r : sim3.relative) EXPECT_LT(r.translation_rmse_m, 1e-12);
  options.align = AlignmentKind::kSe3;
  const TrajectoryEvaluation se3 = evaluateTrajectory(est, gt, options);
  ASSERT_TRUE(se3.ok());
  EXPECT_GT(se3.ate_rmse_m, 0.3);  // half-size copy: the error is of the helix's size
}

TEST(TrajectoryAlignment, PosYawRemovesYawButNotTilt) {
  const std::vector<StampedPose> gt = helix(200);
  EvaluationOptions options;
  options.align = AlignmentKind::kPosYaw;
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()));
  const TrajectoryEvaluation yawed = evaluateTrajectory(transformed(gt, yaw, Eigen::Vector3d(3, -2, 1), 1.0), gt, options);
  ASSERT_TRUE(yawed.ok()) << yawed.message;
  EXPECT_LT(yawed.ate_rmse_m, 1e-12);
  EXPECT_LT(yawed.rotation_rmse_deg, 1e-5);
  // A 5° tilt is observable for a VIO (gravity), so posyaw must leave it as error; se3 not.
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  const std::vector<StampedPose> tilted = transformed(gt, tilt, Eigen::Vector3d::Zero(), 1.0);
  const TrajectoryEvaluation posyaw = evaluateTrajectory(tilted, gt, options);
  ASSERT_TRUE(posyaw.ok());
  // A yaw ψ composed with the 5° tilt has cos(angle/2) = cos(ψ/2) cos(2.5°): the error
  // cannot fall below 5°, and the fitted yaw is small (second order in the tilt).
  EXPECT_GE(posyaw.rotation_rmse_deg, 5.0 - 1e-9);
  EXPECT_LE(posyaw.rotation_rmse_deg, 5.5);
  EXPECT_GT(posyaw.ate_rmse_m, 0.05);
  options.align = AlignmentKind::kSe3;
  EXPECT_LT(evaluateTrajectory(tilted, gt, options).ate_rmse_m, 1e-12);
}

// Hand-computed: no alignment, errors alternating 0.1 m and 0.3 m: RMSE √((0.01 + 0.09)/2),
// mean 0.2, median 0.2, max 0.3.
TEST(TrajectoryEvaluation, AteStatisticsByHand) {
  std::vector<StampedPose> gt;
  std::vector<StampedPose> est;
  for (int k = 0; k < 10; ++k) {
    StampedPose pose;
    pose.t_ns = k * kNsPerS;
    pose.p_world_body = Eigen::Vector3d(k, 0, 0);
    gt.push_back(pose);
    pose.p_world_body.y() += k % 2 == 0 ? 0.1 : 0.3;
    est.push_back(pose);
  }
  EvaluationOptions options;
  options.align = AlignmentKind::kNone;
  const TrajectoryEvaluation e = evaluateTrajectory(est, gt, options);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e.ate_rmse_m, std::sqrt(0.05), 1e-12);
  EXPECT_NEAR(e.ate_mean_m, 0.2, 1e-12);
  EXPECT_NEAR(e.ate_median_m, 0.2, 1e-12);
  EXPECT_NEAR(e.ate_max_m, 0.3, 1e-12);
  EXPECT_NEAR(e.path_length_m, 9.0, 1e-12);
  // These points are collinear: a rigid alignment is not determined.
  options.align = AlignmentKind::kSe3;
  EXPECT_EQ(evaluateTrajectory(est, gt, options).status, EvaluationStatus::kDegenerate);
}

// A 1 % scale error along a straight line: every sub-trajectory of 1 m is 1 cm too long.
TEST(TrajectoryEvaluation, RelativeErrorOfAScaleDrift) {
  std::vector<StampedPose> gt;
  std::vector<StampedPose> est;
  for (int k = 0; k <= 80; ++k) {
    StampedPose pose;
    pose.t_ns = k * kNsPerS / 10;
    pose.p_world_body = Eigen::Vector3d(0.125 * k, 0, 1);  // exact in binary: sums stay exact
    gt.push_back(pose);
    pose.p_world_body.x() *= 1.01;
    est.push_back(pose);
  }
  EvaluationOptions options;
  options.align = AlignmentKind::kNone;
  options.relative_distances_m = {1.0, 5.0};
  const TrajectoryEvaluation e = evaluateTrajectory(est, gt, options);
  ASSERT_TRUE(e.ok());
  ASSERT_EQ(e.relative.size(), 2u);
  EXPECT_EQ(e.relative[0].pairs, 81 - 8);  // starts 0 .. 72 reach 1 m (8 steps) before the end
  EXPECT_NEAR(e.relative[0].translation_rmse_m, 0.01, 1e-12);
  EXPECT_NEAR(e.relative[0].translation_mean_percent, 1.0, 1e-9);
  EXPECT_EQ(e.relative[1].pairs, 81 - 40);
  EXPECT_NEAR(e.relative[1].translation_rmse_m, 0.05, 1e-12);
  EXPECT_NEAR(e.relative[1].rotation_mean_deg, 0.0, 1e-12);
}

TEST(TrajectoryEvaluation, AssociatesWithinTheWindowOnly) {
  std::vector<StampedPose> gt(5);
  for (int k = 0; k < 5; ++k) gt[k].t_ns = k * kNsPerS / 50;  // 0, 20, 40, 60, 80 ms
  std::vector<StampedPose> est(4);
  est[0].t_ns = -5'000'000;  // 5 ms before the first: matched to it
  est[1].t_ns = 29'000'000;  // nearer 20 ms than 40 ms
  est[2].t_ns = 31'000'000;  // nearer 40 ms
  est[3].t_ns = 95'000'000;  // 15 ms after the last: outside 10 ms
  const auto pairs = associateByTime(est, gt, 0.01);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0], std::make_pair(std::size_t{0}, std::size_t{0}));
  EXPECT_EQ(pairs[1], std::make_pair(std::size_t{1}, std::size_t{1}));
  EXPECT_EQ(pairs[2], std::make_pair(std::size_t{2}, std::size_t{2}));
  EXPECT_TRUE(associateByTime(est, {}, 0.01).empty());
  EvaluationOptions options;
  EXPECT_EQ(evaluateTrajectory(est, {}, options).status, EvaluationStatus::kTooFewMatches);
  options.max_time_difference_s = -1.0;
  EXPECT_EQ(evaluateTrajectory(est, gt, options).status, EvaluationStatus::kInvalidInput);
}

class TrajectoryFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("quadtrack_traj_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(folder_ / name) << text;
    return folder_ / name;
  }
  // The message of the InputError reading `text` throws.
  std::string errorOf(const std::string& text) const {
    try {
      readTumTrajectory(write("bad.tum", text));
    } catch (const common::InputError& error) {
      return error.what();
    }
    return "no error";
  }
  fs::path folder_;
};

TEST_F(TrajectoryFileTest, RoundTripsTumFiles) {
  const std::vector<StampedPose> poses = helix(50);
  writeTumTrajectory(folder_ / "out.tum", poses);
  const std::vector<StampedPose> read = readTumTrajectory(folder_ / "out.tum");
  ASSERT_EQ(read.size(), poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    EXPECT_EQ(read[k].t_ns, poses[k].t_ns);
    EXPECT_LT((read[k].p_world_body - poses[k].p_world_body).norm(), 1e-8);
    EXPECT_LT(read[k].q_world_body.angularDistance(poses[k].q_world_body), 1e-8);
  }
}

TEST_F(TrajectoryFileTest, NamesTheLineOfMalformedInput) {
  const std::string good = "# t x y z qx qy qz qw\n\n1.0 0 0 0 0 0 0 1\n";
  EXPECT_NE(errorOf(good + "2.0 0 0 0 0 0 1\n").find("bad.tum:4: expected eight finite numbers"), std::string::npos);
  EXPECT_NE(errorOf(good + "2.0 0 0 0 0 0 0 1 7\n").find("bad.tum:4: expected eight numbers, found more"), std::string::npos);
  EXPECT_NE(errorOf(good + "0.5 0 0 0 0 0 0 1\n").find("bad.tum:4: times must not decrease"), std::string::npos);
  EXPECT_NE(errorOf(good + "2.0 0 0 0 0 0 0 2\n").find("bad.tum:4: expected a unit quaternion"), std::string::npos);
  EXPECT_NE(errorOf(good + "2.0 nan 0 0 0 0 0 1\n").find("bad.tum:4"), std::string::npos);
  EXPECT_THROW(readTumTrajectory(folder_ / "absent.tum"), common::InputError);
  EXPECT_THROW(readTrajectory(folder_), common::InputError);  // a folder without EuRoC ground truth
}

// A time whose nanoseconds do not fit an int64 (here EuRoC nanoseconds written as seconds)
// is an error naming the line; it used to read as INT64_MIN, every such line one stamp
// (fuzz_tum: the copy `quadtrack convert` writes then negated INT64_MIN).
TEST_F(TrajectoryFileTest, RejectsATimeBeyondTheNanosecondRange) {
  const std::string error = errorOf("1403715273262142976 0 0 1 0 0 0 1\n1403715273312142976 0 0 1 0 0 0 1\n");
  EXPECT_NE(error.find("bad.tum:1: time 1.40372e+18 s is out of range"), std::string::npos) << error;
  EXPECT_NE(errorOf("-1e300 0 0 1 0 0 0 1\n").find("bad.tum:1: time"), std::string::npos);
  EXPECT_EQ(readTumTrajectory(write("edge.tum", "-9.2e9 0 0 1 0 0 0 1\n9.2e9 0 0 1 0 0 0 1\n")).size(), 2u);
}

// Every int64 stamp writes as its seconds (a EuRoC ground truth's stamp may be any int64):
// INT64_MIN's magnitude does not fit an int64, and used to be negated as one.
TEST_F(TrajectoryFileTest, WritesTheExtremeStamps) {
  std::vector<StampedPose> poses(3);
  poses[0].t_ns = std::numeric_limits<std::int64_t>::min();
  poses[1].t_ns = -1;
  poses[2].t_ns = std::numeric_limits<std::int64_t>::max();
  writeTumTrajectory(folder_ / "extreme.tum", poses);
  std::ifstream in(folder_ / "extreme.tum");
  std::string header, first, second, third;
  std::getline(in, header);
  in >> first;
  in.ignore(1000, '\n');
  in >> second;
  in.ignore(1000, '\n');
  in >> third;
  EXPECT_EQ(first, "-9223372036.854775808");
  EXPECT_EQ(second, "-0.000000001");
  EXPECT_EQ(third, "9223372036.854775807");
}

// An estimator that re-publishes a refined pose writes its stamp twice: the first pose of
// each stamp is kept, the others are counted; the times after them still read.
TEST_F(TrajectoryFileTest, KeepsTheFirstPoseOfARepeatedStamp) {
  const fs::path file = write("repeated.tum",
                              "1.0 1 0 0 0 0 0 1\n"
                              "1.0 2 0 0 0 0 0 1\n"
                              "1.0 3 0 0 0 0 0 1\n"
                              "2.0 4 0 0 0 0 0 1\n"
                              "2.0 5 0 0 0 0 0 1\n"
                              "3.0 6 0 0 0 0 0 1\n");
  TrajectoryReadStats stats;
  const std::vector<StampedPose> poses = readTumTrajectory(file, &stats);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(stats.repeated_stamps_dropped, 3u);
  EXPECT_EQ(poses[0].p_world_body.x(), 1.0);
  EXPECT_EQ(poses[1].p_world_body.x(), 4.0);
  EXPECT_EQ(poses[2].p_world_body.x(), 6.0);
  EXPECT_EQ(poses[2].t_ns, 3'000'000'000);
  EXPECT_EQ(readTrajectory(file).size(), 3u);  // without stats, the same poses
}

// The recorded EuRoC excerpt read as a trajectory, and evaluated against itself shifted by
// a known transform (posyaw: a yaw and a translation).
TEST(TrajectoryFile, ReadsEurocGroundTruth) {
  const fs::path folder = test::recordedDataFolder() / "euroc_v101_micro";
  if (!fs::is_directory(folder)) GTEST_SKIP() << "no recorded data at " << folder << " (set QUADTRACK_DATA_DIR)";
  const std::vector<StampedPose> gt = readTrajectory(folder);
  ASSERT_GT(gt.size(), 100u);
  const std::vector<StampedPose> est =
      transformed(gt, Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 2, 3), 1.0);
  const TrajectoryEvaluation e = evaluateTrajectory(est, gt);
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_EQ(e.matched, static_cast<int>(gt.size()));
  EXPECT_LT(e.ate_rmse_m, 1e-9);
}

}  // namespace
}  // namespace quadtrack::vio
