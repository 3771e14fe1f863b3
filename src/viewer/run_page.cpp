#include "viewer/run_page.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/input_error.hpp"

namespace quadtrack::viewer {
namespace {

std::string readWhole(const std::filesystem::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw common::InputError(fmt::format("{}: cannot read {}", path.string(), what));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Replaces the one `{{NAME}}` of the template by `value`.
void fill(std::string& page, const std::string& name, const std::string& value, const std::string& template_path) {
  const std::string placeholder = "{{" + name + "}}";
  std::size_t at = page.find(placeholder);
  if (at == std::string::npos) throw common::InputError(fmt::format("{}: no {} in the page template", template_path, placeholder));
  for (; at != std::string::npos; at = page.find(placeholder, at + value.size())) page.replace(at, placeholder.size(), value);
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

// At most kShownPathSamples of a replan's target path (every k-th and the last): the page
// draws it as a line, and the loop samples it every 0.1 s over up to 15 s.
constexpr std::size_t kShownPathSamples = 40;

void thinTargetPath(nlohmann::json& replan) {
  if (!replan.contains("target_path") || !replan["target_path"].is_array()) return;
  const nlohmann::json& path = replan["target_path"];
  if (path.size() <= kShownPathSamples) return;
  const std::size_t stride = (path.size() + kShownPathSamples - 1) / kShownPathSamples;
  nlohmann::json thinned = nlohmann::json::array();
  for (std::size_t k = 0; k < path.size(); k += stride) thinned.push_back(path[k]);
  if ((path.size() - 1) % stride != 0) thinned.push_back(path.back());
  replan["target_path"] = std::move(thinned);
}

// trajectories.jsonl as the page needs it: numbers rounded, target paths thinned. A
// 10-minute run's 58 MB made a page that took 3.9 s to load.
std::string compactJsonLines(const std::string& text, const std::string& path) {
  std::istringstream lines(text);
  std::string line;
  std::string compact;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.empty()) continue;
    nlohmann::json value = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (value.is_discarded()) throw common::InputError(fmt::format("{}:{}: not a JSON line", path, number));
    roundNumbers(value);
    thinTargetPath(value);
    compact += value.dump() + "\n";
  }
  return compact;
}

std::string escapeHtml(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    if (c == '<') escaped += "&lt;";
    else if (c == '>') escaped += "&gt;";
    else if (c == '&') escaped += "&amp;";
    else escaped += c;
  }
  return escaped;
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
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') escaped += '\\';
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
      throw common::InputError(fmt::format("{}: missing (a run folder of quadtrack run has it)", path.string()));
    }
    const std::string text = readWhole(path, "the run's file");
    files[name] = name == "trajectories.jsonl" ? compactJsonLines(text, path.string()) : text;
  }
  std::string title = folder.filename().string();
  if (title.empty()) title = folder.parent_path().filename().string();
  const std::string run = nlohmann::json{{"folder", title}, {"files", files}}.dump(-1, ' ', false,
                                                                                 nlohmann::json::error_handler_t::replace);
  std::string page = readWhole(assets.page_template_path, "the viewer's page template (build the viewer: make build)");
  fill(page, "TITLE", escapeHtml(title), assets.page_template_path);
  // The run last: its text is the user's, and may hold anything, "{{VIEWER}}" too.
  fill(page, "VIEWER", escapeForScript(readWhole(assets.script_path, "the viewer's script (build the viewer: make build)")),
       assets.page_template_path);
  fill(page, "RUN", escapeForScript(run), assets.page_template_path);
  return page;
}

}  // namespace quadtrack::viewer
