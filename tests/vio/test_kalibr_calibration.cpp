// Kalibr's camchain-imucam.yaml and imu.yaml: EuRoC's calibration in Kalibr's layout reads
// as its ASL sensor.yaml files do, written files read back (ours and OpenCV's FileStorage,
// which OpenVINS reads them with), and every malformed file names the file and the key.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "support/recorded_data.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/kalibr_calibration.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;

class KalibrTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("quadtrack_kalibr_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path file = folder_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }

  fs::path folder_;
};

/// A 4 × 4 matrix in Kalibr's own layout (PyYAML's: rows at the key's indentation), %.17g.
std::string kalibrRows(const Eigen::Matrix4d& M) {
  std::string text;
  for (int r = 0; r < 4; ++r) text += fmt::format("  - [{:.17g}, {:.17g}, {:.17g}, {:.17g}]\n", M(r, 0), M(r, 1), M(r, 2), M(r, 3));
  return text;
}

double largestDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

/// EuRoC's camchain-imucam.yaml as Kalibr publishes it (cam0, then cam1 with T_cn_cnm1),
/// from the cameras of the ASL folder (whose IMU is at the body origin: T_cam_imu = T_BS⁻¹).
std::string eurocCamchain(const std::vector<EurocCamera>& cameras) {
  std::string text;
  for (std::size_t k = 0; k < cameras.size(); ++k) {
    const EurocCamera& c = cameras[k];
    const Eigen::Isometry3d T_cam_imu = c.T_body_cam.inverse();
    text += fmt::format("cam{}:\n  T_cam_imu:\n{}", k, kalibrRows(T_cam_imu.matrix()));
    if (k > 0) text += "  T_cn_cnm1:\n" + kalibrRows((T_cam_imu * cameras[k - 1].T_body_cam).matrix());
    text += fmt::format(
        "  cam_overlaps: [{}]\n  camera_model: pinhole\n"
        "  distortion_coeffs: [{:.17g}, {:.17g}, {:.17g}, {:.17g}]\n  distortion_model: radtan\n"
        "  intrinsics: [{:.17g}, {:.17g}, {:.17g}, {:.17g}]\n  resolution: [{}, {}]\n  rostopic: /cam{}/image_raw\n"
        "  timeshift_cam_imu: 0.0\n",
        1 - k, c.intrinsics.k1, c.intrinsics.k2, c.intrinsics.p1, c.intrinsics.p2, c.intrinsics.fx, c.intrinsics.fy,
        c.intrinsics.cx, c.intrinsics.cy, c.width, c.height, k);
  }
  return text;
}

// EuRoC V1_01's calibration in Kalibr's files gives the cameras and IMU of its ASL folder.
TEST_F(KalibrTest, EurocCamchainReadsAsTheAslSensorYaml) {
  const fs::path dataset_folder = test::recordedDataFolder() / "euroc_v101_micro";
  if (!fs::is_directory(dataset_folder)) GTEST_SKIP() << "no recorded data at " << dataset_folder << " (set QUADTRACK_DATA_DIR)";
  const EurocDataset asl = readEurocDataset(dataset_folder);
  ASSERT_EQ(asl.cameras.size(), 2u);
  ASSERT_TRUE(asl.imu.T_body_imu.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  std::vector<std::string> warnings;
  const KalibrCameraChain chain = readKalibrCameraChain(write("camchain-imucam.yaml", eurocCamchain(asl.cameras)), &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(chain.cameras.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const EurocCamera& ours = chain.cameras[k].camera;
    const EurocCamera& theirs = asl.cameras[k];
    EXPECT_EQ(ours.name, theirs.name);
    EXPECT_EQ(chain.cameras[k].rostopic, fmt::format("/cam{}/image_raw", k));
    EXPECT_EQ(ours.width, theirs.width);
    EXPECT_EQ(ours.height, theirs.height);
    EXPECT_EQ(ours.intrinsics.fx, theirs.intrinsics.fx);
    EXPECT_EQ(ours.intrinsics.fy, theirs.intrinsics.fy);
    EXPECT_EQ(ours.intrinsics.cx, theirs.intrinsics.cx);
    EXPECT_EQ(ours.intrinsics.cy, theirs.intrinsics.cy);
    EXPECT_EQ(ours.intrinsics.k1, theirs.intrinsics.k1);
    EXPECT_EQ(ours.intrinsics.k2, theirs.intrinsics.k2);
    EXPECT_EQ(ours.intrinsics.p1, theirs.intrinsics.p1);
    EXPECT_EQ(ours.intrinsics.p2, theirs.intrinsics.p2);
    EXPECT_EQ(ours.intrinsics.distortion_model, common::DistortionModel::kRadialTangential);
    EXPECT_LT(largestDifference(ours.T_body_cam, theirs.T_body_cam), 1e-12) << k;
    EXPECT_EQ(ours.timeshift_cam_imu_s, 0.0);
    EXPECT_EQ(ours.rate_hz, 0.0);  // a camchain has no rate
  }
  // imu.yaml as kalibr_calibrate_imu_camera takes it (flat, with its comments).
  const std::string imu_yaml = fmt::format(
      "#Accelerometers\naccelerometer_noise_density: {:.17g}   #Noise density (continuous-time)\n"
      "accelerometer_random_walk:   {:.17g}   #Bias random walk\n\n#Gyroscopes\n"
      "gyroscope_noise_density:     {:.17g}   #Noise density (continuous-time)\n"
      "gyroscope_random_walk:       {:.17g}   #Bias random walk\n\n"
      "rostopic:                    /imu0      #the IMU ROS topic\n"
      "update_rate:                 {:.17g}      #Hz (for discretization of the values above)\n",
      asl.imu.accelerometer_noise_density, asl.imu.accelerometer_random_walk, asl.imu.gyroscope_noise_density,
      asl.imu.gyroscope_random_walk, asl.imu.rate_hz);
  const KalibrImu imu = readKalibrImu(write("imu.yaml", imu_yaml), &warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(imu.rostopic, "/imu0");
  EXPECT_EQ(imu.imu.accelerometer_noise_density, asl.imu.accelerometer_noise_density);
  EXPECT_EQ(imu.imu.accelerometer_random_walk, asl.imu.accelerometer_random_walk);
  EXPECT_EQ(imu.imu.gyroscope_noise_density, asl.imu.gyroscope_noise_density);
  EXPECT_EQ(imu.imu.gyroscope_random_walk, asl.imu.gyroscope_random_walk);
  EXPECT_EQ(imu.imu.rate_hz, asl.imu.rate_hz);
  EXPECT_TRUE(imu.imu.T_body_imu.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  // Our writer's files give the same cameras again.
  writeKalibrCameraChain(folder_ / "ours.yaml", chain);
  const KalibrCameraChain again = readKalibrCameraChain(folder_ / "ours.yaml");
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_LT(largestDifference(again.cameras[k].camera.T_body_cam, asl.cameras[k].T_body_cam), 1e-12) << k;
  }
}

KalibrCamera radtanCamera() {
  KalibrCamera kalibr;
  EurocCamera& c = kalibr.camera;
  c.name = "cam0";
  c.intrinsics.fx = 458.654, c.intrinsics.fy = 457.296, c.intrinsics.cx = 367.215, c.intrinsics.cy = 248.375;
  c.intrinsics.k1 = -0.28340811, c.intrinsics.k2 = 0.07395907, c.intrinsics.p1 = 0.00019359, c.intrinsics.p2 = 1.76187114e-05;
  c.width = 752, c.height = 480;
  c.T_body_cam.linear() = Eigen::AngleAxisd(1.6, Eigen::Vector3d(0.1, -0.2, 1.0).normalized()).toRotationMatrix();
  c.T_body_cam.translation() = Eigen::Vector3d(-0.0216401454975, -0.064676986768, 0.00981073058949);
  c.timeshift_cam_imu_s = -8.121e-05;
  kalibr.rostopic = "/left/image_raw";
  return kalibr;
}

KalibrCamera equidistantCamera() {
  KalibrCamera kalibr = radtanCamera();
  EurocCamera& c = kalibr.camera;
  c.name = "cam1";
  c.intrinsics = common::PinholeCamera{};
  c.intrinsics.distortion_model = common::DistortionModel::kEquidistant;
  c.intrinsics.fx = 190.97847715128717, c.intrinsics.fy = 190.9733070521226;
  c.intrinsics.cx = 254.93170605935475, c.intrinsics.cy = 256.8974428996504;
  c.intrinsics.k1 = 0.0034823894022493434, c.intrinsics.k2 = 0.0007150348452162257;
  c.intrinsics.k3 = -0.0020532361418706202, c.intrinsics.k4 = 1e-20;  // 1e-20: written "1.0000000000000001e-20"
  c.width = 512, c.height = 512;
  c.T_body_cam.translation().y() -= 0.101;
  c.T_body_cam.linear() = c.T_body_cam.linear() * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  c.timeshift_cam_imu_s = 0.0;
  kalibr.rostopic = "";
  return kalibr;
}

// Write then read: every number as written (17 digits), the IMU in both layouts; the files
// also read in OpenCV's FileStorage (OpenVINS's reader).
TEST_F(KalibrTest, WriteThenReadRoundTrips) {
  KalibrCameraChain chain;
  chain.cameras = {radtanCamera(), equidistantCamera()};
  Eigen::Isometry3d T_body_imu = Eigen::Isometry3d::Identity();
  T_body_imu.translation() = Eigen::Vector3d(0.12, 0.0, -0.01);
  T_body_imu.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const fs::path file = folder_ / "camchain-imucam.yaml";
  writeKalibrCameraChain(file, chain, T_body_imu);
  std::vector<std::string> warnings;
  const KalibrCameraChain read = readKalibrCameraChain(file, &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(read.cameras.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const EurocCamera& ours = read.cameras[k].camera;
    const EurocCamera& written = chain.cameras[k].camera;
    EXPECT_EQ(ours.name, fmt::format("cam{}", k));
    const common::PinholeCamera& a = ours.intrinsics;
    const common::PinholeCamera& b = written.intrinsics;
    EXPECT_EQ(a.distortion_model, b.distortion_model);
    EXPECT_EQ(Eigen::Vector4d(a.fx, a.fy, a.cx, a.cy), Eigen::Vector4d(b.fx, b.fy, b.cx, b.cy));
    EXPECT_EQ(Eigen::Vector4d(a.k1, a.k2, a.p1, a.p2), Eigen::Vector4d(b.k1, b.k2, b.p1, b.p2));
    EXPECT_EQ(Eigen::Vector2d(a.k3, a.k4), Eigen::Vector2d(b.k3, b.k4));
    EXPECT_EQ(ours.width, written.width);
    EXPECT_EQ(ours.timeshift_cam_imu_s, written.timeshift_cam_imu_s);
    // In the IMU's frame now: T_imu_cam = T_body_imu⁻¹ · T_body_cam.
    EXPECT_LT(largestDifference(ours.T_body_cam, T_body_imu.inverse() * written.T_body_cam), 1e-15) << k;
  }
  EXPECT_EQ(read.cameras[0].rostopic, "/left/image_raw");
  EXPECT_EQ(read.cameras[1].rostopic, "/cam1/image_raw");  // EuRoC's name when none was given

  // OpenCV's FileStorage (OpenVINS parses Kalibr files with it) reads the same numbers.
  cv::FileStorage storage(file.string(), cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  ASSERT_TRUE(storage.isOpened());
  const Eigen::Matrix4d T_cam1_imu = (chain.cameras[1].camera.T_body_cam.inverse() * T_body_imu).matrix();
  EXPECT_EQ(static_cast<double>(storage["cam1"]["T_cam_imu"][1][3]), T_cam1_imu(1, 3));
  EXPECT_EQ(static_cast<std::string>(storage["cam1"]["distortion_model"]), "equidistant");
  EXPECT_EQ(static_cast<double>(storage["cam1"]["distortion_coeffs"][3]), 1e-20);
  EXPECT_EQ(static_cast<double>(storage["cam0"]["intrinsics"][2]), 367.215);
  EXPECT_EQ(static_cast<int>(storage["cam0"]["resolution"][0]), 752);
  EXPECT_EQ(static_cast<int>(storage["cam0"]["cam_overlaps"][0]), 1);

  KalibrImu imu;
  imu.imu.gyroscope_noise_density = 1.6968e-04, imu.imu.gyroscope_random_walk = 1.9393e-05;
  imu.imu.accelerometer_noise_density = 2.0e-3, imu.imu.accelerometer_random_walk = 3.0e-3;
  imu.imu.rate_hz = 200.0;
  imu.rostopic = "/imu0";
  for (const KalibrImuLayout layout : {KalibrImuLayout::kImuChain, KalibrImuLayout::kFlat}) {
    const fs::path imu_file = folder_ / "imu.yaml";
    writeKalibrImu(imu_file, imu, layout);
    const KalibrImu back = readKalibrImu(imu_file, &warnings);
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(back.rostopic, "/imu0");
    EXPECT_EQ(back.imu.gyroscope_noise_density, imu.imu.gyroscope_noise_density);
    EXPECT_EQ(back.imu.gyroscope_random_walk, imu.imu.gyroscope_random_walk);
    EXPECT_EQ(back.imu.accelerometer_noise_density, imu.imu.accelerometer_noise_density);
    EXPECT_EQ(back.imu.accelerometer_random_walk, imu.imu.accelerometer_random_walk);
    EXPECT_EQ(back.imu.rate_hz, 200.0);
    cv::FileStorage imu_storage(imu_file.string(), cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    ASSERT_TRUE(imu_storage.isOpened());
    const cv::FileNode node = layout == KalibrImuLayout::kImuChain ? imu_storage["imu0"] : imu_storage.root();
    EXPECT_EQ(static_cast<double>(node["update_rate"]), 200.0);
    EXPECT_EQ(static_cast<double>(node["gyroscope_noise_density"]), 1.6968e-04);
  }
}

/// A valid one-camera chain, its keys one to a line (so a test can drop or change one).
std::string validCamchain() {
  return "cam0:\n"
         "  T_cam_imu:\n"
         "  - [0.0, 1.0, 0.0, 0.05]\n"
         "  - [-1.0, 0.0, 0.0, -0.02]\n"
         "  - [0.0, 0.0, 1.0, 0.01]\n"
         "  - [0.0, 0.0, 0.0, 1.0]\n"
         "  camera_model: pinhole\n"
         "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
         "  distortion_model: radtan\n"
         "  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n"
         "  resolution: [752, 480]\n"
         "  timeshift_cam_imu: 0.001\n"
         "  rostopic: /cam0/image_raw\n";
}

std::string validImu() {
  return "imu0:\n"
         "  accelerometer_noise_density: 2.0e-3\n"
         "  accelerometer_random_walk: 3.0e-3\n"
         "  gyroscope_noise_density: 1.6968e-04\n"
         "  gyroscope_random_walk: 1.9393e-05\n"
         "  update_rate: 200.0\n"
         "  rostopic: /imu0\n";
}

/// The text with the first line containing `needle` replaced by `replacement` (a line).
std::string replaceLine(const std::string& text, const std::string& needle, const std::string& replacement) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  const std::size_t begin = text.rfind('\n', at) + 1;
  const std::size_t end = text.find('\n', at) + 1;
  return text.substr(0, begin) + replacement + text.substr(end);
}

/// The message of the InputError that reading `text` as a camchain (or an imu.yaml) throws.
template <typename Read>
std::string errorOf(const fs::path& file, const Read& read) {
  try {
    read(file);
  } catch (const common::InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no error for " << file << ":\n" << common::readFile(file.string(), 1 << 20);
  return "";
}

class KalibrErrors : public KalibrTest {
 protected:
  std::string chainError(const std::string& text) {
    return errorOf(write("camchain.yaml", text), [](const fs::path& f) { readKalibrCameraChain(f, &sink_); });
  }
  std::string imuError(const std::string& text) {
    return errorOf(write("imu.yaml", text), [](const fs::path& f) { readKalibrImu(f, &sink_); });
  }
  static inline std::vector<std::string> sink_;
};

TEST_F(KalibrErrors, TheValidFilesRead) {
  std::vector<std::string> warnings;
  const KalibrCameraChain chain = readKalibrCameraChain(write("camchain.yaml", validCamchain()), &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(chain.cameras.size(), 1u);
  EXPECT_EQ(chain.cameras[0].camera.timeshift_cam_imu_s, 0.001);
  EXPECT_TRUE(chain.cameras[0].camera.T_body_cam.translation().isApprox(Eigen::Vector3d(-0.02, -0.05, -0.01), 1e-15));
  EXPECT_EQ(readKalibrImu(write("imu.yaml", validImu()), &warnings).imu.rate_hz, 200.0);
  EXPECT_TRUE(warnings.empty());
  // OpenCV's "%YAML:1.0" first line (OpenVINS's files) is accepted.
  EXPECT_EQ(readKalibrCameraChain(write("opencv.yaml", "%YAML:1.0\n" + validCamchain()), &warnings).cameras.size(), 1u);
}

// Every missing key: the message names the file, the line (where the camera's keys start)
// and the key.
TEST_F(KalibrErrors, EveryMissingKeyIsNamed) {
  for (const std::string key : {"camera_model", "intrinsics", "distortion_model", "distortion_coeffs", "resolution"}) {
    const std::string message = chainError(replaceLine(validCamchain(), "  " + key + ":", ""));
    EXPECT_NE(message.find("camchain.yaml:2: key 'cam0': missing required key 'cam0." + key + "'"), std::string::npos)
        << message;
  }
  std::string no_transform = validCamchain();
  for (int k = 0; k < 5; ++k) no_transform = replaceLine(no_transform, k == 0 ? "T_cam_imu" : "  - [", "");
  EXPECT_NE(chainError(no_transform).find("missing required key 'cam0.T_cam_imu'"), std::string::npos);
  for (const std::string key : {"accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density",
                                "gyroscope_random_walk", "update_rate", "rostopic"}) {
    const std::string message = imuError(replaceLine(validImu(), "  " + key + ":", ""));
    EXPECT_NE(message.find("imu.yaml:2: key 'imu0': missing required key 'imu0." + key + "'"), std::string::npos) << message;
  }
  EXPECT_NE(chainError("# nothing but a comment\nfoo: 1\n").find("no camera"), std::string::npos);
  EXPECT_NE(chainError("").find("empty"), std::string::npos);
}

// Wrong lengths, non-finite numbers, non-rigid transforms, unsupported models: the line is
// where the value starts (a matrix's first row).
TEST_F(KalibrErrors, MalformedValuesNameTheKeyAndLine) {
  const auto expectChain = [&](const std::string& needle, const std::string& replacement, const std::string& expected) {
    const std::string message = chainError(replaceLine(validCamchain(), needle, replacement));
    EXPECT_NE(message.find("camchain.yaml:"), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  };
  expectChain("intrinsics", "  intrinsics: [458.654, 457.296, 367.215]\n",
              "camchain.yaml:8: key 'cam0.intrinsics': expected 4 numbers, got 3");
  expectChain("intrinsics", "  intrinsics: [.nan, 457.296, 367.215, 248.375]\n", "cam0.intrinsics[0]");
  expectChain("intrinsics", "  intrinsics: [-458.654, 457.296, 367.215, 248.375]\n", "fu, fv must be > 0");
  expectChain("distortion_coeffs", "  distortion_coeffs: [0.1, 0.2, 0.3, 0.4, 0.5]\n",
              "camchain.yaml:10: key 'cam0.distortion_coeffs': expected 4 numbers, got 5");
  expectChain("resolution", "  resolution: [752, 480, 3]\n", "key 'cam0.resolution': expected [width, height]");
  expectChain("resolution", "  resolution: [752.5, 480]\n", "cam0.resolution[0]");
  expectChain("  - [0.0, 1.0", "  - [0.0, 1.0, 0.0]\n", "camchain.yaml:3: key 'cam0.T_cam_imu[0]': expected 4 numbers, got 3");
  expectChain("  - [0.0, 1.0", "  - [0.0, 1.1, 0.0, 0.05]\n", "camchain.yaml:3: key 'cam0.T_cam_imu': not a rigid transform");
  expectChain("  - [0.0, 0.0, 0.0, 1.0]", "  - [0.0, 0.0, 0.1, 1.0]\n", "key 'cam0.T_cam_imu': not a rigid transform");
  expectChain("  - [0.0, 0.0, 1.0, 0.01]", "  - [0.0, 0.0, -1.0, 0.01]\n", "not a rigid transform");  // a reflection
  expectChain("  - [0.0, 0.0, 0.0, 1.0]", "", "key 'cam0.T_cam_imu': expected a 4 × 4 matrix as a list of 4 rows, got 3");
  expectChain("timeshift_cam_imu", "  timeshift_cam_imu: .inf\n", "cam0.timeshift_cam_imu");
  expectChain("camera_model", "  camera_model: omni\n",
              "camchain.yaml:7: key 'cam0.camera_model': camera model 'omni' is not supported: quadtrack reads camera_model: pinhole");
  expectChain("camera_model", "  camera_model: eucm\n", "'eucm' is not supported");
  expectChain("distortion_model", "  distortion_model: fov\n",
              "key 'cam0.distortion_model': distortion model 'fov' is not supported: expected radtan, equidistant or none");
  expectChain("distortion_model", "  distortion_model: none\n", "distortion_model none takes no coefficients");

  const auto expectImu = [&](const std::string& needle, const std::string& replacement, const std::string& expected) {
    const std::string message = imuError(replaceLine(validImu(), needle, replacement));
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  };
  expectImu("update_rate", "  update_rate: 0\n", "imu.yaml:6: key 'imu0.update_rate': expected a rate > 0 Hz");
  expectImu("gyroscope_noise_density", "  gyroscope_noise_density: -1e-4\n", "key 'imu0.gyroscope_noise_density': expected a number >= 0");
  expectImu("accelerometer_random_walk", "  accelerometer_random_walk: .nan\n", "imu.yaml:3: key 'imu0.accelerometer_random_walk'");
  expectImu("rostopic", "  rostopic: /imu0\n  time_offset: 0.002\n", "key 'imu0.time_offset': only 0 is supported");
  expectImu("rostopic", "  rostopic: /imu0\n  model: perfect\n", "key 'imu0.model': unknown IMU model 'perfect'");
  expectImu("rostopic",
            "  rostopic: /imu0\n  T_i_b:\n  - [1.0, 0.0, 0.0, 0.1]\n  - [0.0, 1.0, 0.0, 0.0]\n  - [0.0, 0.0, 1.0, 0.0]\n"
            "  - [0.0, 0.0, 0.0, 1.0]\n",
            "imu.yaml:9: key 'imu0.T_i_b': only the reference IMU");
}

/// cam0 of validCamchain and a cam1 0.11 m to its right with the given T_cn_cnm1 rows.
std::string twoCameras(const std::string& cam1_name, const Eigen::Matrix4d& T_cn_cnm1) {
  std::string cam1 = validCamchain();
  cam1.replace(0, 5, cam1_name + ":");
  cam1 = replaceLine(cam1, "  - [0.0, 1.0, 0.0, 0.05]", "  - [0.0, 1.0, 0.0, -0.06]\n");
  return validCamchain() + cam1.substr(0, cam1.find("  camera_model")) + "  T_cn_cnm1:\n" + kalibrRows(T_cn_cnm1) +
         cam1.substr(cam1.find("  camera_model"));
}

TEST_F(KalibrErrors, TheChainMustBeConsecutiveAndConsistent) {
  Eigen::Matrix4d T_c1_c0 = Eigen::Matrix4d::Identity();
  T_c1_c0(0, 3) = -0.11;
  std::vector<std::string> warnings;
  const KalibrCameraChain chain = readKalibrCameraChain(write("camchain.yaml", twoCameras("cam1", T_c1_c0)), &warnings);
  ASSERT_EQ(chain.cameras.size(), 2u);
  EXPECT_TRUE(chain.cameras[1].camera.T_body_cam.translation().isApprox(Eigen::Vector3d(-0.02, 0.06, -0.01), 1e-15));
  EXPECT_NE(chainError(twoCameras("cam2", T_c1_c0)).find("key 'cam2': cameras must be named cam0, cam1, ... without a gap (no cam1)"),
            std::string::npos);
  T_c1_c0(0, 3) = -0.1100011;
  const std::string message = chainError(twoCameras("cam1", T_c1_c0));
  EXPECT_NE(message.find("camchain.yaml:21: key 'cam1.T_cn_cnm1': inconsistent with the T_cam_imu of this camera and "
                         "the previous one"),
            std::string::npos)
      << message;
  const std::string on_cam0 = replaceLine(validCamchain(), "  camera_model", "  T_cn_cnm1:\n" + kalibrRows(T_c1_c0) + "  camera_model: pinhole\n");
  EXPECT_NE(chainError(on_cam0).find("key 'cam0.T_cn_cnm1': cam0 has no previous camera"), std::string::npos);
  const std::string overlaps = replaceLine(validCamchain(), "rostopic", "  rostopic: /cam0\n  cam_overlaps: [1]\n");
  EXPECT_NE(chainError(overlaps).find("key 'cam0.cam_overlaps[0]': expected a whole number in [0, 0], got 1"), std::string::npos);
}

// Keys Kalibr's readers do not know are ignored, each with a warning naming its line.
TEST_F(KalibrErrors, UnknownKeysAreIgnoredWithAWarning) {
  std::vector<std::string> warnings;
  const std::string chain = replaceLine(validCamchain(), "rostopic", "  rostopic: /cam0/image_raw\n  line_delay: 1e-5\n") +
                            "calibration_date: 2024-01-01\n";
  EXPECT_EQ(readKalibrCameraChain(write("camchain.yaml", chain), &warnings).cameras.size(), 1u);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("camchain.yaml:15: key 'calibration_date' ignored"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("camchain.yaml:14: key 'cam0.line_delay' ignored"), std::string::npos) << warnings[1];
  warnings.clear();
  // OpenVINS's kalibr_imu_chain.yaml carries the IMU intrinsics it estimates.
  const std::string imu = validImu() + "  model: calibrated\n  time_offset: 0.0\n  Tw:\n  - [1.0, 0.0, 0.0]\n" + "imu1:\n  rostopic: /imu1\n";
  EXPECT_EQ(readKalibrImu(write("imu.yaml", imu), &warnings).rostopic, "/imu0");
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("imu.yaml:12: key 'imu1' ignored"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("imu.yaml:10: key 'imu0.Tw' ignored"), std::string::npos) << warnings[1];
}

// A TUM-VI-like fisheye pair (512 × 512, Kalibr's equidistant model, cam_overlaps and
// T_cn_cnm1 as Kalibr writes them) reads into cameras whose model undistorts their pixels.
TEST_F(KalibrTest, ReadsATumViLikeEquidistantCamchain) {
  Eigen::Isometry3d T_cam0_imu = Eigen::Isometry3d::Identity();
  T_cam0_imu.linear() = Eigen::AngleAxisd(3.11, Eigen::Vector3d(0.02, -0.7, 0.71).normalized()).toRotationMatrix();
  T_cam0_imu.translation() = Eigen::Vector3d(0.047094247958417004, -0.04788273017221637, -0.0697294754693238);
  Eigen::Isometry3d T_cam1_cam0 = Eigen::Isometry3d::Identity();
  T_cam1_cam0.linear() = Eigen::AngleAxisd(0.004, Eigen::Vector3d(0.3, 1.0, 0.1).normalized()).toRotationMatrix();
  T_cam1_cam0.translation() = Eigen::Vector3d(-0.101039, -0.00196767, -0.00103659);
  const Eigen::Isometry3d T_cam1_imu = T_cam1_cam0 * T_cam0_imu;
  const std::string intrinsics[2] = {"[190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504]",
                                     "[190.44236969414825, 190.4344384721956, 252.59949716835982, 254.91723064636983]"};
  const std::string coefficients[2] = {
      "[0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182]",
      "[0.0034003170790442797, 0.001766278153469831, -0.00266312569781606, 0.0003299517423931039]"};
  std::string text;
  for (int k = 0; k < 2; ++k) {
    text += fmt::format("cam{}:\n  T_cam_imu:\n{}", k, kalibrRows((k == 0 ? T_cam0_imu : T_cam1_imu).matrix()));
    if (k == 1) text += "  T_cn_cnm1:\n" + kalibrRows(T_cam1_cam0.matrix());
    text += fmt::format(
        "  cam_overlaps: [{}]\n  camera_model: pinhole\n  distortion_coeffs: {}\n  distortion_model: equidistant\n"
        "  intrinsics: {}\n  resolution: [512, 512]\n  rostopic: /cam{}/image_raw\n",
        1 - k, coefficients[k], intrinsics[k], k);
  }
  std::vector<std::string> warnings;
  const KalibrCameraChain chain = readKalibrCameraChain(write("camchain-imucam.yaml", text), &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(chain.cameras.size(), 2u);
  const common::PinholeCamera& left = chain.cameras[0].camera.intrinsics;
  EXPECT_EQ(left.distortion_model, common::DistortionModel::kEquidistant);
  EXPECT_EQ(left.k3, -0.0020532361418706202);
  EXPECT_EQ(left.k4, 0.00020293673591811182);
  EXPECT_EQ(left.p1, 0.0);
  EXPECT_EQ(chain.cameras[1].camera.intrinsics.fx, 190.44236969414825);
  EXPECT_LT(largestDifference(chain.cameras[1].camera.T_body_cam, T_cam1_imu.inverse()), 1e-15);
  // A pixel 200 px from the centre is 60° off the axis, and comes back through the model.
  const Eigen::Vector2d uv(left.cx + 200.0, left.cy);
  const std::optional<Eigen::Vector2d> xy = left.undistortPixel(uv);
  ASSERT_TRUE(xy.has_value());
  EXPECT_NEAR(std::atan(xy->norm()), 1.04, 0.05);
  EXPECT_LT((*left.project(xy->homogeneous()) - uv).norm(), 1e-9);
  // And it writes to an ASL sensor.yaml (distortion_model: equidistant) that reads back.
  {
    EurocImu imu;
    EurocWriter writer(folder_ / "asl", {chain.cameras[0].camera, chain.cameras[1].camera}, imu);
  }
  const EurocDataset asl = readEurocDataset(folder_ / "asl");
  ASSERT_EQ(asl.cameras.size(), 2u);
  EXPECT_EQ(asl.cameras[1].intrinsics.distortion_model, common::DistortionModel::kEquidistant);
  EXPECT_EQ(asl.cameras[1].intrinsics.k4, 0.0003299517423931039);
  EXPECT_EQ(asl.cameras[1].rate_hz, 0.0);
  EXPECT_NE(common::readFile((folder_ / "asl" / "mav0" / "cam0" / "sensor.yaml").string(), 1 << 16).find("distortion_model: equidistant"),
            std::string::npos);
}

}  // namespace
}  // namespace quadtrack::vio
