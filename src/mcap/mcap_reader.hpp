#pragma once
// Reads a whole MCAP file (mcap.dev/spec), ours or any other writer's, and checks it as it
// goes: the magic at both ends, every record's length against what holds it, each field
// against its record, chunk CRCs, the data section's CRC (Data End) and the summary's CRC
// (Footer) when the writer gave them, zstd chunks decompressed to their stated size, channels
// and schemas defined before use, and the summary (chunk indexes, statistics, summary offsets)
// against the data. Malformed input throws common::InputError naming the file, the byte
// offset and what was expected; it never reads out of bounds.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace quadtrack::mcap {

/// A Schema record.
struct McapSchema {
  std::uint16_t id = 0;
  std::string name;      ///< e.g. "foxglove.SceneUpdate"
  std::string encoding;  ///< e.g. "jsonschema"
  std::string data;
};

/// A Channel record.
struct McapChannel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  ///< 0: no schema
  std::string topic;
  std::string message_encoding;  ///< e.g. "json"
  std::map<std::string, std::string> metadata;
};

/// A Message record.
struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::string data;
};

/// The Statistics record of the summary.
struct McapStatistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

/// Everything a file holds that the tests and tools need.
struct McapFile {
  std::string profile;  ///< of the Header
  std::string library;
  std::vector<McapSchema> schemas;    ///< in order of id
  std::vector<McapChannel> channels;  ///< in order of id
  /// In log-time order; messages of equal log time in the file's order.
  std::vector<McapMessage> messages;
  std::optional<McapStatistics> statistics;  ///< when the summary has one
  std::uint32_t chunk_count = 0;             ///< Chunk records in the data section
  std::map<std::string, std::uint32_t> chunk_compressions;  ///< chunks by compression ("" none)
  bool data_section_crc_checked = false;     ///< Data End gave a CRC (and it matched)
  bool summary_crc_checked = false;          ///< the Footer gave a CRC (and it matched)

  /// The channel of that id, or nullptr.
  const McapChannel* channel(std::uint16_t id) const;
  /// The schema of that id, or nullptr (always for 0).
  const McapSchema* schema(std::uint16_t id) const;
};

/// Limits that keep a hostile file from exhausting memory.
struct McapReaderOptions {
  std::uint64_t max_file_bytes = std::uint64_t{4} << 30;        ///< larger files are refused
  std::uint64_t max_chunk_uncompressed_bytes = std::uint64_t{1} << 30;  ///< per chunk

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Reads and checks the file at `path`; throws common::InputError naming it when the file
/// cannot be read or is malformed (the byte offset and what was expected).
McapFile readMcapFile(const std::string& path, const McapReaderOptions& options = {});

/// As readMcapFile, from bytes in memory; `name` stands for the file in messages.
McapFile readMcapBytes(std::string_view bytes, const std::string& name, const McapReaderOptions& options = {});

}  // namespace quadtrack::mcap
