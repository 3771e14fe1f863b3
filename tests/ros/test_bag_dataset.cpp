#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/input_error.hpp"
#include "ros/bag_dataset.hpp"
#include "ros/python_rosbag.hpp"
#include "support/command_output.hpp"
#include "support/recorded_data.hpp"
#include "support/sanitizer.hpp"
#include "vio/stereo_inertial_odometry.hpp"

// Our bag reader and writer against ROS's own Python library (python3-rosbag): bags that it
// writes from the recorded V1_01 excerpt read here as the ASL folder reads, and bags that we
// write read there with every topic, count and stamp as written.

namespace quadtrack::ros {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path recordedV101() { return test::recordedDataFolder() / "euroc_v101_micro"; }

fs::path freshFolder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("quadtrack_ros_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

// The ASL folder's images as binary PGM files (dir/camN/<ns>.pgm), decoded by OpenCV as the
// ASL reader decodes them, for the Python writer's raw images.
void writePgmImages(const vio::EurocDataset& dataset, const fs::path& dir) {
  for (std::size_t c = 0; c < 2; ++c) {
    fs::create_directories(dir / ("cam" + std::to_string(c)));
    for (const vio::EurocImage& image : dataset.images[c]) {
      const common::GrayImage grey = vio::loadEurocImage(image);
      std::ofstream out(dir / ("cam" + std::to_string(c)) / (std::to_string(image.t_ns) + ".pgm"), std::ios::binary);
      out << "P5\n" << grey.width << " " << grey.height << "\n255\n";
      out.write(reinterpret_cast<const char*>(grey.data()), static_cast<std::streamsize>(grey.pixels.size()));
    }
  }
}

// A bag of the V1_01 excerpt written by python3-rosbag with images of `kind`.
fs::path pythonBagOfV101(const std::string& kind, const fs::path& folder, const vio::EurocDataset& asl) {
  const fs::path pgm = folder / "pgm";
  if (kind != "compressed") writePgmImages(asl, pgm);
  const fs::path bag = folder / ("v101_" + kind + ".bag");
  const test::CommandOutput written =
      test::runRosScript("asl_to_bag.py", recordedV101().string() + " " + bag.string() + " --images " + kind +
                                             " --pgm " + pgm.string() + " --gt /ground_truth/imu");
  EXPECT_EQ(written.exit_code, 0) << written.output;
  return bag;
}

void expectSameDataset(const vio::EurocDataset& bag, const vio::EurocDataset& asl) {
  ASSERT_EQ(bag.images.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(bag.images[c].size(), asl.images[c].size()) << "camera " << c;
    for (std::size_t k = 0; k < asl.images[c].size(); ++k) {
      ASSERT_EQ(bag.images[c][k].t_ns, asl.images[c][k].t_ns);
      ASSERT_TRUE(vio::loadDatasetImage(bag, c, k) == vio::loadDatasetImage(asl, c, k)) << "camera " << c << " image " << k;
    }
  }
  ASSERT_EQ(bag.imu_samples.size(), asl.imu_samples.size());
  for (std::size_t k = 0; k < asl.imu_samples.size(); ++k) {
    ASSERT_EQ(bag.imu_samples[k].t_ns, asl.imu_samples[k].t_ns);
    ASSERT_EQ(bag.imu_samples[k].gyro_imu, asl.imu_samples[k].gyro_imu) << k;
    ASSERT_EQ(bag.imu_samples[k].accel_imu, asl.imu_samples[k].accel_imu) << k;
  }
  ASSERT_EQ(bag.ground_truth.size(), asl.ground_truth.size());
  for (std::size_t k = 0; k < asl.ground_truth.size(); ++k) {
    ASSERT_EQ(bag.ground_truth[k].t_ns, asl.ground_truth[k].t_ns);
    ASSERT_EQ(bag.ground_truth[k].p_world_body, asl.ground_truth[k].p_world_body);
    ASSERT_EQ(bag.ground_truth[k].q_world_body.coeffs(), asl.ground_truth[k].q_world_body.coeffs());
  }
}

class BagOfV101 : public testing::TestWithParam<std::string> {};

// Raw mono8, mono16 (scaled back by 1/256) and PNG-compressed images: the same pixels, IMU
// readings and ground truth as the ASL folder, bit for bit.
TEST_P(BagOfV101, ReadsAsTheAslFolderReads) {
  if (!fs::is_directory(recordedV101())) GTEST_SKIP() << "no recorded data at " << recordedV101();
  const vio::EurocDataset asl = vio::readEurocDataset(recordedV101());
  const fs::path folder = freshFolder("v101_" + GetParam());
  const fs::path bag = pythonBagOfV101(GetParam(), folder, asl);
  const BagDataset read = readBagDataset(bag.string(), asl.cameras, asl.imu, eurocTopics());
  EXPECT_EQ(read.out_of_order, (std::vector<std::size_t>{0, 0, 0, 0}));
  expectSameDataset(read.dataset, asl);
  fs::remove_all(folder);
}

INSTANTIATE_TEST_SUITE_P(ImageKinds, BagOfV101, testing::Values("raw", "mono16", "compressed"));

// The VIO over the bag, with the ASL folder's calibration, gives the ASL folder's poses bit for bit.
TEST(BagDataset, TheVioOnABagOfV101GivesTheAslFoldersPoses) {
  if (!fs::is_directory(recordedV101())) GTEST_SKIP() << "no recorded data at " << recordedV101();
  const vio::EurocDataset asl = vio::readEurocDataset(recordedV101());
  const fs::path folder = freshFolder("v101_vio");
  const fs::path bag = pythonBagOfV101("raw", folder, asl);
  BagDataset read = readBagDataset(bag.string(), asl.cameras, asl.imu, eurocTopics());
  // Under a sanitizer, the first 60 pairs of both (10x slower there; the same assertions; the
  // VIO initialises at about the 20th).
  vio::EurocDataset asl_frames = asl;
  const std::size_t frames = test::kUnderSanitizer ? 60 : asl.images[0].size();
  for (vio::EurocDataset* dataset : {&asl_frames, &read.dataset}) {
    for (std::vector<vio::EurocImage>& images : dataset->images) images.resize(std::min(images.size(), frames));
  }
  // Bit for bit needs the same solves: no wall-clock limit on the solver, whose default cut
  // the iterations short on a loaded machine (as the closed loop's options do, for the same reason).
  vio::VioOptions options;
  options.estimator.max_solver_time_s = 10.0;
  const std::vector<vio::StampedPose> from_asl = vio::estimatedTrajectory(vio::runVio(asl_frames, options));
  const std::vector<vio::StampedPose> from_bag = vio::estimatedTrajectory(vio::runVio(read.dataset, options));
  ASSERT_GT(from_asl.size(), frames / 2);
  ASSERT_EQ(from_bag.size(), from_asl.size());
  for (std::size_t k = 0; k < from_asl.size(); ++k) {
    ASSERT_EQ(from_bag[k].t_ns, from_asl[k].t_ns);
    ASSERT_EQ(from_bag[k].p_world_body, from_asl[k].p_world_body) << k;
    ASSERT_EQ(from_bag[k].q_world_body.coeffs(), from_asl[k].q_world_body.coeffs()) << k;
  }
  fs::remove_all(folder);
}

// Ground truth as each of the four pose messages a bag may carry it in: the ASL folder's
// positions, and its orientations but for a PointStamped's.
TEST(BagDataset, ReadsTheGroundTruthFromEachPoseMessageType) {
  if (!fs::is_directory(recordedV101())) GTEST_SKIP() << "no recorded data at " << recordedV101();
  const vio::EurocDataset asl = vio::readEurocDataset(recordedV101());
  const fs::path folder = freshFolder("gt_types");
  for (const std::string type : {"transform", "pose", "point", "odometry"}) {
    const fs::path bag = folder / (type + ".bag");
    const test::CommandOutput written =
        test::runRosScript("asl_to_bag.py", recordedV101().string() + " " + bag.string() +
                                               " --images none --no-imu --gt /truth --gt-type " + type);
    ASSERT_EQ(written.exit_code, 0) << written.output;
    BagReader reader(bag.string());
    const BagGroundTruth truth = readBagGroundTruth(reader, "/truth");
    EXPECT_EQ(truth.has_orientation, type != "point") << type;
    ASSERT_EQ(truth.states.size(), asl.ground_truth.size()) << type;
    for (std::size_t k = 0; k < truth.states.size(); k += 97) {
      EXPECT_EQ(truth.states[k].t_ns, asl.ground_truth[k].t_ns) << type;
      EXPECT_EQ(truth.states[k].p_world_body, asl.ground_truth[k].p_world_body) << type;
      if (truth.has_orientation) {
        EXPECT_EQ(truth.states[k].q_world_body.coeffs(), asl.ground_truth[k].q_world_body.coeffs()) << type;
      }
    }
  }
  fs::remove_all(folder);
}


// What BagDatasetWriter writes, python3-rosbag reads: each topic's type, count, header
// stamps and record times as written.
TEST(BagDatasetWriter, WritesWhatPythonRosbagReadsBack) {
  const fs::path folder = freshFolder("writer");
  const fs::path bag = folder / "written.bag";
  BagTopics topics = eurocTopics();
  std::vector<std::int64_t> image_ns, imu_ns;
  {
    BagDatasetWriter writer(bag.string(), topics, {"cam0", "cam1"});
    for (int k = 0; k < 40; ++k) {
      const std::int64_t t_ns = 1'000'000'000 + k * 5'000'000;
      common::ImuSample sample;
      sample.t_ns = t_ns;
      sample.accel_imu = Eigen::Vector3d(0.1 * k, 0.0, 9.81);
      writer.addImu(sample);
      imu_ns.push_back(t_ns);
      vio::GroundTruthState truth;
      truth.t_ns = t_ns;
      writer.addGroundTruth(truth);
      if (k % 8 != 0) continue;
      common::GrayImage image(8, 6, static_cast<std::uint8_t>(k));
      writer.addImage(0, t_ns, image);
      writer.addImage(1, t_ns, image);
      image_ns.push_back(t_ns);
    }
    writer.close();
  }
  const json summary = test::pythonBagSummary(bag)["topics"];
  ASSERT_EQ(summary.size(), 4u) << summary.dump();
  const std::map<std::string, std::pair<std::string, std::vector<std::int64_t>>> expected = {
      {topics.cam0, {"sensor_msgs/Image", image_ns}},
      {topics.cam1, {"sensor_msgs/Image", image_ns}},
      {topics.imu, {"sensor_msgs/Imu", imu_ns}},
      {topics.ground_truth, {"geometry_msgs/TransformStamped", imu_ns}}};
  for (const auto& [topic, type_and_stamps] : expected) {
    ASSERT_TRUE(summary.contains(topic)) << topic;
    EXPECT_EQ(summary[topic]["type"], type_and_stamps.first) << topic;
    EXPECT_EQ(summary[topic]["count"], type_and_stamps.second.size()) << topic;
    EXPECT_EQ(summary[topic]["stamps"].get<std::vector<std::int64_t>>(), type_and_stamps.second) << topic;
    EXPECT_EQ(summary[topic]["record"].get<std::vector<std::int64_t>>(), type_and_stamps.second) << topic;
    // header.seq numbered per topic, as a live publisher numbers its messages.
    std::vector<std::uint32_t> seqs(type_and_stamps.second.size());
    std::iota(seqs.begin(), seqs.end(), 0u);
    EXPECT_EQ(summary[topic]["seqs"].get<std::vector<std::uint32_t>>(), seqs) << topic;
  }
  // And ours reads its own bag back.
  vio::EurocCamera camera;
  const BagDataset read = readBagDataset(bag.string(), {camera, camera}, vio::EurocImu{}, topics);
  ASSERT_EQ(read.dataset.images[0].size(), image_ns.size());
  EXPECT_EQ(vio::loadDatasetImage(read.dataset, 1, 2), common::GrayImage(8, 6, 16));
  EXPECT_EQ(read.dataset.imu_samples[7].accel_imu, Eigen::Vector3d(0.1 * 7, 0.0, 9.81));
  fs::remove_all(folder);
}

// A bag cut short, a missing topic, a topic of the wrong type: errors naming the file and what is wrong.
TEST(BagDataset, BadBagsAreInputErrorsNamingTheFileAndTopic) {
  const fs::path folder = freshFolder("bad");
  const fs::path bag = folder / "good.bag";
  {
    BagDatasetWriter writer(bag.string(), eurocTopics(), {"cam0", "cam1"});
    for (int k = 0; k < 200; ++k) {
      common::ImuSample sample;
      sample.t_ns = 1'000'000'000 + k * 5'000'000;
      writer.addImu(sample);
      if (k % 10 == 0) writer.addImage(0, sample.t_ns, common::GrayImage(64, 48, 7));
    }
  }
  vio::EurocCamera camera;
  const auto messageOf = [&](const fs::path& path, const BagTopics& topics) -> std::string {
    try {
      readBagDataset(path.string(), {camera, camera}, vio::EurocImu{}, topics);
    } catch (const common::InputError& error) {
      return error.what();
    }
    return "no error";
  };
  // cam1 was never written.
  const std::string missing = messageOf(bag, eurocTopics());
  EXPECT_NE(missing.find(bag.string()), std::string::npos) << missing;
  EXPECT_NE(missing.find("no topic /cam1/image_raw"), std::string::npos) << missing;
  EXPECT_NE(missing.find("/imu0 (sensor_msgs/Imu)"), std::string::npos) << missing;  // lists what is there
  // The IMU topic named as a camera.
  const std::string wrong_type = messageOf(bag, BagTopics::parse("cam1=/imu0", eurocTopics()));
  EXPECT_NE(wrong_type.find("is a sensor_msgs/Imu, expected sensor_msgs/Image"), std::string::npos) << wrong_type;
  // Cut at several places: never a crash, always an error naming the file.
  const std::uintmax_t size = fs::file_size(bag);
  for (const double fraction : {0.0, 0.001, 0.1, 0.5, 0.9, 0.999}) {
    const fs::path cut = folder / "cut.bag";
    fs::copy_file(bag, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, static_cast<std::uintmax_t>(fraction * static_cast<double>(size)));
    const std::string error = messageOf(cut, BagTopics::parse("cam1=/cam0/image_raw", eurocTopics()));
    EXPECT_NE(error.find(cut.string()), std::string::npos) << fraction << ": " << error;
  }
  fs::remove_all(folder);
}

TEST(BagTopics, ParsesEntriesAndNamesABadOne) {
  const BagTopics topics = BagTopics::parse("imu=/camera/imu,gt=/truth", eurocTopics());
  EXPECT_EQ(topics.cam0, "/cam0/image_raw");
  EXPECT_EQ(topics.imu, "/camera/imu");
  EXPECT_EQ(topics.ground_truth, "/truth");
  EXPECT_THROW(BagTopics::parse("cam2=/x", {}), common::InputError);
  EXPECT_THROW(BagTopics::parse("cam0=", {}), common::InputError);
  EXPECT_THROW(BagTopics::parse("cam0", {}), common::InputError);
}

}  // namespace
}  // namespace quadtrack::ros
