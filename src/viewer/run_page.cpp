#include "viewer/run_page.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/base64.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/xml_escape.hpp"

namespace quadtrack::viewer {
namespace {

// A run's file or an asset, through common::readFile. The cap is far above any run's (a
// 10-minute run's largest file, trajectories.jsonl, is 58 MB).
constexpr std::size_t kMaxFileBytes = std::size_t{1} << 30;

std::string readAsset(const std::string& path, const std::string& what) {
  if (!std::filesystem::exists(path)) throw common::InputError(fmt::format("{}: missing: {} (make build writes it)", path, what));
  return common::readFile(path, kMaxFileBytes);
}

// The template with each `{{NAME}}` replaced by values[NAME], in one pass: what a value
// holds (a folder's name, a run's text) is never searched for placeholders. Throws when the
// template lacks one of them or names another.
std::string filled(const std::string& page_template, const std::map<std::string, std::string>& values,
                   const std::string& template_path) {
  std::string page;
  std::set<std::string> seen;
  std::size_t from = 0;
  for (std::size_t at = page_template.find("{{"); at != std::string::npos; at = page_template.find("{{", from)) {
    const std::size_t end = page_template.find("}}", at);
    if (end == std::string::npos) break;
    const std::string name = page_template.substr(at + 2, end - at - 2);
    const auto value = values.find(name);
    if (value == values.end()) throw common::InputError(fmt::format("{}: unknown placeholder {{{{{}}}}}", template_path, name));
    page.append(page_template, from, at - from).append(value->second);
    seen.insert(name);
    from = end + 2;
  }
  page.append(page_template, from, std::string::npos);
  for (const auto& [name, value] : values) {
    if (!seen.count(name)) throw common::InputError(fmt::format("{}: no {{{{{}}}}} in the page template", template_path, name));
  }
  return page;
}

// A run's file that must be a JSON object (world.json, summary.json).
void requireJsonObject(const std::string& text, const std::filesystem::path& path) {
  const nlohmann::json value = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!value.is_object()) throw common::InputError(fmt::format("{}: expected a JSON object", path.string()));
}

// A run's time series (CSV with a header, TUM with comment lines) must hold two samples
// or more: the page's slider spans them.
void requireTwoRows(const std::string& text, const std::filesystem::path& path, bool has_header) {
  std::size_t rows = 0;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line[0] != '#') ++rows;
  }
  if (has_header && rows > 0) --rows;
  if (rows < 2) throw common::InputError(fmt::format("{}: {} samples; a replay needs 2 or more", path.string(), rows));
}

// Every floating-point number of `value` rounded to 1e-4 (0.1 mm, 0.1 ms: below what the
// page can show), which nlohmann-json then writes in its shortest form.
void roundNumbers(nlohmann::json& value) {
  if (value.is_number_float()) {
    value = std::round(value.get<double>() * 1e4) / 1e4;
    return;
  }
  if (value.is_structured()) {
    for (nlohmann::json& element : value) roundNumbers(element);
  }
}

// kShownPathSamples of a replan's target path, evenly spread from its first sample to its
// last: the page draws it as a line, and the loop samples it every 0.1 s over up to 15 s.
constexpr std::size_t kShownPathSamples = 40;

void thinTargetPath(nlohmann::json& replan) {
  if (!replan.contains("target_path") || !replan["target_path"].is_array()) return;
  const nlohmann::json& path = replan["target_path"];
  if (path.size() <= kShownPathSamples) return;
  nlohmann::json thinned = nlohmann::json::array();
  const double step = static_cast<double>(path.size() - 1) / static_cast<double>(kShownPathSamples - 1);
  for (std::size_t i = 0; i < kShownPathSamples; ++i) {
    thinned.push_back(path[static_cast<std::size_t>(std::lround(static_cast<double>(i) * step))]);
  }
  replan["target_path"] = std::move(thinned);
}

// How deep a trajectories.jsonl line may nest (a replan's is 5 deep): roundNumbers and
// nlohmann-json's dump recurse once per level, and 10 000 nested brackets overflowed the
// stack under ASan (fuzz_run_page), 200 000 in Release.
constexpr std::size_t kMaxJsonLineDepth = 64;

// The deepest nesting of arrays and objects in a JSON text (brackets inside strings not counted).
std::size_t jsonDepth(const std::string& text) {
  std::size_t depth = 0;
  std::size_t deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

// trajectories.jsonl as the page needs it: numbers rounded, target paths thinned. A
// 10-minute run's 58 MB of it made an 84 MB page that took 4.9 s to load.
std::string compactJsonLines(const std::string& text, const std::string& path) {
  std::istringstream lines(text);
  std::string line;
  std::string compact;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.empty()) continue;
    if (jsonDepth(line) > kMaxJsonLineDepth) {
      throw common::InputError(fmt::format("{}:{}: nested more than {} deep (not a replan's line)", path, number, kMaxJsonLineDepth));
    }
    nlohmann::json value = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (value.is_discarded()) throw common::InputError(fmt::format("{}:{}: not a JSON line", path, number));
    roundNumbers(value);
    thinTargetPath(value);
    compact += value.dump() + "\n";
  }
  return compact;
}

// The tag camera's images of a run that recorded them (images.csv, `run --record-images`),
// as [[t, base64 JPEG], ...] in the file's order; null when the run has none.
nlohmann::json cameraImagesJson(const std::filesystem::path& folder) {
  const std::filesystem::path index = folder / "images.csv";
  std::error_code ec;
  if (!std::filesystem::exists(index, ec)) return nullptr;
  std::istringstream lines(common::readFile(index.string(), kMaxFileBytes));
  nlohmann::json images = nlohmann::json::array();
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1 && line != "t,file") {
      throw common::InputError(fmt::format("{}:1: expected the header t,file, got '{}'", index.string(), line));
    }
    if (number == 1 || line.empty()) continue;
    const std::size_t comma = line.find(',');
    const std::string name = comma == std::string::npos ? "" : line.substr(comma + 1);
    char* end = nullptr;
    const double t = std::strtod(line.c_str(), &end);
    const bool time_read = comma != std::string::npos && comma > 0 && end == line.c_str() + comma;
    if (!time_read || !std::isfinite(t) || !common::isPlainFileName(name)) {
      throw common::InputError(fmt::format("{}:{}: expected t,file (a time in s, a file name in images/), got '{}'",
                                           index.string(), number, line));
    }
    const std::string jpeg = common::readFile((folder / "images" / name).string(), kMaxFileBytes);
    images.push_back({t, common::base64Encode(reinterpret_cast<const std::uint8_t*>(jpeg.data()), jpeg.size())});
  }
  return images;
}

}  // namespace

ViewerAssets builtViewerAssets() {
  return {QUADTRACK_VIEWER_DIR "/page.html", QUADTRACK_VIEWER_DIR "/viewer.js"};
}

const std::vector<std::string>& runPageFiles() {
  static const std::vector<std::string> files = {"world.json",         "summary.json",   "timeseries.csv", "events.csv",
                                                 "trajectories.jsonl", "uav_truth.tum", "uav_estimate.tum"};
  return files;
}

std::string escapeForScript(const std::string& text) {
  std::string escaped;
  escaped.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    escaped += text[i];
    const bool closing = text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/';
    const bool comment = text.compare(i, 4, "<!--") == 0;
    if (closing || comment) escaped += '\\';
  }
  return escaped;
}

std::string escapeJsonForScript(const std::string& json) {
  std::string escaped;
  escaped.reserve(json.size());
  for (const char c : json) {
    if (c == '<') escaped += "\\u003c";
    else escaped += c;
  }
  return escaped;
}

std::string runPageHtml(const std::string& run_folder, const ViewerAssets& assets) {
  const std::filesystem::path folder(run_folder);
  if (!std::filesystem::is_directory(folder)) {
    throw common::InputError(fmt::format("{}: not a folder (expected a run's, from quadtrack run --out)", run_folder));
  }
  nlohmann::json files = nlohmann::json::object();
  for (const std::string& name : runPageFiles()) {
    const std::filesystem::path path = folder / name;
    if (!std::filesystem::exists(path)) {
      throw common::InputError(fmt::format(
          "{}: missing (quadtrack run writes it; a run of a version before `view` lacks world.json: run it again)",
          path.string()));
    }
    const std::string text = common::readFile(path.string(), kMaxFileBytes);
    if (name == "world.json" || name == "summary.json") requireJsonObject(text, path);
    if (name == "timeseries.csv" || name == "uav_truth.tum") requireTwoRows(text, path, name == "timeseries.csv");
    files[name] = name == "trajectories.jsonl" ? compactJsonLines(text, path.string()) : text;
  }
  files["images"] = cameraImagesJson(folder);
  std::string title = folder.filename().string();
  if (title.empty()) title = folder.parent_path().filename().string();
  const std::string run = nlohmann::json{{"folder", title}, {"files", files}}.dump(-1, ' ', false,
                                                                                 nlohmann::json::error_handler_t::replace);
  const std::string page_template =
      readAsset(assets.page_template_path, "the viewer's page template");
  const std::string script = readAsset(assets.script_path, "the viewer's script");
  const std::string page = filled(page_template,
                                  {{"TITLE", common::escapeXml(title)}, {"RUN", escapeJsonForScript(run)}, {"VIEWER", escapeForScript(script)}},
                                  assets.page_template_path);
  return page;
}

}  // namespace quadtrack::viewer
