// Writes the seeds that only our own writers make into OUT/pcd, OUT/mavlink_frames, OUT/tlog
// and OUT/mcap (fuzz/make_corpus.sh runs it): a few small PCD clouds in each of the three
// encodings, MAVLink streams of every message quadtrack knows (each prefixed by the two bytes
// of fuzz_mavlink_frames's chunk-size seed), .tlog files of them, and MCAP files with and
// without zstd chunks. Everything is deterministic.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "map/pcd_io.hpp"
#include "mavlink/codec.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/tlog.hpp"
#include "mcap/mcap_writer.hpp"

namespace {

namespace fs = std::filesystem;
namespace mav = quadtrack::mavlink;

void writeBytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void writePcds(const fs::path& folder) {
  fs::create_directories(folder);
  const std::vector<std::vector<Eigen::Vector3d>> clouds = {
      {},
      {{0.0, 0.0, 0.0}},
      {{1.5, -2.25, 0.125}, {3.0, 4.0, 5.0}, {-1e3, 1e-3, 42.0}},
  };
  const struct {
    quadtrack::map::PcdEncoding encoding;
    const char* name;
  } encodings[] = {{quadtrack::map::PcdEncoding::kAscii, "ascii"},
                   {quadtrack::map::PcdEncoding::kBinary, "binary"},
                   {quadtrack::map::PcdEncoding::kBinaryCompressed, "binary_compressed"}};
  for (const auto& encoding : encodings) {
    for (std::size_t c = 0; c < clouds.size(); ++c) {
      quadtrack::map::writePcdFile((folder / (std::string(encoding.name) + "_" + std::to_string(c) + ".pcd")).string(), clouds[c],
                                   encoding.encoding);
    }
  }
}

// One frame of each message quadtrack knows, with non-zero fields where it matters (a
// truncated payload keeps its first bytes).
std::vector<std::vector<std::uint8_t>> messageFrames() {
  const mav::MessageCatalog catalog;
  mav::FrameHeader header;
  std::vector<std::vector<std::uint8_t>> frames;
  const auto add = [&](const auto& message) {
    frames.push_back(mav::encodeMessage(message, header, catalog));
    ++header.sequence;
  };
  mav::Heartbeat heartbeat;
  heartbeat.type = mav::kMavTypeQuadrotor;
  heartbeat.autopilot = mav::kMavAutopilotPx4;
  heartbeat.base_mode = mav::kModeFlagCustomModeEnabled | mav::kModeFlagSafetyArmed;
  heartbeat.custom_mode = 6u << 16;
  add(heartbeat);
  mav::SysStatus status;
  status.voltage_battery = 12000;
  add(status);
  mav::AttitudeQuaternion attitude;
  attitude.time_boot_ms = 1000;
  add(attitude);
  mav::LocalPositionNed position;
  position.time_boot_ms = 1000;
  position.x = 1.0f;
  add(position);
  mav::CommandLong command;
  command.command = mav::kCmdComponentArmDisarm;
  command.param1 = 1.0f;
  add(command);
  mav::CommandAck ack;
  ack.command = mav::kCmdDoSetMode;
  add(ack);
  mav::SetPositionTargetLocalNed setpoint;
  setpoint.time_boot_ms = 2000;
  setpoint.coordinate_frame = mav::kFrameLocalNed;
  add(setpoint);
  mav::PositionTargetLocalNed target;
  target.time_boot_ms = 2000;
  add(target);
  mav::HighresImu imu;
  imu.time_usec = 123456;
  imu.zacc = -9.81f;
  add(imu);
  mav::Timesync sync;
  sync.tc1 = 0;
  sync.ts1 = 42;
  add(sync);
  mav::HilStateQuaternion hil;
  hil.time_usec = 99;
  add(hil);
  mav::StatusText text;
  const char message[] = "fuzz seed";
  std::copy(message, message + sizeof(message) - 1, text.text.begin());
  add(text);
  mav::Odometry odometry;
  odometry.time_usec = 5;
  odometry.estimator_type = mav::kEstimatorTypeVio;
  add(odometry);
  return frames;
}

void writeMavlink(const fs::path& frames_folder, const fs::path& tlog_folder) {
  fs::create_directories(frames_folder);
  fs::create_directories(tlog_folder);
  const std::vector<std::vector<std::uint8_t>> frames = messageFrames();
  // Each frame alone, then all of them in one stream, then the stream with garbage between
  // frames and a frame cut off at the end.
  for (std::size_t k = 0; k < frames.size(); ++k) {
    std::vector<std::uint8_t> bytes = {static_cast<std::uint8_t>(k), 0};
    bytes.insert(bytes.end(), frames[k].begin(), frames[k].end());
    writeBytes(frames_folder / ("frame_" + std::to_string(k) + ".bin"), bytes);
  }
  std::vector<std::uint8_t> stream = {0x34, 0x12};
  std::vector<std::uint8_t> noisy = {0x01, 0x00};
  for (std::size_t k = 0; k < frames.size(); ++k) {
    stream.insert(stream.end(), frames[k].begin(), frames[k].end());
    noisy.insert(noisy.end(), {0xFD, 0x00, static_cast<std::uint8_t>(k)});
    noisy.insert(noisy.end(), frames[k].begin(), frames[k].end());
  }
  noisy.insert(noisy.end(), frames[0].begin(), frames[0].begin() + 5);
  writeBytes(frames_folder / "stream.bin", stream);
  writeBytes(frames_folder / "noisy_stream.bin", noisy);

  std::string error;
  {
    auto tlog = mav::TlogWriter::open((tlog_folder / "all_messages.tlog").string(), &error);
    if (!tlog) throw std::runtime_error(error);
    std::uint64_t t = 1'700'000'000'000'000;
    for (const auto& frame : frames) tlog->write(t += 20'000, frame);
  }
  {
    auto tlog = mav::TlogWriter::open((tlog_folder / "heartbeats.tlog").string(), &error);
    if (!tlog) throw std::runtime_error(error);
    for (int k = 0; k < 3; ++k) tlog->write(1'700'000'000'000'000 + static_cast<std::uint64_t>(k) * 1'000'000, frames[0]);
  }
}

void writeMcaps(const fs::path& folder) {
  fs::create_directories(folder);
  for (const auto compression : {quadtrack::mcap::McapCompression::kNone, quadtrack::mcap::McapCompression::kZstd}) {
    quadtrack::mcap::McapWriterOptions options;
    options.compression = compression;
    options.chunk_size_bytes = 256;  // several chunks
    const std::string name = compression == quadtrack::mcap::McapCompression::kNone ? "plain" : "zstd";
    quadtrack::mcap::McapWriter writer((folder / (name + ".mcap")).string(), options);
    const std::uint16_t schema = writer.addSchema("fuzz.Point", "jsonschema", R"({"type":"object"})");
    const std::uint16_t points = writer.addChannel(schema, "/points", "json", {{"frame", "world"}});
    const std::uint16_t raw = writer.addChannel(0, "/raw", "cdr");
    for (std::uint64_t k = 0; k < 12; ++k) {
      writer.write(points, k * 100'000'000, k * 100'000'000, R"({"x":1.0,"y":2.0,"z":3.0})");
      if (k % 3 == 0) writer.write(raw, k * 100'000'000 + 1, k * 100'000'000, std::string(17, static_cast<char>(k)));
    }
    writer.close();
  }
  quadtrack::mcap::McapWriter empty((folder / "empty.mcap").string());
  empty.close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT\n", argv[0]);
    return 2;
  }
  const fs::path out(argv[1]);
  writePcds(out / "pcd");
  writeMavlink(out / "mavlink_frames", out / "tlog");
  writeMcaps(out / "mcap");
  return 0;
}
