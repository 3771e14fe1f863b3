#include "mcap/mcap_reader.hpp"

#include <zstd.h>

#include <algorithm>
#include <unordered_map>

#include <fmt/format.h>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/validation.hpp"
#include "mcap/mcap_format.hpp"

namespace quadtrack::mcap {
namespace {

// Where a problem lies, for its message: the file, and the chunk when inside one (offsets
// there count from the start of the chunk's uncompressed records).
struct Context {
  std::string name;
  std::optional<std::uint64_t> chunk_offset;

  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const {
    if (chunk_offset) {
      throw common::InputError(
          fmt::format("{}: chunk at byte {}, byte {} of its records: {}", name, *chunk_offset, offset, what));
    }
    throw common::InputError(fmt::format("{}: byte {}: {}", name, offset, what));
  }
};

// A record's fields in order, each checked against what is left of the record.
class Fields {
 public:
  Fields(std::string_view content, std::uint64_t base, std::string record, const Context& context)
      : content_(content), base_(base), record_(std::move(record)), context_(context) {}

  std::uint8_t u8(const char* field) { return static_cast<std::uint8_t>(take(field, 1)[0]); }
  std::uint16_t u16(const char* field) { return static_cast<std::uint16_t>(little(take(field, 2))); }
  std::uint32_t u32(const char* field) { return static_cast<std::uint32_t>(little(take(field, 4))); }
  std::uint64_t u64(const char* field) { return little(take(field, 8)); }
  // A String or uint32 length-prefixed Bytes field (the offset of its bytes in *at).
  std::string_view prefixed32(const char* field, std::uint64_t* at = nullptr) {
    const std::uint32_t length = u32(field);
    if (at != nullptr) *at = offset();
    return take(field, length);
  }
  std::string_view prefixed64(const char* field, std::uint64_t* at = nullptr) {
    const std::uint64_t length = u64(field);
    if (at != nullptr) *at = offset();
    return take(field, length);
  }
  // The rest of the record (a Message's data); fields a newer writer added are ignored.
  std::string_view rest() { return take("data", content_.size() - position_); }
  bool empty() const { return position_ == content_.size(); }
  std::uint64_t offset() const { return base_ + position_; }
  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const {
    context_.fail(offset, fmt::format("{} record: {}", record_, what));
  }

 private:
  std::string_view take(const char* field, std::uint64_t bytes) {
    const std::uint64_t left = content_.size() - position_;
    if (bytes > left) {
      fail(offset(), fmt::format("{}: expected {} bytes, only {} left in the record", field, bytes, left));
    }
    const std::string_view view = content_.substr(position_, bytes);
    position_ += bytes;
    return view;
  }
  static std::uint64_t little(std::string_view bytes) {
    std::uint64_t value = 0;
    for (std::size_t k = bytes.size(); k-- > 0;) value = (value << 8) | static_cast<std::uint8_t>(bytes[k]);
    return value;
  }

  std::string_view content_;
  std::uint64_t base_;
  std::size_t position_ = 0;
  std::string record_;
  const Context& context_;
};

// One record: opcode, its offset (of the opcode) and its content.
struct Record {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;
  std::string_view content;

  std::uint64_t end() const { return offset + kRecordPrefixBytes + content.size(); }
  Opcode op() const { return static_cast<Opcode>(opcode); }
  Fields fields(const Context& context) const {
    return Fields(content, offset + kRecordPrefixBytes, opcodeName(opcode), context);
  }
};

// Splits bytes into records, each length checked against the bytes left.
class RecordScanner {
 public:
  RecordScanner(std::string_view bytes, std::uint64_t base, const Context& context)
      : bytes_(bytes), base_(base), context_(context) {}

  bool done() const { return position_ == bytes_.size(); }
  std::uint64_t offset() const { return base_ + position_; }

  Record next() {
    const std::uint64_t left = bytes_.size() - position_;
    if (left < kRecordPrefixBytes) {
      context_.fail(offset(), fmt::format("expected a record's opcode and length (9 bytes), only {} left", left));
    }
    Record record;
    record.opcode = static_cast<std::uint8_t>(bytes_[position_]);
    record.offset = offset();
    if (record.opcode == 0) context_.fail(offset(), "expected a record, found opcode 0x00 (not a valid opcode)");
    std::uint64_t length = 0;
    for (int k = 8; k >= 1; --k) length = (length << 8) | static_cast<std::uint8_t>(bytes_[position_ + k]);
    if (length > left - kRecordPrefixBytes) {
      context_.fail(offset(), fmt::format("{} record: its length {} runs past the end ({} bytes left)",
                                          opcodeName(record.opcode), length, left - kRecordPrefixBytes));
    }
    record.content = bytes_.substr(position_ + kRecordPrefixBytes, length);
    position_ += kRecordPrefixBytes + length;
    return record;
  }

 private:
  std::string_view bytes_;
  std::uint64_t base_;
  std::size_t position_ = 0;
  const Context& context_;
};

std::map<std::string, std::string> readStringMap(Fields& fields, const char* field, const Context& context) {
  std::uint64_t at = 0;
  const std::string_view bytes = fields.prefixed32(field, &at);
  Fields entries(bytes, at, field, context);
  std::map<std::string, std::string> map;
  while (!entries.empty()) {
    std::string key(entries.prefixed32("key"));
    map[key] = std::string(entries.prefixed32("value"));
  }
  return map;
}

std::map<std::uint16_t, std::uint64_t> readCountMap(Fields& fields, const char* field, const Context& context) {
  std::uint64_t at = 0;
  const std::string_view bytes = fields.prefixed32(field, &at);
  Fields entries(bytes, at, field, context);
  std::map<std::uint16_t, std::uint64_t> map;
  while (!entries.empty()) {
    const std::uint16_t key = entries.u16("channel id");
    map[key] = entries.u64("value");
  }
  return map;
}

bool sameSchema(const McapSchema& a, const McapSchema& b) {
  return a.name == b.name && a.encoding == b.encoding && a.data == b.data;
}
bool sameChannel(const McapChannel& a, const McapChannel& b) {
  return a.schema_id == b.schema_id && a.topic == b.topic && a.message_encoding == b.message_encoding &&
         a.metadata == b.metadata;
}

// A chunk as the data section holds it, for the summary's Chunk Index records.
struct ChunkSeen {
  std::uint64_t length = 0, start_ns = 0, end_ns = 0, compressed_size = 0, uncompressed_size = 0;
  std::string compression;
};

// The record of one summary group member, for the Summary Offset checks.
struct SummaryRecord {
  std::uint64_t offset = 0, end = 0;
  std::uint8_t opcode = 0;
};

// Reads a file front to back, keeping what it found for the summary's checks.
class FileParser {
 public:
  FileParser(std::string_view bytes, const std::string& name, const McapReaderOptions& options)
      : bytes_(bytes), options_(options), context_{name, std::nullopt} {}

  McapFile parse() {
    checkMagic();
    const std::string_view body = bytes_.substr(kMagic.size(), bytes_.size() - 2 * kMagic.size());
    RecordScanner scanner(body, kMagic.size(), context_);
    if (scanner.done()) context_.fail(kMagic.size(), "expected the Header record, found the closing magic");
    const Record header = scanner.next();
    if (header.op() != Opcode::kHeader) {
      context_.fail(header.offset, fmt::format("expected the Header record, found {}", opcodeName(header.opcode)));
    }
    Fields header_fields = header.fields(context_);
    file_.profile = header_fields.prefixed32("profile");
    file_.library = header_fields.prefixed32("library");
    while (true) {
      if (scanner.done()) context_.fail(scanner.offset(), "expected the Footer record before the closing magic");
      const Record record = scanner.next();
      if (record.op() == Opcode::kFooter) {
        if (!scanner.done()) {
          context_.fail(scanner.offset(), "expected the closing magic right after the Footer record");
        }
        readFooter(record);
        break;
      }
      if (phase_ == Phase::kData) {
        readDataRecord(record);
      } else {
        readSummaryRecord(record);
      }
    }
    checkStatistics();
    std::stable_sort(file_.messages.begin(), file_.messages.end(),
                     [](const McapMessage& a, const McapMessage& b) { return a.log_time_ns < b.log_time_ns; });
    return std::move(file_);
  }

 private:
  enum class Phase { kData, kSummary, kSummaryOffsets };

  void checkMagic() const {
    if (bytes_.size() < kMagic.size() || bytes_.substr(0, 5) != kMagic.substr(0, 5)) {
      context_.fail(0, "expected the MCAP magic (0x89 \"MCAP0\\r\\n\"): not an MCAP file");
    }
    if (bytes_.substr(0, kMagic.size()) != kMagic) {
      context_.fail(5, fmt::format("MCAP major version '{}' is not supported (expected '0')", bytes_[5]));
    }
    const std::uint64_t minimum = 2 * kMagic.size() + 2 * kRecordPrefixBytes + 8 + kFooterContentBytes;
    if (bytes_.size() < minimum) {
      context_.fail(bytes_.size(), fmt::format("the file ends after {} bytes; an MCAP file with its Header and Footer "
                                               "has at least {} (truncated?)", bytes_.size(), minimum));
    }
    if (bytes_.substr(bytes_.size() - kMagic.size()) != kMagic) {
      context_.fail(bytes_.size() - kMagic.size(), "expected the closing MCAP magic (the file is truncated or was not closed)");
    }
  }

  void readDataRecord(const Record& record) {
    switch (record.op()) {
      case Opcode::kSchema: readSchema(record, context_); break;
      case Opcode::kChannel: readChannel(record, context_); break;
      case Opcode::kMessage: readMessage(record, context_, nullptr); break;
      case Opcode::kChunk: readChunk(record); break;
      case Opcode::kMessageIndex: readMessageIndex(record); break;
      case Opcode::kAttachment: readAttachment(record); break;
      case Opcode::kMetadata: {
        Fields fields = record.fields(context_);
        fields.prefixed32("name");
        readStringMap(fields, "metadata", context_);
        ++metadata_count_;
        break;
      }
      case Opcode::kDataEnd: readDataEnd(record); break;
      case Opcode::kHeader:
      case Opcode::kFooter:
      case Opcode::kChunkIndex:
      case Opcode::kAttachmentIndex:
      case Opcode::kStatistics:
      case Opcode::kMetadataIndex:
      case Opcode::kSummaryOffset:
        context_.fail(record.offset, fmt::format("{} record in the data section (expected after Data End)",
                                                 opcodeName(record.opcode)));
      default: break;  // an extension's record (0x10 and up): skipped, as the specification asks
    }
    if (record.op() != Opcode::kMessageIndex) after_chunk_ = record.op() == Opcode::kChunk;
  }

  void readSummaryRecord(const Record& record) {
    if (summary_start_ == 0) summary_start_ = record.offset;
    if (record.op() == Opcode::kSummaryOffset) {
      if (phase_ == Phase::kSummary) summary_offset_start_ = record.offset;
      phase_ = Phase::kSummaryOffsets;
      summary_offsets_.push_back(record);
      return;
    }
    if (phase_ == Phase::kSummaryOffsets) {
      context_.fail(record.offset, fmt::format("{} record after the Summary Offset records (expected the Footer)",
                                               opcodeName(record.opcode)));
    }
    summary_records_.push_back({record.offset, record.end(), record.opcode});
    switch (record.op()) {
      case Opcode::kSchema: readSchema(record, context_); break;
      case Opcode::kChannel: readChannel(record, context_); break;
      case Opcode::kChunkIndex: readChunkIndex(record); break;
      case Opcode::kStatistics: readStatistics(record); break;
      case Opcode::kAttachmentIndex:
      case Opcode::kMetadataIndex: {
        Fields fields = record.fields(context_);
        fields.u64("offset");
        fields.u64("length");
        break;
      }
      case Opcode::kHeader:
      case Opcode::kFooter:
      case Opcode::kMessage:
      case Opcode::kChunk:
      case Opcode::kMessageIndex:
      case Opcode::kAttachment:
      case Opcode::kMetadata:
      case Opcode::kDataEnd:
      case Opcode::kSummaryOffset:
        context_.fail(record.offset, fmt::format("{} record in the summary section", opcodeName(record.opcode)));
      default: break;
    }
  }

  void readSchema(const Record& record, const Context& context) {
    Fields fields = record.fields(context);
    McapSchema schema;
    schema.id = fields.u16("id");
    schema.name = fields.prefixed32("name");
    schema.encoding = fields.prefixed32("encoding");
    schema.data = fields.prefixed32("data");
    if (schema.id == 0) return;  // invalid, and to be ignored by readers
    const auto known = schemas_.find(schema.id);
    if (known != schemas_.end()) {
      if (!sameSchema(known->second, schema)) {
        fields.fail(record.offset, fmt::format("schema {} differs from the earlier record of that id", schema.id));
      }
      return;
    }
    schemas_.emplace(schema.id, std::move(schema));
  }

  void readChannel(const Record& record, const Context& context) {
    Fields fields = record.fields(context);
    McapChannel channel;
    channel.id = fields.u16("id");
    channel.schema_id = fields.u16("schema_id");
    channel.topic = fields.prefixed32("topic");
    channel.message_encoding = fields.prefixed32("message_encoding");
    channel.metadata = readStringMap(fields, "metadata", context);
    if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0) {
      fields.fail(record.offset, fmt::format("channel {} ({}) refers to schema {}, which no earlier Schema record defines",
                                             channel.id, channel.topic, channel.schema_id));
    }
    const auto known = channels_.find(channel.id);
    if (known != channels_.end()) {
      if (!sameChannel(known->second, channel)) {
        fields.fail(record.offset, fmt::format("channel {} differs from the earlier record of that id", channel.id));
      }
      return;
    }
    channels_.emplace(channel.id, std::move(channel));
  }

  void readMessage(const Record& record, const Context& context, std::vector<McapMessage>* chunk_messages) {
    Fields fields = record.fields(context);
    McapMessage message;
    message.channel_id = fields.u16("channel_id");
    message.sequence = fields.u32("sequence");
    message.log_time_ns = fields.u64("log_time");
    message.publish_time_ns = fields.u64("publish_time");
    message.data = fields.rest();
    if (channels_.count(message.channel_id) == 0) {
      fields.fail(record.offset, fmt::format("channel {} has no earlier Channel record", message.channel_id));
    }
    ++channel_counts_[message.channel_id];
    if (chunk_messages != nullptr) {
      chunk_messages->push_back(std::move(message));
    } else {
      file_.messages.push_back(std::move(message));
    }
  }

  std::string decompressZstd(std::string_view stored, std::uint64_t uncompressed_size, std::uint64_t at) const {
    // A zstd block yields at most 128 KiB from at least 3 bytes of input: a stated size
    // beyond that cannot be true, and is refused before anything is allocated.
    const std::uint64_t possible = (stored.size() / 3 + 1) * (std::uint64_t{128} << 10);
    if (uncompressed_size > possible) {
      context_.fail(at, fmt::format("Chunk record: uncompressed_size {} is more than zstd can make of {} bytes",
                                    uncompressed_size, stored.size()));
    }
    const unsigned long long frame_size = ZSTD_getFrameContentSize(stored.data(), stored.size());
    if (frame_size == ZSTD_CONTENTSIZE_ERROR) context_.fail(at, "Chunk record: the records are not a zstd frame");
    if (frame_size != ZSTD_CONTENTSIZE_UNKNOWN && frame_size > uncompressed_size) {
      context_.fail(at, fmt::format("Chunk record: the zstd frame holds {} bytes, the chunk says {}", frame_size,
                                    uncompressed_size));
    }
    std::string records(uncompressed_size, '\0');
    const std::size_t size = ZSTD_decompress(records.data(), records.size(), stored.data(), stored.size());
    if (ZSTD_isError(size) != 0) {
      context_.fail(at, fmt::format("Chunk record: zstd cannot decompress the records: {}", ZSTD_getErrorName(size)));
    }
    if (size != uncompressed_size) {
      context_.fail(at, fmt::format("Chunk record: the records decompress to {} bytes, the chunk says {}", size,
                                    uncompressed_size));
    }
    return records;
  }

  void readChunk(const Record& record) {
    Fields fields = record.fields(context_);
    ChunkSeen chunk;
    chunk.length = record.end() - record.offset;
    chunk.start_ns = fields.u64("message_start_time");
    chunk.end_ns = fields.u64("message_end_time");
    chunk.uncompressed_size = fields.u64("uncompressed_size");
    const std::uint32_t crc = fields.u32("uncompressed_crc");
    chunk.compression = fields.prefixed32("compression");
    std::uint64_t records_at = 0;
    const std::string_view stored = fields.prefixed64("records", &records_at);
    chunk.compressed_size = stored.size();
    if (chunk.uncompressed_size > options_.max_chunk_uncompressed_bytes) {
      context_.fail(record.offset, fmt::format("Chunk record: uncompressed_size {} exceeds the reader's limit of {} bytes",
                                               chunk.uncompressed_size, options_.max_chunk_uncompressed_bytes));
    }
    std::string decompressed;
    std::string_view records;
    if (chunk.compression.empty()) {
      if (stored.size() != chunk.uncompressed_size) {
        context_.fail(records_at, fmt::format("Chunk record: {} bytes of uncompressed records, uncompressed_size says {}",
                                              stored.size(), chunk.uncompressed_size));
      }
      records = stored;
    } else if (chunk.compression == "zstd") {
      decompressed = decompressZstd(stored, chunk.uncompressed_size, records_at);
      records = decompressed;
    } else if (chunk.compression == "lz4") {
      context_.fail(record.offset, "Chunk record: lz4 chunks are not supported (only zstd and uncompressed ones)");
    } else {
      context_.fail(record.offset, fmt::format("Chunk record: unknown compression '{}' (expected \"zstd\" or \"\")",
                                               chunk.compression));
    }
    if (crc != 0 && crc32(records) != crc) {
      context_.fail(record.offset, fmt::format("Chunk record: the records' CRC-32 is 0x{:08x}, the chunk says 0x{:08x}",
                                               crc32(records), crc));
    }
    readChunkRecords(records, record.offset, chunk);
    ++file_.chunk_count;
    ++file_.chunk_compressions[chunk.compression];
    chunks_.emplace(record.offset, std::move(chunk));
  }

  void readChunkRecords(std::string_view records, std::uint64_t chunk_offset, const ChunkSeen& chunk) {
    const Context context{context_.name, chunk_offset};
    RecordScanner scanner(records, 0, context);
    std::vector<McapMessage> messages;
    last_chunk_messages_.clear();
    while (!scanner.done()) {
      const Record record = scanner.next();
      switch (record.op()) {
        case Opcode::kSchema: readSchema(record, context); break;
        case Opcode::kChannel: readChannel(record, context); break;
        case Opcode::kMessage:
          readMessage(record, context, &messages);
          if (messages.back().log_time_ns < chunk.start_ns || messages.back().log_time_ns > chunk.end_ns) {
            context.fail(record.offset, fmt::format("Message record: log_time {} lies outside the chunk's [{}, {}]",
                                                    messages.back().log_time_ns, chunk.start_ns, chunk.end_ns));
          }
          last_chunk_messages_[record.offset] = {messages.back().channel_id, messages.back().log_time_ns};
          break;
        case Opcode::kHeader:
        case Opcode::kFooter:
        case Opcode::kChunk:
        case Opcode::kMessageIndex:
        case Opcode::kChunkIndex:
        case Opcode::kAttachment:
        case Opcode::kAttachmentIndex:
        case Opcode::kStatistics:
        case Opcode::kMetadata:
        case Opcode::kMetadataIndex:
        case Opcode::kSummaryOffset:
        case Opcode::kDataEnd:
          context.fail(record.offset, fmt::format("{} record inside a chunk (expected Schema, Channel or Message)",
                                                  opcodeName(record.opcode)));
        default: break;
      }
    }
    for (McapMessage& message : messages) file_.messages.push_back(std::move(message));
  }

  void readMessageIndex(const Record& record) {
    Fields fields = record.fields(context_);
    if (!after_chunk_) fields.fail(record.offset, "expected right after a Chunk record or another Message Index");
    const std::uint16_t channel_id = fields.u16("channel_id");
    std::uint64_t at = 0;
    const std::string_view entries = fields.prefixed32("records", &at);
    if (entries.size() % 16 != 0) {
      fields.fail(at, fmt::format("records: {} bytes, not a whole number of 16-byte (log_time, offset) pairs", entries.size()));
    }
    Fields pairs(entries, at, "Message Index", context_);
    while (!pairs.empty()) {
      const std::uint64_t log_time_ns = pairs.u64("log_time");
      const std::uint64_t offset = pairs.u64("offset");
      const auto message = last_chunk_messages_.find(offset);
      if (message == last_chunk_messages_.end() || message->second.first != channel_id ||
          message->second.second != log_time_ns) {
        fields.fail(record.offset, fmt::format("channel {}: no message of log time {} at byte {} of the chunk before it",
                                               channel_id, log_time_ns, offset));
      }
    }
    message_indexes_[record.offset] = channel_id;
  }

  void readAttachment(const Record& record) {
    Fields fields = record.fields(context_);
    fields.u64("log_time");
    fields.u64("create_time");
    fields.prefixed32("name");
    fields.prefixed32("media_type");
    fields.prefixed64("data");
    const std::uint64_t crc_at = fields.offset() - record.offset - kRecordPrefixBytes;
    const std::uint32_t crc = fields.u32("crc");
    if (crc != 0 && crc32(record.content.substr(0, crc_at)) != crc) {
      fields.fail(record.offset, "the attachment's CRC-32 does not match");
    }
    ++attachment_count_;
  }

  void readDataEnd(const Record& record) {
    Fields fields = record.fields(context_);
    const std::uint32_t crc = fields.u32("data_section_crc");
    if (crc != 0) {
      const std::uint32_t actual = crc32(bytes_.substr(0, record.offset));
      if (actual != crc) {
        fields.fail(record.offset, fmt::format("the data section's CRC-32 is 0x{:08x}, Data End says 0x{:08x}", actual, crc));
      }
      file_.data_section_crc_checked = true;
    }
    phase_ = Phase::kSummary;
  }

  void readChunkIndex(const Record& record) {
    Fields fields = record.fields(context_);
    const std::uint64_t start_ns = fields.u64("message_start_time");
    const std::uint64_t end_ns = fields.u64("message_end_time");
    const std::uint64_t offset = fields.u64("chunk_start_offset");
    const std::uint64_t length = fields.u64("chunk_length");
    const std::map<std::uint16_t, std::uint64_t> index_offsets = readCountMap(fields, "message_index_offsets", context_);
    fields.u64("message_index_length");
    const std::string compression(fields.prefixed32("compression"));
    const std::uint64_t compressed_size = fields.u64("compressed_size");
    const std::uint64_t uncompressed_size = fields.u64("uncompressed_size");
    const auto chunk = chunks_.find(offset);
    if (chunk == chunks_.end()) fields.fail(record.offset, fmt::format("no Chunk record starts at byte {}", offset));
    const ChunkSeen& seen = chunk->second;
    if (seen.length != length || seen.start_ns != start_ns || seen.end_ns != end_ns || seen.compression != compression ||
        seen.compressed_size != compressed_size || seen.uncompressed_size != uncompressed_size) {
      fields.fail(record.offset, fmt::format("does not match the Chunk record at byte {} (length, times, compression "
                                             "or sizes)", offset));
    }
    for (const auto& [channel_id, index_offset] : index_offsets) {
      const auto index = message_indexes_.find(index_offset);
      if (index == message_indexes_.end() || index->second != channel_id) {
        fields.fail(record.offset, fmt::format("channel {}: no Message Index record of it at byte {}", channel_id, index_offset));
      }
    }
    ++chunk_indexes_;
  }

  void readStatistics(const Record& record) {
    Fields fields = record.fields(context_);
    if (file_.statistics) fields.fail(record.offset, "a second Statistics record (a file has at most one)");
    McapStatistics statistics;
    statistics.message_count = fields.u64("message_count");
    statistics.schema_count = fields.u16("schema_count");
    statistics.channel_count = fields.u32("channel_count");
    statistics.attachment_count = fields.u32("attachment_count");
    statistics.metadata_count = fields.u32("metadata_count");
    statistics.chunk_count = fields.u32("chunk_count");
    statistics.message_start_time_ns = fields.u64("message_start_time");
    statistics.message_end_time_ns = fields.u64("message_end_time");
    statistics.channel_message_counts = readCountMap(fields, "channel_message_counts", context_);
    file_.statistics = std::move(statistics);
    statistics_offset_ = record.offset;
  }

  void readFooter(const Record& record) {
    Fields fields = record.fields(context_);
    if (record.content.size() != kFooterContentBytes) {
      fields.fail(record.offset, fmt::format("expected {} bytes of content, found {}", kFooterContentBytes, record.content.size()));
    }
    const std::uint64_t summary_start = fields.u64("summary_start");
    const std::uint64_t summary_offset_start = fields.u64("summary_offset_start");
    const std::uint32_t summary_crc = fields.u32("summary_crc");
    const bool has_summary = !summary_records_.empty() || !summary_offsets_.empty();
    if (summary_start != 0 && (!has_summary || summary_start != summary_start_)) {
      fields.fail(record.offset, fmt::format("summary_start {} is not where the summary section starts ({})", summary_start,
                                             has_summary ? std::to_string(summary_start_) : "none"));
    }
    if (summary_offset_start != 0 && (summary_offsets_.empty() || summary_offset_start != summary_offset_start_)) {
      fields.fail(record.offset, fmt::format("summary_offset_start {} is not where the Summary Offset records start",
                                             summary_offset_start));
    }
    if (summary_crc != 0) {
      const std::uint64_t from = summary_start != 0 ? summary_start : record.offset;
      const std::uint64_t to = record.offset + kRecordPrefixBytes + 16;
      const std::uint32_t actual = crc32(bytes_.substr(from, to - from));
      if (actual != summary_crc) {
        fields.fail(record.offset, fmt::format("the summary's CRC-32 is 0x{:08x}, the Footer says 0x{:08x}", actual, summary_crc));
      }
      file_.summary_crc_checked = true;
    }
    for (const Record& offset : summary_offsets_) checkSummaryOffset(offset);
  }

  // A Summary Offset must span exactly a run of summary records of its opcode.
  void checkSummaryOffset(const Record& record) const {
    Fields fields = record.fields(context_);
    const std::uint8_t opcode = fields.u8("group_opcode");
    const std::uint64_t start = fields.u64("group_start");
    const std::uint64_t length = fields.u64("group_length");
    auto it = std::lower_bound(summary_records_.begin(), summary_records_.end(), start,
                               [](const SummaryRecord& r, std::uint64_t offset) { return r.offset < offset; });
    if (it == summary_records_.end() || it->offset != start || length > summary_records_.back().end - start) {
      fields.fail(record.offset, fmt::format("group_start {} (length {}) is not a group of summary records", start, length));
    }
    for (; it != summary_records_.end() && it->offset < start + length; ++it) {
      if (it->opcode != opcode || it->end > start + length) {
        fields.fail(record.offset, fmt::format("the group of {} records at byte {} holds a {} record at byte {}",
                                               opcodeName(opcode), start, opcodeName(it->opcode), it->offset));
      }
    }
  }

  void checkStatistics() {
    for (auto& [id, schema] : schemas_) file_.schemas.push_back(std::move(schema));
    for (auto& [id, channel] : channels_) file_.channels.push_back(std::move(channel));
    if (chunk_indexes_ != 0 && chunk_indexes_ != file_.chunk_count) {
      context_.fail(summary_start_, fmt::format("the summary indexes {} chunks, the data section has {}", chunk_indexes_,
                                                file_.chunk_count));
    }
    if (!file_.statistics) return;
    const McapStatistics& s = *file_.statistics;
    auto mismatch = [&](const char* what, std::uint64_t stated, std::uint64_t found) {
      if (stated != found) {
        context_.fail(statistics_offset_, fmt::format("Statistics record: {} is {}, the file has {}", what, stated, found));
      }
    };
    mismatch("message_count", s.message_count, file_.messages.size());
    mismatch("schema_count", s.schema_count, file_.schemas.size());
    mismatch("channel_count", s.channel_count, file_.channels.size());
    mismatch("attachment_count", s.attachment_count, attachment_count_);
    mismatch("metadata_count", s.metadata_count, metadata_count_);
    mismatch("chunk_count", s.chunk_count, file_.chunk_count);
    if (!file_.messages.empty()) {
      const auto [first, last] = std::minmax_element(
          file_.messages.begin(), file_.messages.end(),
          [](const McapMessage& a, const McapMessage& b) { return a.log_time_ns < b.log_time_ns; });
      mismatch("message_start_time", s.message_start_time_ns, first->log_time_ns);
      mismatch("message_end_time", s.message_end_time_ns, last->log_time_ns);
    }
    for (const auto& [channel_id, count] : s.channel_message_counts) {
      const auto found = channel_counts_.find(channel_id);
      mismatch(fmt::format("the message count of channel {}", channel_id).c_str(), count,
               found == channel_counts_.end() ? 0 : found->second);
    }
  }

  std::string_view bytes_;
  const McapReaderOptions& options_;
  Context context_;
  McapFile file_;
  Phase phase_ = Phase::kData;
  std::map<std::uint16_t, McapSchema> schemas_;
  std::map<std::uint16_t, McapChannel> channels_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint64_t, ChunkSeen> chunks_;                 // by offset
  std::map<std::uint64_t, std::uint16_t> message_indexes_;    // offset -> channel
  // The last chunk's messages: offset in its records -> (channel, log time).
  std::unordered_map<std::uint64_t, std::pair<std::uint16_t, std::uint64_t>> last_chunk_messages_;
  bool after_chunk_ = false;
  std::uint64_t summary_start_ = 0, summary_offset_start_ = 0, statistics_offset_ = 0;
  std::vector<SummaryRecord> summary_records_;
  std::vector<Record> summary_offsets_;
  std::uint32_t chunk_indexes_ = 0, attachment_count_ = 0, metadata_count_ = 0;
};

}  // namespace

const McapChannel* McapFile::channel(std::uint16_t id) const {
  for (const McapChannel& c : channels) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const McapSchema* McapFile::schema(std::uint16_t id) const {
  for (const McapSchema& s : schemas) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

bool McapReaderOptions::isValid(std::string* error) const {
  if (max_file_bytes == 0) return common::reportInvalid(error, "max_file_bytes must be > 0");
  if (max_chunk_uncompressed_bytes == 0) return common::reportInvalid(error, "max_chunk_uncompressed_bytes must be > 0");
  return true;
}

McapFile readMcapBytes(std::string_view bytes, const std::string& name, const McapReaderOptions& options) {
  std::string error;
  if (!options.isValid(&error)) throw common::InputError(fmt::format("{}: MCAP reader options: {}", name, error));
  return FileParser(bytes, name, options).parse();
}

McapFile readMcapFile(const std::string& path, const McapReaderOptions& options) {
  const std::string bytes = common::readFile(path, options.max_file_bytes);
  return readMcapBytes(bytes, path, options);
}

}  // namespace quadtrack::mcap
