#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "mavlink/codec.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/random_messages.hpp"
#include "mavlink/tlog.hpp"
#include "support/command_output.hpp"

// quadtrack's MAVLink against node-mavlink, an implementation written by others (pinned in
// tests/mavlink/node/package-lock.json, installed by scripts/install-deps.sh): random
// messages of every kind encoded here decode there field for field, and the reverse.

namespace quadtrack::mavlink {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kInterop = fs::path(QUADTRACK_SOURCE_DIR) / "tests" / "mavlink" / "node" / "interop.js";

// The script's JSON lines; fails the test when node or node-mavlink is missing or it fails.
std::vector<json> runInterop(const std::string& arguments) {
  std::vector<json> lines;
  if (!fs::exists(kInterop.parent_path() / "node_modules" / "node-mavlink")) {
    ADD_FAILURE() << "node-mavlink is not installed in " << kInterop.parent_path() << ": run scripts/install-deps.sh";
    return lines;
  }
  const std::string command = "node " + kInterop.string() + " " + arguments;
  const test::CommandOutput run = test::runCommand(command);
  EXPECT_EQ(run.exit_code, 0) << command;
  const std::string& output = run.output;
  std::istringstream stream(output);
  std::string line;
  while (std::getline(stream, line)) {
    if (!line.empty()) lines.push_back(json::parse(line));
  }
  return lines;
}

template <typename T>
bool sameValue(const T& ours, const json& theirs) {
  if constexpr (std::is_floating_point_v<T>) {
    return theirs.is_number() && static_cast<T>(theirs.get<double>()) == ours;
  } else if constexpr (std::is_integral_v<T> && sizeof(T) == 8) {
    return theirs.is_string() && theirs.get<std::string>() == std::to_string(ours);
  } else if constexpr (std::is_integral_v<T>) {
    return theirs.is_number_integer() && theirs.get<long long>() == static_cast<long long>(ours);
  } else if constexpr (std::is_same_v<typename T::value_type, char>) {
    return theirs.is_string() && theirs.get<std::string>() == std::string(ours.data(), strnlen(ours.data(), ours.size()));
  } else {
    if (!theirs.is_array() || theirs.size() != ours.size()) return false;
    for (std::size_t k = 0; k < ours.size(); ++k) {
      if (!sameValue(ours[k], theirs[k])) return false;
    }
    return true;
  }
}

// The names of the fields that differ ("" when all agree).
template <typename Message>
std::string differingFields(const Message& message, const json& fields) {
  std::string differing;
  Message::visitFields(message, [&](std::string_view name, const auto& value) {
    const std::string key(name);
    if (!fields.contains(key) || !sameValue(value, fields[key])) differing += key + " ";
  });
  return differing;
}

fs::path temporaryFile(const std::string& name) {
  return fs::temp_directory_path() / ("quadtrack_mavlink_" + std::to_string(::getpid()) + "_" + name);
}

TEST(MavlinkInterop, NodeMavlinkDecodesEveryMessageWeEncode) {
  const MessageCatalog catalog;
  std::mt19937_64 rng(19);
  std::vector<std::uint8_t> stream;
  std::vector<std::function<std::string(const json&)>> checks;
  constexpr int kPerKind = 20;
  std::uint8_t sequence = 0;
  testing::forEachMessageType([&](auto prototype) {
    using Message = decltype(prototype);
    for (int k = 0; k < kPerKind; ++k) {
      const Message message = testing::randomMessage<Message>(rng);
      const FrameHeader header{sequence++, static_cast<std::uint8_t>(1 + rng() % 250), static_cast<std::uint8_t>(rng())};
      const std::vector<std::uint8_t> frame = encodeMessage(message, header, catalog);
      stream.insert(stream.end(), frame.begin(), frame.end());
      checks.push_back([message, header](const json& line) -> std::string {
        if (line.value("msgid", -1) != static_cast<int>(Message::kId)) return "message id " + line.dump();
        if (line["seq"] != header.sequence || line["sysid"] != header.system_id || line["compid"] != header.component_id) {
          return "header " + line.dump();
        }
        return differingFields(message, line["fields"]);
      });
    }
  });
  const fs::path file = temporaryFile("ours.bin");
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(stream.data()), static_cast<std::streamsize>(stream.size()));
  const std::vector<json> lines = runInterop("decode " + file.string());
  fs::remove(file);
  ASSERT_EQ(lines.size(), checks.size() + 1);
  for (std::size_t k = 0; k < checks.size(); ++k) EXPECT_EQ(checks[k](lines[k]), "") << "message " << k;
  EXPECT_EQ(lines.back()["summary"]["valid"], checks.size());
  EXPECT_EQ(lines.back()["summary"]["invalid"], 0);
  EXPECT_EQ(lines.back()["summary"]["unknown"], 0);
}

TEST(MavlinkInterop, WeDecodeEveryMessageNodeMavlinkEncodes) {
  const MessageCatalog catalog;
  const fs::path file = temporaryFile("theirs.bin");
  constexpr int kPerKind = 20;
  const std::vector<json> lines = runInterop("encode 7 " + std::to_string(kPerKind) + " " + file.string());
  std::ifstream in(file, std::ios::binary);
  const std::vector<std::uint8_t> stream((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(file);
  FrameParser parser(catalog);
  const std::vector<Frame> frames = parser.feed(stream);
  ASSERT_EQ(lines.size(), 13u * kPerKind);
  ASSERT_EQ(frames.size(), lines.size());
  EXPECT_EQ(parser.stats().crc_errors, 0u);
  EXPECT_EQ(parser.stats().skipped_bytes, 0u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const json& line = lines[k];
    ASSERT_EQ(frames[k].message_id, line["msgid"].get<std::uint32_t>()) << k;
    EXPECT_EQ(frames[k].header.sequence, line["seq"].get<int>());
    EXPECT_EQ(frames[k].header.system_id, line["sysid"].get<int>());
    EXPECT_EQ(frames[k].header.component_id, line["compid"].get<int>());
    bool decoded = false;
    testing::forEachMessageType([&](auto prototype) {
      using Message = decltype(prototype);
      const std::optional<Message> message = decodeMessage<Message>(frames[k], catalog);
      if (!message) return;
      decoded = true;
      EXPECT_EQ(differingFields(*message, line["fields"]), "") << "message " << k << " (id " << Message::kId << ")";
    });
    EXPECT_TRUE(decoded) << k;
  }
}

// Our .tlog, read by node-mavlink's telemetry-log splitter: every frame, with its time.
TEST(MavlinkInterop, NodeMavlinkReadsOurTelemetryLog) {
  const MessageCatalog catalog;
  const fs::path path = temporaryFile("flight.tlog");
  std::string error;
  std::vector<std::uint64_t> times;
  {
    auto writer = TlogWriter::open(path.string(), &error);
    ASSERT_NE(writer, nullptr) << error;
    std::mt19937_64 rng(23);
    std::uint8_t sequence = 0;
    testing::forEachMessageType([&](auto prototype) {
      using Message = decltype(prototype);
      for (int k = 0; k < 5; ++k) {
        times.push_back(1'766'000'000'000'000ull + 20'000ull * times.size());
        ASSERT_TRUE(writer->write(times.back(), encodeMessage(testing::randomMessage<Message>(rng), {sequence++, 1, 1}, catalog)));
      }
    });
  }
  const std::vector<json> lines = runInterop("decode " + path.string() + " --tlog");
  fs::remove(path);
  ASSERT_EQ(lines.size(), times.size() + 1);
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_EQ(lines[k]["seq"], k % 256);
    // node-mavlink reads the 8-byte big-endian µs and reports ms.
    EXPECT_EQ(lines[k]["timestamp"], std::to_string(times[k] / 1000)) << k;
  }
  EXPECT_EQ(lines.back()["summary"]["valid"], times.size());
  EXPECT_EQ(lines.back()["summary"]["invalid"], 0);
}

}  // namespace
}  // namespace quadtrack::mavlink
