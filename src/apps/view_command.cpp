#include "apps/view_command.hpp"

#include <unistd.h>

#include <filesystem>

#include <fmt/format.h>

#include "apps/stop_on_signal.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "viewer/page_server.hpp"
#include "viewer/run_page.hpp"

namespace quadtrack::apps {

CLI::App* addViewCommand(CLI::App& app, ViewCommandOptions& options) {
  CLI::App* view = app.add_subcommand("view", "Replay a run in a browser: a 3D scene with a time slider, its events and plots");
  view->add_option("run", options.run_folder, "The run's folder (quadtrack run --out)")->required();
  CLI::Option* port = view->add_option("--port", options.port, "Serve on 127.0.0.1:PORT (0: a free port)")->capture_default_str();
  view->add_option("--export", options.export_path,
                   "Write the page as one self-contained HTML file (opens from disk, no network) instead of serving it")
      ->excludes(port);
  return view;
}

int runViewCommand(const ViewCommandOptions& options) {
  const std::string html = viewer::runPageHtml(options.run_folder, viewer::builtViewerAssets());
  if (options.export_path) {
    common::writeFileAtomic(*options.export_path, html);
    fmt::print("view: {} ({:.1f} MB)\n", *options.export_path, static_cast<double>(html.size()) / 1e6);
    return 0;
  }
  const StopOnSignal stop;
  viewer::servePage(html, options.port, *stop.flag(), [](const std::string& url) {
    fmt::print("view: {} (pid {}; Ctrl-C stops)\n", url, ::getpid());
    std::fflush(stdout);
  });
  return 0;
}

}  // namespace quadtrack::apps
