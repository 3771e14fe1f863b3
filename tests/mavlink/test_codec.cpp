#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <tuple>

#include "mavlink/codec.hpp"
#include "mavlink/crc.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/random_messages.hpp"

namespace quadtrack::mavlink {
namespace {

using testing::forEachMessageType;

TEST(MavlinkCrc, MatchesTheCheckValueOfCrc16Mcrf4xx) {
  // The catalogue value of CRC-16/MCRF4XX: "123456789" gives 0x6F91.
  EXPECT_EQ(crcAccumulate(std::string_view("123456789")), 0x6F91);
  EXPECT_EQ(crcAccumulate(nullptr, 0), kCrcInitial);
}

// The payload lengths and CRC_EXTRA bytes that the MAVLink project publishes for these
// messages (mavlink.io common message set; pymavlink's generated tables), derived here
// from the definitions alone.
TEST(MavlinkLayout, DerivesThePublishedLengthsAndCrcExtras) {
  struct Expected {
    std::uint32_t id;
    std::size_t base_length;
    std::size_t payload_length;
    std::uint8_t crc_extra;
  };
  const Expected expected[] = {{0, 9, 9, 50},       {1, 31, 43, 124},   {31, 32, 48, 246},  {32, 28, 28, 185},
                               {76, 33, 33, 152},   {77, 3, 10, 143},   {84, 53, 53, 143},  {85, 51, 51, 140},
                               {105, 62, 63, 93},   {111, 16, 18, 34},  {115, 64, 64, 4},   {253, 51, 54, 83},
                               {331, 230, 233, 91}};
  const MessageCatalog catalog;
  ASSERT_EQ(catalog.layouts().size(), std::size(expected));
  for (const Expected& e : expected) {
    const MessageLayout* layout = catalog.find(e.id);
    ASSERT_NE(layout, nullptr) << e.id;
    EXPECT_EQ(layout->base_length, e.base_length) << layout->name;
    EXPECT_EQ(layout->payload_length, e.payload_length) << layout->name;
    EXPECT_EQ(layout->crc_extra, e.crc_extra) << layout->name;
  }
  EXPECT_EQ(catalog.find(2), nullptr);
  // Largest types first, the declared order among equals, extensions last as declared.
  const MessageLayout& heartbeat = *catalog.find(0);
  EXPECT_EQ(heartbeat.field("custom_mode")->offset, 0u);
  EXPECT_EQ(heartbeat.field("type")->offset, 4u);
  EXPECT_EQ(heartbeat.field("mavlink_version")->offset, 8u);
  const MessageLayout& ack = *catalog.find(77);
  EXPECT_EQ(ack.field("command")->offset, 0u);
  EXPECT_EQ(ack.field("result")->offset, 2u);
  EXPECT_EQ(ack.field("progress")->offset, 3u);
  EXPECT_EQ(ack.field("result_param2")->offset, 4u);  // an extension is not moved before smaller ones
  EXPECT_THROW(layoutOf({9, "BAD", {{"uint7_t", "x"}}}), std::invalid_argument);
}

TEST(MavlinkCodec, EveryMessageSurvivesAFrameRoundTrip) {
  const MessageCatalog catalog;
  std::mt19937_64 rng(7);
  forEachMessageType([&](auto prototype) {
    using Message = decltype(prototype);
    for (int trial = 0; trial < 50; ++trial) {
      const Message sent = testing::randomMessage<Message>(rng);
      const FrameHeader header{static_cast<std::uint8_t>(trial), 42, 191};
      FrameParser parser(catalog);
      const std::vector<Frame> frames = parser.feed(encodeMessage(sent, header, catalog));
      ASSERT_EQ(frames.size(), 1u) << Message::kId;
      EXPECT_EQ(frames[0].header.sequence, trial);
      EXPECT_EQ(frames[0].header.system_id, 42);
      EXPECT_EQ(frames[0].header.component_id, 191);
      const std::optional<Message> received = decodeMessage<Message>(frames[0], catalog);
      ASSERT_TRUE(received.has_value());
      EXPECT_TRUE(testing::sameFields(sent, *received)) << Message::kId << " trial " << trial;
      EXPECT_FALSE(decodeMessage<Heartbeat>(frames[0], catalog).has_value() && Message::kId != Heartbeat::kId);
    }
  });
}

TEST(MavlinkCodec, TrailingZerosAreNotSentAndReadBackAsZeros) {
  const MessageCatalog catalog;
  Heartbeat heartbeat;
  heartbeat.custom_mode = 0x01020304;
  heartbeat.type = kMavTypeQuadrotor;
  heartbeat.system_status = 0;
  heartbeat.mavlink_version = 0;
  const std::vector<std::uint8_t> frame = encodeMessage(heartbeat, {}, catalog);
  EXPECT_EQ(frame[1], 5);  // custom_mode and type: autopilot .. mavlink_version are zero
  EXPECT_EQ(frame.size(), kHeaderLength + 5 + kChecksumLength);
  FrameParser parser(catalog);
  const std::vector<Frame> frames = parser.feed(frame);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(testing::sameFields(heartbeat, *decodeMessage<Heartbeat>(frames[0], catalog)));
  // An all-zero payload keeps its first byte.
  EXPECT_EQ(encodeMessage(LocalPositionNed{}, {}, catalog)[1], 1);
  // A sender without the extensions: ODOMETRY's base fields only, the extensions read as 0.
  std::mt19937_64 rng(3);
  Odometry odometry = testing::randomMessage<Odometry>(rng);
  const MessageLayout& layout = *catalog.find(Odometry::kId);
  std::vector<std::uint8_t> payload = encodePayload(odometry, layout);
  payload.resize(layout.base_length);
  const Odometry old = decodePayload<Odometry>(payload, layout);
  EXPECT_EQ(old.x, odometry.x);
  EXPECT_EQ(old.velocity_covariance, odometry.velocity_covariance);
  EXPECT_EQ(old.reset_counter, 0);
  EXPECT_EQ(old.estimator_type, 0);
  EXPECT_EQ(old.quality, 0);
}

// A struct whose field disagrees with common.xml is refused, not silently misplaced.
struct WrongHeartbeat {
  static constexpr std::uint32_t kId = 0;
  std::uint16_t custom_mode = 0;  // uint32_t in common.xml
  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("custom_mode", m.custom_mode);
  }
};
struct MisnamedHeartbeat {
  static constexpr std::uint32_t kId = 0;
  std::uint32_t mode = 0;
  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("mode", m.mode);
  }
};

TEST(MavlinkCodec, AStructThatDisagreesWithTheDefinitionIsRefused) {
  const MessageCatalog catalog;
  EXPECT_THROW(encodeMessage(WrongHeartbeat{}, {}, catalog), std::logic_error);
  EXPECT_THROW(encodeMessage(MisnamedHeartbeat{}, {}, catalog), std::logic_error);
  const MessageCatalog empty(std::vector<MessageDefinition>{});
  EXPECT_THROW(encodeMessage(Heartbeat{}, {}, empty), std::logic_error);
}

}  // namespace
}  // namespace quadtrack::mavlink
