#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "support/recorded_data.hpp"
#include "common/input_error.hpp"
#include "vio/euroc_dataset.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;

class EurocTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("quadtrack_euroc_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

// The real EuRoC V1_01 excerpt: its calibration and streams as documented in its README.
TEST(EurocDataset, ReadsTheRecordedV101Excerpt) {
  const fs::path folder = test::recordedDataFolder() / "euroc_v101_micro";
  if (!fs::is_directory(folder)) GTEST_SKIP() << "no recorded data at " << folder << " (set QUADTRACK_DATA_DIR)";
  const EurocDataset dataset = readEurocDataset(folder);
  ASSERT_EQ(dataset.cameras.size(), 2u);
  EXPECT_EQ(dataset.cameras[0].width, 752);
  EXPECT_EQ(dataset.cameras[0].height, 480);
  EXPECT_DOUBLE_EQ(dataset.cameras[0].intrinsics.fx, 458.654);
  EXPECT_DOUBLE_EQ(dataset.cameras[0].intrinsics.k1, -0.28340811);
  EXPECT_DOUBLE_EQ(dataset.cameras[0].T_body_cam.matrix()(0, 0), 0.0148655429818);
  EXPECT_DOUBLE_EQ(dataset.cameras[0].rate_hz, 20.0);
  EXPECT_EQ(dataset.images[0].size(), 95u);
  EXPECT_EQ(dataset.missing_images[0], 0u);
  EXPECT_EQ(dataset.images[1].size(), 95u);
  EXPECT_EQ(dataset.missing_images[1], 4u);  // cam1/data.csv lists 4 frames that are not there
  EXPECT_EQ(dataset.imu_samples.size(), 29120u);
  EXPECT_DOUBLE_EQ(dataset.imu.gyroscope_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(dataset.imu.accelerometer_random_walk, 3.0e-3);
  EXPECT_EQ(dataset.ground_truth.size(), 2895u);
  EXPECT_EQ(dataset.imu_samples.front().t_ns, 1403715273262142976);
  EXPECT_DOUBLE_EQ(dataset.imu_samples.front().accel_imu.x(), 9.0874956666666655);
  const common::GrayImage image = loadEurocImage(dataset.images[0].front());
  EXPECT_EQ(image.width, 752);
  EXPECT_EQ(image.height, 480);
}

EurocCamera testCamera(const std::string& name, double baseline) {
  EurocCamera camera;
  camera.name = name;
  camera.intrinsics.fx = 400.5, camera.intrinsics.fy = 401.25, camera.intrinsics.cx = 31.5, camera.intrinsics.cy = 23.5;
  camera.intrinsics.k1 = -0.01;
  camera.width = 64;
  camera.height = 48;
  camera.rate_hz = 30.0;
  camera.T_body_cam.translation() = Eigen::Vector3d(0.1, -baseline, 0.02);
  camera.T_body_cam.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return camera;
}

// Everything written is read back exactly: %.17g keeps every double and PNG is lossless.
TEST_F(EurocTest, WriteThenReadIsExact) {
  EurocImu imu;
  imu.gyroscope_noise_density = 2.44e-4, imu.gyroscope_random_walk = 3e-5;
  imu.accelerometer_noise_density = 1.47e-3, imu.accelerometer_random_walk = 4.5e-3;
  imu.T_body_imu.translation() = Eigen::Vector3d(0.12, 0.0, 0.0);
  std::vector<common::GrayImage> frames;
  {
    EurocWriter writer(folder_, {testCamera("cam0", 0.0), testCamera("cam1", 0.05)}, imu);
    for (int k = 0; k < 3; ++k) {
      common::GrayImage frame(64, 48);
      for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = static_cast<std::uint8_t>((i * 7 + k * 31) % 256);
      frames.push_back(frame);
      writer.addImage(0, 1000 + 33333333 * k, frame);
      writer.addImage(1, 1000 + 33333333 * k, frame);
    }
    for (int k = 0; k < 20; ++k) {
      writer.addImu({1000 + 5000000 * k, Eigen::Vector3d(0.1 * k, -9.81, 1.0 / 3.0), Eigen::Vector3d(1e-3, -2e-3, M_PI)});
    }
    GroundTruthState state;
    state.t_ns = 1000;
    state.p_world_body = Eigen::Vector3d(1.0 / 7.0, 2.0, -3.0);
    state.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
    state.v_world = Eigen::Vector3d(0.5, 0.25, 0.125);
    writer.addGroundTruth(state);
    EXPECT_EQ(writer.imagesWritten(1), 3u);
    EXPECT_THROW(writer.addImu({1000, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}), std::invalid_argument);
    EXPECT_THROW(writer.addImage(0, 999999999, common::GrayImage(10, 10)), std::invalid_argument);
  }
  const EurocDataset dataset = readEurocDataset(folder_);
  ASSERT_EQ(dataset.cameras.size(), 2u);
  EXPECT_TRUE(dataset.cameras[1].T_body_cam.isApprox(testCamera("cam1", 0.05).T_body_cam, 1e-15));
  EXPECT_EQ(dataset.cameras[1].intrinsics.fy, 401.25);
  EXPECT_EQ(dataset.cameras[1].intrinsics.k1, -0.01);
  ASSERT_EQ(dataset.images[0].size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(loadEurocImage(dataset.images[1][static_cast<std::size_t>(k)]), frames[static_cast<std::size_t>(k)]);
  ASSERT_EQ(dataset.imu_samples.size(), 20u);
  EXPECT_EQ(dataset.imu_samples[7].accel_imu, Eigen::Vector3d(0.1 * 7, -9.81, 1.0 / 3.0));
  EXPECT_EQ(dataset.imu_samples[7].gyro_imu.z(), M_PI);
  EXPECT_EQ(dataset.imu.T_body_imu.translation().x(), 0.12);
  EXPECT_EQ(dataset.imu.accelerometer_random_walk, 4.5e-3);
  ASSERT_EQ(dataset.ground_truth.size(), 1u);
  EXPECT_EQ(dataset.ground_truth[0].p_world_body.x(), 1.0 / 7.0);
  EXPECT_LT(dataset.ground_truth[0].q_world_body.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()))), 1e-15);
  // OpenCV's FileStorage (OpenVINS, VINS-Fusion) needs the %YAML:1.0 first line.
  std::ifstream yaml(folder_ / "mav0" / "cam0" / "sensor.yaml");
  std::string first_line;
  std::getline(yaml, first_line);
  EXPECT_EQ(first_line, "%YAML:1.0");
}

TEST_F(EurocTest, MalformedFilesNameTheFileAndLine) {
  {
    EurocWriter writer(folder_, {testCamera("cam0", 0.0)}, EurocImu{});
    writer.addImu({10, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  }
  const fs::path imu_csv = folder_ / "mav0" / "imu0" / "data.csv";
  auto expectError = [&](const std::string& needle) {
    try {
      readEurocDataset(folder_);
      ADD_FAILURE() << "no error, expected one containing " << needle;
    } catch (const common::InputError& error) {
      EXPECT_NE(std::string(error.what()).find(needle), std::string::npos) << error.what();
    }
  };
  std::ofstream(imu_csv, std::ios::app) << "20,1,2,3,4,5\n";
  expectError("data.csv:3: expected 7 comma-separated fields, got 6");
  std::ofstream(imu_csv, std::ios::trunc) << "#header\n20,1,2,3,4,5,6\n10,1,2,3,4,5,6\n";
  expectError("data.csv:3: timestamp 10 does not increase");
  std::ofstream(imu_csv, std::ios::trunc) << "20,1,2,x,4,5,6\n";
  expectError("data.csv:1: field 4 is not a number");
  std::ofstream(imu_csv, std::ios::trunc) << "20,1,2,3,4,5,6\n";
  std::ofstream(folder_ / "mav0" / "imu0" / "sensor.yaml", std::ios::app) << "unexpected_key: 1\n";
  expectError("unexpected_key");
  fs::remove_all(folder_ / "mav0");
  expectError("no mav0 folder");
}

// A camera's resolution must be whole pixels within [1, 16384], checked before it becomes an
// int: [1e300, 480] was an out-of-range conversion (UBSan; fuzz_euroc_dataset), 480.5 read as 480.
TEST_F(EurocTest, RejectsAResolutionThatIsNotWholePixels) {
  { EurocWriter writer(folder_, {testCamera("cam0", 0.0)}, EurocImu{}); }
  const fs::path yaml = folder_ / "mav0" / "cam0" / "sensor.yaml";
  std::string text;
  {
    std::ifstream in(yaml);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t at = text.find("resolution: [64, 48]");
  ASSERT_NE(at, std::string::npos) << text;
  const auto errorWith = [&](const std::string& resolution) {
    std::string changed = text;
    changed.replace(at, std::string("resolution: [64, 48]").size(), "resolution: " + resolution);
    std::ofstream(yaml, std::ios::trunc) << changed;
    try {
      readEurocDataset(folder_);
    } catch (const common::InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(errorWith("[1e300, 48]").find("resolution[0]': expected a whole number of pixels in [1, 16384], got 1e+300"),
            std::string::npos)
      << errorWith("[1e300, 48]");
  EXPECT_NE(errorWith("[64, 47.5]").find("resolution[1]'"), std::string::npos) << errorWith("[64, 47.5]");
  EXPECT_NE(errorWith("[64, -2147483649]").find("resolution[1]'"), std::string::npos);
  EXPECT_NE(errorWith("[64]").find("expected [width, height], got 1 numbers"), std::string::npos) << errorWith("[64]");
  EXPECT_EQ(errorWith("[64.0, 48]"), "no error");
}

}  // namespace
}  // namespace quadtrack::vio
