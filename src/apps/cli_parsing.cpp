#include "apps/cli_parsing.hpp"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "common/input_error.hpp"

namespace quadtrack::apps {

std::vector<double> parseNumberList(const std::string& text, std::size_t count, const std::string& option,
                                    const std::string& expected) {
  const auto failure = [&] {
    return common::InputError(fmt::format("{}: expected {} ({} numbers), got '{}'", option, expected, count, text));
  };
  std::vector<double> values(count);
  const char* cursor = text.data();
  const char* end = text.data() + text.size();
  for (std::size_t k = 0; k < count; ++k) {
    if (k > 0) {
      if (cursor == end || *cursor != ',') throw failure();
      ++cursor;
    }
    const auto [next, error] = std::from_chars(cursor, end, values[k]);
    if (error != std::errc() || !std::isfinite(values[k])) throw failure();
    cursor = next;
  }
  if (cursor != end) throw failure();
  return values;
}

Eigen::Vector3d parsePoint(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumberList(text, 3, option, "X,Y,Z");
  return {v[0], v[1], v[2]};
}

}  // namespace quadtrack::apps
