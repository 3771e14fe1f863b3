#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/input_error.hpp"
#include "mavlink/codec.hpp"
#include "mavlink/link_impairment.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/tlog.hpp"
#include "mavlink/udp_link.hpp"

namespace quadtrack::mavlink {
namespace {

namespace fs = std::filesystem;

TEST(MavlinkUrl, ParsesBothFormsAndNamesWhatIsWrong) {
  std::string error;
  const auto out = parseMavlinkUrl("udp://127.0.0.1:14580", &error);
  ASSERT_TRUE(out.has_value()) << error;
  EXPECT_EQ(out->host, "127.0.0.1");
  EXPECT_EQ(out->port, 14580);
  EXPECT_FALSE(out->listen);
  const auto in = parseMavlinkUrl("udpin://:14540", &error);
  ASSERT_TRUE(in.has_value()) << error;
  EXPECT_TRUE(in->listen);
  EXPECT_EQ(in->host, "");
  for (const char* bad : {"tcp://1.2.3.4:5", "udp://1.2.3.4", "udp://1.2.3.4:0", "udp://1.2.3.4:70000", "udp://:14540", "udp://h:12x"}) {
    EXPECT_FALSE(parseMavlinkUrl(bad, &error).has_value()) << bad;
    EXPECT_NE(error.find("--mavlink"), std::string::npos) << bad;
  }
}

TEST(UdpLink, ALinkAndAListenerTalkOnTheLoopback) {
  std::string error;
  auto listener = UdpLink::open({"127.0.0.1", 0, true}, &error);
  ASSERT_NE(listener, nullptr) << error;
  const std::uint16_t port = listener->localPort();
  ASSERT_GT(port, 0);
  EXPECT_FALSE(listener->hasPeer());
  EXPECT_FALSE(listener->send(std::vector<std::uint8_t>{1}));  // nobody to answer yet
  auto sender = UdpLink::open({"127.0.0.1", port, false}, &error);
  ASSERT_NE(sender, nullptr) << error;
  const std::vector<std::uint8_t> hello = encodeMessage(Heartbeat{}, {}, MessageCatalog());
  ASSERT_TRUE(sender->send(hello));
  EXPECT_EQ(listener->receive(2.0), hello);
  EXPECT_TRUE(listener->hasPeer());
  ASSERT_TRUE(listener->send(std::vector<std::uint8_t>{9, 8, 7}));  // answers the sender's port
  EXPECT_EQ(sender->receive(2.0), (std::vector<std::uint8_t>{9, 8, 7}));
  EXPECT_TRUE(sender->receive(0.0).empty());
  EXPECT_EQ(UdpLink::open({"no.such.host.invalid", 1, false}, &error), nullptr);
  EXPECT_NE(error.find("no.such.host.invalid"), std::string::npos);
}

TEST(LinkImpairment, DropsDelaysAndReordersAsAsked) {
  LinkImpairmentOptions lossy;
  lossy.loss_probability = 0.2;
  lossy.delay_ms = 20.0;
  lossy.seed = 3;
  LinkImpairment link(lossy);
  constexpr int kDatagrams = 10000;
  std::size_t arrived = 0;
  std::size_t early = 0;
  for (int k = 0; k < kDatagrams; ++k) {
    link.push({static_cast<std::uint8_t>(k & 0xFF), static_cast<std::uint8_t>(k >> 8)}, 0.001 * k);
    for (const auto& datagram : link.due(0.001 * k)) {
      const int sent = datagram[0] | (datagram[1] << 8);
      early += 0.001 * (k - sent) < 0.020 - 1e-9 ? 1 : 0;  // nothing before its 20 ms
      ++arrived;
    }
  }
  EXPECT_EQ(early, 0u);
  EXPECT_GT(arrived, 0u);
  EXPECT_EQ(arrived + link.due(100.0).size() + link.stats().dropped, static_cast<std::size_t>(kDatagrams));
  // The dropped fraction within 4 standard deviations of the binomial's mean.
  const double sigma = std::sqrt(kDatagrams * 0.2 * 0.8);
  EXPECT_NEAR(static_cast<double>(link.stats().dropped), 0.2 * kDatagrams, 4.0 * sigma);
  LinkImpairmentOptions reordering;
  reordering.reorder = true;
  LinkImpairment shuffled(reordering);
  for (int k = 0; k < 100; ++k) shuffled.push({static_cast<std::uint8_t>(k)}, 0.001 * k);
  const auto out = shuffled.due(1.0);
  ASSERT_EQ(out.size(), 100u);
  int inversions = 0;
  for (std::size_t k = 1; k < out.size(); ++k) inversions += out[k][0] < out[k - 1][0] ? 1 : 0;
  EXPECT_GT(inversions, 10);
  std::string error;
  lossy.loss_probability = 1.0;
  EXPECT_FALSE(lossy.isValid(&error));
  EXPECT_NE(error.find("--link-loss"), std::string::npos);
}

TEST(Tlog, RecordsReadBackWithTheirTimes) {
  const fs::path path = fs::temp_directory_path() / ("quadtrack_tlog_" + std::to_string(::getpid()) + ".tlog");
  const MessageCatalog catalog;
  std::string error;
  {
    auto writer = TlogWriter::open(path.string(), &error);
    ASSERT_NE(writer, nullptr) << error;
    for (std::uint8_t k = 0; k < 5; ++k) {
      Heartbeat heartbeat;
      heartbeat.custom_mode = k;
      ASSERT_TRUE(writer->write(1'700'000'000'000'000ull + k, encodeMessage(heartbeat, {k, 1, 1}, catalog)));
    }
  }
  const std::vector<TlogRecord> records = readTlog(path.string());
  ASSERT_EQ(records.size(), 5u);
  for (std::uint8_t k = 0; k < 5; ++k) {
    EXPECT_EQ(records[k].time_us, 1'700'000'000'000'000ull + k);
    FrameParser parser(catalog);
    const auto frames = parser.feed(records[k].frame);
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(decodeMessage<Heartbeat>(frames[0], catalog)->custom_mode, k);
  }
  // A file cut in the middle of a record names the record.
  fs::resize_file(path, fs::file_size(path) - 3);
  try {
    readTlog(path.string());
    ADD_FAILURE() << "a cut-off tlog was read";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut off"), std::string::npos) << e.what();
  }
  fs::remove(path);
  EXPECT_EQ(TlogWriter::open("/nonexistent/dir/x.tlog", &error), nullptr);
  EXPECT_NE(error.find("/nonexistent/dir/x.tlog"), std::string::npos);
}

}  // namespace
}  // namespace quadtrack::mavlink
