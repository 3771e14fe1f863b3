#include "mavlink/frame.hpp"

#include <algorithm>
#include <stdexcept>

#include "mavlink/crc.hpp"

namespace quadtrack::mavlink {

std::vector<std::uint8_t> encodeFrame(const FrameHeader& header, std::uint32_t message_id,
                                      std::span<const std::uint8_t> payload, std::uint8_t crc_extra) {
  if ((header.incompat_flags & kIncompatSigned) != 0) throw std::invalid_argument("encodeFrame: signing is not supported");
  if (payload.size() > 255) throw std::invalid_argument("encodeFrame: a payload holds at most 255 bytes");
  std::size_t length = payload.size();
  while (length > 1 && payload[length - 1] == 0) --length;
  std::vector<std::uint8_t> frame;
  frame.reserve(kHeaderLength + length + kChecksumLength);
  frame.insert(frame.end(), {kMagicV2, static_cast<std::uint8_t>(length), header.incompat_flags, header.compat_flags,
                             header.sequence, header.system_id, header.component_id,
                             static_cast<std::uint8_t>(message_id & 0xFF), static_cast<std::uint8_t>((message_id >> 8) & 0xFF),
                             static_cast<std::uint8_t>((message_id >> 16) & 0xFF)});
  frame.insert(frame.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(length));
  std::uint16_t crc = crcAccumulate(frame.data() + 1, frame.size() - 1);
  crc = crcAccumulate(crc_extra, crc);
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  return frame;
}

FrameParser::FrameParser(MessageCatalog catalog) : catalog_(std::move(catalog)) {}

void FrameParser::skip(std::size_t count) {
  begin_ += count;
  stats_.skipped_bytes += count;
}

bool FrameParser::takeFrame(std::vector<Frame>& frames) {
  const std::size_t available = buffer_.size() - begin_;
  if (available < kHeaderLength) return false;
  const std::uint8_t* start = buffer_.data() + begin_;
  const std::size_t length = start[1];
  const std::uint8_t incompat = start[2];
  const std::uint32_t message_id = start[7] | (static_cast<std::uint32_t>(start[8]) << 8) | (static_cast<std::uint32_t>(start[9]) << 16);
  const MessageLayout* layout = catalog_.find(message_id);
  if (layout == nullptr) {
    // Without its CRC_EXTRA the frame cannot be checked, so its length is not trusted.
    ++stats_.unknown_messages;
    skip(1);
    return true;
  }
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t total = kHeaderLength + length + kChecksumLength + (is_signed ? kSignatureLength : 0);
  if (available < total) return false;
  std::uint16_t crc = crcAccumulate(start + 1, kHeaderLength - 1 + length);
  crc = crcAccumulate(layout->crc_extra, crc);
  const std::uint16_t sent = static_cast<std::uint16_t>(start[kHeaderLength + length] | (start[kHeaderLength + length + 1] << 8));
  if (crc != sent) {
    ++stats_.crc_errors;
    skip(1);
    return true;
  }
  if ((incompat & ~kIncompatSigned) != 0) {
    // The specification: a frame with an incompatibility flag the receiver does not know is dropped.
    ++stats_.unsupported_flags;
    skip(total);
    return true;
  }
  Frame frame;
  frame.header = {start[4], start[5], start[6], incompat, start[3]};
  frame.message_id = message_id;
  frame.payload.assign(start + kHeaderLength, start + kHeaderLength + length);
  frames.push_back(std::move(frame));
  ++stats_.frames;
  if (is_signed) ++stats_.signed_frames;
  begin_ += total;
  return true;
}

std::vector<Frame> FrameParser::feed(std::span<const std::uint8_t> bytes) {
  stats_.bytes += bytes.size();
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  std::vector<Frame> frames;
  while (begin_ < buffer_.size()) {
    const auto* magic = std::find(buffer_.data() + begin_, buffer_.data() + buffer_.size(), kMagicV2);
    skip(static_cast<std::size_t>(magic - (buffer_.data() + begin_)));
    if (begin_ == buffer_.size() || !takeFrame(frames)) break;
  }
  // Keep only the unconsumed tail (at most one frame's worth).
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(begin_));
  begin_ = 0;
  return frames;
}

}  // namespace quadtrack::mavlink
