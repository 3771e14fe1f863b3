#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/cli_parsing.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "map/pcd_io.hpp"
#include "vio/euroc_dataset.hpp"
#include "support/tag_image.hpp"
#include "support/command_output.hpp"
#include "support/sanitizer.hpp"

#include <opencv2/imgcodecs.hpp>

namespace quadtrack::apps {
namespace {

using CommandResult = test::CommandOutput;
using test::runCli;

// A 4 m × 2 m × 2 m room; `world_extra` are further lines of the world section.
std::string roomScenario(const std::string& name, const std::string& world_extra) {
  return "version: 1\nname: " + name + R"(
duration: 10
seed: 0
world:
  bounds: {min: [0, 0, 0], max: [4, 2, 2]}
  resolution: 0.1
)" + world_extra + R"(uav:
  start: {position: [0.5, 1.0, 1.0], yaw: 0}
  radius: 0.2
  limits: {velocity: 1, acceleration: 1}
target:
  tag: {family: tag36h11, id: 3, size: 0.2}
  height: 0.2
  path: {speed: 0.2, waypoints: [[3.5, 1.0]]}
tracking:
  offset: [0, 0, 0.8]
  weights: {tracking: 0.1, length: 0.01}
)";
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("quadtrack_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::string file(const std::string& name) const { return (folder_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }
  std::filesystem::path folder_;
};

TEST_F(CliTest, HelpExplainsEveryOption) {
  const CommandResult help = runCli("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("corridor"), std::string::npos);
  const CommandResult corridor_help = runCli("corridor --help");
  EXPECT_EQ(corridor_help.exit_code, 0);
  for (const char* option : {"--from", "--to", "--json", "--max-box-size", "--max-expansions", "--endpoint-radius"}) {
    EXPECT_NE(corridor_help.output.find(option), std::string::npos) << option;
  }
}

TEST_F(CliTest, CorridorOnTheBuiltinScenarioWritesJson) {
  const CommandResult run = runCli("corridor paper_obstacles --json " + file("out.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("corridor:"), std::string::npos) << run.output;
  std::ifstream in(file("out.json"));
  const nlohmann::json json = nlohmann::json::parse(in);
  EXPECT_EQ(json["status"], "ok");
  EXPECT_GT(json["path"].size(), 10u);
  EXPECT_GE(json["boxes"].size(), 2u);
  EXPECT_EQ(json["boxes"][0]["min"].size(), 3u);
  EXPECT_TRUE(json["timing_ms"]["astar"].is_number());
  EXPECT_TRUE(json["timing_ms"]["corridor"].is_number());
  EXPECT_EQ(json["path"][0], nlohmann::json({0.1, 0.0, 0.5}));
}

TEST_F(CliTest, ExitCodes) {
  // 1: no path, with a status in the JSON.
  const std::string walled =
      write("walled.yaml", roomScenario("walled", "  obstacles:\n    - {min: [1.9, 0, 0], max: [2.1, 2, 2]}\n"));
  const CommandResult none = runCli("corridor " + walled + " --json " + file("none.json"));
  EXPECT_EQ(none.exit_code, 1) << none.output;
  std::ifstream in(file("none.json"));
  EXPECT_EQ(nlohmann::json::parse(in)["status"], "unreachable");

  // 1 also for a goal with no free voxel near it, written to the JSON as such.
  const CommandResult blocked =
      runCli("corridor paper_obstacles --to 4.15,-1.0,1.2 --endpoint-radius 0.1 --json " + file("blocked.json"));
  EXPECT_EQ(blocked.exit_code, 1) << blocked.output;
  std::ifstream blocked_in(file("blocked.json"));
  EXPECT_EQ(nlohmann::json::parse(blocked_in)["status"], "goal_blocked");

  // Extreme but valid limits are clamped, not undefined behaviour.
  for (const char* extreme : {"--max-box-size 1e10", "--endpoint-radius 1e300", "--max-box-size 0.01"}) {
    const CommandResult run = runCli(std::string("corridor paper_obstacles ") + extreme);
    EXPECT_EQ(run.exit_code, 0) << extreme << "\n" << run.output;
  }

  // 2: bad input of every kind, each with a message that names it.
  const std::string broken = write("broken.yaml", "version: 1\nname: [unclosed\n");
  const std::pair<std::string, std::string> bad_inputs[] = {
      {"corridor " + broken, "broken.yaml:"},
      {"corridor " + write("empty.yaml", ""), "empty"},
      {"corridor no_such_scenario", "no_such_scenario"},
      {"corridor paper_obstacles --from 1,2", "--from"},
      {"corridor paper_obstacles --to 1,2,nan", "--to"},
      {"corridor paper_obstacles --from 50,0,1", "--from"},
      {"corridor paper_obstacles --max-box-size -1", "max_box_size"},
      {"corridor paper_obstacles --bogus", "bogus"},
      {"corridor", "scenario"},
      {"corridor /dev/zero", "not a regular file"},
      {"corridor " + folder_.string(), "not a regular file"},
      {"", "subcommand"},
  };
  for (const auto& [arguments, expected] : bad_inputs) {
    const CommandResult bad = runCli(arguments);
    EXPECT_EQ(bad.exit_code, 2) << arguments << "\n" << bad.output;
    EXPECT_NE(bad.output.find(expected), std::string::npos) << arguments << "\n" << bad.output;
  }
}

// A point-cloud map named by the scenario (relative to its folder) blocks like boxes do:
// a wall of points across the room leaves no path, and without it there is one.
TEST_F(CliTest, PointCloudMapFromTheScenario) {
  std::vector<Eigen::Vector3d> wall;
  for (double y = 0.01; y < 2.0; y += 0.05) {
    for (double z = 0.01; z < 2.0; z += 0.05) wall.emplace_back(2.0, y, z);
  }
  map::writePcdFile(file("wall.pcd"), wall, map::PcdEncoding::kBinary);
  const std::string scenario_text = roomScenario("cloud", "  obstacles: []\n  pointcloud: wall.pcd\n");
  const CommandResult walled = runCli("corridor " + write("cloud.yaml", scenario_text));
  EXPECT_EQ(walled.exit_code, 1) << walled.output;
  std::filesystem::remove(file("wall.pcd"));
  const CommandResult missing = runCli("corridor " + file("cloud.yaml"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("wall.pcd"), std::string::npos) << missing.output;
  map::writePcdFile(file("wall.pcd"), {{3.9, 1.9, 1.9}}, map::PcdEncoding::kAscii);
  EXPECT_EQ(runCli("corridor " + file("cloud.yaml")).exit_code, 0);
}

TEST_F(CliTest, PlanWritesTheTrajectoryAndDumpsTheQps) {
  const CommandResult run =
      runCli("plan paper_obstacles --time 5 --json " + file("plan.json") + " --dump-qp " + file("qps"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(file("plan.json"));
  const nlohmann::json plan = nlohmann::json::parse(in);
  EXPECT_EQ(plan["status"], "ok");
  ASSERT_GE(plan["segments"].size(), 1u);
  EXPECT_EQ(plan["segments"][0]["control_points"].size(), 8u);  // degree 7
  // Each segment names its cube, in order and all of them (a split boundary segment shares one).
  int previous_cube = 0;
  for (const auto& segment : plan["segments"]) {
    const int cube = segment["cube"];
    EXPECT_TRUE(cube == previous_cube || cube == previous_cube + 1) << cube;
    previous_cube = cube;
  }
  EXPECT_EQ(plan["segments"].front()["cube"], 0);
  EXPECT_EQ(plan["segments"].back()["cube"].get<std::size_t>() + 1, plan["corridor"].size());
  double duration = 0.0;
  for (const auto& segment : plan["segments"]) duration += segment["duration"].get<double>();
  EXPECT_GE(duration, 3.0 - 1e-9);  // at least the horizon
  for (const char* key : {"snap", "tracking", "length"}) EXPECT_TRUE(plan["cost"][key].is_number()) << key;
  for (const char* key : {"astar", "corridor", "qp", "total"}) EXPECT_TRUE(plan["timing_ms"][key].is_number()) << key;
  // The visibility band's slacks are variables of x and y after the curve's (bezier_qp.hpp).
  const std::size_t band_samples = plan["visibility"]["band_samples"];
  EXPECT_GE(band_samples, 1u);
  EXPECT_LE(band_samples, 6u);  // 1.5 s of samples 0.25 s apart
  EXPECT_GE(plan["visibility"]["excess_m"].get<double>(), 0.0);
  for (const char* axis : {"qp_x.json", "qp_y.json", "qp_z.json"}) {
    std::ifstream qp_in((folder_ / "qps" / axis).string());
    const nlohmann::json qp = nlohmann::json::parse(qp_in);
    const std::size_t n = qp["n"];
    const std::size_t m = qp["m"];
    EXPECT_EQ(n, 8u * plan["segments"].size() + (std::string(axis) == "qp_z.json" ? 0 : band_samples)) << axis;
    EXPECT_EQ(qp["P"]["indptr"].size(), n + 1);
    EXPECT_EQ(qp["A"]["indptr"].size(), n + 1);
    EXPECT_EQ(qp["l"].size(), m);
    EXPECT_EQ(qp["u"].size(), m);
    EXPECT_EQ(qp["q"].size(), n);
    // Upper triangle only: every entry's row index is at most its column.
    for (std::size_t col = 0; col < n; ++col) {
      for (std::size_t k = qp["P"]["indptr"][col]; k < qp["P"]["indptr"][col + 1].get<std::size_t>(); ++k) {
        EXPECT_LE(qp["P"]["indices"][k].get<std::size_t>(), col);
      }
    }
  }
  EXPECT_EQ(runCli("plan paper_obstacles --time -1").exit_code, 2);
  EXPECT_EQ(runCli("plan paper_obstacles --degree 4").exit_code, 2);
  EXPECT_EQ(runCli("plan paper_obstacles --from 99,0,1").exit_code, 2);
  EXPECT_EQ(runCli("plan paper_obstacles --time 5 --free-end").exit_code, 0);
}

// Without --horizon the scenario's planner.horizon holds (obstacle_course_1ms: 1 s); the
// flag's value used to override it with 3 s.
TEST_F(CliTest, PlanUsesTheScenariosHorizonUnlessTold) {
  const auto plannedDuration = [this](const std::string& extra) {
    const CommandResult run = runCli("plan obstacle_course_1ms --time 0 --json " + file("plan.json") + extra);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    std::ifstream in(file("plan.json"));
    const nlohmann::json plan = nlohmann::json::parse(in);
    double duration = 0.0;
    for (const auto& segment : plan["segments"]) duration += segment["duration"].get<double>();
    return duration;
  };
  const double scenarios = plannedDuration("");
  EXPECT_GE(scenarios, 1.0 - 1e-9);
  EXPECT_LT(scenarios, 3.0);
  EXPECT_GE(plannedDuration(" --horizon 3"), 3.0 - 1e-9);
}

TEST_F(CliTest, SweepWeightsWritesTheSixCasesInOrder) {
  const CommandResult run = runCli("sweep-weights paper_obstacles --json " + file("sweep.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(file("sweep.json"));
  const nlohmann::json sweep = nlohmann::json::parse(in);
  ASSERT_EQ(sweep["cases"].size(), 6u);
  const double lambda1[] = {0.0, 1e-4, 1e-4, 1e-3, 1e-1, 1.0};
  const double lambda2[] = {0.0, 1e-2, 1.0, 1e-4, 1e-2, 2.0};
  for (std::size_t k = 0; k < 6; ++k) {
    const nlohmann::json& c = sweep["cases"][k];
    EXPECT_EQ(c["lambda1"].get<double>(), lambda1[k]) << k;
    EXPECT_EQ(c["lambda2"].get<double>(), lambda2[k]) << k;
    EXPECT_EQ(c["status"], "ok") << k;
    EXPECT_GT(c["length"].get<double>(), 0.0) << k;
    EXPECT_GT(c["mean_distance"].get<double>(), 0.0) << k;
  }
  EXPECT_EQ(runCli("sweep-weights paper_obstacles --from 1,2").exit_code, 2);
  EXPECT_EQ(runCli("sweep-weights no_such_scenario").exit_code, 2);
}

// A rendered tag at a known pose: detect finds it, and with intrinsics and size the pose
// in the JSON is the rendered one (corner noise ~0.15 px at 1 m with f = 500 px moves the
// tag by millimetres).
TEST_F(CliTest, DetectWritesDetectionsAndPoses) {
  common::PinholeCamera camera;
  camera.fx = 500.0, camera.fy = 500.0, camera.cx = 320.0, camera.cy = 240.0;
  test::TagScene scene;
  scene.id = 7;
  scene.tag_size = 0.15;
  scene.T_cam_tag.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  scene.T_cam_tag.translation() = Eigen::Vector3d(0.05, -0.03, 1.0);
  ASSERT_TRUE(cv::imwrite(file("tag.png"), test::renderTagImage(scene, camera)));
  const CommandResult run = runCli("detect " + file("tag.png") + " --decimate 1 --tag-size 0.15 --intrinsics 500,500,320,240 --json " +
                                   file("tags.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(file("tags.json"));
  const nlohmann::json json = nlohmann::json::parse(in);
  ASSERT_EQ(json["detections"].size(), 1u);
  const nlohmann::json& detection = json["detections"][0];
  EXPECT_EQ(detection["id"], 7);
  EXPECT_EQ(detection["corners"].size(), 4u);
  ASSERT_EQ(detection["pose"]["status"], "ok") << detection.dump();
  const std::vector<double> t = detection["pose"]["t_cam_tag"];
  EXPECT_LT((Eigen::Vector3d(t[0], t[1], t[2]) - scene.T_cam_tag.translation()).norm(), 0.01);
  const std::vector<double> q = detection["pose"]["q_cam_tag"];
  EXPECT_LT(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).angularDistance(Eigen::Quaterniond(scene.T_cam_tag.linear())), 0.03);
  EXPECT_TRUE(json["timing_ms"].is_number());
  // Without intrinsics: detections but no pose.
  ASSERT_EQ(runCli("detect " + file("tag.png") + " --json " + file("plain.json")).exit_code, 0);
  std::ifstream plain_in(file("plain.json"));
  EXPECT_FALSE(nlohmann::json::parse(plain_in)["detections"][0].contains("pose"));

  EXPECT_EQ(runCli("detect " + file("missing.png")).exit_code, 2);
  EXPECT_EQ(runCli("detect " + write("text.png", "not an image")).exit_code, 2);
  EXPECT_EQ(runCli("detect " + file("tag.png") + " --intrinsics 1,2,3").exit_code, 2);
  EXPECT_EQ(runCli("detect " + file("tag.png") + " --family tag99h9").exit_code, 2);
  EXPECT_EQ(runCli("detect " + file("tag.png") + " --refine-edges maybe").exit_code, 2);
  EXPECT_EQ(runCli("detect " + file("tag.png") + " --tag-size -1 --intrinsics 500,500,320,240").exit_code, 2);
}

// A short excitation flight: the dataset reads back with the stream sizes the rates give,
// the rig's calibration (its cameras' time shift included), and physically consistent IMU
// data: at rest at the start, so the accelerometer's mean over the first 0.2 s reads
// gravity, |f| = g within the rotor vibration's residue (a 1.3 m/s² RMS tone at its 88.6 Hz
// alias averages to under 0.05 m/s² over 40 samples) and the noise (0.02/√40 m/s²).
TEST_F(CliTest, RenderWritesAEurocDataset) {
  const CommandResult run = runCli("render paper_open_room --duration 0.5 --out " + file("dataset"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const vio::EurocDataset dataset = vio::readEurocDataset(file("dataset"));
  ASSERT_EQ(dataset.cameras.size(), 2u);
  EXPECT_EQ(dataset.cameras[0].width, 640);
  // The rig as its calibration reports it: the pair mounted off by a common error, so its
  // 50 mm baseline stays exact (rectified, as the D435i's).
  EXPECT_NEAR((dataset.cameras[0].T_body_cam.translation() - dataset.cameras[1].T_body_cam.translation()).norm(), 0.05,
              1e-12);
  EXPECT_DOUBLE_EQ(dataset.cameras[0].timeshift_cam_imu_s, -0.003);
  // 30 Hz over [0, 0.5] s, stamped 3 ms late: the frame at 0.5 s would come after the last IMU reading.
  EXPECT_EQ(dataset.images[0].size(), 15u);
  EXPECT_EQ(dataset.images[1].size(), 15u);
  EXPECT_EQ(dataset.images[0][1].t_ns - dataset.imu_samples.front().t_ns, 33'333'333 + 3'000'000);
  EXPECT_EQ(dataset.imu_samples.size(), 101u);  // 200 Hz
  EXPECT_EQ(dataset.ground_truth.size(), 101u);
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();
  for (int k = 0; k < 40; ++k) mean_accel += dataset.imu_samples[k].accel_imu / 40.0;
  EXPECT_NEAR(mean_accel.norm(), 9.81, 0.06);
  const common::GrayImage left = vio::loadEurocImage(dataset.images[0][5]);
  const common::GrayImage right = vio::loadEurocImage(dataset.images[1][5]);
  EXPECT_NE(left, right);
  EXPECT_EQ(runCli("render paper_open_room --duration -1 --out " + file("bad")).exit_code, 2);
  // The scenario's simulation section sets the rates.
  std::string scenario = common::readFile(std::string(QUADTRACK_SOURCE_DIR) + "/scenarios/paper_open_room.yaml", 1 << 20);
  scenario += "simulation:\n  imu: {rate: 100}\n  cameras: {rate: 10}\n";
  ASSERT_EQ(runCli("render " + write("slow.yaml", scenario) + " --duration 0.5 --out " + file("slow")).exit_code, 0);
  const vio::EurocDataset slow = vio::readEurocDataset(file("slow"));
  EXPECT_EQ(slow.images[0].size(), 5u);  // 10 Hz, the frame at 0.5 s again past the IMU
  EXPECT_EQ(slow.imu_samples.size(), 51u);
  EXPECT_EQ(slow.imu.rate_hz, 100.0);
  scenario += "  quadrotor: {mass: -1}\n";
  EXPECT_EQ(runCli("render " + write("bad.yaml", scenario) + " --duration 0.5 --out " + file("bad2")).exit_code, 2);
  EXPECT_EQ(runCli("render paper_open_room --duration 0.1").exit_code, 2);  // --out is required
}

TEST(ParseNumberList, CountsAndNamesTheOption) {
  EXPECT_EQ(parseNumberList("1,2,3,4", 4, "--intrinsics", "fx,fy,cx,cy"), std::vector<double>({1, 2, 3, 4}));
  try {
    parseNumberList("1,2", 4, "--intrinsics", "fx,fy,cx,cy");
    FAIL() << "no error";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("--intrinsics: expected fx,fy,cx,cy (4 numbers)"), std::string::npos);
  }
}

TEST(ParsePoint, AcceptsThreeNumbersOnly) {
  EXPECT_EQ(parsePoint("1,-2.5,3e-1", "--from"), Eigen::Vector3d(1, -2.5, 0.3));
  for (const char* bad : {"", "1,2", "1,2,3,4", "1,,3", "a,b,c", "1,2,3 ", "1;2;3", "1,2,inf"}) {
    EXPECT_THROW(parsePoint(bad, "--from"), common::InputError) << bad;
  }
}

// `quadtrack run`: the run output of the design, and bad input as exit 2 with the option.
TEST_F(CliTest, RunWritesTheRunOutputAndTheFigures) {
  const std::string out = file("run");
  const CommandResult run = runCli("run paper_open_room --duration 2 --target truth --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("tracking error xy"), std::string::npos) << run.output;
  for (const char* name : {"summary.json", "timeseries.csv", "events.csv", "replans.csv", "trajectories.jsonl",
                           "uav_truth.tum", "target_truth.tum", "trajectory_3d.svg", "trajectory_top.svg",
                           "tracking_error.svg", "position_xyz.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / name)) << name;
  }
  std::ifstream summary_file(std::filesystem::path(out) / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["scenario"], "paper_open_room");
  EXPECT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 2.0);
  EXPECT_EQ(summary["collisions"].get<int>(), 0);
  // The effective options, with the duration from the command line.
  EXPECT_EQ(summary["options"]["duration"], 2.0);
  EXPECT_EQ(summary["options"]["target"], "truth");
  EXPECT_EQ(summary["options"]["loop"]["control_rate"], 100.0);
  // The default odometry is the VIO: it initialises within the first second and its figures
  // are in the summary; the estimate it flew on is uav_estimate.tum.
  EXPECT_EQ(summary["options"]["odometry"]["source"], "vio");
  ASSERT_TRUE(summary.contains("vio")) << summary.dump(2);
  EXPECT_EQ(summary["vio"]["resets"], 0);
  EXPECT_GE(summary["vio"]["frames"].get<int>(), 55);  // 30 Hz for 2 s, less the last latency
  EXPECT_EQ(summary["events"]["vio_initialised"], 1);
  for (const char* name : {"uav_estimate.tum", "odometry_top.svg", "odometry_error.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / name)) << name;
  }

  // A scenario's `loop:` section reaches the run; a combination out of range names the section.
  const std::string room = common::readFile(std::string(QUADTRACK_SOURCE_DIR) + "/scenarios/paper_open_room.yaml", 1 << 20);
  const std::string held = write("held.yaml", room + "loop: {hold_after: 2.5, replan_rate: 5}\n");
  ASSERT_EQ(runCli("run " + held + " --duration 1 --odometry truth --target truth --no-plots --out " + file("held")).exit_code,
            0);
  std::ifstream held_file(std::filesystem::path(file("held")) / "summary.json");
  const nlohmann::json held_summary = nlohmann::json::parse(held_file);
  EXPECT_EQ(held_summary["options"]["loop"]["hold_after"], 2.5);
  EXPECT_EQ(held_summary["options"]["loop"]["replan_rate"], 5.0);
  EXPECT_EQ(held_summary["planning"]["replans"], 6);  // at 0, 0.2, ..., 1.0 s (the loop includes its end)
  const CommandResult bad_loop =
      runCli("run " + write("bad_loop.yaml", room + "loop: {lost_after: 2, hold_after: 1}\n") + " --out " + file("bad"));
  EXPECT_EQ(bad_loop.exit_code, 2);
  EXPECT_NE(bad_loop.output.find("`loop:` section"), std::string::npos) << bad_loop.output;

  const CommandResult bad_target = runCli("run paper_open_room --target vio --out " + file("bad"));
  EXPECT_EQ(bad_target.exit_code, 2);
  EXPECT_NE(bad_target.output.find("--target"), std::string::npos) << bad_target.output;
  const CommandResult bad_odometry = runCli("run paper_open_room --odometry gps --out " + file("bad"));
  EXPECT_EQ(bad_odometry.exit_code, 2);
  EXPECT_NE(bad_odometry.output.find("--odometry"), std::string::npos) << bad_odometry.output;
  // The truth odometry's noise does not apply to the VIO.
  const CommandResult noisy_vio = runCli("run paper_open_room --odometry-drift 0.1 --out " + file("bad"));
  EXPECT_EQ(noisy_vio.exit_code, 2);
  EXPECT_NE(noisy_vio.output.find("truth odometry only"), std::string::npos) << noisy_vio.output;
  const CommandResult bad_duration = runCli("run paper_open_room --duration -1 --out " + file("bad"));
  EXPECT_EQ(bad_duration.exit_code, 2);
  EXPECT_NE(bad_duration.output.find("duration"), std::string::npos) << bad_duration.output;
}

// The same scenario and seed give the same time series, byte for byte, in two runs with
// different numbers of rendering threads (two processes: a difference between runs would show
// as one), all faults injected (drops, spikes, ghosts, jitter and a VIO restart are seeded
// draws). Release flies the full system; the sanitizers, about ten times slower, the truth
// odometry with the rendered tag (its renderer's threads).
TEST_F(CliTest, SameScenarioAndSeedGiveTheSameTimeSeriesWhateverTheThreads) {
  const std::string faults = write("faults.yaml", R"(faults:
  camera: {drop_probability: 0.1, blackouts: [[0.6, 0.9]]}
  imu: {gaps: [[1.0, 1.1]], outlier_probability: 0.01}
  tag: {false_detection_rate: 0.1, occlusions: [[1.5, 1.8]]}
  vio: {resets: [1.2]}
  clock: {jitter_ms: 2.0}
)");
  const std::string common_args = std::string("run paper_open_room --no-plots --no-mcap --faults ") + faults +
                                  (test::kUnderSanitizer ? " --duration 2 --odometry truth" : " --duration 2.5");
  const auto run = [&](const std::string& name, int threads) {
    const CommandResult result = runCli(common_args + " --threads " + std::to_string(threads) + " --out " + file(name));
    EXPECT_EQ(result.exit_code, 0) << result.output;
    return std::make_pair(common::readFile(file(name + "/timeseries.csv"), 1 << 26),
                          common::readFile(file(name + "/events.csv"), 1 << 26));
  };
  const auto one_thread = run("one", 1);
  const auto three_threads = run("three", 3);
  EXPECT_GT(one_thread.first.size(), 10000U);
  EXPECT_NE(one_thread.second.find("fault_tag_ghost"), std::string::npos) << one_thread.second;
  EXPECT_TRUE(one_thread.first == three_threads.first) << "timeseries.csv differs";
  EXPECT_TRUE(one_thread.second == three_threads.second) << "events.csv differs";
}

// An output folder that cannot be made is bad input, before the run starts (exit 2); a file
// that cannot be written mid-run (here a file-size limit: EFBIG, as ENOSPC on a full disk)
// stops the run cleanly (exit 3), naming the file and the reason, its files cut to whole lines
// and summary.json saying it was interrupted.
TEST_F(CliTest, ARunStopsCleanlyWhenItsOutputCannotBeWritten) {
  write("plain_file", "not a folder");
  const CommandResult no_folder = runCli("run paper_open_room --odometry truth --target truth --out " + file("plain_file/run"));
  EXPECT_EQ(no_folder.exit_code, 2) << no_folder.output;
  EXPECT_NE(no_folder.output.find(file("plain_file/run")), std::string::npos) << no_folder.output;

  // 400 blocks of 512 bytes (POSIX sh's ulimit unit): trajectories.jsonl, about 20 kB a
  // replan, reaches the limit within the first seconds.
  const std::string out = file("limited");
  const CommandResult limited = test::runCommand("ulimit -f 400; " + std::string(QUADTRACK_CLI) +
                                                 " run paper_open_room --odometry truth --target truth --duration 20 "
                                                 "--no-plots --out " + out + " 2>&1");
  EXPECT_EQ(limited.exit_code, 3) << limited.output;
  EXPECT_NE(limited.output.find(out + "/trajectories.jsonl: cannot write: File too large"), std::string::npos)
      << limited.output;
  EXPECT_NE(limited.output.find("the run stopped at"), std::string::npos) << limited.output;
  const nlohmann::json summary = nlohmann::json::parse(common::readFile(out + "/summary.json", 1 << 20));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_LT(summary["sim_time_s"].get<double>(), 20.0);
  for (const char* name : {"timeseries.csv", "events.csv", "replans.csv", "trajectories.jsonl", "uav_truth.tum"}) {
    const std::string text = common::readFile(out + "/" + name, 1 << 26);
    ASSERT_FALSE(text.empty()) << name;
    EXPECT_EQ(text.back(), '\n') << name << " ends in a torn line";
  }
  std::ifstream lines(out + "/trajectories.jsonl");
  for (std::string line; std::getline(lines, line);) EXPECT_TRUE(nlohmann::json::accept(line)) << line.substr(0, 80);
}

// The VIO on a rendered 10 s excitation flight (the shorter version of the 60 s study in
// the README): it starts while moving, never resets, and its ATE after posyaw alignment is
// at most 0.5 % of the distance flown.
// The rendered flight for the VIO: 10 s in Release; under the sanitizers, which run it about
// 10× slower, 4 s (1.6 m of path, most of it after the first second's slow start). The
// allowance of 50 frames before the first pose (the start-up) and the ATE bound of 0.5 % of
// the path are the same for both.
constexpr int kVioFlightSeconds = test::kUnderSanitizer ? 4 : 10;
constexpr double kVioFlightMinimumPath_m = test::kUnderSanitizer ? 1.0 : 2.0;

TEST_F(CliTest, VioFollowsARenderedFlightWithinHalfAPercentOfItsLength) {
  const std::string duration = std::to_string(kVioFlightSeconds);
  ASSERT_EQ(runCli("render paper_open_room --duration " + duration + " --out " + file("flight")).exit_code, 0);
  const CommandResult vio = runCli("vio " + file("flight") + " --gt --out " + file("flight.tum"));
  ASSERT_EQ(vio.exit_code, 0) << vio.output;
  EXPECT_NE(vio.output.find(" 0 resets"), std::string::npos) << vio.output;
  EXPECT_NE(vio.output.find("time per frame: mean"), std::string::npos) << vio.output;
  const CommandResult eval = runCli("eval " + file("flight.tum") + " " + file("flight") + " --json " + file("ate.json"));
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const nlohmann::json report = nlohmann::json::parse(common::readFile(file("ate.json"), 1 << 20));
  const double path_m = report["path_length"].get<double>();
  EXPECT_GT(path_m, kVioFlightMinimumPath_m);
  EXPECT_GT(report["matched"].get<int>(), 30 * kVioFlightSeconds - 50);  // 30 Hz frames, less the start-up
  EXPECT_LE(report["ate_rmse"].get<double>(), 0.005 * path_m) << vio.output;
}

TEST_F(CliTest, VioRejectsBadInputWithExitCodeTwo) {
  const CommandResult missing = runCli("vio " + file("nothing"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("nothing"), std::string::npos) << missing.output;
  ASSERT_EQ(runCli("render paper_open_room --duration 0.5 --out " + file("short")).exit_code, 0);
  const CommandResult typo = runCli("vio " + file("short") + " --config " + write("vio.yaml", "estimator:\n  windw_size: 3\n"));
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.output.find("windw_size"), std::string::npos) << typo.output;
  std::filesystem::remove_all(file("short") + "/mav0/state_groundtruth_estimate0");
  const CommandResult no_truth = runCli("vio " + file("short") + " --gt");
  EXPECT_EQ(no_truth.exit_code, 2);
  EXPECT_NE(no_truth.output.find("--gt"), std::string::npos) << no_truth.output;
}

// `eval` on two TUM files a known offset apart: ATE 0 after se3 alignment, 0.3 m without;
// the JSON has the documented keys; bad files exit 2 naming the line, no matches exit 1.
TEST_F(CliTest, EvalMeasuresTheErrorOfTumFiles) {
  std::string truth = "# t x y z qx qy qz qw\n";
  std::string estimate = truth;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    const double x = std::cos(t), y = std::sin(t), z = 0.1 * t;
    truth += fmt::format("{} {} {} {} 0 0 0 1\n", t, x, y, z);
    estimate += fmt::format("{} {} {} {} 0 0 0 1\n", t + 0.002, x + 0.3, y, z);
  }
  const std::string gt = write("gt.tum", truth);
  const std::string est = write("est.tum", estimate);
  const CommandResult se3 = runCli("eval " + est + " " + gt + " --align se3 --json " + file("se3.json"));
  ASSERT_EQ(se3.exit_code, 0) << se3.output;
  const nlohmann::json report = nlohmann::json::parse(common::readFile(file("se3.json"), 1 << 20));
  EXPECT_EQ(report["matched"], 40);
  EXPECT_EQ(report["align"], "se3");
  EXPECT_LT(report["ate_rmse"].get<double>(), 1e-9);
  EXPECT_TRUE(report.contains("rotation_rmse_deg") && report.contains("relative"));
  const CommandResult none = runCli("eval " + est + " " + gt + " --align none --json " + file("none.json"));
  ASSERT_EQ(none.exit_code, 0) << none.output;
  EXPECT_NEAR(nlohmann::json::parse(common::readFile(file("none.json"), 1 << 20))["ate_rmse"].get<double>(), 0.3, 1e-9);

  const CommandResult bad = runCli("eval " + write("bad.tum", "0 1 2\n") + " " + gt);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.tum:1"), std::string::npos) << bad.output;
  const CommandResult apart = runCli("eval " + est + " " + gt + " --max-dt 0.001");
  EXPECT_EQ(apart.exit_code, 1);
  EXPECT_NE(apart.output.find("0 poses matched"), std::string::npos) << apart.output;
  EXPECT_EQ(runCli("eval " + est + " " + gt + " --align affine").exit_code, 2);
}

// An estimate that re-publishes poses (repeated stamps) is evaluated on the first pose of
// each stamp, and the run says how many it dropped; a time going backwards is still an error.
TEST_F(CliTest, EvalDropsRepeatedStampsAndRefusesTimesGoingBack) {
  std::string truth;
  std::string estimate;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    truth += fmt::format("{} {} {} {} 0 0 0 1\n", t, std::cos(t), std::sin(t), 0.1 * t);
    estimate += fmt::format("{} {} {} {} 0 0 0 1\n", t, std::cos(t), std::sin(t), 0.1 * t);
    if (k % 4 == 0) estimate += fmt::format("{} 9 9 9 0 0 0 1\n", t);  // a re-published pose, far off
  }
  const std::string gt = write("gt.tum", truth);
  const CommandResult repeated = runCli("eval " + write("est.tum", estimate) + " " + gt + " --json " + file("r.json"));
  ASSERT_EQ(repeated.exit_code, 0) << repeated.output;
  EXPECT_NE(repeated.output.find("10 poses with a repeated time stamp dropped"), std::string::npos) << repeated.output;
  const nlohmann::json report = nlohmann::json::parse(common::readFile(file("r.json"), 1 << 20));
  EXPECT_EQ(report["matched"], 40);
  EXPECT_LT(report["ate_rmse"].get<double>(), 1e-9);  // the first pose of each stamp, not the far one
  EXPECT_EQ(report["repeated_stamps_dropped"]["estimate"], 10);
  EXPECT_EQ(report["repeated_stamps_dropped"]["ground_truth"], 0);

  const CommandResult backwards = runCli("eval " + write("back.tum", estimate + "1.0 0 0 0 0 0 0 1\n") + " " + gt);
  EXPECT_EQ(backwards.exit_code, 2);
  EXPECT_NE(backwards.output.find("times must not decrease"), std::string::npos) << backwards.output;
}

}  // namespace
}  // namespace quadtrack::apps
