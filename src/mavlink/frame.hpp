#pragma once
// MAVLink 2 frames (https://mavlink.io/en/guide/serialization.html#mavlink2_packet_format):
//   0xFD, payload length, incompatibility flags, compatibility flags, sequence, system id,
//   component id, message id (24 bits, little-endian), payload, CRC-16 (little-endian)
//   [, 13-byte signature when incompatibility flag 0x01 is set],
// the CRC taken over everything after the magic byte and then the message's CRC_EXTRA.
// Trailing zero bytes of the payload are not sent (the first byte always is); a receiver
// zero-extends what it gets. FrameParser finds frames in a byte stream that may hold
// garbage, corrupted and cut-off frames, and counts what it had to skip.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mavlink/message_catalog.hpp"

namespace quadtrack::mavlink {

inline constexpr std::uint8_t kMagicV2 = 0xFD;
inline constexpr std::size_t kHeaderLength = 10;     ///< magic to message id
inline constexpr std::size_t kChecksumLength = 2;
inline constexpr std::size_t kSignatureLength = 13;
inline constexpr std::uint8_t kIncompatSigned = 0x01;  ///< MAVLINK_IFLAG_SIGNED

/// Who sends a frame, and its place in the sender's sequence.
struct FrameHeader {
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 1;
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
};

/// A frame as received: its header, message id and payload (as sent, possibly truncated).
struct Frame {
  FrameHeader header;
  std::uint32_t message_id = 0;
  std::vector<std::uint8_t> payload;
};

/// The bytes of one frame carrying `payload` (the message's full-length payload; its
/// trailing zeros are dropped here). Unsigned: incompat_flags must not ask for a signature.
std::vector<std::uint8_t> encodeFrame(const FrameHeader& header, std::uint32_t message_id,
                                      std::span<const std::uint8_t> payload, std::uint8_t crc_extra);

/// What FrameParser met, in bytes and frames.
struct ParserStats {
  std::uint64_t bytes = 0;             ///< bytes fed
  std::uint64_t frames = 0;            ///< valid frames delivered
  std::uint64_t skipped_bytes = 0;     ///< bytes outside any valid frame (garbage, MAVLink 1, broken frames)
  std::uint64_t crc_errors = 0;        ///< frame starts of a known message whose checksum failed
  std::uint64_t unknown_messages = 0;  ///< frame starts of a message id the catalog lacks (not checkable)
  std::uint64_t unsupported_flags = 0; ///< valid frames dropped for incompatibility flags we do not know
  std::uint64_t signed_frames = 0;     ///< of frames, those that carried a signature (not verified)
};

/// Streaming parser: bytes in any chunks, valid frames out in order. A start byte whose
/// frame fails (bad CRC, unknown id, cut off by the next frame) is skipped alone, so a
/// valid frame inside or right after a broken one is still found.
class FrameParser {
 public:
  explicit FrameParser(MessageCatalog catalog = MessageCatalog());

  /// Consumes the bytes and returns the frames they complete.
  std::vector<Frame> feed(std::span<const std::uint8_t> bytes);

  const ParserStats& stats() const { return stats_; }
  const MessageCatalog& catalog() const { return catalog_; }

 private:
  // Tries to take one frame at the buffer's start (a magic byte): true when it decided
  // (delivered or skipped something), false when it needs more bytes.
  bool takeFrame(std::vector<Frame>& frames);
  void skip(std::size_t count);

  MessageCatalog catalog_;
  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0;  // first unconsumed byte of buffer_
  ParserStats stats_;
};

}  // namespace quadtrack::mavlink
