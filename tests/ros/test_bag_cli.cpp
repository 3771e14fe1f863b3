#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ros/python_rosbag.hpp"
#include "support/command_output.hpp"
#include "support/recorded_data.hpp"
#include "support/sanitizer.hpp"
#include "ros/bag_dataset.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/kalibr_calibration.hpp"

// The bag paths of the command line, checked with ROS's own Python reader (python3-rosbag):
// `render --out FILE.bag`, `run --bag`, `convert`, and `vio` on bags, with their errors.

namespace quadtrack::ros {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

test::CommandOutput cli(const std::string& arguments) { return test::runCli(arguments); }

json pythonSummary(const fs::path& bag) { return test::pythonBagSummary(bag).value("topics", json::object()); }

class BagCli : public testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() / ("quadtrack_bag_cli_" + std::to_string(::getpid()) + "_" +
                                           testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  std::string file(const std::string& name) const { return (folder_ / name).string(); }

  fs::path folder_;
};

std::vector<std::int64_t> stampsOfCsv(const fs::path& csv) {
  std::vector<std::int64_t> stamps;
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') stamps.push_back(std::stoll(line.substr(0, line.find(','))));
  }
  return stamps;
}

// The same flight rendered as an ASL folder and as a bag: python3-rosbag finds in the bag
// every topic of EuRoC's layout with the ASL folder's counts and stamps.
TEST_F(BagCli, ARenderedBagReadsBackInPythonRosbagAsWritten) {
  const test::CommandOutput bag = cli("render paper_open_room --duration 1 --out " + file("flight.bag"));
  ASSERT_EQ(bag.exit_code, 0) << bag.output;
  const test::CommandOutput asl = cli("render paper_open_room --duration 1 --out " + file("flight"));
  ASSERT_EQ(asl.exit_code, 0) << asl.output;
  EXPECT_TRUE(fs::exists(file("camchain-imucam-flight.yaml")));
  EXPECT_TRUE(fs::exists(file("imu-flight.yaml")));
  const json topics = pythonSummary(file("flight.bag"));
  const fs::path mav0 = folder_ / "flight" / "mav0";
  const std::map<std::string, std::pair<std::string, fs::path>> expected = {
      {"/cam0/image_raw", {"sensor_msgs/Image", mav0 / "cam0" / "data.csv"}},
      {"/cam1/image_raw", {"sensor_msgs/Image", mav0 / "cam1" / "data.csv"}},
      {"/imu0", {"sensor_msgs/Imu", mav0 / "imu0" / "data.csv"}},
      {"/ground_truth/imu", {"geometry_msgs/TransformStamped", mav0 / "state_groundtruth_estimate0" / "data.csv"}}};
  ASSERT_EQ(topics.size(), expected.size()) << topics.dump().substr(0, 400);
  for (const auto& [topic, type_and_csv] : expected) {
    ASSERT_TRUE(topics.contains(topic)) << topic;
    const std::vector<std::int64_t> stamps = stampsOfCsv(type_and_csv.second);
    ASSERT_GT(stamps.size(), 20u) << topic;
    EXPECT_EQ(topics[topic]["type"], type_and_csv.first) << topic;
    EXPECT_EQ(topics[topic]["count"], stamps.size()) << topic;
    EXPECT_EQ(topics[topic]["stamps"].get<std::vector<std::int64_t>>(), stamps) << topic;
    EXPECT_EQ(topics[topic]["record"].get<std::vector<std::int64_t>>(), stamps) << topic;
  }
  // And the VIO reads it with the Kalibr files found beside it.
  const test::CommandOutput vio = cli("vio " + file("flight.bag") + " --gt");
  EXPECT_EQ(vio.exit_code, 0) << vio.output;
  EXPECT_NE(vio.output.find("calibration from " + file("camchain-imucam-flight.yaml")), std::string::npos) << vio.output;
  EXPECT_NE(vio.output.find("ATE RMSE"), std::string::npos) << vio.output;
}

// convert ASL -> bag -> ASL keeps every stream; the VIO on the bag, calibrated by the Kalibr
// files convert wrote, writes the ASL folder's trajectory file.
TEST_F(BagCli, ConvertingV101ToABagAndBackKeepsTheDataAndTheVioTrajectory) {
  const fs::path v101 = test::recordedDataFolder() / "euroc_v101_micro";
  if (!fs::is_directory(v101)) GTEST_SKIP() << "no recorded data at " << v101;
  ASSERT_EQ(cli("convert " + v101.string() + " " + file("v101.bag")).exit_code, 0);
  ASSERT_EQ(cli("convert " + file("v101.bag") + " " + file("back")).exit_code, 0);
  const vio::EurocDataset original = vio::readEurocDataset(v101);
  const vio::EurocDataset back = vio::readEurocDataset(file("back"));
  for (std::size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(back.images[c].size(), original.images[c].size());
    for (std::size_t k = 0; k < original.images[c].size(); k += 10) {
      EXPECT_EQ(back.images[c][k].t_ns, original.images[c][k].t_ns);
      EXPECT_TRUE(vio::loadEurocImage(back.images[c][k]) == vio::loadEurocImage(original.images[c][k]));
    }
    // From the stamps (a camchain has no rate): EuRoC's median interval is 50 000 128 ns.
    EXPECT_NEAR(back.cameras[c].rate_hz, 1e9 / 50'000'128.0, 1e-9);
    // T_BS -> T_cam_imu -> T_BS: EuRoC's rotations are orthonormal only to the 1e-12 of their
    // printed digits, which bounds what two inversions can return.
    EXPECT_NEAR((back.cameras[c].T_body_cam.matrix() - original.cameras[c].T_body_cam.matrix()).norm(), 0.0, 1e-12);
  }
  ASSERT_EQ(back.imu_samples.size(), original.imu_samples.size());
  EXPECT_EQ(back.imu_samples.back().accel_imu, original.imu_samples.back().accel_imu);
  ASSERT_EQ(back.ground_truth.size(), original.ground_truth.size());
  EXPECT_EQ(back.ground_truth.back().p_world_body, original.ground_truth.back().p_world_body);

  if (test::kUnderSanitizer) return;  // the VIO's numbers: the Release tree's business
  // The same poses need the same solves: no wall-clock limit on the solver, whose 50 ms cut the
  // iterations short on a loaded machine.
  const std::string config = file("unlimited.yaml");
  std::ofstream(config) << "estimator:\n  max_solver_time_s: 10\n";
  const std::string vio = "vio --config " + config + " ";
  ASSERT_EQ(cli(vio + v101.string() + " --out " + file("asl.tum")).exit_code, 0);
  ASSERT_EQ(cli(vio + file("v101.bag") + " --out " + file("bag.tum")).exit_code, 0);
  const auto text = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream content;
    content << in.rdbuf();
    return content.str();
  };
  EXPECT_GT(text(file("asl.tum")).size(), 1000u);
  EXPECT_EQ(text(file("bag.tum")), text(file("asl.tum")));
  // The ground truth as TUM, from the bag's Vicon topic and from the ASL folder alike.
  ASSERT_EQ(cli("convert " + file("v101.bag") + " " + file("gt_bag.tum")).exit_code, 0);
  ASSERT_EQ(cli("convert " + v101.string() + " " + file("gt_asl.tum")).exit_code, 0);
  EXPECT_EQ(text(file("gt_bag.tum")), text(file("gt_asl.tum")));
  // --gt FILE: the ground truth from a file rather than the bag's topic, the same ATE line.
  const test::CommandOutput against_topic = cli(vio + file("v101.bag") + " --gt");
  const test::CommandOutput against_file = cli(vio + file("v101.bag") + " --gt " + file("gt_asl.tum"));
  ASSERT_EQ(against_file.exit_code, 0) << against_file.output;
  const auto ateLine = [](const std::string& output) { return output.substr(output.find("ATE RMSE")); };
  ASSERT_NE(against_topic.output.find("ATE RMSE"), std::string::npos) << against_topic.output;
  EXPECT_EQ(ateLine(against_file.output), ateLine(against_topic.output));
}

Eigen::Isometry3d transformOf(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& translation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
  T.translation() = translation;
  return T;
}

// A rig whose IMU is rotated and 10 cm off the body's origin (EuRoC's and our renders' are
// not): an ASL folder converted to a bag gets Kalibr files in the IMU's frame
// (T_imu_cam = T_body_imu⁻¹ · T_body_cam) and the IMU frame's ground truth
// (T_world_imu = T_world_body · T_body_imu); converted back, a folder in that frame. Within
// 1e-12: a few products and inversions of unit-size transforms.
TEST_F(BagCli, ConvertKeepsTheFramesOfARigWhoseImuIsOffTheBody) {
  std::vector<vio::EurocCamera> cameras(2);
  for (std::size_t c = 0; c < 2; ++c) {
    vio::EurocCamera& camera = cameras[c];
    camera.name = "cam" + std::to_string(c);
    camera.intrinsics.fx = camera.intrinsics.fy = 40.0;
    camera.intrinsics.cx = 31.5, camera.intrinsics.cy = 23.5;
    camera.width = 64, camera.height = 48, camera.rate_hz = 20.0;
    camera.T_body_cam = transformOf(Eigen::Vector3d(-1.2, 0.1, -1.3), Eigen::Vector3d(0.05, c == 0 ? 0.03 : -0.03, 0.01));
  }
  vio::EurocImu imu;
  imu.gyroscope_noise_density = 1e-4, imu.gyroscope_random_walk = 1e-5;
  imu.accelerometer_noise_density = 1e-3, imu.accelerometer_random_walk = 1e-4;
  imu.T_body_imu = transformOf(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(0.1, 0.02, -0.03));
  std::vector<vio::GroundTruthState> truth;
  {
    vio::EurocWriter writer(file("rig"), cameras, imu);
    for (int k = 0; k < 20; ++k) {
      const std::int64_t t_ns = 1'000'000'000 + k * 5'000'000;
      common::ImuSample sample;
      sample.t_ns = t_ns;
      writer.addImu(sample);
      vio::GroundTruthState state;
      state.t_ns = t_ns;
      state.p_world_body = Eigen::Vector3d(0.1 * k, 1.0, 2.0);
      state.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d(0.6, 0.0, 0.8)));
      writer.addGroundTruth(state);
      truth.push_back(state);
      if (k % 5 == 0) {
        for (std::size_t c = 0; c < 2; ++c) writer.addImage(c, t_ns, common::GrayImage(64, 48, static_cast<std::uint8_t>(k)));
      }
    }
  }
  const test::CommandOutput to_bag = cli("convert " + file("rig") + " " + file("rig.bag"));
  ASSERT_EQ(to_bag.exit_code, 0) << to_bag.output;
  const vio::KalibrCameraChain chain = vio::readKalibrCameraChain(file("camchain-imucam-rig.yaml"));
  ASSERT_EQ(chain.cameras.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    const Eigen::Matrix4d T_imu_cam = (imu.T_body_imu.inverse() * cameras[c].T_body_cam).matrix();
    EXPECT_LT((chain.cameras[c].camera.T_body_cam.matrix() - T_imu_cam).norm(), 1e-12) << c;
  }
  ros::BagReader reader(file("rig.bag"));
  const ros::BagGroundTruth bag_truth = ros::readBagGroundTruth(reader, "/ground_truth/imu");
  ASSERT_EQ(bag_truth.states.size(), truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.linear() = truth[k].q_world_body.toRotationMatrix();
    T_world_body.translation() = truth[k].p_world_body;
    const Eigen::Isometry3d T_world_imu = T_world_body * imu.T_body_imu;
    Eigen::Isometry3d from_bag = Eigen::Isometry3d::Identity();
    from_bag.linear() = bag_truth.states[k].q_world_body.toRotationMatrix();
    from_bag.translation() = bag_truth.states[k].p_world_body;
    EXPECT_LT((from_bag.matrix() - T_world_imu.matrix()).norm(), 1e-12) << k;
  }
  const test::CommandOutput back = cli("convert " + file("rig.bag") + " " + file("back"));
  ASSERT_EQ(back.exit_code, 0) << back.output;
  const vio::EurocDataset folder = vio::readEurocDataset(file("back"));
  EXPECT_LT((folder.imu.T_body_imu.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  EXPECT_LT((folder.cameras[1].T_body_cam.matrix() - (imu.T_body_imu.inverse() * cameras[1].T_body_cam).matrix()).norm(),
            1e-12);
  // The folder recalibrated by the bag's Kalibr files keeps its own body frame.
  const test::CommandOutput recalibrated =
      cli("convert " + file("rig") + " " + file("recalibrated") + " --calib " + file("camchain-imucam-rig.yaml"));
  ASSERT_EQ(recalibrated.exit_code, 0) << recalibrated.output;
  const vio::EurocDataset same = vio::readEurocDataset(file("recalibrated"));
  EXPECT_LT((same.cameras[0].T_body_cam.matrix() - cameras[0].T_body_cam.matrix()).norm(), 1e-12);
  EXPECT_LT((same.imu.T_body_imu.matrix() - imu.T_body_imu.matrix()).norm(), 1e-12);
}

// run --bag records the sensors and estimates: each topic's stamps increase, the stereo
// pair's agree, and the control-rate topics have one message per control step.
TEST_F(BagCli, ARunsBagHoldsItsSensorsAndEstimates) {
  const test::CommandOutput run =
      cli("run paper_open_room --duration 2 --no-plots --out " + file("run") + " --bag " + file("run.bag"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json topics = pythonSummary(file("run.bag"));
  for (const char* topic : {"/cam0/image_raw", "/cam1/image_raw", "/imu0", "/tag_camera/image_raw", "/ground_truth/imu",
                            "/ground_truth/target", "/quadtrack/odometry", "/quadtrack/setpoint"}) {
    ASSERT_TRUE(topics.contains(topic)) << topic;
    const std::vector<std::int64_t> stamps = topics[topic]["stamps"].get<std::vector<std::int64_t>>();
    ASSERT_GT(stamps.size(), 10u) << topic;
    EXPECT_TRUE(std::is_sorted(stamps.begin(), stamps.end())) << topic;
    EXPECT_EQ(std::set<std::int64_t>(stamps.begin(), stamps.end()).size(), stamps.size()) << topic;
  }
  EXPECT_EQ(topics["/cam0/image_raw"]["stamps"], topics["/cam1/image_raw"]["stamps"]);
  EXPECT_EQ(topics["/quadtrack/odometry"]["type"], "nav_msgs/Odometry");
  std::ifstream timeseries(file("run") + "/timeseries.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(timeseries, line);) ++rows;
  EXPECT_EQ(topics["/quadtrack/odometry"]["count"], rows - 1);  // less the header line
  // The Kalibr files beside it tell the cameras' 3 ms time shift (their stamps are late).
  // cam2 is the tag camera, stamped at its exposure.
  const vio::KalibrCameraChain chain = vio::readKalibrCameraChain(file("camchain-imucam-run.yaml"));
  ASSERT_EQ(chain.cameras.size(), 3u);
  EXPECT_NEAR(chain.cameras[0].camera.timeshift_cam_imu_s, -0.003, 1e-12);
  EXPECT_EQ(chain.cameras[2].rostopic, "/tag_camera/image_raw");
  EXPECT_EQ(chain.cameras[2].camera.timeshift_cam_imu_s, 0.0);
  // The IMU runs through the VIO's warm-up, before the mission's first control step.
  EXPECT_LT(topics["/imu0"]["stamps"][0].get<std::int64_t>(), topics["/quadtrack/odometry"]["stamps"][0].get<std::int64_t>());
}

// Bad input: exit 2 and a message naming the file and what is wrong.
TEST_F(BagCli, BadBagsAndCalibrationsExitTwoNamingTheFileAndTheProblem) {
  ASSERT_EQ(cli("render paper_open_room --duration 0.5 --out " + file("flight.bag")).exit_code, 0);
  const std::string camchain = file("camchain-imucam-flight.yaml");

  const test::CommandOutput no_topic = cli("vio " + file("flight.bag") + " --topics cam1=/camera/infra2/image_rect_raw");
  EXPECT_EQ(no_topic.exit_code, 2) << no_topic.output;
  EXPECT_NE(no_topic.output.find("no topic /camera/infra2/image_rect_raw"), std::string::npos) << no_topic.output;

  fs::copy_file(file("flight.bag"), file("cut.bag"));
  fs::resize_file(file("cut.bag"), fs::file_size(file("cut.bag")) / 2);
  const test::CommandOutput cut = cli("vio " + file("cut.bag") + " --calib " + camchain);
  EXPECT_EQ(cut.exit_code, 2) << cut.output;
  EXPECT_NE(cut.output.find(file("cut.bag")), std::string::npos) << cut.output;

  const test::CommandOutput no_calibration = cli("vio " + file("cut.bag"));
  EXPECT_EQ(no_calibration.exit_code, 2) << no_calibration.output;
  EXPECT_NE(no_calibration.output.find("--calib"), std::string::npos) << no_calibration.output;

  // A camchain without cam1's intrinsics.
  std::ifstream in(camchain);
  std::stringstream text;
  text << in.rdbuf();
  std::string broken = text.str();
  const std::size_t cam1 = broken.find("cam1:");
  const std::size_t intrinsics = broken.find("  intrinsics:", cam1);
  ASSERT_NE(intrinsics, std::string::npos);
  broken.erase(intrinsics, broken.find('\n', intrinsics) + 1 - intrinsics);
  std::ofstream(file("broken.yaml")) << broken;
  const test::CommandOutput missing_key = cli("vio " + file("flight.bag") + " --calib " + file("broken.yaml"));
  EXPECT_EQ(missing_key.exit_code, 2) << missing_key.output;
  EXPECT_NE(missing_key.output.find(file("broken.yaml")), std::string::npos) << missing_key.output;
  EXPECT_NE(missing_key.output.find("intrinsics"), std::string::npos) << missing_key.output;

  // Without imu.yaml the VIO runs on its own noise densities; convert will not write zeros.
  fs::remove(file("imu-flight.yaml"));
  const test::CommandOutput no_imu = cli("vio " + file("flight.bag"));
  EXPECT_NE(no_imu.exit_code, 2) << no_imu.output;  // not bad input (0.5 s is too short to initialise: 1)
  EXPECT_NE(no_imu.output.find("15 stereo frames"), std::string::npos) << no_imu.output;
  EXPECT_NE(no_imu.output.find("no imu.yaml (--imu): the estimator's own IMU noise densities"), std::string::npos)
      << no_imu.output;
  const test::CommandOutput no_imu_convert = cli("convert " + file("flight.bag") + " " + file("flight_asl"));
  EXPECT_EQ(no_imu_convert.exit_code, 2) << no_imu_convert.output;
  EXPECT_NE(no_imu_convert.output.find("give its imu.yaml (--imu)"), std::string::npos) << no_imu_convert.output;

  const test::CommandOutput not_a_bag = cli("run paper_open_room --duration 0.1 --out " + file("r") + " --bag " + file("x.mcap"));
  EXPECT_EQ(not_a_bag.exit_code, 2) << not_a_bag.output;
}

}  // namespace
}  // namespace quadtrack::ros
