#include "mcap/mcap_writer.hpp"

#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/validation.hpp"
#include "mcap/mcap_format.hpp"

namespace quadtrack::mcap {
namespace {

std::string headerContent(const McapWriterOptions& options) {
  std::string content;
  FieldWriter fields(content);
  fields.prefixed32(options.profile);
  fields.prefixed32(options.library);
  return content;
}

// <record type><length> of a group of records that all share one opcode, for the summary
// offsets: where it starts and how long it is.
struct Group {
  Opcode opcode;
  std::uint64_t start = 0;
  std::uint64_t length = 0;
};

}  // namespace

const char* toString(McapCompression compression) { return compression == McapCompression::kZstd ? "zstd" : ""; }

bool McapWriterOptions::isValid(std::string* error) const {
  if (chunk_size_bytes == 0) return common::reportInvalid(error, "chunk_size_bytes must be > 0");
  if (compression == McapCompression::kZstd && (zstd_level < 1 || zstd_level > 19)) {
    return common::reportInvalid(error, fmt::format("zstd_level must be within [1, 19], got {}", zstd_level));
  }
  return true;
}

McapWriter::McapWriter(std::string path, McapWriterOptions options) : path_(std::move(path)), options_(std::move(options)) {
  std::string error;
  if (!options_.isValid(&error)) throw common::InputError(fmt::format("{}: MCAP writer options: {}", path_, error));
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) throw common::InputError(fmt::format("{}: cannot open for writing: {}", path_, std::strerror(errno)));
  std::string start(kMagic);
  appendRecord(start, Opcode::kHeader, headerContent(options_));
  try {
    writeToFile(start);
  } catch (...) {
    // The destructor does not run for a constructor that throws: release the file here.
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}\n", e.what());
  }
}

void McapWriter::requireOpen() const {
  if (!error_.empty()) throw common::InputError(error_);
  if (file_ == nullptr) throw std::logic_error(fmt::format("{}: the MCAP writer is closed", path_));
}

void McapWriter::fail(const std::string& what) {
  error_ = fmt::format("{}: {}", path_, what);
  throw common::InputError(error_);
}

void McapWriter::writeToFile(std::string_view bytes) {
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    fail(fmt::format("write failed at byte {}: {}", offset_, std::strerror(errno)));
  }
  offset_ += bytes.size();
  running_crc_ = crc32(bytes, running_crc_);
}

std::uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding, std::string_view data) {
  requireOpen();
  if (schema_records_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::invalid_argument(fmt::format("{}: too many schemas", path_));
  }
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string content;
  FieldWriter fields(content);
  fields.u16(id);
  fields.prefixed32(name);
  fields.prefixed32(encoding);
  fields.prefixed32(data);
  std::string record;
  appendRecord(record, Opcode::kSchema, content);
  // Straight into the data section (the file's order puts it before any chunk that is still
  // being built), and again in the summary.
  writeToFile(record);
  schema_records_.push_back(std::move(record));
  return id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  requireOpen();
  if (schema_id > schema_records_.size()) {
    throw std::invalid_argument(fmt::format("{}: channel {}: unknown schema id {}", path_, topic, schema_id));
  }
  if (channels_.size() > std::numeric_limits<std::uint16_t>::max()) {
    throw std::invalid_argument(fmt::format("{}: too many channels", path_));
  }
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::string map;
  FieldWriter map_fields(map);
  for (const auto& [key, value] : metadata) {
    map_fields.prefixed32(key);
    map_fields.prefixed32(value);
  }
  std::string content;
  FieldWriter fields(content);
  fields.u16(id);
  fields.u16(schema_id);
  fields.prefixed32(topic);
  fields.prefixed32(message_encoding);
  fields.prefixed32(map);
  ChannelState channel;
  appendRecord(channel.record, Opcode::kChannel, content);
  writeToFile(channel.record);
  channels_.push_back(std::move(channel));
  return id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                       std::string_view data) {
  requireOpen();
  if (channel_id >= channels_.size()) {
    throw std::invalid_argument(fmt::format("{}: unknown channel id {}", path_, channel_id));
  }
  ChannelState& channel = channels_[channel_id];
  const std::uint64_t offset_in_chunk = chunk_records_.size();
  FieldWriter fields(chunk_records_);
  fields.u8(static_cast<std::uint8_t>(Opcode::kMessage));
  fields.u64(2 + 4 + 8 + 8 + data.size());
  fields.u16(channel_id);
  fields.u32(channel.sequence++);
  fields.u64(log_time_ns);
  fields.u64(publish_time_ns);
  fields.raw(data);
  chunk_entries_[channel_id].emplace_back(log_time_ns, offset_in_chunk);
  const bool first_in_chunk = offset_in_chunk == 0;
  chunk_start_ns_ = first_in_chunk ? log_time_ns : std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = first_in_chunk ? log_time_ns : std::max(chunk_end_ns_, log_time_ns);
  start_ns_ = message_count_ == 0 ? log_time_ns : std::min(start_ns_, log_time_ns);
  end_ns_ = message_count_ == 0 ? log_time_ns : std::max(end_ns_, log_time_ns);
  ++message_count_;
  ++channel.messages;
  if (chunk_records_.size() >= options_.chunk_size_bytes) flushChunk();
}

std::string McapWriter::compressed(const std::string& records, std::string* compression) const {
  *compression = toString(options_.compression);
  if (options_.compression == McapCompression::kNone) return records;
  std::string out(ZSTD_compressBound(records.size()), '\0');
  const std::size_t size = ZSTD_compress(out.data(), out.size(), records.data(), records.size(), options_.zstd_level);
  if (ZSTD_isError(size) != 0) {
    throw common::InputError(fmt::format("{}: zstd compression failed: {}", path_, ZSTD_getErrorName(size)));
  }
  out.resize(size);
  return out;
}

void McapWriter::flushChunk() {
  if (chunk_records_.empty()) return;
  std::string compression;
  const std::string stored = compressed(chunk_records_, &compression);
  ChunkIndexEntry index;
  index.start_ns = chunk_start_ns_;
  index.end_ns = chunk_end_ns_;
  index.offset = offset_;
  index.compressed_size = stored.size();
  index.uncompressed_size = chunk_records_.size();
  std::string content;
  FieldWriter fields(content);
  fields.u64(chunk_start_ns_);
  fields.u64(chunk_end_ns_);
  fields.u64(chunk_records_.size());
  fields.u32(crc32(chunk_records_));
  fields.prefixed32(compression);
  fields.prefixed64(stored);
  std::string out;
  appendRecord(out, Opcode::kChunk, content);
  index.length = out.size();
  // One Message Index per channel of the chunk, in channel order, right after it.
  for (const auto& [channel_id, entries] : chunk_entries_) {
    std::string array;
    FieldWriter array_fields(array);
    for (const auto& [log_time_ns, offset] : entries) {
      array_fields.u64(log_time_ns);
      array_fields.u64(offset);
    }
    std::string index_content;
    FieldWriter index_fields(index_content);
    index_fields.u16(channel_id);
    index_fields.prefixed32(array);
    index.message_index_offsets[channel_id] = offset_ + out.size();
    appendRecord(out, Opcode::kMessageIndex, index_content);
  }
  index.message_index_length = offset_ + out.size() - index.offset - index.length;
  writeToFile(out);
  // Flushed chunk by chunk: a killed run keeps its chunks, and a full disk shows up here.
  if (std::fflush(file_) != 0) fail(fmt::format("write failed at byte {}: {}", offset_, std::strerror(errno)));
  chunk_indexes_.push_back(std::move(index));
  chunk_records_.clear();
  chunk_entries_.clear();
}

void McapWriter::writeSummaryAndFooter() {
  std::string data_end;
  FieldWriter data_end_fields(data_end);
  data_end_fields.u32(running_crc_);  // of every byte from the leading magic to here
  std::string out;
  appendRecord(out, Opcode::kDataEnd, data_end);
  writeToFile(out);

  // The summary: groups by opcode, each remembered for its Summary Offset record.
  const std::uint64_t summary_start = offset_;
  running_crc_ = 0;
  std::string summary;
  std::vector<Group> groups;
  auto group = [&](Opcode opcode, auto&& append_records) {
    const std::uint64_t start = summary_start + summary.size();
    append_records();
    const std::uint64_t length = summary_start + summary.size() - start;
    if (length > 0) groups.push_back({opcode, start, length});
  };
  group(Opcode::kSchema, [&] {
    for (const std::string& record : schema_records_) summary += record;
  });
  group(Opcode::kChannel, [&] {
    for (const ChannelState& channel : channels_) summary += channel.record;
  });
  group(Opcode::kChunkIndex, [&] {
    for (const ChunkIndexEntry& index : chunk_indexes_) {
      std::string offsets;
      FieldWriter offset_fields(offsets);
      for (const auto& [channel_id, offset] : index.message_index_offsets) {
        offset_fields.u16(channel_id);
        offset_fields.u64(offset);
      }
      std::string content;
      FieldWriter fields(content);
      fields.u64(index.start_ns);
      fields.u64(index.end_ns);
      fields.u64(index.offset);
      fields.u64(index.length);
      fields.prefixed32(offsets);
      fields.u64(index.message_index_length);
      fields.prefixed32(toString(options_.compression));
      fields.u64(index.compressed_size);
      fields.u64(index.uncompressed_size);
      appendRecord(summary, Opcode::kChunkIndex, content);
    }
  });
  group(Opcode::kStatistics, [&] {
    std::string counts;
    FieldWriter count_fields(counts);
    for (std::size_t id = 0; id < channels_.size(); ++id) {
      count_fields.u16(static_cast<std::uint16_t>(id));
      count_fields.u64(channels_[id].messages);
    }
    std::string content;
    FieldWriter fields(content);
    fields.u64(message_count_);
    fields.u16(static_cast<std::uint16_t>(schema_records_.size()));
    fields.u32(static_cast<std::uint32_t>(channels_.size()));
    fields.u32(0);  // attachments
    fields.u32(0);  // metadata
    fields.u32(static_cast<std::uint32_t>(chunk_indexes_.size()));
    fields.u64(start_ns_);
    fields.u64(end_ns_);
    fields.prefixed32(counts);
    appendRecord(summary, Opcode::kStatistics, content);
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    std::string content;
    FieldWriter fields(content);
    fields.u8(static_cast<std::uint8_t>(g.opcode));
    fields.u64(g.start);
    fields.u64(g.length);
    appendRecord(summary, Opcode::kSummaryOffset, content);
  }
  // The Footer's CRC covers the summary, the summary offsets and the Footer up to its own
  // summary_offset_start field.
  std::string footer_start;
  FieldWriter footer_fields(footer_start);
  footer_fields.u8(static_cast<std::uint8_t>(Opcode::kFooter));
  footer_fields.u64(kFooterContentBytes);
  footer_fields.u64(summary_start);
  footer_fields.u64(groups.empty() ? 0 : summary_offset_start);
  const std::uint32_t summary_crc = crc32(footer_start, crc32(summary));
  footer_fields.u32(summary_crc);
  footer_start += kMagic;
  writeToFile(summary);
  writeToFile(footer_start);
}

void McapWriter::close() {
  if (file_ == nullptr) return;
  const bool failed = !error_.empty();
  try {
    if (!failed) {
      flushChunk();
      writeSummaryAndFooter();
    }
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
  const int closed = std::fclose(file_);
  file_ = nullptr;
  // After a failure the caller has had its exception; closing only releases the file.
  if (!failed && closed != 0) fail(fmt::format("cannot complete the file: {}", std::strerror(errno)));
}

}  // namespace quadtrack::mcap
