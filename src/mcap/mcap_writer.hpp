#pragma once
// An MCAP writer (mcap.dev/spec): magic and Header, Schema and Channel records in the data
// section, messages batched into Chunk records (zstd-compressed or not, each with the CRC of
// its uncompressed records) each followed by one Message Index per channel it holds, then
// Data End with the data section's CRC, the summary section (Schema, Channel, Chunk Index
// and Statistics groups), a Summary Offset per group, the Footer with the summary's CRC, and
// the closing magic. Every chunk is flushed to the file when it is complete, so a killed
// process leaves a file whose complete chunks a streaming reader still reads.

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace quadtrack::mcap {

/// How a chunk's records are compressed.
enum class McapCompression {
  kNone,  ///< stored as they are (compression "")
  kZstd,  ///< Zstandard, through libzstd (compression "zstd")
};

/// Options of McapWriter.
struct McapWriterOptions {
  std::string profile;                          ///< Header profile; "" for none of the well-known ones
  std::string library = "quadtrack";            ///< Header library: the writer's name and version
  std::uint64_t chunk_size_bytes = 1u << 20;    ///< a chunk is closed once its records reach this size
  McapCompression compression = McapCompression::kZstd;
  /// zstd's level, 1 (fastest) to 19: 3, zstd's own default, compresses the run's JSON 5-10x
  /// at several hundred MB/s.
  int zstd_level = 3;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Writes one MCAP file. Not thread-safe. Errors of the file (it cannot be created, the disk
/// is full) throw common::InputError naming the file; afterwards every call throws it again
/// and close() only releases the file. Destroying an open writer closes it (finalising the
/// file); an error then is printed to stderr, as a destructor cannot throw.
class McapWriter {
 public:
  /// Creates (truncates) `path` and writes the magic and the Header. Throws
  /// common::InputError when the options are invalid or the file cannot be written.
  explicit McapWriter(std::string path, McapWriterOptions options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Registers a schema (e.g. name "foxglove.SceneUpdate", encoding "jsonschema") and returns
  /// its id (1, 2, ...; 0 means "no schema" in MCAP). Throws std::logic_error after close().
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, std::string_view data);
  /// Registers a channel on `topic` whose messages follow schema_id (0: none) and returns its
  /// id (0, 1, ...). Throws std::invalid_argument for an unknown schema id.
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// Appends a message to the current chunk; times in ns on the file's clock. Throws
  /// std::invalid_argument for an unknown channel id, common::InputError when a full chunk
  /// cannot be written.
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, std::string_view data);
  /// Writes the last chunk, the summary and the footer, and closes the file (idempotent).
  /// Throws common::InputError when the file cannot be completed.
  void close();

  /// The file's path.
  const std::string& path() const { return path_; }
  /// Bytes handed to the file so far (the file's size once closed).
  std::uint64_t bytesWritten() const { return offset_; }
  /// Messages written so far.
  std::uint64_t messageCount() const { return message_count_; }

 private:
  struct ChannelState {
    std::string record;        // the Channel record, for the summary
    std::uint32_t sequence = 0;
    std::uint64_t messages = 0;
  };
  struct ChunkIndexEntry {
    std::uint64_t start_ns = 0, end_ns = 0, offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length = 0;
    std::uint64_t compressed_size = 0, uncompressed_size = 0;
  };

  void requireOpen() const;
  void writeToFile(std::string_view bytes);
  void flushChunk();
  std::string compressed(const std::string& records, std::string* compression) const;
  void writeSummaryAndFooter();
  [[noreturn]] void fail(const std::string& what);

  std::string path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::string error_;             // the first failure, repeated by later calls
  std::uint64_t offset_ = 0;      // bytes written to the file
  std::uint32_t running_crc_ = 0;  // of everything written since the CRC's section began
  std::vector<std::string> schema_records_;  // by id - 1
  std::vector<ChannelState> channels_;       // by id
  std::uint64_t message_count_ = 0;
  std::uint64_t start_ns_ = 0, end_ns_ = 0;
  // The chunk being built: its records, times and each channel's (log time, offset) entries.
  std::string chunk_records_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_entries_;
  std::vector<ChunkIndexEntry> chunk_indexes_;
};

/// The well-known name of a compression ("zstd", "" for none).
const char* toString(McapCompression compression);

}  // namespace quadtrack::mcap
