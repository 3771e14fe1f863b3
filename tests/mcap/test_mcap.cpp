#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "mcap/mcap_format.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"
#include "support/temporary_path.hpp"

// Our MCAP writer against our reader: round trips over channels, chunks and compressions,
// and the reader against every truncation and every flipped byte of a small file, garbage
// and hand-made records it must refuse with an InputError (never a crash).

namespace quadtrack::mcap {
namespace {

namespace fs = std::filesystem;

// A message as written, to compare with what the reader gives back.
struct Written {
  std::uint16_t channel = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::string data;
};

// Writes `count` messages over three channels of two schemas; sizes vary so that chunks
// close at different records. Returns the messages in log-time order.
std::vector<Written> writeSample(const fs::path& path, const McapWriterOptions& options, int count) {
  McapWriter writer(path.string(), options);
  const std::uint16_t pose = writer.addSchema("test.Pose", "jsonschema", R"({"type":"object"})");
  const std::uint16_t blob = writer.addSchema("test.Blob", "", "");
  const std::uint16_t channels[3] = {
      writer.addChannel(pose, "/pose", "json", {{"frame", "world"}}),
      writer.addChannel(pose, "/pose_estimate", "json"),
      writer.addChannel(blob, "/blob", "application/octet-stream"),
  };
  std::vector<Written> written;
  std::mt19937_64 rng(20);
  for (int k = 0; k < count; ++k) {
    Written message;
    message.channel = channels[k % 3];
    message.log_time_ns = 1000 * static_cast<std::uint64_t>(k);
    message.publish_time_ns = message.log_time_ns + 1;
    if (message.channel == channels[2]) {
      message.data.resize(rng() % 700);
      for (char& c : message.data) c = static_cast<char>(rng());
    } else {
      message.data = "{\"k\":" + std::to_string(k) + ",\"x\":" + std::to_string(rng() % 1000) + "}";
    }
    writer.write(message.channel, message.log_time_ns, message.publish_time_ns, message.data);
    written.push_back(message);
  }
  writer.close();
  return written;
}

McapWriterOptions smallChunks(McapCompression compression) {
  McapWriterOptions options;
  options.chunk_size_bytes = 2048;
  options.compression = compression;
  options.library = "quadtrack test";
  return options;
}

void expectSameMessages(const McapFile& file, const std::vector<Written>& written) {
  ASSERT_EQ(file.messages.size(), written.size());
  for (std::size_t k = 0; k < written.size(); ++k) {
    EXPECT_EQ(file.messages[k].channel_id, written[k].channel) << k;
    EXPECT_EQ(file.messages[k].log_time_ns, written[k].log_time_ns) << k;
    EXPECT_EQ(file.messages[k].publish_time_ns, written[k].publish_time_ns) << k;
    EXPECT_EQ(file.messages[k].data, written[k].data) << k;
  }
}

class McapRoundTrip : public ::testing::TestWithParam<McapCompression> {};

TEST_P(McapRoundTrip, EveryMessageComesBackInManyChunks) {
  const fs::path path = test::temporaryPath("quadtrack_mcap", "round_trip.mcap");
  const std::vector<Written> written = writeSample(path, smallChunks(GetParam()), 600);
  const McapFile file = readMcapFile(path.string());
  fs::remove(path);
  expectSameMessages(file, written);
  EXPECT_EQ(file.library, "quadtrack test");
  ASSERT_EQ(file.schemas.size(), 2u);
  EXPECT_EQ(file.schemas[0].name, "test.Pose");
  EXPECT_EQ(file.schemas[0].encoding, "jsonschema");
  ASSERT_EQ(file.channels.size(), 3u);
  EXPECT_EQ(file.channels[0].topic, "/pose");
  EXPECT_EQ(file.channels[0].metadata.at("frame"), "world");
  EXPECT_EQ(file.channels[2].message_encoding, "application/octet-stream");
  EXPECT_GT(file.chunk_count, 20u);
  EXPECT_EQ(file.chunk_compressions.size(), 1u);
  EXPECT_EQ(file.chunk_compressions.begin()->first, toString(GetParam()));
  EXPECT_TRUE(file.data_section_crc_checked);
  EXPECT_TRUE(file.summary_crc_checked);
  // Sequences count per channel.
  EXPECT_EQ(file.messages[3].sequence, 1u);
  ASSERT_TRUE(file.statistics);
  EXPECT_EQ(file.statistics->message_count, 600u);
  EXPECT_EQ(file.statistics->chunk_count, file.chunk_count);
  EXPECT_EQ(file.statistics->channel_message_counts.at(0), 200u);
  EXPECT_EQ(file.statistics->message_end_time_ns, 599000u);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip, ::testing::Values(McapCompression::kZstd, McapCompression::kNone),
                         [](const auto& info) { return info.param == McapCompression::kZstd ? "zstd" : "none"; });

TEST(McapWriter, ZstdChunksAreSmallerThanStoredOnes) {
  const fs::path zstd = test::temporaryPath("quadtrack_mcap", "zstd.mcap");
  const fs::path none = test::temporaryPath("quadtrack_mcap", "none.mcap");
  McapWriterOptions options;
  options.compression = McapCompression::kZstd;
  writeSample(zstd, options, 3000);
  options.compression = McapCompression::kNone;
  writeSample(none, options, 3000);
  EXPECT_LT(fs::file_size(zstd), fs::file_size(none));
  fs::remove(zstd);
  fs::remove(none);
}

TEST(McapWriter, MessagesComeBackInLogTimeOrder) {
  const fs::path path = test::temporaryPath("quadtrack_mcap", "order.mcap");
  {
    McapWriter writer(path.string(), smallChunks(McapCompression::kZstd));
    const std::uint16_t channel = writer.addChannel(0, "/late", "json");
    for (const std::uint64_t t : {50u, 10u, 30u, 10u, 20u}) writer.write(channel, t, t, std::to_string(t));
  }
  const McapFile file = readMcapFile(path.string());
  fs::remove(path);
  std::vector<std::string> order;
  for (const McapMessage& m : file.messages) order.push_back(m.data + "@" + std::to_string(m.sequence));
  EXPECT_EQ(order, (std::vector<std::string>{"10@1", "10@3", "20@4", "30@2", "50@0"}));
  EXPECT_EQ(file.statistics->message_start_time_ns, 10u);
  EXPECT_EQ(file.statistics->message_end_time_ns, 50u);
}

TEST(McapWriter, AFileWithoutMessagesIsValid) {
  const fs::path empty = test::temporaryPath("quadtrack_mcap", "empty.mcap");
  McapWriter(empty.string()).close();
  const McapFile file = readMcapFile(empty.string());
  EXPECT_TRUE(file.messages.empty());
  EXPECT_EQ(file.chunk_count, 0u);
  ASSERT_TRUE(file.statistics);
  EXPECT_EQ(file.statistics->message_count, 0u);
  EXPECT_EQ(file.statistics->message_start_time_ns, 0u);

  const fs::path channels_only = test::temporaryPath("quadtrack_mcap", "channels_only.mcap");
  {
    McapWriter writer(channels_only.string());
    writer.addChannel(writer.addSchema("s", "jsonschema", "{}"), "/t", "json");
  }
  const McapFile with_channels = readMcapFile(channels_only.string());
  EXPECT_EQ(with_channels.channels.size(), 1u);
  EXPECT_EQ(with_channels.schemas.size(), 1u);
  EXPECT_TRUE(with_channels.messages.empty());
  fs::remove(empty);
  fs::remove(channels_only);
}

TEST(McapWriter, ADestroyedWriterFinalisesItsFile) {
  const fs::path path = test::temporaryPath("quadtrack_mcap", "destroyed.mcap");
  {
    McapWriter writer(path.string());
    const std::uint16_t channel = writer.addChannel(0, "/t", "json");
    writer.write(channel, 5, 5, "{}");
  }
  EXPECT_EQ(readMcapFile(path.string()).messages.size(), 1u);
  fs::remove(path);
}

TEST(McapWriter, CloseIsIdempotentAndLaterCallsAreRefused) {
  const fs::path path = test::temporaryPath("quadtrack_mcap", "closed.mcap");
  McapWriter writer(path.string());
  const std::uint16_t channel = writer.addChannel(0, "/t", "json");
  writer.close();
  writer.close();
  EXPECT_THROW(writer.write(channel, 1, 1, "{}"), std::logic_error);
  EXPECT_THROW(writer.addChannel(0, "/u", "json"), std::logic_error);
  fs::remove(path);
}

TEST(McapWriter, RefusesUnknownIdsAndInvalidOptions) {
  const fs::path path = test::temporaryPath("quadtrack_mcap", "ids.mcap");
  McapWriter writer(path.string());
  EXPECT_THROW(writer.addChannel(3, "/t", "json"), std::invalid_argument);
  EXPECT_THROW(writer.write(0, 1, 1, "{}"), std::invalid_argument);
  writer.close();
  fs::remove(path);
  McapWriterOptions options;
  options.zstd_level = 40;
  std::string error;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("zstd_level"), std::string::npos);
  EXPECT_THROW(McapWriter(path.string(), options), common::InputError);
  options = McapWriterOptions{};
  options.chunk_size_bytes = 0;
  EXPECT_FALSE(options.isValid(&error));
}

TEST(McapWriter, AnUnwritableFileIsAnInputErrorNamingIt) {
  const std::string path = "/nonexistent-folder-of-quadtrack/run.mcap";
  try {
    McapWriter writer(path);
    FAIL() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(McapWriter, AFullDiskIsAnInputErrorNamingTheFile) {
  // Linux's /dev/full stands in for a full disk; a system without it cannot run this test.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "/dev/full is absent: no full disk to write to here";
  McapWriterOptions options;
  options.chunk_size_bytes = 1024;
  McapWriter writer("/dev/full", options);
  const std::uint16_t channel = writer.addChannel(0, "/t", "json");
  const std::string data(600, 'x');
  try {
    for (int k = 0; k < 100; ++k) writer.write(channel, static_cast<std::uint64_t>(k), 0, data);
    writer.close();
    FAIL() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left"), std::string::npos) << e.what();
  }
  // The writer stays failed, and closing it only releases the file.
  EXPECT_THROW(writer.write(channel, 200, 0, data), common::InputError);
  EXPECT_NO_THROW(writer.close());
}

// A small file: two schemas, three channels, a few chunks (every kind of record we write).
std::string smallFile(McapCompression compression) {
  const fs::path path = test::temporaryPath("quadtrack_mcap", "small.mcap");
  McapWriterOptions options = smallChunks(compression);
  options.chunk_size_bytes = 300;
  writeSample(path, options, 12);
  std::string bytes = common::readFile(path.string(), 1 << 20);
  fs::remove(path);
  return bytes;
}

TEST(McapReader, EveryTruncationIsAnInputError) {
  for (const McapCompression compression : {McapCompression::kZstd, McapCompression::kNone}) {
    const std::string bytes = smallFile(compression);
    ASSERT_NO_THROW(readMcapBytes(bytes, "small.mcap"));
    for (std::size_t size = 0; size < bytes.size(); ++size) {
      EXPECT_THROW(readMcapBytes(std::string_view(bytes).substr(0, size), "small.mcap"), common::InputError)
          << "truncated to " << size << " of " << bytes.size() << " bytes";
    }
  }
}

TEST(McapReader, EveryFlippedByteIsAnInputError) {
  // The chunk, data-section and summary CRCs, the magic and the lengths cover every byte.
  for (const McapCompression compression : {McapCompression::kZstd, McapCompression::kNone}) {
    const std::string bytes = smallFile(compression);
    for (std::size_t k = 0; k < bytes.size(); ++k) {
      std::string corrupted = bytes;
      corrupted[k] = static_cast<char>(corrupted[k] ^ 0x5A);
      EXPECT_THROW(readMcapBytes(corrupted, "small.mcap"), common::InputError) << "byte " << k << " of " << bytes.size();
    }
  }
}

TEST(McapReader, ErrorsNameTheFileTheOffsetAndWhatWasExpected) {
  std::string bytes = smallFile(McapCompression::kNone);
  bytes[bytes.size() - 1] = 'X';
  try {
    readMcapBytes(bytes, "runs/x/run.mcap");
    FAIL();
  } catch (const common::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "runs/x/run.mcap: byte " + std::to_string(bytes.size() - 8) +
                                         ": expected the closing MCAP magic (the file is truncated or was not closed)");
  }
  EXPECT_THROW(readMcapFile("/nonexistent/run.mcap"), common::InputError);
}

TEST(McapReader, GarbageIsAnInputErrorAndRandomMutationsNeverCrash) {
  std::mt19937_64 rng(2020);
  for (int k = 0; k < 200; ++k) {
    std::string garbage(rng() % 400, '\0');
    for (char& c : garbage) c = static_cast<char>(rng());
    if (k % 2 == 0 && garbage.size() >= 16) {  // behind a real magic, and before one
      garbage.replace(0, 8, kMagic);
      garbage.replace(garbage.size() - 8, 8, kMagic);
    }
    EXPECT_THROW(readMcapBytes(garbage, "garbage.mcap"), common::InputError);
  }
  // Several bytes changed at once: an error or (rarely) a file that still checks out.
  const std::string bytes = smallFile(McapCompression::kZstd);
  for (int k = 0; k < 3000; ++k) {
    std::string mutated = bytes;
    for (int changes = 1 + static_cast<int>(rng() % 4); changes > 0; --changes) {
      mutated[rng() % mutated.size()] = static_cast<char>(rng());
    }
    try {
      readMcapBytes(mutated, "mutated.mcap");
    } catch (const common::InputError&) {
    }
  }
}

// A file by hand: magic, Header, the given data-section records, Footer without summary.
std::string handMade(const std::string& records) {
  std::string bytes(kMagic);
  std::string header;
  FieldWriter fields(header);
  fields.prefixed32("");
  fields.prefixed32("hand");
  appendRecord(bytes, Opcode::kHeader, header);
  bytes += records;
  std::string footer;
  FieldWriter footer_fields(footer);
  footer_fields.u64(0);
  footer_fields.u64(0);
  footer_fields.u32(0);
  appendRecord(bytes, Opcode::kFooter, footer);
  return bytes + std::string(kMagic);
}

std::string chunkRecord(const std::string& compression, const std::string& records) {
  std::string content;
  FieldWriter fields(content);
  fields.u64(0);
  fields.u64(0);
  fields.u64(records.size());
  fields.u32(0);
  fields.prefixed32(compression);
  fields.prefixed64(records);
  std::string record;
  appendRecord(record, Opcode::kChunk, content);
  return record;
}

std::string errorOf(const std::string& bytes) {
  try {
    readMcapBytes(bytes, "hand.mcap");
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(McapReader, AHandMadeMinimalFileReads) {
  const McapFile file = readMcapBytes(handMade(""), "hand.mcap");
  EXPECT_EQ(file.library, "hand");
  EXPECT_FALSE(file.statistics);
}

TEST(McapReader, Lz4ChunksAreRefusedClearly) {
  EXPECT_NE(errorOf(handMade(chunkRecord("lz4", "abc"))).find("lz4 chunks are not supported"), std::string::npos);
  EXPECT_NE(errorOf(handMade(chunkRecord("brotli", ""))).find("unknown compression 'brotli'"), std::string::npos);
}

TEST(McapReader, RefusesMessagesBeforeTheirChannelAndBadRecords) {
  std::string message;
  FieldWriter fields(message);
  fields.u16(7);
  fields.u32(0);
  fields.u64(1);
  fields.u64(1);
  std::string record;
  appendRecord(record, Opcode::kMessage, message);
  EXPECT_NE(errorOf(handMade(record)).find("channel 7 has no earlier Channel record"), std::string::npos);
  // A record whose length runs past the file.
  std::string overlong;
  FieldWriter overlong_fields(overlong);
  overlong_fields.u8(0x03);
  overlong_fields.u64(1u << 30);
  EXPECT_NE(errorOf(handMade(overlong)).find("runs past the end"), std::string::npos);
  // A zstd chunk that claims a size its bytes cannot hold.
  std::string bomb;
  FieldWriter bomb_fields(bomb);
  bomb_fields.u64(0);
  bomb_fields.u64(0);
  bomb_fields.u64(std::uint64_t{1} << 29);
  bomb_fields.u32(0);
  bomb_fields.prefixed32("zstd");
  bomb_fields.prefixed64("tiny");
  std::string bomb_record;
  appendRecord(bomb_record, Opcode::kChunk, bomb);
  EXPECT_NE(errorOf(handMade(bomb_record)).find("more than zstd can make"), std::string::npos);
  // A summary record in the data section.
  std::string statistics;
  appendRecord(statistics, Opcode::kStatistics, std::string(46, '\0'));
  EXPECT_NE(errorOf(handMade(statistics)).find("in the data section"), std::string::npos);
}

}  // namespace
}  // namespace quadtrack::mcap
