#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "ros/bag_dataset.hpp"
#include "support/command_output.hpp"
#include "support/ros_master.hpp"
#include "support/sanitizer.hpp"
#include "vio/trajectory_evaluation.hpp"

// quadtrack_node against a real master: a closed-loop run's bag (its stereo pair, IMU and tag
// camera, with its Kalibr files) played by rosbag into the node, its outputs recorded by
// rosbag, and compared with the run's truth and the offline VIO on the same bag.

namespace quadtrack::ros {
namespace {

namespace fs = std::filesystem;

test::CommandOutput cli(const std::string& arguments) {
  std::string command = QUADTRACK_CLI;
  command.append(" ").append(arguments).append(" 2>&1");
  return test::runCommand(command);
}

// The "ATE RMSE X m" of a `quadtrack vio` output.
double ateOf(const std::string& output) {
  std::smatch match;
  if (!std::regex_search(output, match, std::regex("ATE RMSE ([0-9.]+) m"))) return NAN;
  return std::stod(match[1]);
}

std::vector<vio::StampedPose> posesOf(const BagGroundTruth& truth) {
  std::vector<vio::StampedPose> poses;
  for (const vio::GroundTruthState& state : truth.states) poses.push_back({state.t_ns, state.p_world_body, state.q_world_body});
  return poses;
}

class QuadtrackNode : public testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() / ("quadtrack_node_" + std::to_string(::getpid()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    master_ = std::make_unique<test::RosMaster>();
  }
  void TearDown() override {
    master_.reset();
    fs::remove_all(folder_);
  }
  std::string file(const std::string& name) const { return (folder_ / name).string(); }

  fs::path folder_;
  std::unique_ptr<test::RosMaster> master_;
};

const std::vector<std::string> kOutputs = {"/quadtrack/odometry", "/quadtrack/odometry/imu_rate", "/quadtrack/target",
                                           "/quadtrack/trajectory", "/quadtrack/corridor", "/quadtrack/status"};

// The run's bag through the node at real time: the odometry stamped with the stereo pairs'
// stamps (the sensors' time) and as accurate as the offline VIO on the same bag (within
// 1.5x: the node's IMU and images meet in another order than the offline reader's), the
// target within 0.1 m of the truth while it is tracked, and a status with no image lost.
TEST_F(QuadtrackNode, TracksAPlayedRunAsTheOfflineVioDoes) {
  const double duration_s = test::kUnderSanitizer ? 4.0 : 8.0;
  const test::CommandOutput run = cli(fmt::format("run paper_open_room --duration {} --no-plots --no-mcap --out {} --bag {}",
                                                  duration_s, file("run"), file("run.bag")));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const test::CommandOutput offline = cli("vio " + file("run.bag") + " --gt");
  ASSERT_EQ(offline.exit_code, 0) << offline.output;
  const double offline_ate_m = ateOf(offline.output);
  ASSERT_TRUE(std::isfinite(offline_ate_m)) << offline.output;

  test::RosProcess node = master_->spawn(
      {QUADTRACK_NODE, "__name:=quadtrack", "_scenario:=paper_open_room", "_calib:=" + file("camchain-imucam-run.yaml"),
       "_imu_calib:=" + file("imu-run.yaml"), "_cam0_topic:=/cam0/image_raw", "_cam1_topic:=/cam1/image_raw",
       "_imu_topic:=/imu0", "_color_topic:=/tag_camera/image_raw"},
      "node");
  test::RosProcess recorder = master_->record(file("out.bag"), kOutputs);
  ASSERT_TRUE(master_->waitForSubscriber(kOutputs, "/quadtrack_test_record", 30.0));
  const std::string rate = test::kUnderSanitizer ? "0.25" : "1";
  test::RosProcess play = master_->play(file("run.bag"), {"--wait-for-subscribers", "-r", rate},
                                        {"/cam0/image_raw", "/cam1/image_raw", "/imu0", "/tag_camera/image_raw"});
  const std::optional<int> played = play.wait(300.0);
  ASSERT_TRUE(played.has_value()) << "rosbag play did not finish";
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the node's last frames, the recorder's last writes
  EXPECT_EQ(node.stop(SIGINT), 0);
  recorder.stop(SIGINT);
  // The node's own count of what it lost at this rate: nothing.
  std::ifstream log(master_->home() / "node.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  std::smatch counts;
  ASSERT_TRUE(std::regex_search(text, counts, std::regex("received ([0-9]+) stereo pairs, ([0-9]+) IMU readings; lost ([0-9]+) "
                                                         "images, rejected ([0-9]+) IMU readings")))
      << text.substr(text.size() > 2000 ? text.size() - 2000 : 0);
  std::printf("node: %s\n", counts[0].str().c_str());
  EXPECT_EQ(std::stoi(counts[3]), 0) << counts[0];
  EXPECT_EQ(std::stoi(counts[4]), 0) << counts[0];

  BagReader in(file("run.bag"));
  BagReader out(file("out.bag"));
  const BagGroundTruth truth = readBagGroundTruth(in, "/ground_truth/imu");
  const BagGroundTruth odometry = readBagGroundTruth(out, "/quadtrack/odometry");
  ASSERT_GT(odometry.states.size(), 100u);
  // Stamped in the sensors' time: each odometry message carries a stereo pair's stamp.
  std::set<std::int64_t> pair_stamps;
  for (const BagMessage& message : in.messages({"/cam0/image_raw"})) pair_stamps.insert(in.readImage(message).stamp_ns);
  for (const vio::GroundTruthState& state : odometry.states) EXPECT_TRUE(pair_stamps.count(state.t_ns) == 1) << state.t_ns;
  const vio::TrajectoryEvaluation evaluation = vio::evaluateTrajectory(posesOf(odometry), posesOf(truth));
  ASSERT_TRUE(evaluation.ok()) << evaluation.message;
  RecordProperty("node_ate_m", std::to_string(evaluation.ate_rmse_m));
  RecordProperty("offline_ate_m", std::to_string(offline_ate_m));
  std::printf("node ATE %.4f m over %d poses, offline VIO %.4f m\n", evaluation.ate_rmse_m, evaluation.matched, offline_ate_m);
  EXPECT_LT(evaluation.ate_rmse_m, 1.5 * offline_ate_m);

  // The target while tracked, against the truth at the same control step.
  const BagGroundTruth target_truth = readBagGroundTruth(in, "/ground_truth/target");
  const BagGroundTruth target = readBagGroundTruth(out, "/quadtrack/target");
  ASSERT_GT(target.states.size(), 50u);
  std::map<std::int64_t, Eigen::Vector3d> truth_at;
  for (const vio::GroundTruthState& state : target_truth.states) truth_at[state.t_ns] = state.p_world_body;
  double sum_squared = 0.0;
  int matched = 0;
  for (const vio::GroundTruthState& state : target.states) {
    const auto found = truth_at.find(state.t_ns);
    if (found == truth_at.end()) continue;
    sum_squared += (state.p_world_body - found->second).head<2>().squaredNorm();
    ++matched;
  }
  ASSERT_GT(matched, 50);
  const double target_rms_m = std::sqrt(sum_squared / matched);
  std::printf("target estimate RMS %.4f m over %d control steps\n", target_rms_m, matched);
  EXPECT_LT(target_rms_m, 0.1);
}

}  // namespace
}  // namespace quadtrack::ros
