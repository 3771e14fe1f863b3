#include "map/pcd_io.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <optional>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "common/file_io.hpp"
#include "common/input_error.hpp"

namespace quadtrack::map {
namespace {

using common::InputError;

constexpr std::size_t kSizeMax = std::numeric_limits<std::size_t>::max();

// LZF's densest item is a 3-byte back-reference producing 264 bytes, so no stream expands more than 88 times.
// A claimed uncompressed size above that is rejected before the output buffer is allocated.
constexpr std::size_t kLzfMaxExpansion = 88;
constexpr std::size_t kLzfMaxLiteral = 32;

template <typename... Args>
[[noreturn]] void fail(const std::string& source, fmt::format_string<Args...> format, Args&&... args) {
  throw InputError(fmt::format("{}: {}", source, fmt::format(format, std::forward<Args>(args)...)));
}

template <typename... Args>
[[noreturn]] void failAt(const std::string& source, std::size_t line, fmt::format_string<Args...> format,
                         Args&&... args) {
  throw InputError(fmt::format("{}:{}: {}", source, line, fmt::format(format, std::forward<Args>(args)...)));
}

std::optional<std::size_t> checkedMul(std::size_t a, std::size_t b) {
  if (a != 0 && b > kSizeMax / a) return std::nullopt;
  return a * b;
}

std::optional<std::size_t> checkedAdd(std::size_t a, std::size_t b) {
  if (b > kSizeMax - a) return std::nullopt;
  return a + b;
}

// Header text may be binary junk; messages show at most 32 characters of it with unprintable bytes escaped, so
// an error never carries control characters to the terminal.
std::string printable(std::string_view text) {
  constexpr std::size_t kMaxShown = 32;
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (text.size() > kMaxShown) out += "...";
  return out;
}

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Hands out the whitespace-separated tokens of one line, one at a time, without allocating.
class Tokenizer {
 public:
  explicit Tokenizer(std::string_view text) : rest_(text) {}

  std::optional<std::string_view> next() {
    while (!rest_.empty() && isBlank(rest_.front())) rest_.remove_prefix(1);
    if (rest_.empty()) return std::nullopt;
    std::size_t end = 0;
    while (end < rest_.size() && !isBlank(rest_[end])) ++end;
    const std::string_view token = rest_.substr(0, end);
    rest_.remove_prefix(end);
    return token;
  }

  /// Tokens left on the line (used only to word an error message).
  std::size_t remaining() {
    std::size_t n = 0;
    while (next()) ++n;
    return n;
  }

 private:
  std::string_view rest_;
};

std::vector<std::string_view> tokenize(std::string_view line) {
  std::vector<std::string_view> tokens;
  Tokenizer tokenizer(line);
  while (const auto token = tokenizer.next()) tokens.push_back(*token);
  return tokens;
}

std::string joined(const std::vector<std::string_view>& tokens) {
  std::string out;
  for (const std::string_view token : tokens) {
    if (!out.empty()) out += ' ';
    out += token;
  }
  return out;
}

/// One line of the input (without its '\n') and the offset where the following line starts.
struct Line {
  std::string_view text;
  std::size_t next = 0;
};

Line lineAt(std::string_view bytes, std::size_t pos) {
  const std::size_t newline = bytes.find('\n', pos);
  if (newline == std::string_view::npos) return {bytes.substr(pos), bytes.size()};
  return {bytes.substr(pos, newline - pos), newline + 1};
}

// ---------------------------------------------------------------------------------------------------------------
// Header

/// Header keywords, in the order the format lists them (and kKeywordNames spells them).
enum class Keyword : std::size_t {
  kVersion,
  kFields,
  kSize,
  kType,
  kCount,
  kWidth,
  kHeight,
  kViewpoint,
  kPoints,
  kData
};

constexpr std::array<std::string_view, 10> kKeywordNames = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                            "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

/// The values of one header keyword and its 1-based line; line 0 means the keyword did not appear.
struct HeaderEntry {
  std::vector<std::string_view> values;
  std::size_t line = 0;
};

/// The header as written, before any value is interpreted.
struct RawHeader {
  std::array<HeaderEntry, kKeywordNames.size()> entries;
  std::size_t data_offset = 0;  ///< first byte after the DATA line
  std::size_t data_line = 0;    ///< line number of the DATA line

  const HeaderEntry& operator[](Keyword k) const { return entries[static_cast<std::size_t>(k)]; }
  HeaderEntry& operator[](Keyword k) { return entries[static_cast<std::size_t>(k)]; }
};

Keyword keywordOf(std::string_view token, const std::string& source, std::size_t line) {
  for (std::size_t i = 0; i < kKeywordNames.size(); ++i) {
    if (token == kKeywordNames[i]) return static_cast<Keyword>(i);
  }
  failAt(source, line,
         "unknown header keyword '{}': expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS "
         "or DATA",
         printable(token));
}

// Scans lines up to and including DATA; everything after that line is data and is never tokenized.
RawHeader scanHeader(std::string_view bytes, const std::string& source) {
  if (bytes.empty()) fail(source, "file is empty: expected a PCD header");
  RawHeader raw;
  std::size_t pos = 0;
  std::size_t number = 0;
  while (pos < bytes.size()) {
    const Line line = lineAt(bytes, pos);
    pos = line.next;
    ++number;
    const std::vector<std::string_view> tokens = tokenize(line.text);
    if (tokens.empty() || tokens.front().front() == '#') continue;
    const Keyword keyword = keywordOf(tokens.front(), source, number);
    HeaderEntry& entry = raw[keyword];
    if (entry.line != 0) {
      failAt(source, number, "second {} line (the first is line {})", tokens.front(), entry.line);
    }
    entry.values.assign(tokens.begin() + 1, tokens.end());
    entry.line = number;
    if (keyword == Keyword::kData) {
      raw.data_offset = pos;
      raw.data_line = number;
      return raw;
    }
  }
  fail(source, "header ends without a DATA line (expected DATA ascii, binary or binary_compressed)");
}

const HeaderEntry& require(const RawHeader& raw, Keyword keyword, const std::string& source) {
  const HeaderEntry& entry = raw[keyword];
  if (entry.line == 0) {
    failAt(source, raw.data_line, "the header has no {} line before DATA",
           kKeywordNames[static_cast<std::size_t>(keyword)]);
  }
  return entry;
}

std::size_t parseWhole(std::string_view token, std::string_view what, const std::string& source, std::size_t line) {
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error == std::errc::result_out_of_range) {
    failAt(source, line, "{} {} is too large: expected at most {}", what, printable(token), kSizeMax);
  }
  if (error != std::errc() || end != token.data() + token.size() || value > kSizeMax) {
    failAt(source, line, "{} expects a whole number >= 0, got '{}'", what, printable(token));
  }
  return static_cast<std::size_t>(value);
}

std::size_t singleWhole(const HeaderEntry& entry, std::string_view keyword, const std::string& source) {
  if (entry.values.size() != 1) {
    failAt(source, entry.line, "{} has {} values, expected 1", keyword, entry.values.size());
  }
  return parseWhole(entry.values.front(), keyword, source, entry.line);
}

void checkVersion(const RawHeader& raw, const std::string& source) {
  const HeaderEntry& entry = raw[Keyword::kVersion];
  if (entry.line == 0) return;  // some old writers omit it; the remaining keywords say enough
  if (entry.values.size() == 1) {
    const std::string_view v = entry.values.front();
    if (v == "0.7" || v == ".7" || v == "0.6" || v == ".6") return;
  }
  failAt(source, entry.line, "VERSION '{}' is not supported: expected 0.6 or 0.7", printable(joined(entry.values)));
}

/// One field of a point as the header declares it.
struct Field {
  std::string_view name;
  std::size_t size = 0;
  char type = 0;
  std::size_t count = 1;
  std::size_t offset = 0;  ///< bytes before this field in a packed point
};

const HeaderEntry& perField(const RawHeader& raw, Keyword keyword, std::size_t fields, const std::string& source) {
  const HeaderEntry& entry = require(raw, keyword, source);
  if (entry.values.size() != fields) {
    failAt(source, entry.line, "{} has {} entries, FIELDS has {}", kKeywordNames[static_cast<std::size_t>(keyword)],
           entry.values.size(), fields);
  }
  return entry;
}

void readSizes(const RawHeader& raw, std::vector<Field>& fields, const std::string& source) {
  const HeaderEntry& entry = perField(raw, Keyword::kSize, fields.size(), source);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::size_t size = parseWhole(entry.values[i], "SIZE", source, entry.line);
    if (size != 1 && size != 2 && size != 4 && size != 8) {
      failAt(source, entry.line, "SIZE of field '{}' is {}: expected 1, 2, 4 or 8", printable(fields[i].name), size);
    }
    fields[i].size = size;
  }
}

void readTypes(const RawHeader& raw, std::vector<Field>& fields, const std::string& source) {
  const HeaderEntry& entry = perField(raw, Keyword::kType, fields.size(), source);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string_view type = entry.values[i];
    if (type != "I" && type != "U" && type != "F") {
      failAt(source, entry.line, "TYPE of field '{}' is '{}': expected I, U or F", printable(fields[i].name),
             printable(type));
    }
    // There is no 1- or 2-byte float in PCD (PCL has no such type either).
    if (type == "F" && fields[i].size != 4 && fields[i].size != 8) {
      failAt(source, entry.line, "field '{}' has TYPE F with SIZE {}: F needs SIZE 4 or 8", printable(fields[i].name),
             fields[i].size);
    }
    fields[i].type = type.front();
  }
}

void readCounts(const RawHeader& raw, std::vector<Field>& fields, const std::string& source) {
  if (raw[Keyword::kCount].line == 0) return;  // optional: every field then holds one value
  const HeaderEntry& entry = perField(raw, Keyword::kCount, fields.size(), source);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::size_t count = parseWhole(entry.values[i], "COUNT", source, entry.line);
    if (count == 0) {
      failAt(source, entry.line, "COUNT of field '{}' is 0: expected 1 or more", printable(fields[i].name));
    }
    fields[i].count = count;
  }
}

std::vector<Field> readFields(const RawHeader& raw, const std::string& source) {
  const HeaderEntry& entry = require(raw, Keyword::kFields, source);
  if (entry.values.empty()) failAt(source, entry.line, "FIELDS lists no fields: expected at least x y z");
  std::vector<Field> fields(entry.values.size());
  for (std::size_t i = 0; i < fields.size(); ++i) fields[i].name = entry.values[i];
  readSizes(raw, fields, source);
  readTypes(raw, fields, source);
  readCounts(raw, fields, source);
  return fields;
}

/// Indices of the x, y and z fields; each must appear exactly once with COUNT 1.
std::array<std::size_t, 3> findXyz(const std::vector<Field>& fields, const RawHeader& raw, const std::string& source) {
  constexpr std::array<std::string_view, 3> kNames = {"x", "y", "z"};
  const std::size_t fields_line = raw[Keyword::kFields].line;
  std::array<std::size_t, 3> found{};
  for (std::size_t axis = 0; axis < kNames.size(); ++axis) {
    std::optional<std::size_t> index;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].name != kNames[axis]) continue;
      if (index) failAt(source, fields_line, "FIELDS lists '{}' twice", kNames[axis]);
      index = i;
    }
    if (!index) failAt(source, fields_line, "FIELDS has no '{}': x, y and z are required", kNames[axis]);
    if (fields[*index].count != 1) {
      failAt(source, raw[Keyword::kCount].line, "field '{}' has COUNT {}: x, y and z need COUNT 1", kNames[axis],
             fields[*index].count);
    }
    found[axis] = *index;
  }
  return found;
}

std::size_t readPointCount(const RawHeader& raw, const std::string& source) {
  const std::size_t width = singleWhole(require(raw, Keyword::kWidth, source), "WIDTH", source);
  const HeaderEntry& height_entry = require(raw, Keyword::kHeight, source);
  const std::size_t height = singleWhole(height_entry, "HEIGHT", source);
  const auto product = checkedMul(width, height);
  if (!product) failAt(source, height_entry.line, "WIDTH*HEIGHT = {}*{} is too large", width, height);
  const HeaderEntry& points_entry = raw[Keyword::kPoints];
  if (points_entry.line == 0) return *product;  // v0.6 headers have no POINTS
  const std::size_t points = singleWhole(points_entry, "POINTS", source);
  if (points != *product) {
    failAt(source, points_entry.line, "POINTS is {} but WIDTH*HEIGHT is {}*{} = {}", points, width, height, *product);
  }
  return points;
}

void checkViewpoint(const RawHeader& raw, const std::string& source) {
  const HeaderEntry& entry = raw[Keyword::kViewpoint];
  if (entry.line == 0) return;
  if (entry.values.size() != 7) {
    failAt(source, entry.line, "VIEWPOINT has {} values, expected 7 (tx ty tz qw qx qy qz)", entry.values.size());
  }
  for (const std::string_view token : entry.values) {
    double value = 0.0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(value)) {
      failAt(source, entry.line, "VIEWPOINT value '{}' is not a finite number", printable(token));
    }
  }
}

PcdEncoding readEncoding(const RawHeader& raw, const std::string& source) {
  const HeaderEntry& entry = raw[Keyword::kData];
  if (entry.values.size() == 1) {
    const std::string_view kind = entry.values.front();
    if (kind == "ascii") return PcdEncoding::kAscii;
    if (kind == "binary") return PcdEncoding::kBinary;
    if (kind == "binary_compressed") return PcdEncoding::kBinaryCompressed;
  }
  failAt(source, entry.line, "DATA '{}' is unknown: expected DATA ascii, binary or binary_compressed",
         printable(joined(entry.values)));
}

/// Everything the data readers need, validated.
struct Header {
  std::vector<Field> fields;
  std::array<std::size_t, 3> xyz{};  ///< indices of the x, y, z fields
  std::size_t points = 0;
  std::size_t point_size = 0;        ///< bytes of one packed point
  std::size_t values_per_point = 0;  ///< numbers on one ascii line
  PcdEncoding encoding = PcdEncoding::kAscii;
  std::size_t data_offset = 0;
  std::size_t first_data_line = 0;
};

// Offsets and totals use checked arithmetic: COUNT values come from the file and may be absurd.
void computeLayout(Header& header, const RawHeader& raw, const std::string& source) {
  std::size_t offset = 0;
  std::size_t values = 0;
  for (Field& field : header.fields) {
    field.offset = offset;
    const auto bytes = checkedMul(field.size, field.count);
    const auto next_offset = bytes ? checkedAdd(offset, *bytes) : std::nullopt;
    const auto next_values = checkedAdd(values, field.count);
    if (!next_offset || !next_values) {
      failAt(source, raw[Keyword::kCount].line, "field '{}' makes a point larger than any file can hold",
             printable(field.name));
    }
    offset = *next_offset;
    values = *next_values;
  }
  header.point_size = offset;
  header.values_per_point = values;
}

Header parseHeader(std::string_view bytes, const std::string& source) {
  const RawHeader raw = scanHeader(bytes, source);
  checkVersion(raw, source);
  Header header;
  header.fields = readFields(raw, source);
  header.xyz = findXyz(header.fields, raw, source);
  computeLayout(header, raw, source);
  header.points = readPointCount(raw, source);
  checkViewpoint(raw, source);
  header.encoding = readEncoding(raw, source);
  header.data_offset = raw.data_offset;
  header.first_data_line = raw.data_line + 1;
  return header;
}

// ---------------------------------------------------------------------------------------------------------------
// Data

void addPoint(PointCloud& cloud, const Eigen::Vector3d& point) {
  if (point.allFinite()) {
    cloud.points.push_back(point);
  } else {
    ++cloud.skipped_non_finite;
  }
}

// double -> float is undefined behaviour outside float's range; IEEE rounding gives infinity there, so do that.
float toFloat32(double value) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (value > kMax) return std::numeric_limits<float>::infinity();
  if (value < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

// An ascii value of an F4 field is a float32, as in a binary file: rounding it keeps ascii and binary files of the
// same cloud identical after reading.
double asFieldValue(double value, const Field& field) {
  if (field.type == 'F' && field.size == 4) return static_cast<double>(toFloat32(value));
  return value;
}

/// Parses one ascii value; "nan" and "inf" are accepted (organized clouds mark missing points with nan). Numbers
/// outside double's range ("1e999", "1e-999") are rejected too: from_chars cannot tell overflow from underflow.
std::optional<double> parseNumber(std::string_view token) {
  // from_chars rejects a leading '+'; strip it only before a digit or a point ("+-1" stays invalid).
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

Eigen::Vector3d parseAsciiPoint(std::string_view text, const Header& header, const std::string& source,
                                std::size_t line) {
  Tokenizer tokens(text);
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::size_t seen = 0;
  for (std::size_t f = 0; f < header.fields.size(); ++f) {
    const Field& field = header.fields[f];
    for (std::size_t k = 0; k < field.count; ++k, ++seen) {
      const auto token = tokens.next();
      if (!token) failAt(source, line, "point has {} values, expected {}", seen, header.values_per_point);
      const auto value = parseNumber(*token);
      if (!value) {
        failAt(source, line, "value '{}' of field '{}' is not a number (or is out of range)", printable(*token),
               printable(field.name));
      }
      for (std::size_t axis = 0; axis < 3; ++axis) {
        if (header.xyz[axis] == f) point[static_cast<Eigen::Index>(axis)] = asFieldValue(*value, field);
      }
    }
  }
  const std::size_t extra = tokens.remaining();
  if (extra != 0) failAt(source, line, "point has {} values, expected {}", seen + extra, header.values_per_point);
  return point;
}

PointCloud readAscii(std::string_view data, const Header& header, const std::string& source) {
  PointCloud cloud;
  // Every ascii point takes at least two bytes ("0\n"), which bounds the reservation by the bytes present.
  cloud.points.reserve(std::min(header.points, data.size() / 2 + 1));
  std::size_t read = 0;
  std::size_t pos = 0;
  for (std::size_t number = header.first_data_line; pos < data.size(); ++number) {
    const Line line = lineAt(data, pos);
    pos = line.next;
    if (!Tokenizer(line.text).next()) continue;  // blank lines, typically a trailing one
    if (read == header.points) failAt(source, number, "more points than the {} the header says", header.points);
    addPoint(cloud, parseAsciiPoint(line.text, header, source, number));
    ++read;
  }
  if (read != header.points) fail(source, "DATA ascii has {} points, the header says {}", read, header.points);
  return cloud;
}

// Assembles little-endian bytes one by one: alignment-safe, and correct on any host byte order.
double decodeValue(const char* bytes, const Field& field) {
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < field.size; ++i) {
    bits |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  }
  if (field.type == 'F') {
    if (field.size == 4) return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
    return std::bit_cast<double>(bits);
  }
  if (field.type == 'U') return static_cast<double>(bits);
  const unsigned shift = static_cast<unsigned>(64 - 8 * field.size);  // sign-extend from the field's width
  return static_cast<double>(static_cast<std::int64_t>(bits << shift) >> shift);
}

std::size_t dataBytes(const Header& header, std::string_view kind, const std::string& source) {
  const auto bytes = checkedMul(header.points, header.point_size);
  if (!bytes) {
    fail(source, "DATA {} claims {} points of {} bytes each, more than any file can hold", kind, header.points,
         header.point_size);
  }
  return *bytes;
}

PointCloud readBinary(std::string_view data, const Header& header, const std::string& source) {
  const std::size_t needed = dataBytes(header, "binary", source);
  if (data.size() < needed) {
    fail(source, "DATA binary needs {} bytes for {} points, the file has {} after the header", needed, header.points,
         data.size());
  }
  PointCloud cloud;
  cloud.points.reserve(header.points);
  for (std::size_t i = 0; i < header.points; ++i) {
    const char* point = data.data() + i * header.point_size;
    Eigen::Vector3d p;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const Field& field = header.fields[header.xyz[axis]];
      p[static_cast<Eigen::Index>(axis)] = decodeValue(point + field.offset, field);
    }
    addPoint(cloud, p);
  }
  return cloud;
}

/// Decodes an LZF stream into exactly `expected` bytes, checking every read and write against its buffer.
class LzfDecoder {
 public:
  LzfDecoder(std::string_view in, std::size_t expected, const std::string& source)
      : in_(in), out_(expected, '\0'), source_(source) {}

  std::string run() && {
    while (ip_ < in_.size()) {
      const std::size_t ctrl = nextByte();
      if (ctrl < kLzfMaxLiteral) {
        literal(ctrl + 1);
      } else {
        backReference(ctrl);
      }
    }
    if (op_ != out_.size()) {
      fail(source_, "LZF data decompresses to {} bytes, the header of the data says {}", op_, out_.size());
    }
    return std::move(out_);
  }

 private:
  std::size_t nextByte() {
    if (ip_ >= in_.size()) fail(source_, "LZF data ends in the middle of a back-reference");
    return static_cast<unsigned char>(in_[ip_++]);
  }

  void reserveOutput(std::size_t length) const {
    if (length > out_.size() - op_) {
      fail(source_, "LZF data at compressed byte {} writes past the {} bytes the data header says", ip_, out_.size());
    }
  }

  void literal(std::size_t length) {
    if (length > in_.size() - ip_) {
      fail(source_, "LZF literal of {} bytes at compressed byte {} runs past the end of the data", length, ip_);
    }
    reserveOutput(length);
    std::memcpy(out_.data() + op_, in_.data() + ip_, length);
    ip_ += length;
    op_ += length;
  }

  void backReference(std::size_t ctrl) {
    std::size_t length = ctrl >> 5;
    if (length == 7) length += nextByte();
    length += 2;
    const std::size_t distance = (((ctrl & 31u) << 8) | nextByte()) + 1;
    if (distance > op_) {
      fail(source_, "LZF back-reference at compressed byte {} reaches {} bytes back, only {} are decoded", ip_,
           distance, op_);
    }
    reserveOutput(length);
    // Byte by byte on purpose: when distance < length the source overlaps the output and repeats a pattern.
    for (std::size_t i = 0; i < length; ++i, ++op_) out_[op_] = out_[op_ - distance];
  }

  std::string_view in_;
  std::string out_;
  const std::string& source_;
  std::size_t ip_ = 0;
  std::size_t op_ = 0;
};

std::uint32_t readLe32(std::string_view data, std::size_t at) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    value |= static_cast<std::uint32_t>(static_cast<unsigned char>(data[at + i])) << (8 * i);
  }
  return value;
}

std::string decompress(std::string_view data, const Header& header, const std::string& source) {
  constexpr std::size_t kSizeFields = 8;
  if (data.size() < kSizeFields) {
    fail(source, "DATA binary_compressed needs {} bytes of sizes after the header, the file has {}", kSizeFields,
         data.size());
  }
  const std::size_t compressed = readLe32(data, 0);
  const std::size_t uncompressed = readLe32(data, 4);
  const std::string_view payload = data.substr(kSizeFields);
  if (compressed > payload.size()) {
    fail(source, "DATA binary_compressed says {} compressed bytes, the file has {} after the size fields", compressed,
         payload.size());
  }
  const std::size_t needed = dataBytes(header, "binary_compressed", source);
  if (uncompressed != needed) {
    fail(source, "DATA binary_compressed says {} uncompressed bytes, but {} points of {} bytes need {}", uncompressed,
         header.points, header.point_size, needed);
  }
  if (uncompressed > compressed * kLzfMaxExpansion) {
    fail(source, "DATA binary_compressed claims {} bytes from {} compressed bytes; LZF expands at most {} times",
         uncompressed, compressed, kLzfMaxExpansion);
  }
  return LzfDecoder(payload.substr(0, compressed), uncompressed, source).run();
}

// binary_compressed stores fields one after another ("all x, then all y, ..."), not point by point.
PointCloud readCompressed(std::string_view data, const Header& header, const std::string& source) {
  const std::string plain = decompress(data, header, source);
  PointCloud cloud;
  cloud.points.reserve(header.points);
  for (std::size_t i = 0; i < header.points; ++i) {
    Eigen::Vector3d p;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const Field& field = header.fields[header.xyz[axis]];
      const std::size_t at = header.points * field.offset + i * field.size;
      p[static_cast<Eigen::Index>(axis)] = decodeValue(plain.data() + at, field);
    }
    addPoint(cloud, p);
  }
  return cloud;
}

// ---------------------------------------------------------------------------------------------------------------
// Files and writing

std::string_view encodingName(PcdEncoding encoding) {
  switch (encoding) {
    case PcdEncoding::kAscii: return "ascii";
    case PcdEncoding::kBinary: return "binary";
    case PcdEncoding::kBinaryCompressed: return "binary_compressed";
  }
  return "ascii";
}

std::string headerText(std::size_t points, PcdEncoding encoding) {
  return fmt::format(
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z\n"
      "SIZE 4 4 4\n"
      "TYPE F F F\n"
      "COUNT 1 1 1\n"
      "WIDTH {}\n"
      "HEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS {}\n"
      "DATA {}\n",
      points, points, encodingName(encoding));
}

void appendLe32(std::string& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xffu));
}

void appendFloat(std::string& out, double value) { appendLe32(out, std::bit_cast<std::uint32_t>(toFloat32(value))); }

std::string asciiBody(const std::vector<Eigen::Vector3d>& points) {
  std::string out;
  auto sink = std::back_inserter(out);
  // 9 significant digits are enough for any float32 to read back as the same float32.
  for (const Eigen::Vector3d& p : points) {
    fmt::format_to(sink, "{:.9g} {:.9g} {:.9g}\n", toFloat32(p.x()), toFloat32(p.y()), toFloat32(p.z()));
  }
  return out;
}

std::string binaryBody(const std::vector<Eigen::Vector3d>& points) {
  std::string out;
  out.reserve(points.size() * 12);
  for (const Eigen::Vector3d& p : points) {
    for (Eigen::Index axis = 0; axis < 3; ++axis) appendFloat(out, p[axis]);
  }
  return out;
}

// The encoder emits literal runs only. That is a valid LZF stream for any decoder (PCL's included) and keeps the
// writer trivially correct; the cost is 1 byte per 32 instead of compression, acceptable for map files.
std::string lzfLiterals(std::string_view plain) {
  std::string out;
  out.reserve(plain.size() + plain.size() / kLzfMaxLiteral + 1);
  for (std::size_t pos = 0; pos < plain.size(); pos += kLzfMaxLiteral) {
    const std::size_t length = std::min(kLzfMaxLiteral, plain.size() - pos);
    out.push_back(static_cast<char>(length - 1));
    out.append(plain.substr(pos, length));
  }
  return out;
}

std::string compressedBody(const std::vector<Eigen::Vector3d>& points, const std::string& path) {
  std::string plain;
  plain.reserve(points.size() * 12);
  for (Eigen::Index axis = 0; axis < 3; ++axis) {
    for (const Eigen::Vector3d& p : points) appendFloat(plain, p[axis]);
  }
  const std::string stream = lzfLiterals(plain);
  // The format stores both sizes as uint32, which caps a compressed cloud at about 350 million points.
  if (stream.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InputError(
        fmt::format("{}: {} points are too many for binary_compressed (4 GiB limit)", path, points.size()));
  }
  std::string out;
  appendLe32(out, static_cast<std::uint32_t>(stream.size()));
  appendLe32(out, static_cast<std::uint32_t>(plain.size()));
  return out + stream;
}

std::string body(const std::vector<Eigen::Vector3d>& points, PcdEncoding encoding, const std::string& path) {
  switch (encoding) {
    case PcdEncoding::kAscii: return asciiBody(points);
    case PcdEncoding::kBinary: return binaryBody(points);
    case PcdEncoding::kBinaryCompressed: return compressedBody(points, path);
  }
  return asciiBody(points);
}

}  // namespace

PointCloud parsePcd(std::string_view bytes, const std::string& source) {
  const Header header = parseHeader(bytes, source);
  const std::string_view data = bytes.substr(header.data_offset);
  switch (header.encoding) {
    case PcdEncoding::kAscii: return readAscii(data, header, source);
    case PcdEncoding::kBinary: return readBinary(data, header, source);
    case PcdEncoding::kBinaryCompressed: return readCompressed(data, header, source);
  }
  fail(source, "unknown DATA encoding");
}

PointCloud readPcdFile(const std::string& path) {
  // 1 GiB holds some 60 million float xyz points in binary: more than a planning map needs.
  constexpr std::size_t kMaxPcdBytes = std::size_t{1} << 30;
  return parsePcd(common::readFile(path, kMaxPcdBytes), path);
}

void writePcdFile(const std::string& path, const std::vector<Eigen::Vector3d>& points, PcdEncoding encoding) {
  common::writeFileAtomic(path, headerText(points.size(), encoding) + body(points, encoding, path));
}

}  // namespace quadtrack::map
