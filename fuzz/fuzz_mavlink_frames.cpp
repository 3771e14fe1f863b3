// mavlink::FrameParser on a byte stream fed in chunks whose sizes come from the input's
// first two bytes, each frame decoded as every message quadtrack knows. The parser throws
// nothing (garbage is counted and skipped), so any exception is a finding; so are frames or
// statistics that differ from those of the same stream fed at once, a frame that is not the
// catalog's, or a frame decoded as no message or as two.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "fuzz_support.hpp"
#include "mavlink/frame.hpp"
#include "mavlink_decode.hpp"

namespace {

bool sameFrames(const std::vector<quadtrack::mavlink::Frame>& a, const std::vector<quadtrack::mavlink::Frame>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& x = a[i].header;
    const auto& y = b[i].header;
    if (a[i].message_id != b[i].message_id || a[i].payload != b[i].payload || x.sequence != y.sequence ||
        x.system_id != y.system_id || x.component_id != y.component_id || x.incompat_flags != y.incompat_flags ||
        x.compat_flags != y.compat_flags) {
      return false;
    }
  }
  return true;
}

bool sameStats(const quadtrack::mavlink::ParserStats& a, const quadtrack::mavlink::ParserStats& b) {
  return a.bytes == b.bytes && a.frames == b.frames && a.skipped_bytes == b.skipped_bytes && a.crc_errors == b.crc_errors &&
         a.unknown_messages == b.unknown_messages && a.unsupported_flags == b.unsupported_flags &&
         a.signed_frames == b.signed_frames;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mav = quadtrack::mavlink;
  if (size < 2) return 0;
  quadtrack::fuzz::ChunkSizes chunks(static_cast<std::uint16_t>(data[0] | (data[1] << 8)));
  const std::span<const std::uint8_t> stream(data + 2, size - 2);

  static const mav::MessageCatalog catalog;
  mav::FrameParser chunked(catalog);
  std::vector<mav::Frame> frames;
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min(chunks.next(), stream.size() - at);
    for (mav::Frame& frame : chunked.feed(stream.subspan(at, n))) frames.push_back(std::move(frame));
    at += n;
  }
  mav::FrameParser whole(catalog);
  const std::vector<mav::Frame> at_once = whole.feed(stream);
  if (!sameFrames(frames, at_once) || !sameStats(chunked.stats(), whole.stats())) std::abort();
  if (chunked.stats().bytes != stream.size() || chunked.stats().frames != frames.size()) std::abort();
  for (const mav::Frame& frame : frames) {
    if (catalog.find(frame.message_id) == nullptr) std::abort();
    if (quadtrack::fuzz::decodeFrame(frame, catalog) != 1) std::abort();
  }
  return 0;
}
