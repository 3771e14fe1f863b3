#pragma once
// Schema-checked reading of YAML documents with errors that name the file, the line and
// the full key path ("world.bounds.min[2]"). Every read either returns a validated value
// or throws common::InputError; yaml-cpp's own exceptions never escape.

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "common/input_error.hpp"

namespace quadtrack::common {

/// Limits applied before yaml-cpp sees the text, so hostile files fail cleanly.
struct YamlParseLimits {
  std::size_t max_bytes = 1 << 20;  ///< larger files are rejected (scenarios are small)
  int max_nesting = 32;             ///< deepest flow or block nesting accepted
};

class YamlMap;

/// One node of a parsed document together with its key path and source file name.
class YamlValue {
 public:
  YamlValue(YAML::Node node, std::string path, std::string source);

  /// A finite number (plain scalar); rejects strings, .nan, .inf and out-of-range values.
  double asDouble() const;
  /// A whole number that fits in int64.
  std::int64_t asInt64() const;
  /// A plain or quoted scalar, as text.
  std::string asString() const;
  /// true/false (YAML 1.2 core spelling).
  bool asBool() const;
  /// A sequence of exactly N finite numbers.
  Eigen::Vector3d asVector3() const;
  Eigen::Vector2d asVector2() const;
  /// The elements of a sequence (any length, checked by the caller).
  std::vector<YamlValue> asSequence() const;
  /// The node as a mapping, whose keys the caller then consumes.
  YamlMap asMap() const;

  /// Throws InputError "source:line: key 'path': message".
  [[noreturn]] void fail(const std::string& message) const;

  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }
  /// 1-based line of the node in the source, or 0 when unknown.
  int line() const;

 private:
  std::vector<double> numbers(std::size_t expected_count) const;
  YAML::Node node_;
  std::string path_;
  std::string source_;
};

/// A mapping read key by key; finish() rejects every key that was not consumed.
class YamlMap {
 public:
  YamlMap(YAML::Node node, std::string path, std::string source);

  /// The value of a key that must be present.
  YamlValue required(const std::string& key);
  /// The value of a key that may be absent (a present null counts as given).
  std::optional<YamlValue> optional(const std::string& key);
  /// Throws for the first key (in file order) that no required()/optional() call read.
  void finish() const;
  /// Throws InputError naming this mapping.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  std::string childPath(const std::string& key) const;
  YAML::Node node_;
  std::string path_;
  std::string source_;
  std::set<std::string> consumed_;
};

/// Parses a whole document; the root must be a mapping. Throws InputError on any problem.
YamlMap parseYamlDocument(std::string_view text, const std::string& source, const YamlParseLimits& limits = {});

}  // namespace quadtrack::common
