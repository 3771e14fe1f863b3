#include "mcap/mcap_format.hpp"

#include <zlib.h>

#include <algorithm>

#include <fmt/format.h>

namespace quadtrack::mcap {

std::string opcodeName(std::uint8_t opcode) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::kHeader: return "Header";
    case Opcode::kFooter: return "Footer";
    case Opcode::kSchema: return "Schema";
    case Opcode::kChannel: return "Channel";
    case Opcode::kMessage: return "Message";
    case Opcode::kChunk: return "Chunk";
    case Opcode::kMessageIndex: return "Message Index";
    case Opcode::kChunkIndex: return "Chunk Index";
    case Opcode::kAttachment: return "Attachment";
    case Opcode::kAttachmentIndex: return "Attachment Index";
    case Opcode::kStatistics: return "Statistics";
    case Opcode::kMetadata: return "Metadata";
    case Opcode::kMetadataIndex: return "Metadata Index";
    case Opcode::kSummaryOffset: return "Summary Offset";
    case Opcode::kDataEnd: return "Data End";
  }
  return fmt::format("unknown (0x{:02X})", opcode);
}

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  // zlib's crc32_z takes a size_t length, so a chunk above 4 GiB needs no loop.
  return static_cast<std::uint32_t>(
      ::crc32_z(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<z_size_t>(bytes.size())));
}

void FieldWriter::prefixed32(std::string_view bytes) {
  u32(static_cast<std::uint32_t>(bytes.size()));
  out_.append(bytes);
}

void FieldWriter::prefixed64(std::string_view bytes) {
  u64(bytes.size());
  out_.append(bytes);
}

void appendRecord(std::string& out, Opcode opcode, std::string_view content) {
  FieldWriter writer(out);
  writer.u8(static_cast<std::uint8_t>(opcode));
  writer.u64(content.size());
  writer.raw(content);
}

}  // namespace quadtrack::mcap
