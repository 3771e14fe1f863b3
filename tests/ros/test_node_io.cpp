#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "ros/imu_merger.hpp"
#include "ros/node_io.hpp"
#include "ros/rosbag_io.hpp"
#include "support/command_output.hpp"
#include "support/ros_master.hpp"
#include "support/sanitizer.hpp"

// The ROS 1 node's layer (node_io.hpp) against a real master: the IMU merger and the options
// alone, then SensorPublisher -> NodeIo in one process, rosbag play -> NodeIo over TCP, and
// NodeIo -> rosbag record read back by ROS's own Python reader.

namespace quadtrack::ros {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;

// ---------------------------------------------------------------------------------------
// ImuMerger

// A specific force that is linear in time: linear interpolation reproduces it.
Eigen::Vector3d linearAccel(std::int64_t t_ns) {
  const double t = static_cast<double>(t_ns) * 1e-9;
  return {0.5 + 2.0 * t, -1.0 + 0.25 * t, 9.81 - 0.1 * t};
}

Eigen::Vector3d gyroAt(std::int64_t t_ns) {
  const double t = static_cast<double>(t_ns) * 1e-9;
  return {std::sin(t), std::cos(t), 0.1 * t};
}

struct ImuEvent {
  bool accel = false;
  std::int64_t t_ns = 0;
};

// realsense's D435i rates, scaled: the accelerometer at 100 Hz from 0, the gyroscope at 400 Hz.
std::vector<ImuEvent> accelEvents(std::int64_t end_ns) {
  std::vector<ImuEvent> events;
  for (std::int64_t t = 0; t <= end_ns; t += 10 * kMs) events.push_back({true, t});
  return events;
}
std::vector<ImuEvent> gyroEvents(std::int64_t start_ns, std::int64_t end_ns) {
  std::vector<ImuEvent> events;
  for (std::int64_t t = start_ns; t <= end_ns; t += 2'500'000) events.push_back({false, t});
  return events;
}

std::vector<common::ImuSample> feed(ImuMerger& merger, const std::vector<ImuEvent>& events) {
  std::vector<common::ImuSample> out;
  for (const ImuEvent& e : events) {
    const auto produced = e.accel ? merger.addAccel(e.t_ns, linearAccel(e.t_ns)) : merger.addGyro(e.t_ns, gyroAt(e.t_ns));
    out.insert(out.end(), produced.begin(), produced.end());
  }
  return out;
}

std::vector<ImuEvent> inTimeOrder(std::vector<ImuEvent> a, const std::vector<ImuEvent>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::stable_sort(a.begin(), a.end(), [](const ImuEvent& x, const ImuEvent& y) { return x.t_ns < y.t_ns; });
  return a;
}

TEST(ImuMerger, InterpolatesTheAccelerometerLinearlyAtTheGyroscopesStamps) {
  ImuMerger merger;
  const auto out = feed(merger, inTimeOrder(accelEvents(100 * kMs), gyroEvents(0, 100 * kMs)));
  ASSERT_EQ(out.size(), 41u);  // every gyroscope reading from 0 to 100 ms
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::int64_t t = static_cast<std::int64_t>(i) * 2'500'000;
    EXPECT_EQ(out[i].t_ns, t);
    EXPECT_EQ(out[i].gyro_imu, gyroAt(t));
    EXPECT_LT((out[i].accel_imu - linearAccel(t)).norm(), 1e-12) << "at " << t;
    if (t % (10 * kMs) == 0) {
      EXPECT_EQ(out[i].accel_imu, linearAccel(t)) << "an accelerometer stamp: its own reading";
    }
  }
  EXPECT_EQ(merger.counts().merged, 41u);
  EXPECT_EQ(merger.pending(), 0u);
}

TEST(ImuMerger, GivesTheSameReadingsWhateverOrderTheTwoStreamsArriveIn) {
  const auto accel = accelEvents(200 * kMs);
  const auto gyro = gyroEvents(1'000'000, 200 * kMs);
  ImuMerger reference_merger;
  const auto reference = feed(reference_merger, inTimeOrder(accel, gyro));
  ASSERT_EQ(reference.size(), gyro.size());

  std::vector<std::vector<ImuEvent>> orders;
  std::vector<ImuEvent> gyro_first = gyro;
  gyro_first.insert(gyro_first.end(), accel.begin(), accel.end());
  orders.push_back(gyro_first);
  std::vector<ImuEvent> accel_first = accel;
  accel_first.insert(accel_first.end(), gyro.begin(), gyro.end());
  orders.push_back(accel_first);
  std::mt19937 random(7);
  for (int trial = 0; trial < 20; ++trial) {  // random interleavings keeping each stream's order
    std::vector<ImuEvent> mixed;
    std::size_t a = 0, g = 0;
    while (a < accel.size() || g < gyro.size()) {
      const bool take_accel = g == gyro.size() || (a < accel.size() && random() % 2 == 0);
      mixed.push_back(take_accel ? accel[a++] : gyro[g++]);
    }
    orders.push_back(mixed);
  }
  for (const auto& order : orders) {
    ImuMerger merger;
    const auto out = feed(merger, order);
    ASSERT_EQ(out.size(), reference.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i].t_ns, reference[i].t_ns);
      EXPECT_EQ(out[i].accel_imu, reference[i].accel_imu);
      EXPECT_EQ(out[i].gyro_imu, reference[i].gyro_imu);
    }
    EXPECT_EQ(merger.counts().gyro_before_accel, 0u);
  }
}

TEST(ImuMerger, DropsGyroscopeReadingsBeforeTheFirstAccelerometerReading) {
  ImuMerger merger;
  EXPECT_TRUE(merger.addGyro(0, gyroAt(0)).empty());
  EXPECT_TRUE(merger.addGyro(1 * kMs, gyroAt(1 * kMs)).empty());
  EXPECT_TRUE(merger.addGyro(2 * kMs, gyroAt(2 * kMs)).empty());
  EXPECT_EQ(merger.pending(), 3u);
  EXPECT_TRUE(merger.addAccel(1'500'000, linearAccel(1'500'000)).empty());
  EXPECT_EQ(merger.counts().gyro_before_accel, 2u);
  const auto out = merger.addAccel(3 * kMs, linearAccel(3 * kMs));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].t_ns, 2 * kMs);
  EXPECT_LT((out[0].accel_imu - linearAccel(2 * kMs)).norm(), 1e-12);
}

TEST(ImuMerger, DropsAndCountsStampsThatDoNotIncrease) {
  ImuMerger merger;
  merger.addAccel(10 * kMs, linearAccel(10 * kMs));
  EXPECT_TRUE(merger.addAccel(10 * kMs, linearAccel(10 * kMs)).empty());
  EXPECT_TRUE(merger.addAccel(5 * kMs, linearAccel(5 * kMs)).empty());
  EXPECT_EQ(merger.counts().accel_out_of_order, 2u);
  EXPECT_EQ(merger.addGyro(10 * kMs, gyroAt(10 * kMs)).size(), 1u);
  EXPECT_TRUE(merger.addGyro(10 * kMs, gyroAt(10 * kMs)).empty());
  EXPECT_TRUE(merger.addGyro(9 * kMs, gyroAt(9 * kMs)).empty());
  EXPECT_EQ(merger.counts().gyro_out_of_order, 2u);
  EXPECT_EQ(merger.counts().merged, 1u);
}

TEST(ImuMerger, BoundsTheGyroscopeReadingsWaitingForTheAccelerometer) {
  ImuMerger merger(5);
  merger.addAccel(0, linearAccel(0));
  for (std::int64_t k = 1; k <= 10; ++k) EXPECT_TRUE(merger.addGyro(k * kMs, gyroAt(k * kMs)).empty());
  EXPECT_EQ(merger.pending(), 5u);
  EXPECT_EQ(merger.counts().gyro_overflow, 5u);
  const auto out = merger.addAccel(20 * kMs, linearAccel(20 * kMs));
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out.front().t_ns, 6 * kMs);
  EXPECT_EQ(out.back().t_ns, 10 * kMs);
}

TEST(SequenceGapCounter, CountsTheMissingNumbersAndRestartsOnAStepBack) {
  SequenceGapCounter gaps;
  EXPECT_EQ(gaps.add(5), 0u);
  EXPECT_EQ(gaps.add(6), 0u);
  EXPECT_EQ(gaps.add(9), 2u);
  EXPECT_EQ(gaps.add(0), 0u);  // a publisher restarted
  EXPECT_EQ(gaps.add(0), 0u);  // a bag's own zeros
  EXPECT_EQ(gaps.add(1), 0u);
}

// ---------------------------------------------------------------------------------------
// Options

TEST(NodeIoOptions, DefaultsAreTheD435iNamesAndValid) {
  const NodeIoOptions options;
  std::string error;
  EXPECT_TRUE(options.isValid(&error)) << error;
  EXPECT_EQ(options.cam0_topic, "/camera/infra1/image_rect_raw");
  EXPECT_EQ(options.cam1_topic, "/camera/infra2/image_rect_raw");
  EXPECT_EQ(options.imu_topic, "/camera/imu");
  EXPECT_EQ(options.accel_topic, "/camera/accel/sample");
  EXPECT_EQ(options.gyro_topic, "/camera/gyro/sample");
  EXPECT_EQ(options.color_topic, "/camera/color/image_raw");
  EXPECT_EQ(options.odometry_topic, "~odometry");
  EXPECT_EQ(nodeIoParameterNames().size(), 28u);
}

TEST(NodeIoOptions, IsValidNamesTheBadParameter) {
  const std::vector<std::pair<std::function<void(NodeIoOptions&)>, std::string>> cases = {
      {[](NodeIoOptions& o) { o.cam0_topic = ""; }, "~cam0_topic"},
      {[](NodeIoOptions& o) { o.imu_topic = "/camera/i mu"; }, "~imu_topic"},
      {[](NodeIoOptions& o) { o.map_topic = "~map/"; }, "~map_topic"},
      {[](NodeIoOptions& o) { o.trajectory_topic = "/a//b"; }, "~trajectory_topic"},
      {[](NodeIoOptions& o) { o.cam1_topic = o.cam0_topic; }, "~cam1_topic"},
      {[](NodeIoOptions& o) { o.image_queue = 0; }, "~image_queue"},
      {[](NodeIoOptions& o) { o.imu_queue = -1; }, "~imu_queue"},
      {[](NodeIoOptions& o) { o.body_frame = "/body"; }, "~body_frame"},
      {[](NodeIoOptions& o) { o.target_frame = "world"; }, "~target_frame"},
      {[](NodeIoOptions& o) {
         o.imu_input = ImuInput::kSeparate;
         o.gyro_topic = o.accel_topic;
       },
       "~gyro_topic"},
  };
  for (const auto& [change, parameter] : cases) {
    NodeIoOptions options;
    change(options);
    std::string error;
    EXPECT_FALSE(options.isValid(&error)) << parameter;
    EXPECT_EQ(error.rfind(parameter + ":", 0), 0u) << error;
  }
  NodeIoOptions no_colour;
  no_colour.color_topic = "";
  EXPECT_TRUE(no_colour.isValid(nullptr));
}

TEST(CameraInfo, OfPinholeIntrinsicsIsPlumbBob) {
  PinholeIntrinsics intrinsics;
  intrinsics.width = 640, intrinsics.height = 480;
  intrinsics.fx = 380, intrinsics.fy = 381, intrinsics.cx = 320.5, intrinsics.cy = 240.5;
  intrinsics.k1 = -0.1, intrinsics.k2 = 0.01, intrinsics.p1 = 1e-4, intrinsics.p2 = -2e-4;
  const CameraInfo info = cameraInfoOf(intrinsics, 7, "cam1", -380 * 0.05);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_EQ(info.d, (std::vector<double>{-0.1, 0.01, 1e-4, -2e-4, 0.0}));
  EXPECT_EQ(info.k, (std::array<double, 9>{380, 0, 320.5, 0, 381, 240.5, 0, 0, 1}));
  EXPECT_EQ(info.p, (std::array<double, 12>{380, 0, 320.5, -19, 0, 381, 240.5, 0, 0, 0, 1, 0}));
  EXPECT_EQ(info.r, (std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  EXPECT_EQ(info.stamp_ns, 7);
  EXPECT_EQ(info.width, 640u);
}

// ---------------------------------------------------------------------------------------
// Against a real master. One master and one roscpp node per process (roscpp initialises
// once): ctest runs each test in its own process; run alone, the suite shares them.

const char* const kNodeName = "quadtrack_node_test";

class RosNode : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    master_ = new test::RosMaster();
    master_->exportToThisProcess();
  }
  static void TearDownTestSuite() {
    shutdownRos();
    delete master_;
    master_ = nullptr;
  }
  void SetUp() override {
    folder_ = fs::temp_directory_path() / ("quadtrack_node_io_" + std::to_string(::getpid()) + "_" +
                                           testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Polls `done` up to `timeout_s`.
  static bool waitFor(const std::function<bool()>& done, double timeout_s = 10.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done()) {
      if (std::chrono::steady_clock::now() >= end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  static test::RosMaster* master_;
  fs::path folder_;
  int argc_ = 1;
  char arg0_[16] = "test_node_io";
  char* argv_[2] = {arg0_, nullptr};
};

test::RosMaster* RosNode::master_ = nullptr;

BagImage monoImage(std::int64_t stamp_ns, std::uint32_t width, std::uint32_t height, std::uint8_t seed) {
  BagImage image;
  image.stamp_ns = stamp_ns;
  image.encoding = "mono8";
  image.width = width;
  image.height = height;
  image.step = width;
  image.data.resize(static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = static_cast<std::uint8_t>(seed + i * 7);
  return image;
}

// What the callbacks of a NodeIo saw, and on which threads.
struct Received {
  std::mutex mutex;
  std::vector<std::pair<BagImage, BagImage>> pairs;
  std::vector<common::ImuSample> imu;
  std::vector<BagImage> colour;
  std::map<CameraId, CameraInfo> infos;
  std::set<std::thread::id> image_threads, imu_threads;

  void attach(NodeIo& io) {
    io.setStereoCallback([this](const BagImage& a, const BagImage& b) {
      const std::lock_guard<std::mutex> lock(mutex);
      pairs.emplace_back(a, b);
      image_threads.insert(std::this_thread::get_id());
    });
    io.setImuCallback([this](const common::ImuSample& s) {
      const std::lock_guard<std::mutex> lock(mutex);
      imu.push_back(s);
      imu_threads.insert(std::this_thread::get_id());
    });
    io.setColorCallback([this](const BagImage& image) {
      const std::lock_guard<std::mutex> lock(mutex);
      colour.push_back(image);
      image_threads.insert(std::this_thread::get_id());
    });
    io.setCameraInfoCallback([this](CameraId camera, const CameraInfo& info) {
      const std::lock_guard<std::mutex> lock(mutex);
      EXPECT_EQ(infos.count(camera), 0u) << "only the first camera_info of a topic";
      infos[camera] = info;
      image_threads.insert(std::this_thread::get_id());
    });
  }
};

// SensorPublisher -> NodeIo in one process (roscpp's intraprocess path): 30 stereo pairs and
// an unpaired image, 200 Hz IMU, 10 Hz colour and the camera infos arrive with their stamps
// and pixels, on the documented threads, counted.
TEST_F(RosNode, SensorPublisherToNodeIoKeepsStampsPairsAndCounts) {
  const NodeIoOptions options;
  NodeIo io(argc_, argv_, kNodeName, false);
  Received received;
  received.attach(io);
  io.start(options);
  SensorPublisher sensors(argc_, argv_, kNodeName, options);
  ASSERT_TRUE(sensors.waitForSubscribers(10.0));

  PinholeIntrinsics intrinsics;
  intrinsics.width = 64, intrinsics.height = 48, intrinsics.fx = intrinsics.fy = 40, intrinsics.cx = 32,
  intrinsics.cy = 24;
  sensors.publishCameraInfo(CameraId::kCam0, cameraInfoOf(intrinsics, kS, ""));
  sensors.publishCameraInfo(CameraId::kCam1, cameraInfoOf(intrinsics, kS, "", -2.0));
  sensors.publishCameraInfo(CameraId::kColor, cameraInfoOf(intrinsics, kS, ""));
  sensors.publishCameraInfo(CameraId::kCam0, cameraInfoOf(intrinsics, 2 * kS, ""));  // counted, not handed on

  // Sensor events over 1 s from t0 in time order, paced at a quarter of real time.
  const std::int64_t t0 = 5 * kS;
  const std::int64_t frame = 33'333'333;
  std::vector<std::int64_t> frame_stamps, imu_stamps;
  std::int64_t next_imu = t0, next_frame = t0;
  int frames = 0;
  while (frames < 30 || next_imu < t0 + kS) {
    if (frames < 30 && next_frame <= next_imu) {
      sensors.publishStereo(monoImage(next_frame, 64, 48, static_cast<std::uint8_t>(frames)),
                            monoImage(next_frame, 64, 48, static_cast<std::uint8_t>(100 + frames)));
      frame_stamps.push_back(next_frame);
      if (frames % 3 == 0) {
        BagImage colour = monoImage(next_frame, 32, 24, 1);
        colour.encoding = "rgb8";
        colour.step = 3 * 32;
        colour.data.resize(3 * 32 * 24, 9);
        sensors.publishImage(CameraId::kColor, colour);
      }
      if (frames == 15) sensors.publishImage(CameraId::kCam0, monoImage(next_frame + 1, 64, 48, 0));  // no partner
      ++frames;
      next_frame += frame;
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
    } else {
      common::ImuSample sample;
      sample.t_ns = next_imu;
      sample.accel_imu = linearAccel(next_imu - t0);
      sample.gyro_imu = gyroAt(next_imu - t0);
      sensors.publishImu(sample);
      imu_stamps.push_back(next_imu);
      next_imu += 5 * kMs;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  ASSERT_TRUE(waitFor([&] {
    const NodeIoCounts c = io.counts();
    return c.stereo_pairs == 30 && c.imu_delivered == imu_stamps.size() && c.color.received == 10 &&
           c.sync_dropped == 1 && c.cam0_info.received == 2 && c.cam1_info.received == 1 && c.color_info.received == 1;
  })) << "pairs " << io.counts().stereo_pairs << ", IMU " << io.counts().imu_delivered << ", sync dropped "
      << io.counts().sync_dropped;
  io.stop();

  const NodeIoCounts counts = io.counts();
  EXPECT_EQ(counts.cam0.received, 31u);
  EXPECT_EQ(counts.cam1.received, 30u);
  EXPECT_EQ(counts.cam0.seq_gaps, 0u);
  EXPECT_EQ(counts.cam1.seq_gaps, 0u);
  EXPECT_EQ(counts.imu.received, 200u);
  EXPECT_EQ(counts.imu.seq_gaps, 0u);
  EXPECT_EQ(counts.imu_rejected, 0u);
  EXPECT_EQ(counts.imagesLost(), 1u);  // the unpaired image
  EXPECT_EQ(counts.cam0.topic, options.cam0_topic);

  ASSERT_EQ(received.pairs.size(), 30u);
  for (std::size_t i = 0; i < received.pairs.size(); ++i) {
    const auto& [cam0, cam1] = received.pairs[i];
    EXPECT_EQ(cam0.stamp_ns, frame_stamps[i]);
    EXPECT_EQ(cam1.stamp_ns, frame_stamps[i]);
    EXPECT_EQ(cam0.data, monoImage(frame_stamps[i], 64, 48, static_cast<std::uint8_t>(i)).data);
    EXPECT_EQ(cam1.data, monoImage(frame_stamps[i], 64, 48, static_cast<std::uint8_t>(100 + i)).data);
    EXPECT_EQ(cam0.frame_id, "cam0");
    EXPECT_EQ(cam1.frame_id, "cam1");
    EXPECT_EQ(cam0.encoding, "mono8");
    EXPECT_EQ(cam0.width, 64u);
  }
  ASSERT_EQ(received.imu.size(), imu_stamps.size());
  for (std::size_t i = 0; i < imu_stamps.size(); ++i) {
    EXPECT_EQ(received.imu[i].t_ns, imu_stamps[i]);
    EXPECT_EQ(received.imu[i].accel_imu, linearAccel(imu_stamps[i] - t0));
    EXPECT_EQ(received.imu[i].gyro_imu, gyroAt(imu_stamps[i] - t0));
  }
  ASSERT_EQ(received.colour.size(), 10u);
  EXPECT_EQ(received.colour[0].encoding, "rgb8");
  EXPECT_EQ(received.colour[0].frame_id, "tag_camera");
  ASSERT_EQ(received.infos.size(), 3u);
  EXPECT_EQ(received.infos[CameraId::kCam0].stamp_ns, kS);
  EXPECT_EQ(received.infos[CameraId::kCam1].p[3], -2.0);
  EXPECT_EQ(received.infos[CameraId::kCam0].frame_id, "cam0");
  EXPECT_EQ(received.infos[CameraId::kCam0].k, cameraInfoOf(intrinsics, 0, "").k);

  // One image thread and one IMU thread, neither the caller's.
  EXPECT_EQ(received.image_threads.size(), 1u);
  EXPECT_EQ(received.imu_threads.size(), 1u);
  EXPECT_NE(*received.image_threads.begin(), *received.imu_threads.begin());
  EXPECT_EQ(received.image_threads.count(std::this_thread::get_id()), 0u);
}

// realsense2_camera's separate streams (accelerometer 100 Hz, gyroscope 200 Hz, unaligned):
// the node hands on the gyroscope's stamps with the accelerometer interpolated.
TEST_F(RosNode, SeparateAccelerometerAndGyroscopeAreMergedAtTheGyroscopesStamps) {
  NodeIoOptions options;
  options.imu_input = ImuInput::kSeparate;
  NodeIo io(argc_, argv_, kNodeName, false);
  Received received;
  received.attach(io);
  io.start(options);
  SensorPublisher sensors(argc_, argv_, kNodeName, options);
  ASSERT_TRUE(sensors.waitForSubscribers(10.0));

  const std::int64_t t0 = 3 * kS;
  std::vector<ImuEvent> events = inTimeOrder(accelEvents(kS), gyroEvents(-2'000'000, kS));  // one gyro before the first accel
  std::vector<std::int64_t> expected;
  for (const ImuEvent& e : events) {
    if (e.accel) {
      sensors.publishAccel(t0 + e.t_ns, linearAccel(e.t_ns));
    } else {
      sensors.publishGyro(t0 + e.t_ns, gyroAt(e.t_ns));
      if (e.t_ns >= 0) expected.push_back(t0 + e.t_ns);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ASSERT_TRUE(waitFor([&] { return io.counts().imu_delivered == expected.size(); }))
      << io.counts().imu_delivered << " of " << expected.size();
  io.stop();
  const NodeIoCounts counts = io.counts();
  EXPECT_EQ(counts.accel.received, 101u);
  EXPECT_EQ(counts.gyro.received, gyroEvents(-2'000'000, kS).size());
  EXPECT_EQ(counts.accel.seq_gaps + counts.gyro.seq_gaps, 0u);
  EXPECT_EQ(counts.imu_rejected, 1u);  // the gyroscope reading at -2 ms, before the first accelerometer reading
  ASSERT_EQ(received.imu.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(received.imu[i].t_ns, expected[i]);
    EXPECT_LT((received.imu[i].accel_imu - linearAccel(expected[i] - t0)).norm(), 1e-9);
    EXPECT_EQ(received.imu[i].gyro_imu, gyroAt(expected[i] - t0));
  }
}

// The private parameters override the defaults; a wrong type is named.
TEST_F(RosNode, ReadOptionsTakesThePrivateParameters) {
  NodeIo io(argc_, argv_, kNodeName, false);
  const std::string ns = std::string("/") + kNodeName;
  const test::CommandOutput set = master_->runWithEnvironment(
      "/usr/bin/rosparam set " + ns +
      " '{cam0_topic: /left/image, imu_input: separate, gyro_topic: /g, image_queue: 3, world_frame: map, "
      "odometry_topic: /odom}' 2>&1");
  ASSERT_EQ(set.exit_code, 0) << set.output;
  const NodeIoOptions options = io.readOptions();
  EXPECT_EQ(options.cam0_topic, "/left/image");
  EXPECT_EQ(options.imu_input, ImuInput::kSeparate);
  EXPECT_EQ(options.gyro_topic, "/g");
  EXPECT_EQ(options.image_queue, 3);
  EXPECT_EQ(options.world_frame, "map");
  EXPECT_EQ(options.odometry_topic, "/odom");
  EXPECT_EQ(options.cam1_topic, NodeIoOptions().cam1_topic);

  ASSERT_EQ(master_->runWithEnvironment("/usr/bin/rosparam set " + ns + "/imu_queue abc 2>&1").exit_code, 0);
  try {
    io.readOptions();
    ADD_FAILURE() << "a string for ~imu_queue was taken";
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()).rfind("~imu_queue", 0), 0u) << error.what();
  }
  ASSERT_EQ(master_->runWithEnvironment("/usr/bin/rosparam set " + ns + "/imu_queue 10 2>&1").exit_code, 0);
  ASSERT_EQ(master_->runWithEnvironment("/usr/bin/rosparam set " + ns + "/imu_input both 2>&1").exit_code, 0);
  EXPECT_THROW(io.readOptions(), std::invalid_argument);

  // The node's own parameters.
  ASSERT_EQ(master_->runWithEnvironment("/usr/bin/rosparam set " + ns +
                                        " '{calib: /data/camchain-imucam.yaml, rate: 2, scale: 0.5, mavlink: true}' 2>&1")
                .exit_code,
            0);
  EXPECT_EQ(io.stringParameter("calib"), std::optional<std::string>("/data/camchain-imucam.yaml"));
  EXPECT_EQ(io.intParameter("rate"), std::optional<int>(2));
  EXPECT_EQ(io.doubleParameter("rate"), std::optional<double>(2.0));
  EXPECT_EQ(io.doubleParameter("scale"), std::optional<double>(0.5));
  EXPECT_EQ(io.boolParameter("mavlink"), std::optional<bool>(true));
  EXPECT_FALSE(io.stringParameter("imu_calib").has_value());
  EXPECT_THROW(io.intParameter("calib"), std::invalid_argument);
  master_->runWithEnvironment("/usr/bin/rosparam delete " + ns + " 2>&1");
}

// Writes a D435i-named bag: stereo 640 x 480 mono8 at 30 Hz and the IMU at 200 Hz for `seconds`.
void writeD435iBag(const std::string& path, const NodeIoOptions& topics, std::int64_t t0, int seconds,
                   std::vector<std::int64_t>* frame_stamps, std::vector<std::int64_t>* imu_stamps) {
  BagWriter writer(path);
  const std::int64_t end = t0 + seconds * kS;
  std::int64_t next_frame = t0, next_imu = t0;
  int frame = 0;
  while (next_frame < end || next_imu < end) {
    if (next_frame < end && next_frame <= next_imu) {
      BagImage cam0 = monoImage(next_frame, 640, 480, static_cast<std::uint8_t>(frame));
      cam0.frame_id = "cam0";
      BagImage cam1 = monoImage(next_frame, 640, 480, static_cast<std::uint8_t>(frame + 1));
      cam1.frame_id = "cam1";
      writer.writeImage(topics.cam0_topic, cam0);
      writer.writeImage(topics.cam1_topic, cam1);
      frame_stamps->push_back(next_frame);
      ++frame;
      next_frame = t0 + (static_cast<std::int64_t>(frame) * kS) / 30;
    } else {
      BagImu imu;
      imu.stamp_ns = next_imu;
      imu.frame_id = "imu";
      const Eigen::Vector3d a = linearAccel(next_imu - t0), w = gyroAt(next_imu - t0);
      imu.linear_acceleration = {a.x(), a.y(), a.z()};
      imu.angular_velocity = {w.x(), w.y(), w.z()};
      writer.writeImu(topics.imu_topic, imu);
      imu_stamps->push_back(next_imu);
      next_imu += 5 * kMs;
    }
  }
  writer.close();
}

// rosbag play (its own process, over TCP) -> NodeIo at real time: every pair and IMU reading
// with the bag's stamps, nothing lost, and a 25 ms stereo callback never holds up the IMU.
// (Under a sanitizer, everything about 10 times slower: 5 ms at half the rate.)
TEST_F(RosNode, ABagPlayedByRosbagReachesNodeIoWithEveryMessage) {
  const NodeIoOptions options;
  std::vector<std::int64_t> frame_stamps, imu_stamps;
  const std::string bag = (folder_ / "d435i.bag").string();
  writeD435iBag(bag, options, 100 * kS, 2, &frame_stamps, &imu_stamps);
  ASSERT_EQ(frame_stamps.size(), 60u);
  ASSERT_EQ(imu_stamps.size(), 400u);

  const int work_ms = test::kUnderSanitizer ? 5 : 25;
  const std::string rate = test::kUnderSanitizer ? "0.5" : "1";
  NodeIo io(argc_, argv_, kNodeName, false);
  std::mutex mutex;
  std::vector<std::int64_t> pair_stamps, imu_received;
  std::vector<std::pair<std::chrono::steady_clock::time_point, std::chrono::steady_clock::time_point>> stereo_busy;
  std::vector<std::chrono::steady_clock::time_point> imu_times;
  io.setStereoCallback([&](const BagImage& a, const BagImage& b) {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(a.stamp_ns, b.stamp_ns);
    EXPECT_EQ(a.data.size(), 640u * 480u);
    std::this_thread::sleep_for(std::chrono::milliseconds(work_ms));  // the VIO's front end, roughly
    const std::lock_guard<std::mutex> lock(mutex);
    pair_stamps.push_back(a.stamp_ns);
    stereo_busy.emplace_back(start, std::chrono::steady_clock::now());
  });
  io.setImuCallback([&](const common::ImuSample& s) {
    const std::lock_guard<std::mutex> lock(mutex);
    imu_received.push_back(s.t_ns);
    imu_times.push_back(std::chrono::steady_clock::now());
  });
  io.start(options);

  const auto started = std::chrono::steady_clock::now();
  test::RosProcess play =
      master_->play(bag, {"--wait-for-subscribers", "-r", rate}, {options.cam0_topic, options.cam1_topic, options.imu_topic});
  const std::optional<int> played = play.wait(60.0);
  ASSERT_TRUE(played.has_value()) << "rosbag play did not finish";
  EXPECT_EQ(*played, 0);
  const double play_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_TRUE(waitFor([&] { return io.counts().stereo_pairs == 60 && io.counts().imu_delivered == 400; }))
      << "pairs " << io.counts().stereo_pairs << ", IMU " << io.counts().imu_delivered << ", cam0 "
      << io.counts().cam0.received << ", cam1 " << io.counts().cam1.received << ", sync dropped "
      << io.counts().sync_dropped;
  io.stop();

  const NodeIoCounts counts = io.counts();
  EXPECT_EQ(counts.cam0.received, 60u);
  EXPECT_EQ(counts.cam1.received, 60u);
  EXPECT_EQ(counts.imu.received, 400u);
  EXPECT_EQ(counts.imagesLost(), 0u);
  EXPECT_EQ(counts.imu.seq_gaps, 0u);
  EXPECT_EQ(counts.imu_rejected, 0u);
  EXPECT_EQ(pair_stamps, frame_stamps);
  EXPECT_EQ(imu_received, imu_stamps);
  // IMU callbacks ran while a stereo callback was busy: they have a thread of their own.
  std::size_t during_stereo = 0;
  for (const auto& t : imu_times) {
    for (const auto& [begin, end] : stereo_busy) {
      if (t > begin && t < end) {
        ++during_stereo;
        break;
      }
    }
  }
  EXPECT_GT(during_stereo, test::kUnderSanitizer ? 10u : 100u) << "IMU readings delivered while a stereo callback ran";
  std::printf("rosbag play of 2 s (60 pairs 640x480, 400 IMU): %.2f s including the wait for subscribers; "
              "%zu IMU callbacks during stereo callbacks\n",
              play_s, during_stereo);
}

// Runs ROS's Python reader over a recorded bag: per topic its type, and per message the
// header stamp and what the message carries (TF transforms, markers, path poses).
json recordedBag(const std::string& bag) {
  const std::string script = R"(
import json, sys, rosbag
topics = {}
with rosbag.Bag(sys.argv[1]) as bag:
    for name, info in bag.get_type_and_topic_info().topics.items():
        topics[name] = {"type": info.msg_type, "messages": []}
    for name, m, t in bag.read_messages():
        e = {}
        if hasattr(m, "header"):
            e["stamp"] = m.header.stamp.to_nsec()
            e["frame"] = m.header.frame_id
        if hasattr(m, "child_frame_id"):
            e["child"] = m.child_frame_id
        if hasattr(m, "transforms"):
            e["transforms"] = [[x.header.frame_id, x.child_frame_id, x.header.stamp.to_nsec()] for x in m.transforms]
        if hasattr(m, "markers"):
            e["markers"] = [[x.type, x.action, x.ns, x.id, x.header.stamp.to_nsec(), x.scale.x, x.color.a] for x in m.markers]
        if hasattr(m, "poses"):
            e["poses"] = [p.header.stamp.to_nsec() for p in m.poses]
        if hasattr(m, "status"):
            e["status"] = [[s.name, s.level, s.message, [[v.key, v.value] for v in s.values]] for s in m.status]
        topics[name]["messages"].append(e)
json.dump(topics, sys.stdout)
)";
  const test::CommandOutput out = test::runCommand(test::pythonCommand(script, {bag}));
  EXPECT_EQ(out.exit_code, 0) << out.output;
  return out.exit_code == 0 ? json::parse(out.output) : json::object();
}

// NodeIo's publishers -> rosbag record (its own process) -> python3-rosbag: every output with
// its message type and the caller's stamps (sensor time, not the wall clock).
TEST_F(RosNode, PublishedOutputsReachRosbagRecordWithTheCallersStamps) {
  const NodeIoOptions options;
  NodeIo io(argc_, argv_, kNodeName, false);
  io.start(options);
  const std::vector<OutputTopic> outputs = {OutputTopic::kOdometry,   OutputTopic::kImuRateOdometry,
                                            OutputTopic::kTarget,     OutputTopic::kPrediction,
                                            OutputTopic::kTrajectory, OutputTopic::kCorridor,
                                            OutputTopic::kMap,        OutputTopic::kStatus};
  std::vector<std::string> topics;
  for (const OutputTopic o : outputs) topics.push_back(io.resolvedName(o));
  EXPECT_EQ(topics.front(), std::string("/") + kNodeName + "/odometry");
  EXPECT_EQ(topics[1], std::string("/") + kNodeName + "/odometry/imu_rate");
  topics.push_back("/tf");
  topics.push_back("/tf_static");
  const std::string out_bag = (folder_ / "outputs.bag").string();
  test::RosProcess record = master_->record(out_bag, topics);
  ASSERT_TRUE(master_->waitForSubscriber(topics, "/quadtrack_test_record", 20.0));
  std::vector<OutputTopic> connected = outputs;
  connected.push_back(OutputTopic::kTf);
  ASSERT_TRUE(waitFor([&] {
    return std::all_of(connected.begin(), connected.end(), [&](OutputTopic o) { return io.subscriberCount(o) > 0; });
  }));

  const std::int64_t t0 = 1 * kS + 250 * kMs;
  for (int k = 0; k < 5; ++k) {
    OdometryMessage odometry;
    odometry.stamp_ns = t0 + k * 100 * kMs;
    odometry.pose.position = {1.0 + k, 2.0, 0.5};
    odometry.linear_velocity_body = {0.1, 0, 0};
    if (k == 0) odometry.pose_covariance = std::array<double, 36>{0.01};
    io.publishOdometry(odometry);
    for (int j = 0; j < 4; ++j) {
      odometry.stamp_ns += 5 * kMs;
      io.publishImuRateOdometry(odometry);
    }
    io.publishTransforms({{t0 + k * 100 * kMs, "world", "body", odometry.pose},
                          {t0 + k * 100 * kMs, "world", "target", Pose{{3.0, 0.5, 0.2}, {0, 0, 0, 1}}}});
  }
  io.publishStaticTransforms({{t0, "body", "cam0", Pose{{0.1, 0.025, 0}, {-0.5, 0.5, -0.5, 0.5}}},
                              {t0, "body", "cam1", Pose{{0.1, -0.025, 0}, {-0.5, 0.5, -0.5, 0.5}}}});
  io.publishStaticTransforms({{t0, "body", "tag_camera", Pose{{0, 0, -0.05}, {1, 0, 0, 0}}}});
  PoseWithCovarianceMessage target;
  target.stamp_ns = t0 + 33 * kMs;
  target.pose.position = {3.0, 0.5, 0.2};
  target.covariance[0] = target.covariance[7] = 0.04;
  io.publishTarget(target);
  io.publishPrediction(t0 + 33 * kMs, {{t0 + 33 * kMs, {}}, {t0 + 133 * kMs, {}}, {t0 + 233 * kMs, {}}});
  io.publishTrajectory(t0 + 100 * kMs, {{t0 + 100 * kMs, {}}, {t0 + 200 * kMs, {}}});
  MarkerSet corridor;
  corridor.stamp_ns = t0 + 100 * kMs;
  corridor.ns = "corridor";
  corridor.boxes = {{{0, 0, 0}, {1, 1, 1}, {0, 0.5f, 1, 0.2f}}, {{0.5, 0, 0}, {2, 1, 1.5}, {0, 0.5f, 1, 0.2f}}};
  corridor.line_strips = {{{{0.5, 0.5, 0.5}, {1.5, 0.5, 0.7}}, 0.02, {1, 1, 0, 1}}};
  io.publishCorridor(corridor);
  MarkerSet map;
  map.stamp_ns = t0;
  map.ns = "map";
  map.boxes = {{{4, -3, 0}, {4.3, -0.4, 2.5}, {0.6f, 0.6f, 0.6f, 1}}};
  io.publishMap(map);
  io.publishStatus(t0 + 100 * kMs, {{"quadtrack/vio", DiagnosticLevel::kOk, "tracking", "", {{"pairs", "30"}}},
                                    {"quadtrack/planner", DiagnosticLevel::kWarn, "replan failed", "", {}}});
  EXPECT_THROW(io.publishTarget(PoseWithCovarianceMessage{-1, {}, {}}), std::invalid_argument);

  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(record.stop(SIGINT, 10.0), 0);
  io.stop();

  json bag = recordedBag(out_bag);
  const auto type = [&](const std::string& t) { return bag.contains(t) ? bag[t]["type"].get<std::string>() : "missing"; };
  EXPECT_EQ(type(topics[0]), "nav_msgs/Odometry");
  EXPECT_EQ(type(topics[1]), "nav_msgs/Odometry");
  EXPECT_EQ(type(topics[2]), "geometry_msgs/PoseWithCovarianceStamped");
  EXPECT_EQ(type(topics[3]), "nav_msgs/Path");
  EXPECT_EQ(type(topics[4]), "nav_msgs/Path");
  EXPECT_EQ(type(topics[5]), "visualization_msgs/MarkerArray");
  EXPECT_EQ(type(topics[6]), "visualization_msgs/MarkerArray");
  EXPECT_EQ(type(topics[7]), "diagnostic_msgs/DiagnosticArray");
  EXPECT_EQ(type("/tf"), "tf2_msgs/TFMessage");
  EXPECT_EQ(type("/tf_static"), "tf2_msgs/TFMessage");
  if (bag.empty()) return;

  const json& odometry = bag[topics[0]]["messages"];
  ASSERT_EQ(odometry.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(odometry[k]["stamp"].get<std::int64_t>(), t0 + k * 100 * kMs);
    EXPECT_EQ(odometry[k]["frame"], "world");
    EXPECT_EQ(odometry[k]["child"], "body");
  }
  EXPECT_EQ(bag[topics[1]]["messages"].size(), 20u);
  EXPECT_EQ(bag[topics[1]]["messages"][3]["stamp"].get<std::int64_t>(), t0 + 20 * kMs);
  EXPECT_EQ(bag[topics[2]]["messages"][0]["stamp"].get<std::int64_t>(), t0 + 33 * kMs);
  EXPECT_EQ(bag[topics[3]]["messages"][0]["poses"].get<std::vector<std::int64_t>>(),
            (std::vector<std::int64_t>{t0 + 33 * kMs, t0 + 133 * kMs, t0 + 233 * kMs}));
  EXPECT_EQ(bag[topics[4]]["messages"][0]["stamp"].get<std::int64_t>(), t0 + 100 * kMs);
  const json& corridor_markers = bag[topics[5]]["messages"][0]["markers"];
  ASSERT_EQ(corridor_markers.size(), 4u);  // DELETEALL, two CUBEs, a LINE_STRIP
  EXPECT_EQ(corridor_markers[0][1], 3);    // DELETEALL
  EXPECT_EQ(corridor_markers[1][0], 1);    // CUBE
  EXPECT_EQ(corridor_markers[2][3], 1);    // id
  EXPECT_DOUBLE_EQ(corridor_markers[2][5].get<double>(), 1.5);  // the second box's x edge
  EXPECT_NEAR(corridor_markers[1][6].get<double>(), 0.2, 1e-6);
  EXPECT_EQ(corridor_markers[3][0], 4);    // LINE_STRIP
  EXPECT_EQ(corridor_markers[3][2], "corridor_lines");
  for (const json& marker : corridor_markers) EXPECT_EQ(marker[4].get<std::int64_t>(), t0 + 100 * kMs);
  EXPECT_EQ(bag[topics[6]]["messages"][0]["markers"].size(), 2u);
  const json& status = bag[topics[7]]["messages"][0];
  EXPECT_EQ(status["stamp"].get<std::int64_t>(), t0 + 100 * kMs);
  ASSERT_EQ(status["status"].size(), 2u);
  EXPECT_EQ(status["status"][0][0], "quadtrack/vio");
  EXPECT_EQ(status["status"][1][1], 1);
  EXPECT_EQ(status["status"][0][3][0][1], "30");
  const json& tf = bag["/tf"]["messages"];
  ASSERT_EQ(tf.size(), 5u);
  EXPECT_EQ(tf[2]["transforms"][1][1], "target");
  EXPECT_EQ(tf[2]["transforms"][1][2].get<std::int64_t>(), t0 + 200 * kMs);
  // The static transforms accumulate: the last /tf_static message has all three cameras.
  const json& tf_static = bag["/tf_static"]["messages"];
  ASSERT_FALSE(tf_static.empty());
  std::set<std::string> children;
  for (const json& t : tf_static.back()["transforms"]) children.insert(t[1].get<std::string>());
  EXPECT_EQ(children, (std::set<std::string>{"cam0", "cam1", "tag_camera"}));
}

// Transport throughput at several play rates (not run by default: its numbers are the
// machine's). --gtest_also_run_disabled_tests --gtest_filter=RosNode.DISABLED_*
TEST_F(RosNode, DISABLED_ThroughputAtPlayRates) {
  const NodeIoOptions options;
  std::vector<std::int64_t> frame_stamps, imu_stamps;
  const std::string bag = (folder_ / "d435i.bag").string();
  writeD435iBag(bag, options, 100 * kS, 5, &frame_stamps, &imu_stamps);
  for (const double rate : {1.0, 2.0, 4.0, 8.0}) {
    NodeIo io(argc_, argv_, kNodeName, false);
    io.setStereoCallback([](const BagImage&, const BagImage&) {});
    io.start(options);
    const auto started = std::chrono::steady_clock::now();
    test::RosProcess play = master_->play(bag, {"--wait-for-subscribers", "-r", std::to_string(rate)},
                                          {options.cam0_topic, options.cam1_topic, options.imu_topic});
    ASSERT_TRUE(play.wait(120.0).has_value());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    io.stop();
    const NodeIoCounts c = io.counts();
    const auto n = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
    std::printf("rate %.0fx: %.2f s wall; cam0 %llu cam1 %llu (seq gaps %llu, %llu) pairs %llu of %zu (sync dropped "
                "%llu), IMU %llu of %zu (seq gaps %llu)\n",
                rate, wall, n(c.cam0.received), n(c.cam1.received), n(c.cam0.seq_gaps), n(c.cam1.seq_gaps),
                n(c.stereo_pairs), frame_stamps.size(), n(c.sync_dropped), n(c.imu_delivered), imu_stamps.size(),
                n(c.imu.seq_gaps));
  }
}

}  // namespace
}  // namespace quadtrack::ros
