#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavlink/codec.hpp"
#include "mavlink/frame.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/px4_modes.hpp"
#include "mavlink/tlog.hpp"
#include "ros/bag_dataset.hpp"
#include "ros/python_rosbag.hpp"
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

test::CommandOutput cli(const std::string& arguments) { return test::runCli(arguments); }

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
                                           "/quadtrack/target/prediction", "/quadtrack/trajectory", "/quadtrack/corridor",
                                           "/quadtrack/status"};

// Whether p lies in one of the boxes (JSON {"min": [..], "max": [..]}) within tolerance_m.
bool insideOne(const Eigen::Vector3d& p, const nlohmann::json& boxes, double tolerance_m) {
  for (const nlohmann::json& box : boxes) {
    const Eigen::Vector3d min(box["min"][0], box["min"][1], box["min"][2]);
    const Eigen::Vector3d max(box["max"][0], box["max"][1], box["max"][2]);
    if ((p.array() >= min.array() - tolerance_m).all() && (p.array() <= max.array() + tolerance_m).all()) return true;
  }
  return false;
}

// One event of the node's log: "[quadtrack_node] T s KIND: DETAIL".
struct NodeEvent {
  double t_s = 0.0;
  std::string kind;
  std::string line;
};

std::vector<NodeEvent> nodeEvents(const std::string& log) {
  const std::regex event(R"(\[quadtrack_node\] ([-0-9.]+) s ([a-z_]+): [^\n]*)");
  std::vector<NodeEvent> events;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), event); it != std::sregex_iterator(); ++it) {
    events.push_back({std::stod((*it)[1]), (*it)[2], it->str()});
  }
  return events;
}

// The node's mission seconds in [0, duration_s] during which its odometry tracked: it holds
// from its start until vio_initialised, and from each odometry_hold, vio_stale, vio_reset or
// vio_restart until vio_recovered. The core plans only while the odometry tracks.
double trackedSeconds(const std::vector<NodeEvent>& events, double duration_s) {
  const std::set<std::string> losses = {"odometry_hold", "vio_stale", "vio_reset", "vio_restart"};
  const std::set<std::string> regains = {"vio_initialised", "vio_recovered"};
  double tracked_s = 0.0;
  bool tracking = false;
  double tracking_since_s = 0.0;
  for (const NodeEvent& event : events) {
    const double t_s = std::clamp(event.t_s, 0.0, duration_s);
    if (regains.count(event.kind) != 0 && !tracking) {
      tracking = true;
      tracking_since_s = t_s;
    } else if (losses.count(event.kind) != 0 && tracking) {
      tracking = false;
      tracked_s += t_s - tracking_since_s;
    }
  }
  if (tracking) tracked_s += duration_s - tracking_since_s;
  return tracked_s;
}

// What the node published (recorded in out_bag) against the run's bag (its truth, its stereo
// stamps): its own count of what it lost (images: at most max_lost_fraction of them), the odometry stamped at control steps on
// the sensors' clock and within 1.5x of the offline VIO's ATE, the target
// within 0.1 m of the truth while tracked, and every planned path inside its corridor.
void checkNodeOutputs(const fs::path& node_log, const std::string& run_bag, const std::string& out_bag,
                      double offline_ate_m, double duration_s, double max_lost_fraction = 0.0) {
  // The node's own count of what it lost: at most max_lost_fraction of the images.
  std::ifstream log(node_log);
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  std::smatch counts;
  ASSERT_TRUE(std::regex_search(text, counts, std::regex("received ([0-9]+) stereo pairs, ([0-9]+) IMU readings; lost ([0-9]+) "
                                                         "images, rejected ([0-9]+) IMU readings")))
      << text.substr(text.size() > 2000 ? text.size() - 2000 : 0);
  std::printf("node: %s\n", counts[0].str().c_str());
  // The node's events (the odometry's losses, the plans' status changes), for the log.
  const std::vector<NodeEvent> events = nodeEvents(text);
  for (const NodeEvent& event : events) std::printf("  %s\n", event.line.c_str());
  EXPECT_LE(std::stoi(counts[3]), max_lost_fraction * 2 * std::stoi(counts[1])) << counts[0];
  EXPECT_EQ(std::stoi(counts[4]), 0) << counts[0];

  BagReader in(run_bag);
  BagReader out(out_bag);
  const BagGroundTruth truth = readBagGroundTruth(in, "/ground_truth/imu");
  const BagGroundTruth odometry = readBagGroundTruth(out, "/quadtrack/odometry");
  ASSERT_GT(odometry.states.size(), 100u);
  // Stamped in the sensors' time: each camera-rate odometry message at a control step (the
  // time its estimate is at: on the 100 Hz grid from the first IMU reading), each IMU-rate
  // one at an IMU reading's stamp, all within the sensors' span.
  std::vector<std::int64_t> imu_stamps;
  for (const BagMessage& message : in.messages({"/imu0"})) imu_stamps.push_back(in.readImu(message).stamp_ns);
  ASSERT_GT(imu_stamps.size(), 100u);
  constexpr std::int64_t kControlPeriodNs = 10'000'000;
  for (const vio::GroundTruthState& state : odometry.states) {
    EXPECT_EQ((state.t_ns - imu_stamps.front()) % kControlPeriodNs, 0) << state.t_ns;
    EXPECT_GE(state.t_ns, imu_stamps.front()) << "before the sensors' first reading";
    EXPECT_LE(state.t_ns, imu_stamps.back()) << "after the sensors' last reading";
  }
  const BagGroundTruth imu_rate = readBagGroundTruth(out, "/quadtrack/odometry/imu_rate");
  const std::set<std::int64_t> imu_stamp_set(imu_stamps.begin(), imu_stamps.end());
  ASSERT_GT(imu_rate.states.size(), 100u);
  for (const vio::GroundTruthState& state : imu_rate.states) EXPECT_EQ(imu_stamp_set.count(state.t_ns), 1u) << state.t_ns;
  // One per reading after the mission's start (the warm-up's first), none lost on the way.
  const double imu_rate_hz = static_cast<double>(imu_rate.states.size() - 1) /
                             (static_cast<double>(imu_rate.states.back().t_ns - imu_rate.states.front().t_ns) * 1e-9);
  EXPECT_NEAR(imu_rate_hz, 200.0, 200.0 * max_lost_fraction + 1.0);
  const vio::TrajectoryEvaluation evaluation = vio::evaluateTrajectory(posesOf(odometry), posesOf(truth));
  ASSERT_TRUE(evaluation.ok()) << evaluation.message;
  testing::Test::RecordProperty("node_ate_m", std::to_string(evaluation.ate_rmse_m));
  testing::Test::RecordProperty("offline_ate_m", std::to_string(offline_ate_m));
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

  // Every planned path (sampled at 20 Hz) inside the corridor of the replan that made it
  // (the same stamp), within the QP's feasibility of the planner's own tests (1e-6 m): the
  // corridor bounds each segment's control points, so its curve (their convex hull).
  const nlohmann::json plans =
      test::pythonBagPlans(out_bag, "/quadtrack/trajectory", "/quadtrack/corridor", "/quadtrack/target");
  std::map<std::int64_t, nlohmann::json> corridor_at;
  for (const nlohmann::json& corridor : plans["corridors"]) corridor_at[corridor["stamp"].get<std::int64_t>()] = corridor["boxes"];
  // A path at each 10 Hz replan while the odometry tracks (80 %: a failed plan is not
  // adopted), and the odometry tracking for at least half of the run. A CI run beside a
  // compiler had 39 paths of 61 with no input lost; its log was not kept (the events are
  // printed above now), so whether its odometry held is not known.
  const double tracked_s = trackedSeconds(events, duration_s);
  std::printf("odometry tracked %.2f s of the mission's %.2f s\n", tracked_s, duration_s);
  EXPECT_GE(tracked_s, 0.5 * duration_s) << "the odometry did not track for half of the run";
  ASSERT_GE(plans["paths"].size(), static_cast<std::size_t>(tracked_s * 10 * 0.8))
      << "replans at 10 Hz while the odometry tracks; the node's log:\n" << text.substr(text.size() > 4000 ? text.size() - 4000 : 0);
  int points = 0;
  for (const nlohmann::json& path : plans["paths"]) {
    const auto corridor = corridor_at.find(path["stamp"].get<std::int64_t>());
    ASSERT_NE(corridor, corridor_at.end()) << "no corridor of stamp " << path["stamp"];
    for (const nlohmann::json& point : path["points"]) {
      const Eigen::Vector3d p(point[0], point[1], point[2]);
      EXPECT_TRUE(insideOne(p, corridor->second, 1e-6)) << p.transpose() << " at stamp " << path["stamp"];
      ++points;
    }
  }
  std::printf("%zu planned paths, %d points, all inside their corridors\n", plans["paths"].size(), points);
  // The target's covariance is the EKF's: x, y and the heading (ROS's rows 0, 1 and 5) a
  // positive-definite block, the known z, roll and pitch zero.
  ASSERT_GT(plans["targets"].size(), 50u);
  for (const nlohmann::json& target : plans["targets"]) {
    const std::vector<double> c = target["covariance"].get<std::vector<double>>();
    ASSERT_EQ(c.size(), 36u);
    Eigen::Matrix3d block;
    const std::array<int, 3> rows = {0, 1, 5};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) block(i, j) = c[static_cast<std::size_t>(rows[i] * 6 + rows[j])];
    }
    EXPECT_TRUE(block.isApprox(block.transpose())) << block;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(block).eigenvalues().minCoeff(), 0.0) << block;
    for (const int known : {2, 3, 4}) {
      for (int k = 0; k < 6; ++k) {
        EXPECT_EQ(c[static_cast<std::size_t>(known * 6 + k)], 0.0) << "row " << known;
        EXPECT_EQ(c[static_cast<std::size_t>(k * 6 + known)], 0.0) << "column " << known;
      }
    }
  }
  // The target's prediction goes with each replan.
  EXPECT_GE(out.messages({"/quadtrack/target/prediction"}).size(), plans["paths"].size());
}

// The run the played-bag test plays (paper_open_room, its bag with the Kalibr files beside it)
// and the offline VIO's ATE on that bag, in `folder`.
constexpr double kPlayedRunDuration_s = test::kUnderSanitizer ? 4.0 : 8.0;
constexpr const char* kOfflineAteFile = "offline_ate.txt";  // written last: its presence means done

double makePlayedRun(const fs::path& folder) {
  fs::remove_all(folder);
  fs::create_directories(folder);
  const test::CommandOutput run = cli(fmt::format("run paper_open_room --duration {} --no-plots --no-mcap --out {} --bag {}",
                                                  kPlayedRunDuration_s, (folder / "run").string(), (folder / "run.bag").string()));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const test::CommandOutput offline = cli("vio " + (folder / "run.bag").string() + " --gt");
  EXPECT_EQ(offline.exit_code, 0) << offline.output;
  const double offline_ate_m = ateOf(offline.output);
  EXPECT_TRUE(std::isfinite(offline_ate_m)) << offline.output;
  if (std::isfinite(offline_ate_m)) std::ofstream(folder / kOfflineAteFile) << fmt::format("{:.17g}\n", offline_ate_m);
  return offline_ate_m;
}

// The folder ctest's fixture made the played run in (QUADTRACK_PLAYED_RUN, set by
// tests/CMakeLists.txt), or none.
std::optional<fs::path> fixtureFolder() {
  const char* folder = std::getenv("QUADTRACK_PLAYED_RUN");
  if (folder == nullptr || *folder == '\0') return std::nullopt;
  return fs::path(folder);
}

// Makes the played run ahead, as ctest's fixture (FIXTURES_SETUP): the serial test that plays
// it then spends its time alone on the machine playing, not making it (10 s of its 25).
// Without ctest it makes one in a folder of its own, with the same checks.
TEST(QuadtrackNodePlayedRun, RecordsTheRunsBagAndTheOfflineVioOnIt) {
  const fs::path folder = fixtureFolder().value_or(fs::temp_directory_path() / ("quadtrack_played_" + std::to_string(::getpid())));
  const double offline_ate_m = makePlayedRun(folder);
  EXPECT_TRUE(std::isfinite(offline_ate_m));
  EXPECT_TRUE(fs::exists(folder / "camchain-imucam-run.yaml"));
  EXPECT_TRUE(fs::exists(folder / "imu-run.yaml"));
  if (!fixtureFolder()) fs::remove_all(folder);
}

// The run's bag through the node at real time: the odometry stamped in the sensors' time and
// as accurate as the offline VIO on the same bag (within
// 1.5x: the node's IMU and images meet in another order than the offline reader's), the
// target within 0.1 m of the truth while it is tracked, every planned path inside the
// corridor of its replan, and a status with no image lost: the node keeps up at 30 Hz stereo
// and 200 Hz IMU with the machine's two cores to itself and the player (ctest runs it alone).
TEST_F(QuadtrackNode, TracksAPlayedRunAsTheOfflineVioDoes) {
  // The fixture's run when ctest made it, else one made here.
  fs::path played_run = folder_;
  double offline_ate_m = NAN;
  if (const std::optional<fs::path> fixture = fixtureFolder(); fixture && fs::exists(*fixture / kOfflineAteFile)) {
    played_run = *fixture;
    std::ifstream(played_run / kOfflineAteFile) >> offline_ate_m;
  } else {
    offline_ate_m = makePlayedRun(played_run);
  }
  ASSERT_TRUE(std::isfinite(offline_ate_m));
  const auto in_played = [&played_run](const std::string& name) { return (played_run / name).string(); };

  test::RosProcess node = master_->spawn(
      {QUADTRACK_NODE, "__name:=quadtrack", "_scenario:=paper_open_room", "_calib:=" + in_played("camchain-imucam-run.yaml"),
       "_imu_calib:=" + in_played("imu-run.yaml"), "_cam0_topic:=/cam0/image_raw", "_cam1_topic:=/cam1/image_raw",
       "_imu_topic:=/imu0", "_color_topic:=/tag_camera/image_raw"},
      "node");
  test::RosProcess recorder = master_->record(file("out.bag"), kOutputs);
  ASSERT_TRUE(master_->waitForSubscriber(kOutputs, "/quadtrack_test_record", 30.0));
  const std::string rate = test::kUnderSanitizer ? "0.25" : "1";
  test::RosProcess play = master_->play(in_played("run.bag"), {"--wait-for-subscribers", "-r", rate},
                                        {"/cam0/image_raw", "/cam1/image_raw", "/imu0", "/tag_camera/image_raw"});
  const std::optional<int> played = play.wait(300.0);
  ASSERT_TRUE(played.has_value()) << "rosbag play did not finish";
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the node's last frames, the recorder's last writes
  EXPECT_EQ(node.stop(SIGINT), 0);
  recorder.stop(SIGINT);
  checkNodeOutputs(master_->home() / "node.log", in_played("run.bag"), file("out.bag"), offline_ate_m, kPlayedRunDuration_s);
  if (!HasFailure()) fs::remove_all(played_run);  // 240 MB of bag; kept when a check failed, to look at
}

// The node on the simulator, live: `run --ros` publishes the rendered sensors on the D435i's
// topics (the node's defaults: no remapping) and the rig's Kalibr files, and the node tracks
// as on the played bag. The run also records its bag (the same clock), for the truth and the
// offline VIO to compare with.
TEST_F(QuadtrackNode, TracksTheSimulatorLiveOnTheD435iTopicsOfRunRos) {
  const double duration_s = 6.0;
  test::RosProcess run = master_->spawn({QUADTRACK_CLI, "run", "paper_open_room", "--duration", fmt::format("{}", duration_s),
                                         "--no-plots", "--no-mcap", "--out", file("run"), "--bag", file("run.bag"), "--ros",
                                         "--ros-wait", "60"},
                                        "run");
  const fs::path camchain = folder_ / "run" / "camchain-imucam-ros.yaml";
  for (int i = 0; i < 300 && !fs::exists(camchain) && run.running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(fs::exists(camchain)) << "run --ros wrote no Kalibr files";
  // The recorder first, subscribed before the node starts: the run starts publishing as soon
  // as the node subscribes.
  test::RosProcess recorder = master_->record(file("out.bag"), kOutputs);
  ASSERT_TRUE(master_->waitForSubscriber(kOutputs, "/quadtrack_test_record", 30.0));
  test::RosProcess node = master_->spawn({QUADTRACK_NODE, "__name:=quadtrack", "_scenario:=paper_open_room",
                                          "_calib:=" + camchain.string(), "_imu_calib:=" + file("run/imu-ros.yaml")},
                                         "node");
  const std::optional<int> ran = run.wait(300.0);
  ASSERT_TRUE(ran.has_value()) << "run --ros did not finish";
  EXPECT_EQ(*ran, 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the node's last frames, the recorder's last writes
  EXPECT_EQ(node.stop(SIGINT), 0);
  recorder.stop(SIGINT);
  const test::CommandOutput offline = cli("vio " + file("run.bag") + " --gt");
  ASSERT_EQ(offline.exit_code, 0) << offline.output;
  const double offline_ate_m = ateOf(offline.output);
  ASSERT_TRUE(std::isfinite(offline_ate_m)) << offline.output;
  // The simulator renders while the node runs, on the same two cores as another test of the
  // suite: a pair lost to a full queue when all three compute at once is counted, and allowed
  // up to 2 %. With ~image_queue 5 a CI run lost 6 pairs of 226 and two busy loops beside the
  // test cost 3 pairs in each of three runs; with the default 20, none in six runs.
  checkNodeOutputs(master_->home() / "node.log", file("run.bag"), file("out.bag"), offline_ate_m, duration_s, 0.02);
}

// The vehicle's side of a .tlog (`quadtrack sitl`'s vehicle.tlog): the frames decoded, in order.
std::vector<std::pair<std::uint64_t, mavlink::Frame>> framesOf(const fs::path& tlog) {
  std::vector<std::pair<std::uint64_t, mavlink::Frame>> frames;
  mavlink::FrameParser parser;
  for (const mavlink::TlogRecord& record : mavlink::readTlog(tlog.string())) {
    for (mavlink::Frame& frame : parser.feed(record.frame)) frames.emplace_back(record.time_us, std::move(frame));
  }
  return frames;
}

// The node drives a flight controller over MAVLink (~mavlink): `quadtrack sitl` (PX4's
// offboard rules, the vehicle's physics) gets the setpoint stream, is asked for OFFBOARD after
// a second of it (PX4 refuses it before), and holds when the node asks as it stops; the setpoints come at
// the stream's 50 Hz (the link's thread) from the control step's 100 Hz references.
TEST_F(QuadtrackNode, DrivesAFlightControllerInOffboardOverMavlink) {
  const test::CommandOutput run =
      cli(fmt::format("run paper_open_room --duration 6 --no-plots --no-mcap --out {} --bag {}", file("run"), file("run.bag")));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  test::RosProcess sitl = master_->spawn({QUADTRACK_CLI, "sitl", "paper_open_room", "--mavlink", "udpin://127.0.0.1:0",
                                          "--out", file("sitl")},
                                         "sitl");
  std::smatch port;
  for (int i = 0; i < 100; ++i) {
    std::ifstream log(master_->home() / "sitl.log");
    const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    if (std::regex_search(text, port, std::regex("udpin://127\\.0\\.0\\.1:([0-9]+)"))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(port.empty()) << "sitl printed no port";
  const std::string link = "udp://127.0.0.1:" + port[1].str();
  test::RosProcess node = master_->spawn(
      {QUADTRACK_NODE, "__name:=quadtrack", "_scenario:=paper_open_room", "_calib:=" + file("camchain-imucam-run.yaml"),
       "_imu_calib:=" + file("imu-run.yaml"), "_cam0_topic:=/cam0/image_raw", "_cam1_topic:=/cam1/image_raw",
       "_imu_topic:=/imu0", "_color_topic:=/tag_camera/image_raw", "_mavlink:=" + link,
       "_mavlink_tlog:=" + file("companion.tlog")},
      "node");
  test::RosProcess play = master_->play(file("run.bag"), {"--wait-for-subscribers"},
                                        {"/cam0/image_raw", "/cam1/image_raw", "/imu0", "/tag_camera/image_raw"});
  // Stopped while the bag still plays, so that the stream is live and only the node's hold
  // (not the vehicle's own offboard-loss rule) can make the vehicle hold.
  std::this_thread::sleep_for(std::chrono::milliseconds(5500));
  EXPECT_EQ(node.stop(SIGINT), 0);  // after its hold request
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the vehicle's next 1 Hz heartbeat tells the mode
  sitl.stop(SIGINT);
  ASSERT_TRUE(play.wait(60.0).has_value()) << "rosbag play did not finish";

  std::ifstream node_log(master_->home() / "node.log");
  const std::string node_text((std::istreambuf_iterator<char>(node_log)), std::istreambuf_iterator<char>());
  EXPECT_NE(node_text.find("mavlink: offboard"), std::string::npos) << node_text.substr(0, 3000);
  EXPECT_NE(node_text.find("mavlink: the vehicle holds"), std::string::npos) << node_text.substr(0, 3000);
  const mavlink::MessageCatalog catalog;
  std::vector<std::uint64_t> setpoint_times;
  std::optional<std::uint64_t> offboard_since;
  std::uint32_t last_mode = 0;
  for (const auto& [time_us, frame] : framesOf(folder_ / "sitl" / "vehicle.tlog")) {
    if (frame.header.component_id == mavlink::kCompIdOnboardComputer &&
        mavlink::decodeMessage<mavlink::SetPositionTargetLocalNed>(frame, catalog)) {
      setpoint_times.push_back(time_us);
    }
    if (frame.header.component_id != mavlink::kCompIdAutopilot) continue;
    if (const auto heartbeat = mavlink::decodeMessage<mavlink::Heartbeat>(frame, catalog)) {
      last_mode = heartbeat->custom_mode;
      if (!offboard_since && last_mode == mavlink::px4CustomMode(mavlink::Px4MainMode::kOffboard)) offboard_since = time_us;
    }
  }
  ASSERT_GT(setpoint_times.size(), 100u);
  ASSERT_TRUE(offboard_since.has_value()) << "the vehicle never reported OFFBOARD";
  // In OFFBOARD only after the stream had run (PX4's rule, which the vehicle enforces).
  EXPECT_GE(*offboard_since, setpoint_times.front() + 900'000);
  EXPECT_EQ(last_mode, mavlink::px4CustomMode(mavlink::Px4MainMode::kAuto, mavlink::Px4AutoMode::kLoiter)) << "not holding at the end";
  const double stream_s = static_cast<double>(setpoint_times.back() - setpoint_times.front()) * 1e-6;
  const double rate_hz = static_cast<double>(setpoint_times.size() - 1) / stream_s;
  std::printf("%zu setpoints over %.2f s (%.1f Hz); OFFBOARD %.2f s after the first\n", setpoint_times.size(), stream_s, rate_hz,
              static_cast<double>(*offboard_since - setpoint_times.front()) * 1e-6);
  EXPECT_NEAR(rate_hz, 50.0, 2.5);  // the link's own thread paces it, not the cameras' callbacks
  // The companion's own log: its first OFFBOARD request after a second of stream, and a hold
  // request of its own, which the vehicle accepted.
  std::optional<std::uint64_t> first_setpoint_us, first_offboard_request_us, hold_request_us;
  bool hold_accepted = false;
  for (const auto& [time_us, frame] : framesOf(file("companion.tlog"))) {
    const bool ours = frame.header.component_id == mavlink::kCompIdOnboardComputer;
    if (ours && !first_setpoint_us && mavlink::decodeMessage<mavlink::SetPositionTargetLocalNed>(frame, catalog)) first_setpoint_us = time_us;
    const auto command = ours ? mavlink::decodeMessage<mavlink::CommandLong>(frame, catalog) : std::nullopt;
    if (command && command->command == mavlink::kCmdDoSetMode) {
      const auto main = static_cast<mavlink::Px4MainMode>(static_cast<std::uint8_t>(command->param2));
      if (main == mavlink::Px4MainMode::kOffboard && !first_offboard_request_us) first_offboard_request_us = time_us;
      if (main == mavlink::Px4MainMode::kAuto) hold_request_us = time_us;
    }
    const auto ack = ours ? std::nullopt : mavlink::decodeMessage<mavlink::CommandAck>(frame, catalog);
    if (ack && hold_request_us && time_us >= *hold_request_us && ack->command == mavlink::kCmdDoSetMode) {
      hold_accepted = ack->result == mavlink::kResultAccepted;
    }
  }
  ASSERT_TRUE(first_setpoint_us && first_offboard_request_us);
  EXPECT_GE(*first_offboard_request_us, *first_setpoint_us + 1'000'000);
  ASSERT_TRUE(hold_request_us.has_value()) << "the node asked for no hold";
  EXPECT_TRUE(hold_accepted);
}

// A ~mavlink that is no MAVLink URL: the node says which parameter and exits 2 (bad input).
TEST_F(QuadtrackNode, RefusesABadMavlinkParameter) {
  const test::CommandOutput run =
      cli(fmt::format("run paper_open_room --duration 0.5 --odometry truth --no-plots --no-mcap --out {} --bag {}", file("run"),
                      file("run.bag")));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  test::RosProcess node = master_->spawn({QUADTRACK_NODE, "__name:=quadtrack", "_calib:=" + file("camchain-imucam-run.yaml"),
                                          "_mavlink:=tcp://127.0.0.1:14540"},
                                         "node");
  const std::optional<int> exited = node.wait(30.0);
  ASSERT_TRUE(exited.has_value());
  EXPECT_EQ(*exited, 2);
  std::ifstream log(master_->home() / "node.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("~mavlink: expected udp://HOST:PORT or udpin://[HOST]:PORT, got 'tcp://127.0.0.1:14540'"), std::string::npos)
      << text;
}

// Without a master, run --ros says so and exits 2 before the run starts.
TEST(RunRos, RefusesToStartWithoutAMaster) {
  const test::CommandOutput refused =
      test::runCommand("ROS_MASTER_URI=http://127.0.0.1:1 " + std::string(QUADTRACK_CLI) +
                       " run paper_open_room --duration 1 --no-plots --no-mcap --ros --out " +
                       (fs::temp_directory_path() / ("quadtrack_run_ros_" + std::to_string(::getpid()))).string() + " 2>&1");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("no ROS master"), std::string::npos) << refused.output;
  fs::remove_all(fs::temp_directory_path() / ("quadtrack_run_ros_" + std::to_string(::getpid())));
}

}  // namespace
}  // namespace quadtrack::ros
