#include <gtest/gtest.h>

#include <random>

#include "mavlink/codec.hpp"
#include "mavlink/crc.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/random_messages.hpp"

namespace quadtrack::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

void append(Bytes& stream, const Bytes& bytes) { stream.insert(stream.end(), bytes.begin(), bytes.end()); }

// A valid frame of a random message among a few kinds, with sequence number `sequence`.
Bytes randomFrame(std::mt19937_64& rng, std::uint8_t sequence, const MessageCatalog& catalog) {
  const FrameHeader header{sequence, 1, 1};
  switch (rng() % 4) {
    case 0: return encodeMessage(testing::randomMessage<Heartbeat>(rng), header, catalog);
    case 1: return encodeMessage(testing::randomMessage<SetPositionTargetLocalNed>(rng), header, catalog);
    case 2: return encodeMessage(testing::randomMessage<Odometry>(rng), header, catalog);
    default: return encodeMessage(testing::randomMessage<CommandAck>(rng), header, catalog);
  }
}

Bytes randomBytes(std::mt19937_64& rng, std::size_t max_length) {
  Bytes bytes(rng() % (max_length + 1));
  for (std::uint8_t& b : bytes) b = static_cast<std::uint8_t>(rng());
  return bytes;
}

TEST(FrameParser, FindsFramesFedByteByByteAndAcrossGarbage) {
  const MessageCatalog catalog;
  std::mt19937_64 rng(11);
  Bytes stream;
  std::vector<Bytes> sent;
  for (int k = 0; k < 200; ++k) {
    append(stream, randomBytes(rng, 40));
    sent.push_back(randomFrame(rng, static_cast<std::uint8_t>(k), catalog));
    append(stream, sent.back());
  }
  FrameParser parser(catalog);
  std::vector<Frame> received;
  for (const std::uint8_t byte : stream) {
    for (Frame& frame : parser.feed(std::span(&byte, 1))) received.push_back(std::move(frame));
  }
  ASSERT_EQ(received.size(), sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(received[k].header.sequence, static_cast<std::uint8_t>(k));
    EXPECT_EQ(encodeFrame(received[k].header, received[k].message_id, received[k].payload,
                          catalog.find(received[k].message_id)->crc_extra),
              sent[k]);
  }
  const ParserStats& stats = parser.stats();
  EXPECT_EQ(stats.bytes, stream.size());
  EXPECT_EQ(stats.frames, sent.size());
  std::size_t frame_bytes = 0;
  for (const Bytes& frame : sent) frame_bytes += frame.size();
  EXPECT_EQ(stats.skipped_bytes, stream.size() - frame_bytes);  // every garbage byte, and nothing else
}

TEST(FrameParser, SkipsBrokenFramesAndCountsThem) {
  const MessageCatalog catalog;
  std::mt19937_64 rng(5);
  const Bytes good = encodeMessage(testing::randomMessage<Odometry>(rng), {}, catalog);
  Bytes stream;
  Bytes bad_crc = good;
  bad_crc[20] ^= 0x40;
  append(stream, bad_crc);
  append(stream, Bytes(good.begin(), good.begin() + 30));  // cut off by the next frame
  append(stream, good);
  Bytes unknown = good;
  unknown[7] = 0x02;  // message id 0x00014B → 0x000102: not in the catalogue
  append(stream, unknown);
  Bytes v1 = {0xFE, 0x01, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00};  // a MAVLink 1 frame
  append(stream, v1);
  FrameParser parser(catalog);
  const std::vector<Frame> frames = parser.feed(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].message_id, Odometry::kId);
  EXPECT_EQ(parser.stats().crc_errors, 2u);  // the corrupted one and the cut-off one
  EXPECT_GE(parser.stats().unknown_messages, 1u);
  EXPECT_EQ(parser.stats().frames, 1u);
}

TEST(FrameParser, DeliversSignedFramesAndDropsUnknownIncompatibilityFlags) {
  const MessageCatalog catalog;
  const MessageLayout& layout = *catalog.find(Heartbeat::kId);
  Heartbeat heartbeat;
  heartbeat.custom_mode = 7;
  const Bytes payload = encodePayload(heartbeat, layout);
  // A signed frame: flag 0x01, the CRC as usual, then 13 signature bytes (not checked).
  Bytes signed_frame = encodeFrame({}, Heartbeat::kId, payload, layout.crc_extra);
  signed_frame[2] = kIncompatSigned;
  const std::uint16_t crc = crcAccumulate(layout.crc_extra, crcAccumulate(signed_frame.data() + 1, signed_frame.size() - 3));
  signed_frame[signed_frame.size() - 2] = static_cast<std::uint8_t>(crc & 0xFF);
  signed_frame[signed_frame.size() - 1] = static_cast<std::uint8_t>(crc >> 8);
  signed_frame.insert(signed_frame.end(), kSignatureLength, 0xAB);
  Bytes strange = encodeFrame({}, Heartbeat::kId, payload, layout.crc_extra);
  strange[2] = 0x04;  // an incompatibility flag nobody defined
  const std::uint16_t crc2 = crcAccumulate(layout.crc_extra, crcAccumulate(strange.data() + 1, strange.size() - 3));
  strange[strange.size() - 2] = static_cast<std::uint8_t>(crc2 & 0xFF);
  strange[strange.size() - 1] = static_cast<std::uint8_t>(crc2 >> 8);
  Bytes stream = signed_frame;
  append(stream, strange);
  FrameParser parser(catalog);
  const std::vector<Frame> frames = parser.feed(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decodeMessage<Heartbeat>(frames[0], catalog)->custom_mode, 7u);
  EXPECT_EQ(parser.stats().signed_frames, 1u);
  EXPECT_EQ(parser.stats().unsupported_flags, 1u);
  EXPECT_THROW(encodeFrame({0, 1, 1, kIncompatSigned, 0}, 0, payload, 50), std::invalid_argument);
}

// The acceptance's robustness run: 10^6 random byte strings, then 10^5 corrupted valid
// frames (a flipped byte, a cut, or both), each followed by an intact frame: nothing
// crashes (the suite also runs under ASan and UBSan), every intact frame comes out, in
// order, and hardly anything else.
TEST(FrameParser, RecoversEveryValidFrameFromRandomAndCorruptedStreams) {
  const MessageCatalog catalog;
  std::mt19937_64 rng(2026);
  FrameParser parser(catalog);
  // Intact frame k carries k in its sequence number and component id (16 bits), corrupted
  // ones system id 2: the frames that come out tell exactly which intact ones were missed.
  std::uint64_t intact = 0;
  std::uint64_t recovered = 0;
  std::uint64_t missed = 0;
  std::uint64_t next_index = 0;
  auto check = [&](const std::vector<Frame>& frames) {
    for (const Frame& frame : frames) {
      if (frame.header.system_id != 1) continue;
      const std::uint64_t index = frame.header.sequence | (frame.header.component_id << 8);
      const std::uint64_t skipped = (index - next_index) & 0xFFFF;
      missed += skipped;
      next_index = (index + 1) & 0xFFFF;
      ++recovered;
    }
  };
  auto framed = [&](std::uint8_t system_id, std::uint64_t index) {
    const FrameHeader header{static_cast<std::uint8_t>(index & 0xFF), system_id, static_cast<std::uint8_t>((index >> 8) & 0xFF)};
    switch (rng() % 3) {
      case 0: return encodeMessage(testing::randomMessage<Heartbeat>(rng), header, catalog);
      case 1: return encodeMessage(testing::randomMessage<SetPositionTargetLocalNed>(rng), header, catalog);
      default: return encodeMessage(testing::randomMessage<Odometry>(rng), header, catalog);
    }
  };
  Bytes chunk;
  for (int k = 0; k < 1'000'000; ++k) {
    chunk = randomBytes(rng, 64);
    if (k % 10 == 0) append(chunk, framed(1, intact++));
    check(parser.feed(chunk));
  }
  const std::uint64_t random_frames = parser.stats().frames;
  for (int k = 0; k < 100'000; ++k) {
    Bytes broken = framed(2, 0);
    broken[2 + rng() % (broken.size() - 2)] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    if (rng() % 2 == 0) broken.resize(1 + rng() % (broken.size() - 1));
    broken[0] = kMagicV2;
    chunk = broken;
    append(chunk, framed(1, intact++));
    check(parser.feed(chunk));
  }
  check(parser.feed(Bytes(300, 0)));  // flushes a broken frame still waiting for its length
  const ParserStats& stats = parser.stats();
  std::printf("[ stats    ] %llu bytes, %llu frames, %llu skipped bytes, %llu CRC errors, %llu unknown ids, %llu bad flags; "
              "%llu of %llu intact frames missed\n",
              static_cast<unsigned long long>(stats.bytes), static_cast<unsigned long long>(stats.frames),
              static_cast<unsigned long long>(stats.skipped_bytes), static_cast<unsigned long long>(stats.crc_errors),
              static_cast<unsigned long long>(stats.unknown_messages), static_cast<unsigned long long>(stats.unsupported_flags),
              static_cast<unsigned long long>(missed), static_cast<unsigned long long>(intact));
  EXPECT_EQ(random_frames, 100'000u);  // random bytes never passed for a frame
  // A broken frame passes (and swallows the intact one after it) only when its CRC-16
  // matches by chance: 2^-16 for each of the ~5·10^4 cut ones, 0.8 expected. Every other
  // intact frame comes out, in order.
  EXPECT_EQ(recovered + missed, intact);
  EXPECT_LE(missed, 3u);
  EXPECT_LE(stats.frames - recovered, 3u);
  // Each corrupted frame's start byte is a failed candidate: a bad checksum, or an id
  // that its corruption made unknown.
  EXPECT_GE(stats.crc_errors + stats.unknown_messages, 100'000u - 3);
}

}  // namespace
}  // namespace quadtrack::mavlink
