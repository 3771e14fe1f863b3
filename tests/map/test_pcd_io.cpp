// Tests for the PCD reader and writer: round trips of every encoding, hand-written files with extra fields, and
// malformed or random input, which must always end in common::InputError and never in a crash.

#include "map/pcd_io.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/output_error.hpp"

namespace quadtrack::map {
namespace {

using common::InputError;

constexpr const char* kSource = "map.pcd";
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A PCD header whose lines can each be replaced, so malformed variants stay one-line edits.
struct HeaderSpec {
  std::string fields = "x y z";
  std::string size = "4 4 4";
  std::string type = "F F F";
  std::string count = "1 1 1";
  std::string width = "1";
  std::string height = "1";
  std::string points = "1";
  std::string data = "ascii";
};

// Line numbers: VERSION 1, FIELDS 2, SIZE 3, TYPE 4, COUNT 5, WIDTH 6, HEIGHT 7, VIEWPOINT 8, POINTS 9, DATA 10.
std::string pcdHeader(const HeaderSpec& spec) {
  return fmt::format(
      "VERSION 0.7\nFIELDS {}\nSIZE {}\nTYPE {}\nCOUNT {}\nWIDTH {}\nHEIGHT {}\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS {}\nDATA {}\n",
      spec.fields, spec.size, spec.type, spec.count, spec.width, spec.height, spec.points, spec.data);
}

HeaderSpec xyzSpec(std::size_t points, std::string data) {
  HeaderSpec spec;
  spec.width = std::to_string(points);
  spec.points = std::to_string(points);
  spec.data = std::move(data);
  return spec;
}

/// Appends a number's bytes in little-endian order, whatever the host order.
template <typename T>
void put(std::string& out, T value) {
  using Bits = std::conditional_t<sizeof(T) == 1, std::uint8_t,
                                  std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                                     std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  const auto bits = static_cast<std::uint64_t>(std::bit_cast<Bits>(value));
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xffu));
}

std::string bytesOf(std::initializer_list<unsigned> values) {
  std::string out;
  for (const unsigned v : values) out.push_back(static_cast<char>(v));
  return out;
}

/// A valid LZF stream made only of literal runs (at most 32 bytes each).
std::string literalLzf(std::string_view plain) {
  std::string out;
  for (std::size_t pos = 0; pos < plain.size(); pos += 32) {
    const std::size_t length = std::min<std::size_t>(32, plain.size() - pos);
    out.push_back(static_cast<char>(length - 1));
    out.append(plain.substr(pos, length));
  }
  return out;
}

/// binary_compressed payload: compressed size, uncompressed size, stream.
std::string compressedPayload(std::string_view stream, std::size_t uncompressed) {
  std::string out;
  put(out, static_cast<std::uint32_t>(stream.size()));
  put(out, static_cast<std::uint32_t>(uncompressed));
  out.append(stream);
  return out;
}

std::string errorOf(std::string_view bytes) {
  try {
    parsePcd(bytes, kSource);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

bool contains(const std::string& text, std::string_view part) { return text.find(part) != std::string::npos; }

std::string replaced(std::string text, std::string_view from, std::string_view to) {
  const std::size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// What the writer stores: each coordinate rounded to float32.
Eigen::Vector3d asFloat32(const Eigen::Vector3d& p) { return p.cast<float>().cast<double>(); }

std::vector<Eigen::Vector3d> samplePoints() {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> coordinate(-500.0, 500.0);
  std::vector<Eigen::Vector3d> points = {
      {0.0, 0.0, 0.0},       {-0.0, 1e-8, -1e-8},  {0.1, 0.2, 0.3},
      {1e30, -1e30, 3.0e38}, {1e-40, -1e-42, 7.0}, {123456.789, -98765.4321, 0.000123456789},
  };
  for (int i = 0; i < 500; ++i) points.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
  return points;
}

void expectSamePoints(const std::vector<Eigen::Vector3d>& actual, const std::vector<Eigen::Vector3d>& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < actual.size(); ++i) {
    EXPECT_EQ(actual[i], expected[i]) << "point " << i << ": " << actual[i].transpose() << " vs "
                                      << expected[i].transpose();
  }
}

/// Every test gets its own temporary folder, removed afterwards.
class PcdIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           fmt::format("quadtrack_pcd_io_{}_{:08x}", info->name(), std::random_device{}());
    std::filesystem::create_directories(dir_);
  }

  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::string path(std::string_view name) const { return (dir_ / name).string(); }

  void roundTrip(PcdEncoding encoding) {
    const std::vector<Eigen::Vector3d> points = samplePoints();
    const std::string file = path("cloud.pcd");
    writePcdFile(file, points, encoding);
    const PointCloud cloud = readPcdFile(file);
    std::vector<Eigen::Vector3d> expected;
    expected.reserve(points.size());
    for (const Eigen::Vector3d& p : points) expected.push_back(asFloat32(p));
    EXPECT_EQ(cloud.skipped_non_finite, 0u);
    expectSamePoints(cloud.points, expected);
  }

  std::filesystem::path dir_;
};

// ---------------------------------------------------------------------------------------------------------------
// Round trips

TEST_F(PcdIo, RoundTripAscii) { roundTrip(PcdEncoding::kAscii); }

TEST_F(PcdIo, RoundTripBinary) { roundTrip(PcdEncoding::kBinary); }

TEST_F(PcdIo, RoundTripBinaryCompressed) { roundTrip(PcdEncoding::kBinaryCompressed); }

TEST_F(PcdIo, RoundTripEmptyCloud) {
  for (const PcdEncoding encoding : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string file = path("empty.pcd");
    writePcdFile(file, {}, encoding);
    const PointCloud cloud = readPcdFile(file);
    EXPECT_TRUE(cloud.points.empty());
    EXPECT_EQ(cloud.skipped_non_finite, 0u);
  }
}

TEST_F(PcdIo, WriterProducesV07HeaderAndNonFiniteRoundTripsAsSkipped) {
  const std::string file = path("nan.pcd");
  writePcdFile(file, {{1.0, 2.0, 3.0}, {kNan, 0.0, 0.0}, {0.0, -kInf, 0.0}, {4.0, 5.0, 6.0}}, PcdEncoding::kAscii);
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(contains(text, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\n"))
      << text;
  EXPECT_TRUE(contains(text, "POINTS 4\nDATA ascii\n1 2 3\n")) << text;
  const PointCloud cloud = readPcdFile(file);
  EXPECT_EQ(cloud.skipped_non_finite, 2u);
  expectSamePoints(cloud.points, {{1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}});
}

// ---------------------------------------------------------------------------------------------------------------
// Hand-written files

TEST_F(PcdIo, AsciiExtraFieldsWithMixedTypes) {
  const std::string text =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS intensity x y z ring time\n"
      "SIZE 4 4 4 4 2 8\n"
      "TYPE F F F F U F\n"
      "COUNT 1 1 1 1 1 1\n"
      "WIDTH 3\n"
      "HEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 3\n"
      "DATA ascii\n"
      "0.5 1 2 3 7 1700000000.25\n"
      "12\t-1.5 +2.5 -3.5e1 65535 0\n"
      "255 4 5 6 0 -1\n";
  const PointCloud cloud = parsePcd(text, kSource);
  EXPECT_EQ(cloud.skipped_non_finite, 0u);
  expectSamePoints(cloud.points, {{1.0, 2.0, 3.0}, {-1.5, 2.5, -35.0}, {4.0, 5.0, 6.0}});
}

TEST_F(PcdIo, AsciiRgbAndCountThreeNormal) {
  const std::string text =
      "VERSION .7\n"
      "FIELDS x y z rgb normal curvature\n"
      "SIZE 4 4 4 4 4 4\n"
      "TYPE F F F F F F\n"
      "COUNT 1 1 1 1 3 1\n"
      "WIDTH 2\n"
      "HEIGHT 1\n"
      "POINTS 2\n"
      "DATA ascii\n"
      "1.25 2.5 3.75 4.2108e+06 0 0 1 0.01\n"
      "-1 -2 -3 1.0e-38 0.6 0.8 0 0\n";
  const PointCloud cloud = parsePcd(text, kSource);
  expectSamePoints(cloud.points, {{1.25, 2.5, 3.75}, {-1.0, -2.0, -3.0}});
  // One value too few on the second point: the normal's three values are all required.
  const std::string short_line = text.substr(0, text.rfind("-1 -2")) + "-1 -2 -3 1 0.6 0.8 0\n";
  EXPECT_EQ(errorOf(short_line), "map.pcd:11: point has 7 values, expected 8");
}

TEST_F(PcdIo, CommentsCrlfAndV06HeaderWithoutPoints) {
  const std::string text =
      "# written by an old tool\r\n"
      "VERSION 0.6\r\n"
      "  # indented comment\r\n"
      "\r\n"
      "FIELDS x y z\r\n"
      "SIZE 4 4 4\r\n"
      "TYPE F F F\r\n"
      "WIDTH 2\r\n"
      "HEIGHT 1\r\n"
      "DATA ascii\r\n"
      "1 2 3\r\n"
      "\r\n"
      "4 5 6\r\n"
      "\r\n";
  const PointCloud cloud = parsePcd(text, kSource);
  expectSamePoints(cloud.points, {{1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}});
}

TEST_F(PcdIo, AsciiF8Coordinates) {
  HeaderSpec spec = xyzSpec(2, "ascii");
  spec.size = "8 8 8";
  const std::string text = pcdHeader(spec) + "0.1 0.2 0.30000000000000004\n-1234567.123456789 1e-300 4e300\n";
  const PointCloud cloud = parsePcd(text, kSource);
  // Exact doubles: an F8 field must not pass through float.
  expectSamePoints(cloud.points, {{0.1, 0.2, 0.30000000000000004}, {-1234567.123456789, 1e-300, 4e300}});
}

TEST_F(PcdIo, BinaryF8AndIntegerCoordinatesAmongOtherFields) {
  HeaderSpec spec = xyzSpec(2, "binary");
  spec.fields = "pad x y z label";
  spec.size = "1 2 1 8 4";
  spec.type = "U I U F I";
  spec.count = "3 1 1 1 2";
  std::string text = pcdHeader(spec);
  // Point size 3 + 2 + 1 + 8 + 8 = 22 bytes: the doubles land on unaligned offsets.
  for (const auto& [x, y, z] : {std::tuple<std::int16_t, std::uint8_t, double>{-300, 200, 0.1},
                                std::tuple<std::int16_t, std::uint8_t, double>{32767, 0, -2.5e100}}) {
    text += "abc";
    put(text, x);
    put(text, y);
    put(text, z);
    put(text, std::int32_t{-1});
    put(text, std::int32_t{7});
  }
  const PointCloud cloud = parsePcd(text, kSource);
  expectSamePoints(cloud.points, {{-300.0, 200.0, 0.1}, {32767.0, 0.0, -2.5e100}});
}

TEST_F(PcdIo, BinaryAllIntegerWidths) {
  HeaderSpec spec = xyzSpec(1, "binary");
  spec.fields = "a x b y c z";
  spec.size = "8 1 2 4 4 8";
  spec.type = "I I U I U U";
  spec.count = "1 1 1 1 1 1";
  std::string text = pcdHeader(spec);
  put(text, std::int64_t{-5});
  put(text, std::int8_t{-128});
  put(text, std::uint16_t{65535});
  put(text, std::int32_t{-2000000000});
  put(text, std::uint32_t{4000000000u});
  put(text, std::uint64_t{1} << 40);
  const PointCloud cloud = parsePcd(text, kSource);
  expectSamePoints(cloud.points, {{-128.0, -2000000000.0, 1099511627776.0}});
}

TEST_F(PcdIo, AsciiNanPointsSkippedAndCounted) {
  HeaderSpec spec = xyzSpec(3, "ascii");
  spec.fields = "x y z intensity";
  spec.size = "4 4 4 4";
  spec.type = "F F F F";
  spec.count = "1 1 1 1";
  spec.height = "2";
  spec.points = "6";
  const std::string text = pcdHeader(spec) +
                           "1 2 3 nan\n"
                           "nan nan nan 0\n"
                           "4 5 6 1\n"
                           "7 NaN 9 1\n"
                           "inf 0 0 1\n"
                           "10 11 -12 nan\n";
  const PointCloud cloud = parsePcd(text, kSource);
  EXPECT_EQ(cloud.skipped_non_finite, 3u);
  expectSamePoints(cloud.points, {{1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}, {10.0, 11.0, -12.0}});
}

TEST_F(PcdIo, BinaryNanAndInfPointsSkipped) {
  std::string text = pcdHeader(xyzSpec(4, "binary"));
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(std::nanf(""), 0, 0),
                                  Eigen::Vector3f(0, 0, -std::numeric_limits<float>::infinity()),
                                  Eigen::Vector3f(4, 5, 6)}) {
    for (int axis = 0; axis < 3; ++axis) put(text, p[axis]);
  }
  const PointCloud cloud = parsePcd(text, kSource);
  EXPECT_EQ(cloud.skipped_non_finite, 2u);
  expectSamePoints(cloud.points, {{1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}});
}

TEST_F(PcdIo, CompressedDataIsFieldByField) {
  HeaderSpec spec = xyzSpec(3, "binary_compressed");
  spec.fields = "x intensity y z";
  spec.size = "4 2 8 4";
  spec.type = "F U F F";
  spec.count = "1 2 1 1";
  std::string plain;
  for (const float x : {1.0f, 2.0f, 3.0f}) put(plain, x);
  for (int i = 0; i < 6; ++i) put(plain, static_cast<std::uint16_t>(i));
  for (const double y : {0.1, 0.2, 0.3}) put(plain, y);
  for (const float z : {-1.0f, -2.0f, -3.0f}) put(plain, z);
  const std::string text = pcdHeader(spec) + compressedPayload(literalLzf(plain), plain.size());
  const PointCloud cloud = parsePcd(text, kSource);
  expectSamePoints(cloud.points, {{1.0, 0.1, -1.0}, {2.0, 0.2, -2.0}, {3.0, 0.3, -3.0}});
}

TEST_F(PcdIo, LzfShortBackReference) {
  // Two points, x = y = z = [1, 2]: the 8-byte pattern "1.0f 2.0f" once as a literal, then twice copied from 8
  // bytes back with the short form (ctrl 0xC0: length 6 + 2 = 8, offset (0 << 8 | 7) + 1 = 8).
  const std::string stream = bytesOf({0x07, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0xc0, 0x07, 0xc0, 0x07});
  const std::string text = pcdHeader(xyzSpec(2, "binary_compressed")) + compressedPayload(stream, 24);
  const PointCloud cloud = parsePcd(text, kSource);
  expectSamePoints(cloud.points, {{1.0, 1.0, 1.0}, {2.0, 2.0, 2.0}});
}

TEST_F(PcdIo, LzfLongOverlappingBackReference) {
  // Two points, all six values 1.0f: one 4-byte literal, then a 20-byte copy from 4 bytes back, which overlaps its
  // own output (ctrl 0xE0: length 7 + extra 11 + 2 = 20, offset (0 << 8 | 3) + 1 = 4).
  const std::string stream = bytesOf({0x03, 0x00, 0x00, 0x80, 0x3f, 0xe0, 0x0b, 0x03});
  const std::string text = pcdHeader(xyzSpec(2, "binary_compressed")) + compressedPayload(stream, 24);
  const PointCloud cloud = parsePcd(text, kSource);
  expectSamePoints(cloud.points, {{1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}});
}

TEST_F(PcdIo, LzfOffsetBeyondHighByteUsesBothOffsetBytes) {
  // 300 literal bytes, then a 9-byte copy from 300 back: offset 299 = (1 << 8) | 43, ctrl = (7 << 5) | 1.
  // One point with a 309-byte layout: x, y, z last so the copied bytes must land exactly.
  HeaderSpec spec = xyzSpec(1, "binary_compressed");
  spec.fields = "blob x y z";
  spec.size = "1 4 4 1";
  spec.type = "U F F U";
  spec.count = "300 1 1 1";
  std::string plain;
  for (int i = 0; i < 300; ++i) plain.push_back(static_cast<char>(i == 0 ? 0 : i % 7));
  std::string stream = literalLzf(plain);
  stream += bytesOf({0xe1, 0x00, 0x2b});  // length 7 + 0 + 2 = 9
  const std::string text = pcdHeader(spec) + compressedPayload(stream, 309);
  const PointCloud cloud = parsePcd(text, kSource);
  // Copied bytes are plain[0..8] = 00 01 02 03 04 05 06 00 01: x = bytes 0..3, y = 4..7, z = byte 8.
  const auto x = static_cast<double>(std::bit_cast<float>(std::uint32_t{0x03020100}));
  const auto y = static_cast<double>(std::bit_cast<float>(std::uint32_t{0x00060504}));
  expectSamePoints(cloud.points, {{x, y, 1.0}});
}

// ---------------------------------------------------------------------------------------------------------------
// Malformed input

struct BadCase {
  std::string name;
  std::string bytes;
  std::string expected;  ///< part of the message, after the source name
};

std::vector<BadCase> badCases() {
  const auto with = [](auto edit) {
    HeaderSpec spec = xyzSpec(1, "ascii");
    edit(spec);
    return pcdHeader(spec) + "1 2 3\n";
  };
  const std::string valid = with([](HeaderSpec&) {});
  std::vector<BadCase> cases = {
      {"empty", "", "map.pcd: file is empty"},
      {"binary junk", bytesOf({0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0x00}),
       "map.pcd:1: unknown header keyword '\\x89PNG': expected VERSION"},
      {"no DATA", "VERSION 0.7\nFIELDS x y z\n", "map.pcd: header ends without a DATA line"},
      {"unknown DATA", with([](HeaderSpec& s) { s.data = "zstd"; }),
       "map.pcd:10: DATA 'zstd' is unknown: expected DATA ascii, binary or binary_compressed"},
      {"DATA two words", with([](HeaderSpec& s) { s.data = "ascii binary"; }),
       "map.pcd:10: DATA 'ascii binary' is unknown"},
      {"SIZE count", with([](HeaderSpec& s) { s.size = "4 4"; }), "map.pcd:3: SIZE has 2 entries, FIELDS has 3"},
      {"TYPE count", with([](HeaderSpec& s) { s.type = "F F F F"; }), "map.pcd:4: TYPE has 4 entries, FIELDS has 3"},
      {"COUNT count", with([](HeaderSpec& s) { s.count = "1 1"; }), "map.pcd:5: COUNT has 2 entries, FIELDS has 3"},
      {"F2", with([](HeaderSpec& s) { s.size = "4 2 4"; }), "map.pcd:4: field 'y' has TYPE F with SIZE 2"},
      {"F1", with([](HeaderSpec& s) { s.size = "1 4 4"; }), "map.pcd:4: field 'x' has TYPE F with SIZE 1"},
      {"I3", with([](HeaderSpec& s) {
         s.size = "4 4 3";
         s.type = "F F I";
       }),
       "map.pcd:3: SIZE of field 'z' is 3: expected 1, 2, 4 or 8"},
      {"SIZE 16", with([](HeaderSpec& s) { s.size = "4 4 16"; }), "map.pcd:3: SIZE of field 'z' is 16"},
      {"SIZE word", with([](HeaderSpec& s) { s.size = "4 four 4"; }), "map.pcd:3: SIZE expects a whole number"},
      {"TYPE D", with([](HeaderSpec& s) { s.type = "F D F"; }), "map.pcd:4: TYPE of field 'y' is 'D'"},
      {"COUNT 0", with([](HeaderSpec& s) {
         s.fields = "x y z w";
         s.size = "4 4 4 4";
         s.type = "F F F F";
         s.count = "1 1 1 0";
       }),
       "map.pcd:5: COUNT of field 'w' is 0"},
      {"x COUNT 2", with([](HeaderSpec& s) { s.count = "2 1 1"; }), "map.pcd:5: field 'x' has COUNT 2"},
      {"missing z", with([](HeaderSpec& s) { s.fields = "x y intensity"; }), "map.pcd:2: FIELDS has no 'z'"},
      {"missing xyz", with([](HeaderSpec& s) { s.fields = "a b c"; }), "map.pcd:2: FIELDS has no 'x'"},
      {"duplicate x", with([](HeaderSpec& s) { s.fields = "x y x"; }), "map.pcd:2: FIELDS lists 'x' twice"},
      {"no fields", "FIELDS\nDATA ascii\n", "map.pcd:1: FIELDS lists no fields"},
      {"negative WIDTH", with([](HeaderSpec& s) { s.width = "-5"; }),
       "map.pcd:6: WIDTH expects a whole number >= 0, got '-5'"},
      {"huge WIDTH", with([](HeaderSpec& s) { s.width = "99999999999999999999999"; }), "map.pcd:6: WIDTH 9999"},
      {"WIDTH*HEIGHT overflow", with([](HeaderSpec& s) {
         s.width = "4294967296";
         s.height = "4294967296";
       }),
       "map.pcd:7: WIDTH*HEIGHT = 4294967296*4294967296 is too large"},
      {"POINTS mismatch", with([](HeaderSpec& s) {
         s.width = "640";
         s.height = "480";
         s.points = "100";
       }),
       "map.pcd:9: POINTS is 100 but WIDTH*HEIGHT is 640*480 = 307200"},
      {"WIDTH two values", with([](HeaderSpec& s) { s.width = "1 1"; }), "map.pcd:6: WIDTH has 2 values"},
      {"missing WIDTH", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nHEIGHT 1\nDATA ascii\n",
       "map.pcd:5: the header has no WIDTH line before DATA"},
      {"missing SIZE", "FIELDS x y z\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n",
       "map.pcd:5: the header has no SIZE line"},
      {"duplicate keyword", "FIELDS x y z\nFIELDS x y z\n", "map.pcd:2: second FIELDS line (the first is line 1)"},
      {"unknown keyword", "VERSION 0.7\nCOLOR red\n", "map.pcd:2: unknown header keyword 'COLOR'"},
      {"lower-case keyword", "version 0.7\n", "map.pcd:1: unknown header keyword 'version'"},
      {"VERSION 0.9", replaced(valid, "VERSION 0.7", "VERSION 0.9"), "map.pcd:1: VERSION '0.9' is not supported"},
      {"VIEWPOINT six", replaced(valid, "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 1 0 0"),
       "map.pcd:8: VIEWPOINT has 6 values, expected 7"},
      {"VIEWPOINT nan", replaced(valid, "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 nan 1 0 0 0"),
       "map.pcd:8: VIEWPOINT value 'nan' is not a finite number"},
      {"VIEWPOINT word", replaced(valid, "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 one 0 0 0"),
       "map.pcd:8: VIEWPOINT value 'one' is not a finite number"},
      {"ascii too many values", pcdHeader(xyzSpec(2, "ascii")) + "1 2 3\n4 5 6 7\n",
       "map.pcd:12: point has 4 values, expected 3"},
      {"ascii too few values", pcdHeader(xyzSpec(1, "ascii")) + "1 2\n", "map.pcd:11: point has 2 values, expected 3"},
      {"ascii not a number", pcdHeader(xyzSpec(1, "ascii")) + "1 2 3x\n",
       "map.pcd:11: value '3x' of field 'z' is not a number"},
      {"ascii out of range", pcdHeader(xyzSpec(1, "ascii")) + "1e999 2 3\n",
       "map.pcd:11: value '1e999' of field 'x' is not a number"},
      {"ascii too few points", pcdHeader(xyzSpec(3, "ascii")) + "1 2 3\n",
       "map.pcd: DATA ascii has 1 points, the header says 3"},
      {"ascii too many points", pcdHeader(xyzSpec(1, "ascii")) + "1 2 3\n4 5 6\n",
       "map.pcd:12: more points than the 1 the header says"},
      {"ascii huge POINTS", pcdHeader(xyzSpec(1000000000000000000, "ascii")) + "1 2 3\n",
       "map.pcd: DATA ascii has 1 points, the header says 1000000000000000000"},
      {"ascii huge COUNT", with([](HeaderSpec& s) {
         s.fields = "x y z n";
         s.size = "4 4 4 4";
         s.type = "F F F F";
         s.count = "1 1 1 1000000000000000000";
       }),
       "map.pcd:11: point has 3 values, expected 1000000000000000003"},
      {"COUNT overflow", with([](HeaderSpec& s) {
         s.fields = "x y z n";
         s.size = "4 4 4 8";
         s.type = "F F F F";
         s.count = "1 1 1 18446744073709551615";
       }),
       "map.pcd:5: field 'n' makes a point larger than any file can hold"},
      {"binary truncated", pcdHeader(xyzSpec(100, "binary")) + std::string(800, '\0'),
       "map.pcd: DATA binary needs 1200 bytes for 100 points, the file has 800 after the header"},
      {"binary huge POINTS", pcdHeader(xyzSpec(1000000000000000000, "binary")) + std::string(12, '\0'),
       "map.pcd: DATA binary needs 12000000000000000000 bytes"},
      {"binary POINTS overflow", pcdHeader(xyzSpec(std::numeric_limits<std::size_t>::max(), "binary")),
       "map.pcd: DATA binary claims 18446744073709551615 points of 12 bytes each"},
      {"compressed no sizes", pcdHeader(xyzSpec(1, "binary_compressed")) + "abc",
       "map.pcd: DATA binary_compressed needs 8 bytes of sizes after the header, the file has 3"},
      {"compressed empty stream", pcdHeader(xyzSpec(1, "binary_compressed")) + compressedPayload("", 12),
       "map.pcd: DATA binary_compressed claims 12 bytes from 0 compressed bytes"},
      {"compressed wrong uncompressed size",
       pcdHeader(xyzSpec(2, "binary_compressed")) + compressedPayload(literalLzf(std::string(12, '\0')), 12),
       "map.pcd: DATA binary_compressed says 12 uncompressed bytes, but 2 points of 12 bytes need 24"},
      {"compressed size beyond file", [] {
         std::string text = pcdHeader(xyzSpec(1, "binary_compressed"));
         put(text, std::uint32_t{1000});
         put(text, std::uint32_t{12});
         return text + literalLzf(std::string(12, '\0'));
       }(),
       "map.pcd: DATA binary_compressed says 1000 compressed bytes, the file has 13 after the size fields"},
      {"compressed absurd expansion", [] {
         std::string text = pcdHeader(xyzSpec(357913941, "binary_compressed"));
         put(text, std::uint32_t{3});
         put(text, std::uint32_t{4294967292u});
         return text + bytesOf({0x00, 0x00, 0xe0});
       }(),
       "map.pcd: DATA binary_compressed claims 4294967292 bytes from 3 compressed bytes; LZF expands at most 88 times"},
      {"lzf reference before start",
       pcdHeader(xyzSpec(1, "binary_compressed")) + compressedPayload(bytesOf({0x00, 0x41, 0x20, 0x05, 0x00}), 12),
       "map.pcd: LZF back-reference at compressed byte 4 reaches 6 bytes back, only 1 are decoded"},
      {"lzf literal past end",
       pcdHeader(xyzSpec(1, "binary_compressed")) + compressedPayload(bytesOf({0x1f, 1, 2}), 12),
       "map.pcd: LZF literal of 32 bytes at compressed byte 1 runs past the end of the data"},
      {"lzf output overflow",
       pcdHeader(xyzSpec(1, "binary_compressed")) + compressedPayload(literalLzf(std::string(13, 'a')), 12),
       "map.pcd: LZF data at compressed byte 1 writes past the 12 bytes"},
      {"lzf short output",
       pcdHeader(xyzSpec(1, "binary_compressed")) + compressedPayload(literalLzf(std::string(11, 'a')), 12),
       "map.pcd: LZF data decompresses to 11 bytes, the header of the data says 12"},
      {"lzf cut reference",
       pcdHeader(xyzSpec(1, "binary_compressed")) + compressedPayload(bytesOf({0x00, 0x41, 0xe0}), 12),
       "map.pcd: LZF data ends in the middle of a back-reference"},
  };
  return cases;
}

TEST_F(PcdIo, MalformedInputThrowsInputErrorNamingSource) {
  for (const BadCase& c : badCases()) {
    SCOPED_TRACE(c.name);
    EXPECT_THROW(parsePcd(c.bytes, kSource), InputError);
    const std::string message = errorOf(c.bytes);
    EXPECT_TRUE(contains(message, kSource)) << message;
    EXPECT_TRUE(contains(message, c.expected)) << "message: " << message << "\nexpected to contain: " << c.expected;
  }
}

TEST_F(PcdIo, ErrorMessagesSayLineAndExpectation) {
  HeaderSpec spec = xyzSpec(1, "ascii");
  spec.size = "4 4";
  EXPECT_EQ(errorOf(pcdHeader(spec) + "1 2 3\n"), "map.pcd:3: SIZE has 2 entries, FIELDS has 3");
  EXPECT_EQ(errorOf(pcdHeader(xyzSpec(100, "binary")) + std::string(800, '\0')),
            "map.pcd: DATA binary needs 1200 bytes for 100 points, the file has 800 after the header");
  // Unprintable header bytes are escaped and long junk is cut, so messages stay one readable line.
  const std::string message = errorOf(std::string(1000, '\x01'));
  EXPECT_TRUE(contains(message, "map.pcd:1: unknown header keyword '\\x01\\x01")) << message;
  EXPECT_LT(message.size(), 300u);
}

// ---------------------------------------------------------------------------------------------------------------
// Random input: every outcome is a parsed cloud or an InputError naming the source

void expectParsesOrThrows(const std::string& bytes, std::size_t iteration) {
  try {
    const PointCloud cloud = parsePcd(bytes, kSource);
    for (const Eigen::Vector3d& p : cloud.points) ASSERT_TRUE(p.allFinite()) << "iteration " << iteration;
  } catch (const InputError& e) {
    ASSERT_TRUE(contains(e.what(), kSource)) << "iteration " << iteration << ": " << e.what();
  } catch (const std::exception& e) {
    FAIL() << "iteration " << iteration << ": unexpected exception " << e.what();
  } catch (...) {
    FAIL() << "iteration " << iteration << ": unexpected non-standard exception";
  }
}

TEST_F(PcdIo, RandomBytesParseOrThrow) {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> length(0, 400);
  for (std::size_t i = 0; i < 2000; ++i) {
    std::string bytes;
    const std::size_t n = length(rng);
    for (std::size_t k = 0; k < n; ++k) bytes.push_back(static_cast<char>(byte(rng)));
    ASSERT_NO_FATAL_FAILURE(expectParsesOrThrows(bytes, i));
  }
}

TEST_F(PcdIo, RandomHeaderTokensParseOrThrow) {
  // Header-shaped noise reaches the later checks that plain random bytes never get past.
  const std::vector<std::string> words = {
      "VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA", "ascii",
      "binary", "binary_compressed", "x", "y", "z", "rgb", "1", "2", "3", "4", "8", "0", "-1", "F", "I", "U", "nan",
      "0.7", "#", "18446744073709551615", "4294967296", "1e999", "+1", ".5", "\n", "\n", "\n", " ", "\t", "\r\n",
      std::string(1, '\0')};
  std::mt19937 rng(77);
  std::uniform_int_distribution<std::size_t> pick(0, words.size() - 1);
  std::uniform_int_distribution<std::size_t> length(0, 80);
  std::uniform_int_distribution<int> byte(0, 255);
  for (std::size_t i = 0; i < 3000; ++i) {
    std::string bytes;
    const std::size_t n = length(rng);
    for (std::size_t k = 0; k < n; ++k) bytes += words[pick(rng)] + " ";
    for (std::size_t k = 0; k < n % 13; ++k) bytes.push_back(static_cast<char>(byte(rng)));
    ASSERT_NO_FATAL_FAILURE(expectParsesOrThrows(bytes, i));
  }
}

std::string mutate(std::string bytes, std::mt19937& rng) {
  std::uniform_int_distribution<int> kind(0, 5);
  std::uniform_int_distribution<int> byte(0, 255);
  const auto at = [&](std::size_t size) { return std::uniform_int_distribution<std::size_t>(0, size)(rng); };
  const int edits = 1 + kind(rng) % 3;
  for (int e = 0; e < edits; ++e) {
    const std::size_t pos = at(bytes.size());
    switch (kind(rng)) {
      case 0:
        if (pos < bytes.size()) bytes[pos] = static_cast<char>(byte(rng));
        break;
      case 1: bytes.insert(pos, 1, static_cast<char>(byte(rng))); break;
      case 2: bytes.erase(pos, at(16)); break;
      case 3: bytes.resize(pos); break;
      case 4: bytes.insert(pos, bytes.substr(at(bytes.size()), at(24))); break;
      default: bytes.insert(pos, "99999999999"); break;
    }
  }
  return bytes;
}

TEST_F(PcdIo, MutatedFilesParseOrThrow) {
  std::vector<std::string> originals;
  std::vector<Eigen::Vector3d> points;
  // 200 points so that most mutations land in the data section rather than the header.
  points.reserve(200);
  for (int i = 0; i < 200; ++i) points.emplace_back(i * 0.5, -i, i % 3 == 0 ? kNan : 1000.0 + i);
  for (const PcdEncoding encoding : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string file = path("original.pcd");
    writePcdFile(file, points, encoding);
    std::ifstream in(file, std::ios::binary);
    originals.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_NO_THROW(parsePcd(originals.back(), kSource));
  }
  originals.push_back(pcdHeader(xyzSpec(2, "binary_compressed")) +
                      compressedPayload(bytesOf({0x03, 0x00, 0x00, 0x80, 0x3f, 0xe0, 0x0b, 0x03}), 24));
  std::mt19937 rng(9001);
  std::size_t iteration = 0;
  for (const std::string& original : originals) {
    for (int i = 0; i < 1500; ++i, ++iteration) {
      ASSERT_NO_FATAL_FAILURE(expectParsesOrThrows(mutate(original, rng), iteration));
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Files

TEST_F(PcdIo, ReadMissingFileNamesPath) {
  const std::string file = path("missing.pcd");
  EXPECT_THROW(readPcdFile(file), InputError);
  try {
    readPcdFile(file);
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), file)) << e.what();
  }
}

TEST_F(PcdIo, ReadDirectoryThrows) {
  EXPECT_THROW(readPcdFile(dir_.string()), InputError);
}

TEST_F(PcdIo, ParseErrorsFromFilesNameTheFile) {
  const std::string file = path("bad.pcd");
  {
    std::ofstream out(file, std::ios::binary);
    out << "VERSION 0.7\nFIELDS x y\n";
  }
  try {
    readPcdFile(file);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), file + ": header ends without a DATA line")) << e.what();
  }
}

TEST_F(PcdIo, WriteToMissingDirectoryThrows) {
  const std::string file = path("no/such/dir/cloud.pcd");
  EXPECT_THROW(writePcdFile(file, {{1.0, 2.0, 3.0}}, PcdEncoding::kBinary), common::OutputError);
  try {
    writePcdFile(file, {{1.0, 2.0, 3.0}}, PcdEncoding::kAscii);
    ADD_FAILURE() << "no error for a missing folder";
  } catch (const common::OutputError& e) {
    EXPECT_TRUE(contains(e.what(), file)) << e.what();
    EXPECT_TRUE(contains(e.what(), "No such file or directory")) << e.what();
  }
}

}  // namespace
}  // namespace quadtrack::map
