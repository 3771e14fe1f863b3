// The replay page (src/viewer, `quadtrack view`): the page's text, its server, and, in
// Release, the page in Debian's Chromium (tests/viewer/browser_check.mjs, playwright-core)
// both exported (file://, network off) and served.

#include <signal.h>
#include <sys/types.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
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

// What fakeRun writes into each file the page reads: JSON objects, two-sample series and one
// replan, each naming its file and holding a closing script tag.
std::map<std::string, std::string> fakeRunFiles() {
  std::map<std::string, std::string> files;
  for (const std::string& file : viewer::runPageFiles()) {
    const std::string mark = "contents of " + file + " </script> <!-- ";
    if (file.ends_with(".json")) {
      files[file] = nlohmann::json{{"note", mark}}.dump() + "\n";
    } else if (file.ends_with(".csv")) {
      files[file] = "t,note\n0.0," + mark + "\n0.1,x\n";
    } else if (file.ends_with(".tum")) {
      files[file] = "# " + mark + "\n0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0 1\n";
    } else {
      files[file] = replanLine() + "\n";
    }
  }
  return files;
}

fs::path fakeRun(const std::string& name) {
  const fs::path folder = freshFolder(name);
  for (const auto& [file, text] : fakeRunFiles()) std::ofstream(folder / file) << text;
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

// servePage on a thread of its own, stopped and joined when it goes (also when an
// assertion ends the test early).
struct ServerThread {
  std::atomic<bool> stop{false};
  std::atomic<bool> listening{false};
  std::string url;
  std::thread thread;
  ServerThread(const std::string& html, std::uint16_t port) {
    thread = std::thread([this, html, port] {
      viewer::servePage(html, port, stop, [this](const std::string& u) {
        url = u;
        listening = true;
      });
    });
    for (int i = 0; i < 200 && !listening; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ~ServerThread() {
    stop = true;
    thread.join();
  }
  int port() const { return std::stoi(url.substr(url.rfind(':') + 1)); }
};

TEST(RunPage, EscapesBreakEveryClosingTagAndCommentAndKeepTheText) {
  EXPECT_EQ(viewer::escapeForScript("a</script>b</ <!--"), "a<\\/script>b<\\/ <\\!--");
  EXPECT_EQ(viewer::escapeForScript("a < b / c"), "a < b / c");
  const std::string json = nlohmann::json{{"k", "x</script><!--<y"}}.dump();
  const std::string escaped = viewer::escapeJsonForScript(json);
  EXPECT_EQ(escaped.find('<'), std::string::npos) << escaped;
  EXPECT_EQ(nlohmann::json::parse(escaped), nlohmann::json::parse(json));  // the same JSON
}

TEST(RunPage, InlinesEveryFileOfTheRunAndTheViewerScript) {
  const fs::path run = fakeRun("inline");
  const std::string html = viewer::runPageHtml(run.string(), viewer::builtViewerAssets());
  const nlohmann::json inlined = inlinedRun(html);
  ASSERT_TRUE(inlined.contains("files")) << html.substr(0, 400);
  for (const auto& [file, text] : fakeRunFiles()) {
    if (file == "trajectories.jsonl") continue;
    EXPECT_EQ(inlined["files"][file], text) << file;
  }
  // The replans as the page draws them: numbers to 1e-4, 40 target-path samples spread
  // from the first to the last of the 100 here (sample i of 40 is round(99 i / 39)).
  const nlohmann::json replan = nlohmann::json::parse(inlined["files"]["trajectories.jsonl"].get<std::string>());
  EXPECT_EQ(replan["note"], "</script>");
  const nlohmann::json& path = replan["target_path"];
  ASSERT_EQ(path.size(), 40u);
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
  std::ofstream(run / "world.json") << "[1, 2]";
  EXPECT_THROW(viewer::runPageHtml(run.string(), viewer::builtViewerAssets()), common::InputError);  // not an object
  std::ofstream(run / "world.json") << "{}";
  std::ofstream(run / "timeseries.csv") << "t,x\n0.0,1\n";
  EXPECT_THROW(viewer::runPageHtml(run.string(), viewer::builtViewerAssets()), common::InputError);  // one sample
  std::ofstream(run / "timeseries.csv") << "t,x\n0.0,1\n0.1,2\n";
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
  ServerThread server("<html>page</html>", 0);
  ASSERT_TRUE(server.listening.load());
  const std::string url = server.url;
  ASSERT_TRUE(std::regex_match(url, std::regex("http://127\\.0\\.0\\.1:[0-9]+/")));
  const test::CommandOutput page = test::runCommand("curl -s -i " + url);
  EXPECT_NE(page.output.find("200 OK"), std::string::npos) << page.output;
  EXPECT_NE(page.output.find("<html>page</html>"), std::string::npos) << page.output;
  const test::CommandOutput other = test::runCommand("curl -s -i " + url + "other");
  EXPECT_NE(other.output.find("404"), std::string::npos) << other.output;
  // A client that connects and sends nothing holds the server 2 s at most.
  const test::CommandOutput idle_then_page =
      test::runCommand("bash -c 'exec 3<>/dev/tcp/127.0.0.1/" + std::to_string(server.port()) +
                       "; sleep 5' > /dev/null 2>&1 & sleep 0.2; curl -s -m 4 " + url);
  EXPECT_NE(idle_then_page.output.find("<html>page</html>"), std::string::npos) << idle_then_page.output;
}

TEST(ViewCli, RefusesAFolderThatIsNotARunABadPortAndOneInUse) {
  const fs::path folder = freshFolder("not_a_run");
  const test::CommandOutput view = test::runCli("view " + folder.string() + " --export " + (folder / "x.html").string());
  EXPECT_EQ(view.exit_code, 2) << view.output;
  EXPECT_NE(view.output.find("world.json"), std::string::npos) << view.output;
  EXPECT_FALSE(fs::exists(folder / "x.html"));
  fs::remove_all(folder);

  const fs::path run = fakeRun("ports");
  const test::CommandOutput bad = test::runCli("view " + run.string() + " --port 70000");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--port"), std::string::npos) << bad.output;
  const test::CommandOutput both = test::runCli("view " + run.string() + " --port 0 --export " + (run / "x.html").string());
  EXPECT_EQ(both.exit_code, 2) << both.output;
  const ServerThread taken("<html></html>", 0);
  ASSERT_TRUE(taken.listening.load());
  const test::CommandOutput in_use = test::runCli("view " + run.string() + " --port " + std::to_string(taken.port()));
  EXPECT_EQ(in_use.exit_code, 2) << in_use.output;
  EXPECT_NE(in_use.output.find("cannot listen"), std::string::npos) << in_use.output;
  fs::remove_all(run);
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
  const bool listening = std::regex_search(first, found, std::regex("(http://127\\.0\\.0\\.1:[0-9]+/) \\(pid ([0-9]+)"));
  if (!listening) {
    pclose(server);  // it printed an error and exited
    FAIL() << first;
  }
  const test::CommandOutput checked = browserCheck(found[1].str(), "");
  EXPECT_EQ(checked.exit_code, 0) << checked.output;
  std::printf("%s", checked.output.c_str());
  ::kill(static_cast<pid_t>(std::stol(found[2].str())), SIGINT);
  EXPECT_EQ(test::exitCodeOf(pclose(server)), 0);
}
#endif
