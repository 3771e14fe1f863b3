#include "apps/view_command.hpp"

#include <unistd.h>

#include <filesystem>

#include <fmt/format.h>

#include "apps/stop_on_signal.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "viewer/campaign_page.hpp"
#include "viewer/page_server.hpp"
#include "viewer/run_page.hpp"

namespace quadtrack::apps {

namespace fs = std::filesystem;

CLI::App* addViewCommand(CLI::App& app, ViewCommandOptions& options) {
  CLI::App* view = app.add_subcommand("view", "Replay a run in a browser: a 3D scene with a time slider, its events and plots");
  view->add_option("folder", options.folder, "The run's folder (quadtrack run --out), or a campaign's (quadtrack campaign --out)")
      ->required();
  CLI::Option* port = view->add_option("--port", options.port, "Serve on 127.0.0.1:PORT (0: a free port)")->capture_default_str();
  view->add_option("--export", options.export_path,
                   "Write the page as one self-contained HTML file (opens from disk, no network) instead of serving it")
      ->excludes(port);
  return view;
}

namespace {

void printListening(const std::string& url) {
  fmt::print("view: {} (pid {}; Ctrl-C stops)\n", url, ::getpid());
  std::fflush(stdout);
}

// A campaign's site: the index at /, each run's replay page at /runs/ID/ (made when asked
// for), its SVG figures at /runs/ID/FILE.svg.
viewer::SiteFiles campaignSite(const std::string& folder) {
  return [folder](const std::string& path) -> std::optional<viewer::ServedFile> {
    const fs::path root(folder);
    if (path == "/" || path == "/index.html") {
      return viewer::ServedFile{viewer::campaignIndexHtml(
          folder, [](const std::string& id) { return "runs/" + id + "/"; },
          [](const std::string& id, const std::string& file) { return "runs/" + id + "/" + file; })};
    }
    if (path.rfind("/runs/", 0) != 0) return std::nullopt;
    const std::string rest = path.substr(6);
    const std::size_t slash = rest.find('/');
    if (slash == std::string::npos) return std::nullopt;
    const std::string id = rest.substr(0, slash);
    const std::string file = rest.substr(slash + 1);
    std::error_code ec;
    if (!common::isPlainFileName(id) || !fs::is_directory(root / "runs" / id, ec)) return std::nullopt;
    if (file.empty() || file == "replay.html") {
      // The page the campaign wrote, else one made from the run's files now.
      const fs::path written = root / "runs" / id / "replay.html";
      if (fs::is_regular_file(written, ec)) return viewer::ServedFile{common::readFile(written.string(), std::size_t{1} << 30)};
      return viewer::ServedFile{viewer::runPageHtml((root / "runs" / id).string(), viewer::builtViewerAssets())};
    }
    if (!common::isPlainFileName(file) || !file.ends_with(".svg") || !fs::is_regular_file(root / "runs" / id / file, ec)) {
      return std::nullopt;
    }
    return viewer::ServedFile{common::readFile((root / "runs" / id / file).string(), 64 << 20), "image/svg+xml"};
  };
}

// The campaign's index written to `path`, its links relative to the file's folder: the
// replays the campaign wrote (runs/ID/replay.html) and the figures.
int exportCampaignIndex(const std::string& folder, const std::string& path) {
  const fs::path from = fs::absolute(fs::path(path)).parent_path();
  const fs::path runs = fs::absolute(fs::path(folder) / "runs");
  const auto relative = [&from](const fs::path& target) { return fs::relative(target, from).generic_string(); };
  const std::string html = viewer::campaignIndexHtml(
      folder,
      [&](const std::string& id) {
        std::error_code ec;
        return fs::exists(runs / id / "replay.html", ec) ? relative(runs / id / "replay.html") : std::string();
      },
      [&](const std::string& id, const std::string& file) { return relative(runs / id / file); });
  common::writeFileAtomic(path, html);
  fmt::print("view: {} (the campaign's index; {:.1f} MB)\n", path, static_cast<double>(html.size()) / 1e6);
  return 0;
}

}  // namespace

int runViewCommand(const ViewCommandOptions& options) {
  if (viewer::isCampaignFolder(options.folder)) {
    if (options.export_path) return exportCampaignIndex(options.folder, *options.export_path);
    const StopOnSignal stop;
    viewer::serveSite(campaignSite(options.folder), options.port, *stop.flag(), printListening);
    return 0;
  }
  const std::string html = viewer::runPageHtml(options.folder, viewer::builtViewerAssets());
  if (options.export_path) {
    common::writeFileAtomic(*options.export_path, html);
    fmt::print("view: {} ({:.1f} MB)\n", *options.export_path, static_cast<double>(html.size()) / 1e6);
    return 0;
  }
  // Installed only now: a Ctrl-C while the page is built ends the program at once.
  const StopOnSignal stop;
  viewer::servePage(html, options.port, *stop.flag(), printListening);
  return 0;
}

}  // namespace quadtrack::apps
