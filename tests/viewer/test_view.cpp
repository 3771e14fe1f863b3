// The replay page (src/viewer, `quadtrack view`): the page's text, its server, and, in
// Release, the page in Debian's Chromium (tests/viewer/browser_check.mjs, playwright-core)
// both exported (file://, network off) and served.

#include <signal.h>
#include <sys/types.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/input_error.hpp"
#include "support/command_output.hpp"
#include "viewer/page_server.hpp"
#include "viewer/run_page.hpp"

namespace fs = std::filesystem;
using namespace quadtrack;

namespace {

fs::path freshFolder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("quadtrack_view_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

// A replan line of trajectories.jsonl with a 100-sample target path, at full precision.
std::string replanLine() {
  nlohmann::json path = nlohmann::json::array();
  for (int k = 0; k < 100; ++k) path.push_back({0.1 * k, 1.0 / 3.0 + k, 2.0 / 3.0, 0.2});
  return nlohmann::json{{"t", 0.0}, {"start_time", 0.0}, {"target_path", path}, {"note", "</script>"}}.dump();
}

// A folder holding the files the page reads, each with a line naming it (trajectories.jsonl
// one replan).
fs::path fakeRun(const std::string& name) {
  const fs::path folder = freshFolder(name);
  for (const std::string& file : viewer::runPageFiles()) std::ofstream(folder / file) << "contents of " << file << " </script>\n";
  std::ofstream(folder / "trajectories.jsonl") << replanLine() << "\n";
  return folder;
}

// The JSON inlined into a page.
nlohmann::json inlinedRun(const std::string& html) {
  const std::string open = "<script id=\"quadtrack-run\" type=\"application/json\">";
  const std::size_t begin = html.find(open);
  const std::size_t end = html.find("</script>", begin);
  if (begin == std::string::npos || end == std::string::npos) return {};
  return nlohmann::json::parse(html.substr(begin + open.size(), end - begin - open.size()));
}

}  // namespace

TEST(RunPage, EscapeForScriptBreaksEveryClosingTagAndKeepsTheText) {
  EXPECT_EQ(viewer::escapeForScript("a</script>b</"), "a<\\/script>b<\\/");
  EXPECT_EQ(viewer::escapeForScript("a < b / c"), "a < b / c");
  // The same string to JSON.
  EXPECT_EQ(nlohmann::json::parse(viewer::escapeForScript(nlohmann::json("x</y").dump())), "x</y");
}

TEST(RunPage, InlinesEveryFileOfTheRunAndTheViewerScript) {
  const fs::path run = fakeRun("inline");
  const std::string html = viewer::runPageHtml(run.string(), viewer::builtViewerAssets());
  const nlohmann::json inlined = inlinedRun(html);
  ASSERT_TRUE(inlined.contains("files")) << html.substr(0, 400);
  for (const std::string& file : viewer::runPageFiles()) {
    if (file == "trajectories.jsonl") continue;
    EXPECT_EQ(inlined["files"][file], "contents of " + file + " </script>\n") << file;
  }
  // The replans as the page draws them: numbers to 1e-4, at most 40 target-path samples
  // (every third of the 100 here: 0, 3, ..., 99, which is the last).
  const nlohmann::json replan = nlohmann::json::parse(inlined["files"]["trajectories.jsonl"].get<std::string>());
  EXPECT_EQ(replan["note"], "</script>");
  const nlohmann::json& path = replan["target_path"];
  ASSERT_EQ(path.size(), 34u);
  EXPECT_EQ(path[1][1], 3.3333);  // sample 3: 1/3 + 3, rounded
  EXPECT_EQ(path.back()[0], 9.9);
  EXPECT_EQ(path.back()[1], 99.3333);
  EXPECT_EQ(html.find("{{"), std::string::npos) << "a placeholder is left";
  EXPECT_NE(html.find("quadtrackViewer"), std::string::npos) << "no viewer script";
  fs::remove_all(run);
}

TEST(RunPage, NamesTheMissingFileOrFolderAndTheBadLine) {
  const fs::path run = fakeRun("missing");
  fs::remove(run / "world.json");
  try {
    viewer::runPageHtml(run.string(), viewer::builtViewerAssets());
    ADD_FAILURE() << "no error";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find((run / "world.json").string()), std::string::npos) << error.what();
  }
  EXPECT_THROW(viewer::runPageHtml((run / "nowhere").string(), viewer::builtViewerAssets()), common::InputError);
  std::ofstream(run / "world.json") << "{}";
  EXPECT_THROW(viewer::runPageHtml(run.string(), {"/nonexistent/page.html", "/nonexistent/viewer.js"}), common::InputError);
  std::ofstream(run / "trajectories.jsonl") << replanLine() << "\n{not json\n";
  try {
    viewer::runPageHtml(run.string(), viewer::builtViewerAssets());
    ADD_FAILURE() << "no error";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("trajectories.jsonl:2"), std::string::npos) << error.what();
  }
  fs::remove_all(run);
}

// The server in process: the page at /, 404 elsewhere, and it returns once told to stop.
TEST(PageServer, ServesThePageAtTheRootUntilStopped) {
  std::atomic<bool> stop{false};
  std::string url;
  std::atomic<bool> listening{false};
  std::thread server([&] {
    viewer::servePage("<html>page</html>", 0, stop, [&](const std::string& u) {
      url = u;
      listening = true;
    });
  });
  for (int i = 0; i < 200 && !listening; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(listening.load());
  ASSERT_TRUE(std::regex_match(url, std::regex("http://127\\.0\\.0\\.1:[0-9]+/")));
  const test::CommandOutput page = test::runCommand("curl -s -i " + url);
  EXPECT_NE(page.output.find("200 OK"), std::string::npos) << page.output;
  EXPECT_NE(page.output.find("<html>page</html>"), std::string::npos) << page.output;
  const test::CommandOutput other = test::runCommand("curl -s -i " + url + "other");
  EXPECT_NE(other.output.find("404"), std::string::npos) << other.output;
  stop = true;
  server.join();
}

TEST(ViewCli, RefusesAFolderThatIsNotARunAndABadPort) {
  const fs::path folder = freshFolder("not_a_run");
  const test::CommandOutput view = test::runCli("view " + folder.string() + " --export " + (folder / "x.html").string());
  EXPECT_EQ(view.exit_code, 2) << view.output;
  EXPECT_NE(view.output.find("world.json"), std::string::npos) << view.output;
  EXPECT_FALSE(fs::exists(folder / "x.html"));
  const test::CommandOutput port = test::runCli("view " + folder.string() + " --port 70000");
  EXPECT_EQ(port.exit_code, 2) << port.output;
  fs::remove_all(folder);
}

#ifdef QUADTRACK_BROWSER_TESTS
namespace {

// A short run of paper_open_room (the tag in view, events, replans) to look at.
const fs::path& shortRun() {
  static const fs::path folder = [] {
    const fs::path f = freshFolder("run");
    const test::CommandOutput run = test::runCli("run paper_open_room --duration 6 --no-plots --no-mcap --out " + f.string());
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return f;
  }();
  return folder;
}

test::CommandOutput browserCheck(const std::string& url, const std::string& flags) {
  return test::runCommand("QUADTRACK_VIEWER_NODE_MODULES=" QUADTRACK_VIEWER_NODE_MODULES " node " QUADTRACK_SOURCE_DIR
                          "/tests/viewer/browser_check.mjs " + url + " " + shortRun().string() + " " + flags + " 2>&1");
}

}  // namespace

// The exported page from a file:// URL with the network off: drawn, the UAV moving with the
// slider, the cursor on timeseries.csv's values, events.csv's events, no console error.
TEST(ViewInChromium, TheExportedPageShowsTheRunOfflineFromDisk) {
  const fs::path html = shortRun() / "replay.html";
  const test::CommandOutput exported = test::runCli("view " + shortRun().string() + " --export " + html.string());
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  const test::CommandOutput checked = browserCheck("file://" + html.string(), "--offline");
  EXPECT_EQ(checked.exit_code, 0) << checked.output;
  std::printf("%s", checked.output.c_str());
}

// The same checks on the page `quadtrack view` serves, which stops on Ctrl-C with 0.
TEST(ViewInChromium, TheServedPageShowsTheRunAndCtrlCStopsTheServer) {
  const std::string command = "exec " + std::string(QUADTRACK_CLI) + " view " + shortRun().string() + " --port 0 2>&1";
  FILE* server = popen(command.c_str(), "r");
  ASSERT_NE(server, nullptr);
  std::array<char, 512> line{};
  ASSERT_NE(std::fgets(line.data(), line.size(), server), nullptr);
  std::smatch found;
  const std::string first(line.data());
  ASSERT_TRUE(std::regex_search(first, found, std::regex("(http://127\\.0\\.0\\.1:[0-9]+/) \\(pid ([0-9]+)"))) << first;
  const test::CommandOutput checked = browserCheck(found[1].str(), "");
  EXPECT_EQ(checked.exit_code, 0) << checked.output;
  std::printf("%s", checked.output.c_str());
  ::kill(static_cast<pid_t>(std::stol(found[2].str())), SIGINT);
  EXPECT_EQ(test::exitCodeOf(pclose(server)), 0);
}
#endif
