#pragma once
// The MCAP container's constants and its little-endian field encoding, as the specification
// (mcap.dev/spec, major version 0) lays them out; shared by McapWriter and readMcapFile.
// A record is <opcode u8><content length u64><content>; strings, byte arrays, arrays and
// maps carry a u32 byte length (a chunk's records a u64 one).

#include <cstdint>
#include <string>
#include <string_view>

namespace quadtrack::mcap {

/// The 8 bytes that open and close every MCAP file: 0x89 "MCAP" '0' (major version) "\r\n".
inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

/// Record opcodes of the specification (0x80-0xFF are left to applications).
enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// The record's name as the specification spells it ("Chunk Index"), or "unknown (0xNN)".
std::string opcodeName(std::uint8_t opcode);

/// Bytes of a record's opcode and length prefix.
inline constexpr std::uint64_t kRecordPrefixBytes = 9;
/// Bytes of the Footer's content (summary_start, summary_offset_start, summary_crc).
inline constexpr std::uint64_t kFooterContentBytes = 20;

/// CRC-32 (ISO-HDLC, zlib's) of bytes, continuing from `crc` (0 to start).
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

/// Appends MCAP's little-endian fields to a byte string.
class FieldWriter {
 public:
  /// Appends to `out`, which must outlive the writer.
  explicit FieldWriter(std::string& out) : out_(out) {}

  void u8(std::uint8_t value) { out_.push_back(static_cast<char>(value)); }
  void u16(std::uint16_t value) { little(value, 2); }
  void u32(std::uint32_t value) { little(value, 4); }
  void u64(std::uint64_t value) { little(value, 8); }
  /// A String or uint32 length-prefixed Bytes field.
  void prefixed32(std::string_view bytes);
  /// A uint64 length-prefixed Bytes field.
  void prefixed64(std::string_view bytes);
  /// Bytes without a prefix (a Message's data, a record already encoded).
  void raw(std::string_view bytes) { out_.append(bytes); }

 private:
  void little(std::uint64_t value, int bytes) {
    for (int k = 0; k < bytes; ++k) out_.push_back(static_cast<char>((value >> (8 * k)) & 0xFFu));
  }

  std::string& out_;
};

/// Appends a whole record, <opcode><content length><content>, to `out`.
void appendRecord(std::string& out, Opcode opcode, std::string_view content);

}  // namespace quadtrack::mcap
