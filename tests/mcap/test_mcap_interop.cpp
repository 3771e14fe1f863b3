#include <gtest/gtest.h>


#include <algorithm>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"
#include "mcap/node_interop.hpp"
#include "support/temporary_path.hpp"

// Our MCAP writer and reader against @mcap/core (tests/mcap/node): files we write read there
// with both its indexed and its streaming reader, every CRC checked, and the summary's
// figures agree; a file its McapWriter writes reads here message for message.

namespace quadtrack::mcap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::runMcapInterop;

std::string base64Decode(const std::string& text) {
  static const std::string kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::uint32_t bits = 0;
  int count = 0;
  for (const char c : text) {
    const std::size_t value = kAlphabet.find(c);
    if (value == std::string::npos) continue;  // '=' padding
    bits = (bits << 6) | static_cast<std::uint32_t>(value);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<char>((bits >> count) & 0xFF));
    }
  }
  return out;
}

// Writes three channels with JSON messages (valid against their own schema) and raw bytes.
void writeMixed(const fs::path& path, McapCompression compression, int count) {
  McapWriterOptions options;
  options.compression = compression;
  options.chunk_size_bytes = 4096;
  McapWriter writer(path.string(), options);
  const std::uint16_t reading = writer.addSchema(
      "test.Reading", "jsonschema",
      R"({"type":"object","properties":{"k":{"type":"integer"},"v":{"type":"number"}},"required":["k","v"]})");
  const std::uint16_t a = writer.addChannel(reading, "/a", "json", {{"unit", "m"}});
  const std::uint16_t b = writer.addChannel(reading, "/b", "json");
  const std::uint16_t raw = writer.addChannel(0, "/raw", "application/octet-stream");
  for (int k = 0; k < count; ++k) {
    const auto t = static_cast<std::uint64_t>(k) * 10'000'000u + 5u;
    writer.write(k % 2 == 0 ? a : b, t, t, json{{"k", k}, {"v", 0.5 * k}}.dump());
    if (k % 5 == 0) writer.write(raw, t + 1, t + 1, std::string(static_cast<std::size_t>(k), static_cast<char>(k)));
  }
  writer.close();
}

class McapInterop : public ::testing::TestWithParam<McapCompression> {};

TEST_P(McapInterop, McapCoreReadsOurFileWithEveryCrcAndTheSummaryAgreeing) {
  const fs::path path = test::temporaryPath("quadtrack_mcap_interop", "ours.mcap");
  writeMixed(path, GetParam(), 500);
  const McapFile ours = readMcapFile(path.string());
  const json theirs = runMcapInterop("read", path.string());
  fs::remove(path);
  ASSERT_TRUE(theirs.is_object());
  ASSERT_TRUE(theirs["ok"].get<bool>()) << theirs.dump();
  const json& indexed = theirs["indexed"];
  EXPECT_EQ(indexed["summary_crc"], "ok");
  EXPECT_EQ(indexed["data_section_crc"], "ok");
  EXPECT_TRUE(indexed["log_time_ordered"].get<bool>());
  ASSERT_EQ(indexed["schemas"].size(), 1u);
  EXPECT_EQ(indexed["schemas"][0]["name"], "test.Reading");
  ASSERT_EQ(indexed["channels"].size(), 3u);
  EXPECT_EQ(indexed["channels"][0]["metadata"]["unit"], "m");
  EXPECT_EQ(indexed["topics"]["/a"]["count"], 250);
  EXPECT_EQ(indexed["topics"]["/b"]["count"], 250);
  EXPECT_EQ(indexed["topics"]["/raw"]["count"], 100);
  for (const char* topic : {"/a", "/b"}) {
    EXPECT_EQ(indexed["topics"][topic]["json_errors"], 0) << topic;
    EXPECT_EQ(indexed["topics"][topic]["schema_errors"], 0) << indexed["topics"][topic].dump();
  }
  const json& statistics = indexed["statistics"];
  EXPECT_EQ(statistics["message_count"], ours.messages.size());
  EXPECT_EQ(statistics["chunk_count"], ours.chunk_count);
  EXPECT_EQ(indexed["chunk_indexes"], ours.chunk_count);
  EXPECT_EQ(statistics["message_start_time"], std::to_string(ours.messages.front().log_time_ns));
  EXPECT_EQ(statistics["message_end_time"], std::to_string(ours.messages.back().log_time_ns));
  EXPECT_EQ(statistics["channel_message_counts"]["2"], 100);
  EXPECT_EQ(theirs["stream"]["counts"]["/a"], 250);
  EXPECT_EQ(theirs["stream"]["chunks"], ours.chunk_count);
  EXPECT_TRUE(theirs["stream"]["data_end"].get<bool>());
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapInterop, ::testing::Values(McapCompression::kZstd, McapCompression::kNone),
                         [](const auto& info) { return info.param == McapCompression::kZstd ? "zstd" : "none"; });

TEST(McapInterop, McapCoreReadsAFileWithoutMessages) {
  const fs::path path = test::temporaryPath("quadtrack_mcap_interop", "empty.mcap");
  McapWriter(path.string()).close();
  const json theirs = runMcapInterop("read", path.string());
  fs::remove(path);
  ASSERT_TRUE(theirs.is_object());
  EXPECT_TRUE(theirs["ok"].get<bool>()) << theirs.dump();
  EXPECT_EQ(theirs["indexed"]["statistics"]["message_count"], 0);
}

TEST(McapInterop, WeReadWhatMcapCoresWriterWrites) {
  const fs::path path = test::temporaryPath("quadtrack_mcap_interop", "theirs.mcap");
  const json written = runMcapInterop("write", path.string());
  ASSERT_TRUE(written.is_object());
  ASSERT_TRUE(written["ok"].get<bool>()) << written.dump();
  const McapFile file = readMcapFile(path.string());
  fs::remove(path);
  EXPECT_EQ(file.library, "@mcap/core interop test");
  ASSERT_EQ(file.channels.size(), 3u);
  EXPECT_EQ(file.channels[0].topic, "/readings");
  EXPECT_EQ(file.channels[0].metadata.at("unit"), "m");
  ASSERT_EQ(file.schemas.size(), 1u);
  EXPECT_EQ(file.schemas[0].name, "interop.Reading");
  EXPECT_GT(file.chunk_count, 1u);
  ASSERT_TRUE(file.statistics);
  // Theirs in log-time order (stable, as ours), message for message.
  std::vector<json> expected(written["messages"].begin(), written["messages"].end());
  std::stable_sort(expected.begin(), expected.end(), [](const json& a, const json& b) {
    return std::stoull(a["log_time"].get<std::string>()) < std::stoull(b["log_time"].get<std::string>());
  });
  ASSERT_EQ(file.messages.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const McapMessage& message = file.messages[k];
    EXPECT_EQ(message.channel_id, expected[k]["channel"].get<int>()) << k;
    EXPECT_EQ(message.sequence, expected[k]["sequence"].get<std::uint32_t>()) << k;
    EXPECT_EQ(std::to_string(message.log_time_ns), expected[k]["log_time"].get<std::string>()) << k;
    EXPECT_EQ(std::to_string(message.publish_time_ns), expected[k]["publish_time"].get<std::string>()) << k;
    EXPECT_EQ(message.data, base64Decode(expected[k]["data"].get<std::string>())) << k;
  }
}

}  // namespace
}  // namespace quadtrack::mcap
