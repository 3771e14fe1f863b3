#include "common/yaml_reader.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

namespace quadtrack::common {
namespace {

std::string describeType(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return fmt::format("'{}'", node.Scalar());
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    default: return "nothing";
  }
}

std::string location(const std::string& source, int line) {
  return line > 0 ? fmt::format("{}:{}", source, line) : source;
}

// YAML's spellings of NaN and infinity (.nan, .inf, -.Inf, ...), which from_chars does not read.
bool isYamlNonFinite(std::string_view text) {
  if (!text.empty() && text.front() == '-') text.remove_prefix(1);
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == ".nan" || lower == ".inf";
}

int lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

// yaml-cpp rejects very deep documents itself, but with the message "bad file"; this scan
// gives the user the line and the reason. It over-counts brackets inside quoted strings,
// which only matters for documents that are already far outside what a scenario looks like.
void checkStructure(std::string_view text, const std::string& source, const YamlParseLimits& limits) {
  if (text.size() > limits.max_bytes) {
    throw InputError(fmt::format("{}: file is {} bytes, more than the {} a YAML document may have", source,
                                 text.size(), limits.max_bytes));
  }
  int line = 1;
  int flow_depth = 0;
  bool at_line_start = true;
  int indent = 0;
  bool in_comment = false;
  bool seen_content = false;
  bool ended = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\0') throw InputError(fmt::format("{}:{}: NUL byte: this is not a YAML text file", source, line));
    if (c == '\n') {
      ++line;
      at_line_start = true;
      indent = 0;
      in_comment = false;
      continue;
    }
    if (in_comment) continue;
    if (at_line_start && indent == 0) {
      // A directive (%YAML) and the "---" after it open the document; "..." may close it.
      if (c == '%' && !seen_content) {
        in_comment = true;
        continue;
      }
      if (text.substr(i, 3) == "---" && seen_content) {
        throw InputError(fmt::format("{}:{}: a second YAML document; a file holds one", source, line));
      }
      if (text.substr(i, 3) == "...") ended = true;
    }
    if (ended && c != '.' && c != ' ' && c != '\t' && c != '\r' && c != '#') {
      throw InputError(fmt::format("{}:{}: text after the end of the document ('...')", source, line));
    }
    if (at_line_start && (c == ' ' || c == '-')) {
      // Block nesting shows as indentation, including compact "- - -" sequences.
      if (++indent > 4 * limits.max_nesting) {
        throw InputError(fmt::format("{}:{}: nesting deeper than {} levels", source, line, limits.max_nesting));
      }
      continue;
    }
    at_line_start = false;
    if (c == '#') {
      in_comment = true;
      continue;
    }
    if (c != ' ' && c != '\t' && c != '\r') seen_content = true;
    if (c == '[' || c == '{') {
      if (++flow_depth > limits.max_nesting) {
        throw InputError(fmt::format("{}:{}: nesting deeper than {} levels", source, line, limits.max_nesting));
      }
    }
    if ((c == ']' || c == '}') && flow_depth > 0) --flow_depth;
  }
}

}  // namespace

YamlValue::YamlValue(YAML::Node node, std::string path, std::string source)
    : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)) {}

int YamlValue::line() const { return lineOf(node_); }

void YamlValue::fail(const std::string& message) const {
  throw InputError(fmt::format("{}: key '{}': {}", location(source_, line()), path_, message));
}

double YamlValue::asDouble() const {
  // Only plain scalars are numbers: "1.0" in quotes is a string in YAML.
  if (!node_.IsScalar() || node_.Tag() == "!") fail(fmt::format("expected a number, got {}", describeType(node_)));
  std::string_view text = node_.Scalar();
  if (text.size() > 1 && text.front() == '+' && text[1] != '-') text.remove_prefix(1);  // from_chars rejects '+'
  if (isYamlNonFinite(text)) fail(fmt::format("expected a finite number, got '{}'", node_.Scalar()));
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range) fail(fmt::format("number '{}' is out of range", node_.Scalar()));
  if (error != std::errc() || end != text.data() + text.size()) {
    fail(fmt::format("expected a number, got {}", describeType(node_)));
  }
  if (!std::isfinite(value)) fail(fmt::format("expected a finite number, got '{}'", node_.Scalar()));
  return value;
}

std::int64_t YamlValue::asInt64() const {
  if (!node_.IsScalar() || node_.Tag() == "!") fail(fmt::format("expected a whole number, got {}", describeType(node_)));
  std::string_view text = node_.Scalar();
  if (text.size() > 1 && text.front() == '+' && text[1] != '-') text.remove_prefix(1);
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range) fail(fmt::format("number '{}' is out of range", node_.Scalar()));
  if (error != std::errc() || end != text.data() + text.size()) {
    fail(fmt::format("expected a whole number, got {}", describeType(node_)));
  }
  return value;
}

std::string YamlValue::asString() const {
  if (!node_.IsScalar()) fail(fmt::format("expected a string, got {}", describeType(node_)));
  return node_.Scalar();
}

bool YamlValue::asBool() const {
  if (node_.IsScalar() && node_.Tag() != "!") {
    if (node_.Scalar() == "true") return true;
    if (node_.Scalar() == "false") return false;
  }
  fail(fmt::format("expected true or false, got {}", describeType(node_)));
}

std::vector<double> YamlValue::numbers(std::size_t expected_count) const {
  if (!node_.IsSequence() || node_.size() != expected_count) {
    fail(fmt::format("expected a sequence of {} numbers, got {}", expected_count,
                     node_.IsSequence() ? fmt::format("{} elements", node_.size()) : describeType(node_)));
  }
  std::vector<double> values;
  for (const YamlValue& element : asSequence()) values.push_back(element.asDouble());
  return values;
}

Eigen::Vector3d YamlValue::asVector3() const {
  const std::vector<double> v = numbers(3);
  return {v[0], v[1], v[2]};
}

Eigen::Vector2d YamlValue::asVector2() const {
  const std::vector<double> v = numbers(2);
  return {v[0], v[1]};
}

std::vector<YamlValue> YamlValue::asSequence() const {
  if (!node_.IsSequence()) fail(fmt::format("expected a sequence, got {}", describeType(node_)));
  std::vector<YamlValue> elements;
  elements.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) {
    elements.emplace_back(node_[i], fmt::format("{}[{}]", path_, i), source_);
  }
  return elements;
}

YamlMap YamlValue::asMap() const {
  if (!node_.IsMap()) fail(fmt::format("expected a mapping, got {}", describeType(node_)));
  return YamlMap(node_, path_, source_);
}

YamlMap::YamlMap(YAML::Node node, std::string path, std::string source)
    : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)) {}

std::string YamlMap::childPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void YamlMap::fail(const std::string& message) const {
  const std::string where = location(source_, lineOf(node_));
  if (path_.empty()) throw InputError(fmt::format("{}: {}", where, message));
  throw InputError(fmt::format("{}: key '{}': {}", where, path_, message));
}

YamlValue YamlMap::required(const std::string& key) {
  std::optional<YamlValue> value = optional(key);
  if (!value) fail(fmt::format("missing required key '{}'", childPath(key)));
  return *value;
}

std::optional<YamlValue> YamlMap::optional(const std::string& key) {
  consumed_.insert(key);
  // Iterate instead of node_[key]: operator[] on a const map is fine, but iterating also
  // catches duplicate keys, which yaml-cpp otherwise resolves silently.
  std::optional<YamlValue> found;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar() || entry.first.Scalar() != key) continue;
    if (found) {
      throw InputError(fmt::format("{}: key '{}' given twice", location(source_, lineOf(entry.first)), childPath(key)));
    }
    found.emplace(entry.second, childPath(key), source_);
  }
  return found;
}

void YamlMap::finish() const {
  for (const auto& entry : node_) {
    const int line = lineOf(entry.first);
    if (!entry.first.IsScalar()) {
      throw InputError(fmt::format("{}: in '{}': keys must be plain names", location(source_, line), path_));
    }
    if (consumed_.count(entry.first.Scalar()) == 0) {
      throw InputError(
          fmt::format("{}: unknown key '{}'", location(source_, line), childPath(entry.first.Scalar())));
    }
  }
}

YamlMap parseYamlDocument(std::string_view text, const std::string& source, const YamlParseLimits& limits) {
  checkStructure(text, source, limits);
  YAML::Node document;
  try {
    // YAML::Load, not LoadAll: yaml-cpp 0.7's LoadAll loops forever on inputs such as ","
    // (upstream issue 1040). A second document is rejected by checkStructure instead.
    document = YAML::Load(std::string(text));
  } catch (const YAML::Exception& error) {
    const int line = error.mark.is_null() ? 0 : error.mark.line + 1;
    throw InputError(fmt::format("{}: not valid YAML: {}", location(source, line), error.msg));
  }
  if (document.IsNull()) throw InputError(fmt::format("{}: the file is empty", source));
  if (!document.IsMap()) {
    throw InputError(fmt::format("{}: expected a mapping at the top level, got {}", source, describeType(document)));
  }
  return YamlMap(document, "", source);
}

}  // namespace quadtrack::common
