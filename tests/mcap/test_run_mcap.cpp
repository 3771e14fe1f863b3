#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "mcap/mcap_reader.hpp"
#include "mcap/node_interop.hpp"
#include "support/command_output.hpp"
#include "scenario/scenario.hpp"
#include "system/loop_options.hpp"
#include "system/run_mcap.hpp"
#include "system/tracking_loop.hpp"
#include "vio/trajectory_file.hpp"

// run.mcap of a short closed loop: @mcap/core validates it, every message matches Foxglove's
// JSON schemas, and the counts follow the run (a SceneUpdate per replan, the world once,
// transforms, paths and images at their rates); the file survives a full disk as an error
// that names it, and `quadtrack run` writes it (or, with --no-mcap, does not).

namespace quadtrack::system {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path temporaryPath(const std::string& name) {
  return fs::temp_directory_path() / ("quadtrack_run_mcap_" + std::to_string(::getpid()) + "_" + name);
}

// Counts what the loop reports, to compare with the file.
struct Counts : LoopObserver {
  int samples = 0, events = 0, replans = 0, tag_images = 0;
  std::int64_t mission_start_ns = -1;
  double first_event_t_s = 1e9;
  void onSensorClock(std::int64_t start_ns) override { mission_start_ns = start_ns; }
  void onSample(const LoopSample&) override { ++samples; }
  void onEvent(const LoopEvent& event) override {
    ++events;
    first_event_t_s = std::min(first_event_t_s, event.t_s);
  }
  void onReplan(const ReplanRecord&) override { ++replans; }
  void onTagImage(std::int64_t, const common::GrayImage&) override { ++tag_images; }
};

Counts runWithMcap(const std::string& path, OdometrySource odometry, double duration_s) {
  const scenario::Scenario scenario = scenario::loadBuiltinScenario("paper_open_room");
  TrackingLoopOptions options = loopOptionsFor(scenario);
  options.duration_s = duration_s;
  options.odometry = odometry;
  options.target = TargetSource::kTag;
  Counts counts;
  McapRecorder recorder(path, scenario);
  runTrackingLoop(scenario, options, {&counts, &recorder});
  recorder.close();
  EXPECT_EQ(recorder.error(), "");
  EXPECT_EQ(recorder.bytesWritten(), fs::file_size(path));
  return counts;
}

int count(const json& topics, const std::string& topic) { return topics.contains(topic) ? topics[topic]["count"].get<int>() : 0; }

TEST(RunMcap, McapCoreValidatesAShortRunAndItsCountsFollowTheRun) {
  const fs::path path = temporaryPath("loop.mcap");
  const Counts counts = runWithMcap(path.string(), OdometrySource::kTruth, 4.0);
  const json theirs = mcap::testing::runMcapInterop("read", path.string());
  const mcap::McapFile ours = mcap::readMcapFile(path.string());
  fs::remove(path);
  ASSERT_TRUE(theirs.is_object());
  ASSERT_TRUE(theirs["ok"].get<bool>()) << theirs.dump();
  const json& indexed = theirs["indexed"];
  EXPECT_EQ(indexed["summary_crc"], "ok");
  EXPECT_EQ(indexed["data_section_crc"], "ok");
  std::map<std::string, std::string> schema_of;
  for (const json& channel : indexed["channels"]) schema_of[channel["topic"]] = channel["schema"];
  EXPECT_EQ(schema_of["/world"], "foxglove.SceneUpdate");
  EXPECT_EQ(schema_of["/planning/corridor"], "foxglove.SceneUpdate");
  EXPECT_EQ(schema_of["/planning/trajectory"], "foxglove.SceneUpdate");
  EXPECT_EQ(schema_of["/tf"], "foxglove.FrameTransforms");
  EXPECT_EQ(schema_of["/uav/path"], "foxglove.PosesInFrame");
  EXPECT_EQ(schema_of["/target/path_estimate"], "foxglove.PosesInFrame");
  EXPECT_EQ(schema_of["/tag_camera/image/compressed"], "foxglove.CompressedImage");
  EXPECT_EQ(schema_of["/tracking_error"], "quadtrack.TrackingError");
  EXPECT_EQ(schema_of["/events"], "quadtrack.Event");
  const json& topics = indexed["topics"];
  for (const auto& [topic, entry] : topics.items()) {
    EXPECT_EQ(entry["json_errors"], 0) << topic;
    EXPECT_EQ(entry["schema_errors"], 0) << topic << ": " << entry["first_error"];
  }
  ASSERT_GT(counts.replans, 30);
  EXPECT_EQ(count(topics, "/world"), 1);
  EXPECT_EQ(count(topics, "/planning/corridor"), counts.replans);
  EXPECT_EQ(count(topics, "/planning/trajectory"), counts.replans);
  EXPECT_EQ(count(topics, "/tracking_error"), counts.samples);
  EXPECT_EQ(count(topics, "/tf"), (counts.samples + 1) / 2);  // 50 of the 100 Hz steps
  EXPECT_EQ(count(topics, "/events"), counts.events);
  EXPECT_EQ(count(topics, "/uav/path"), 5);  // 1 Hz over 0-4 s
  EXPECT_EQ(count(topics, "/target/path"), 5);
  EXPECT_EQ(counts.tag_images, 121);  // 30 Hz
  EXPECT_EQ(count(topics, "/tag_camera/image/compressed"), 21);  // 5 Hz
  EXPECT_EQ(indexed["statistics"]["message_count"], ours.messages.size());
  EXPECT_EQ(theirs["stream"]["counts"]["/tf"], count(topics, "/tf"));
  // Without a warm-up the sensors' clock is the mission's: the last step at 4 s.
  EXPECT_EQ(ours.messages.back().log_time_ns, 4'000'000'000u);
}

TEST(RunMcap, LogTimesAreTheSensorsClockWhichStartsWithTheWarmUp) {
  const fs::path path = temporaryPath("vio.mcap");
  const Counts counts = runWithMcap(path.string(), OdometrySource::kVio, 0.5);
  const mcap::McapFile file = mcap::readMcapFile(path.string());
  fs::remove(path);
  ASSERT_GT(counts.mission_start_ns, 0);
  ASSERT_LT(counts.first_event_t_s, 0.0);  // the warm-up's events
  std::uint16_t tracking_error = 0;
  for (const mcap::McapChannel& channel : file.channels) {
    if (channel.topic == "/tracking_error") tracking_error = channel.id;
  }
  std::uint64_t first_sample_ns = 0;
  for (const mcap::McapMessage& message : file.messages) {
    if (message.channel_id == tracking_error) {
      first_sample_ns = message.log_time_ns;
      break;
    }
  }
  EXPECT_EQ(first_sample_ns, static_cast<std::uint64_t>(counts.mission_start_ns));
  const json first = json::parse(file.messages.front().data, nullptr, false);
  EXPECT_EQ(file.messages.front().log_time_ns, 0u);  // the world, latched at the start
  EXPECT_TRUE(first.contains("entities"));
}

TEST(RunMcap, AFullDiskEndsTheRecordingWithAnErrorNamingTheFile) {
  // Linux's /dev/full stands in for a full disk; a system without it cannot run this test.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "/dev/full is absent: no full disk to write to here";
  const scenario::Scenario scenario = scenario::loadBuiltinScenario("paper_open_room");
  McapRecorderOptions options;
  options.writer.chunk_size_bytes = 4096;
  McapRecorder recorder("/dev/full", scenario, options);
  LoopSample sample;
  for (int k = 0; k < 200; ++k) {
    sample.t_s = 0.01 * k;
    recorder.onSample(sample);  // never throws: the run goes on
  }
  recorder.close();
  EXPECT_NE(recorder.error().find("/dev/full"), std::string::npos) << recorder.error();
  McapRecorder unwritable("/nonexistent-quadtrack-folder/run.mcap", scenario);
  unwritable.onSample(sample);
  EXPECT_NE(unwritable.error().find("/nonexistent-quadtrack-folder/run.mcap"), std::string::npos);
}

using test::runCli;

TEST(RunMcap, QuadtrackRunWritesRunMcapUnlessToldNotTo) {
  const fs::path folder = temporaryPath("cli");
  const std::string common_arguments = "paper_open_room --duration 1 --odometry truth --no-plots --out ";
  const test::CommandOutput run = runCli("run " + common_arguments + (folder / "with").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("replay: " + (folder / "with" / "run.mcap").string()), std::string::npos) << run.output;
  EXPECT_GT(mcap::readMcapFile((folder / "with" / "run.mcap").string()).messages.size(), 100u);
  // convert turns its /tf frames into TUM trajectories: the truth at the /tf rate (50 Hz)
  // where uav_truth.tum has it at the control rate (100 Hz), equal within the two files'
  // roundings (run.mcap: 0.01 mm; the TUM file: 1 µm).
  const fs::path tum = folder / "uav.tum";
  const test::CommandOutput converted = runCli("convert " + (folder / "with" / "run.mcap").string() + " " + tum.string() + " --frame body");
  ASSERT_EQ(converted.exit_code, 0) << converted.output;
  const std::vector<vio::StampedPose> from_mcap = vio::readTumTrajectory(tum);
  const std::vector<vio::StampedPose> from_csv = vio::readTumTrajectory(folder / "with" / "uav_truth.tum");
  ASSERT_EQ(from_mcap.size(), 51u);
  ASSERT_EQ(from_csv.size(), 101u);
  for (std::size_t k = 0; k < from_mcap.size(); ++k) {
    EXPECT_EQ(from_mcap[k].t_ns, from_csv[2 * k].t_ns);
    EXPECT_LT((from_mcap[k].p_world_body - from_csv[2 * k].p_world_body).lpNorm<Eigen::Infinity>(), 0.5e-5 + 0.5e-6) << k;
  }
  // With the VIO, whose warm-up starts the log clock 1.5 s before the mission, the TUM file
  // is on the mission's clock all the same (/tf's mission_start_ns).
  const test::CommandOutput vio_run = runCli("run paper_open_room --duration 0.5 --no-plots --out " + (folder / "vio").string());
  ASSERT_EQ(vio_run.exit_code, 0) << vio_run.output;
  const test::CommandOutput vio_converted =
      runCli("convert " + (folder / "vio" / "run.mcap").string() + " " + tum.string() + " --frame body");
  ASSERT_EQ(vio_converted.exit_code, 0) << vio_converted.output;
  const std::vector<vio::StampedPose> vio_mcap = vio::readTumTrajectory(tum);
  const std::vector<vio::StampedPose> vio_csv = vio::readTumTrajectory(folder / "vio" / "uav_truth.tum");
  ASSERT_EQ(vio_mcap.size(), 26u);
  EXPECT_EQ(vio_mcap.front().t_ns, 0);
  EXPECT_EQ(vio_mcap.back().t_ns, vio_csv.back().t_ns);
  EXPECT_LT((vio_mcap.back().p_world_body - vio_csv.back().p_world_body).lpNorm<Eigen::Infinity>(), 0.5e-5 + 0.5e-6);
  // Garbage and a cut file: exit 2 naming the file and what was expected.
  std::ofstream(folder / "garbage.mcap") << "not an mcap file at all";
  const test::CommandOutput garbage = runCli("convert " + (folder / "garbage.mcap").string() + " " + tum.string());
  EXPECT_EQ(garbage.exit_code, 2) << garbage.output;
  EXPECT_NE(garbage.output.find((folder / "garbage.mcap").string() + ": byte 0: expected the MCAP magic"), std::string::npos)
      << garbage.output;
  fs::copy_file(folder / "with" / "run.mcap", folder / "cut.mcap");
  fs::resize_file(folder / "cut.mcap", fs::file_size(folder / "cut.mcap") / 2);
  const test::CommandOutput cut = runCli("convert " + (folder / "cut.mcap").string() + " " + tum.string());
  EXPECT_EQ(cut.exit_code, 2) << cut.output;
  EXPECT_NE(cut.output.find((folder / "cut.mcap").string() + ": byte"), std::string::npos) << cut.output;

  const test::CommandOutput without = runCli("run " + common_arguments + (folder / "without").string() + " --no-mcap");
  ASSERT_EQ(without.exit_code, 0) << without.output;
  EXPECT_FALSE(fs::exists(folder / "without" / "run.mcap"));
  // run.mcap cannot be created (a folder is in its way): a warning naming it, and the run
  // and its CSV files go on.
  fs::create_directories(folder / "blocked" / "run.mcap");
  const test::CommandOutput blocked = runCli("run " + common_arguments + (folder / "blocked").string());
  EXPECT_EQ(blocked.exit_code, 0) << blocked.output;
  EXPECT_NE(blocked.output.find((folder / "blocked" / "run.mcap").string() + ": cannot open for writing"), std::string::npos)
      << blocked.output;
  EXPECT_GT(fs::file_size(folder / "blocked" / "timeseries.csv"), 1000u);
  fs::remove_all(folder);
}

}  // namespace
}  // namespace quadtrack::system
