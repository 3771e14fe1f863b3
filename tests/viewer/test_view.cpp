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

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "support/command_output.hpp"
#include "viewer/campaign_page.hpp"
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

// The tag camera's images inlined into a page.
nlohmann::json inlinedImages(const std::string& html) {
  return inlinedRun(html)["files"]["images"];
}

}  // namespace

// `quadtrack view FOLDER --port 0` as a process: the URL and pid it prints when it listens
// (empty URL when it printed an error and exited instead: `first_line` says what).
struct ViewProcess {
  FILE* output = nullptr;
  std::string first_line;
  std::string url;
  pid_t pid = 0;
  explicit ViewProcess(const fs::path& folder) {
    // Under `timeout`: a server that printed something else but went on serving ends anyway.
    output = popen(("exec timeout 300 " + std::string(QUADTRACK_CLI) + " view " + folder.string() + " --port 0 2>&1").c_str(), "r");
    std::array<char, 512> line{};
    if (output == nullptr || std::fgets(line.data(), line.size(), output) == nullptr) return;
    first_line = line.data();
    std::smatch found;
    if (!std::regex_search(first_line, found, std::regex("(http://127\\.0\\.0\\.1:[0-9]+/) \\(pid ([0-9]+)"))) return;
    url = found[1].str();
    pid = static_cast<pid_t>(std::stol(found[2].str()));
  }
  /// Ctrl-C (SIGINT) when it listens; its exit code.
  int stop() {
    if (pid > 0) ::kill(pid, SIGINT);
    const int status = output == nullptr ? -1 : pclose(output);
    output = nullptr;
    return test::exitCodeOf(status);
  }
  ~ViewProcess() {
    if (output != nullptr) stop();
  }
};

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

// A trajectories.jsonl line nested deeper than a replan's is an error naming it: such a line
// (fuzz_run_page: 10 000 brackets) overflowed the stack in the rounding of its numbers. A
// replan's own depth, and brackets inside strings, are fine.
TEST(RunPage, RefusesATrajectoryLineNestedTooDeep) {
  const fs::path run = fakeRun("deep");
  const std::size_t depth = 200'000;
  std::ofstream(run / "trajectories.jsonl") << replanLine() << "\n" << std::string(depth, '[') << std::string(depth, ']') << "\n";
  try {
    viewer::runPageHtml(run.string(), viewer::builtViewerAssets());
    ADD_FAILURE() << "no error";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("trajectories.jsonl:2: nested more than 64 deep"), std::string::npos) << error.what();
  }
  std::ofstream(run / "trajectories.jsonl") << replanLine() << "\n"
                                            << R"({"note":")" << std::string(100, '[') << R"(\"[","a":[[[[[1]]]]]})" << "\n";
  const std::string lines = inlinedRun(viewer::runPageHtml(run.string(), viewer::builtViewerAssets()))["files"]["trajectories.jsonl"];
  EXPECT_NE(lines.find(R"("a":[[[[[1]]]]])"), std::string::npos) << lines;
  fs::remove_all(run);
}

// A run with the tag camera's images: images.csv's rows inlined as [t, base64 JPEG] in its
// order; a bad row or a missing image is an error naming it.
TEST(RunPage, InlinesTheTagCamerasImagesInTheirOrder) {
  const fs::path run = fakeRun("images");
  EXPECT_TRUE(inlinedImages(viewer::runPageHtml(run.string(), viewer::builtViewerAssets())).is_null());
  fs::create_directories(run / "images");
  std::ofstream(run / "images" / "000000500.jpg", std::ios::binary) << std::string("\xff\xd8jpeg", 6);
  std::ofstream(run / "images" / "000001000.jpg", std::ios::binary) << "ab";
  std::ofstream(run / "images.csv") << "t,file\n0.5000,000000500.jpg\n1.0000,000001000.jpg\n";
  const nlohmann::json images = inlinedImages(viewer::runPageHtml(run.string(), viewer::builtViewerAssets()));
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0], nlohmann::json::array({0.5, "/9hqcGVn"}));  // base64 of FF D8 'j' 'p' 'e' 'g'
  EXPECT_EQ(images[1], nlohmann::json::array({1.0, "YWI="}));
  const auto error_of = [&run] {
    try {
      viewer::runPageHtml(run.string(), viewer::builtViewerAssets());
    } catch (const common::InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  std::ofstream(run / "images.csv") << "t,file\n0.5000,../world.json\n";
  EXPECT_NE(error_of().find("images.csv:2"), std::string::npos) << error_of();
  std::ofstream(run / "images.csv") << "t,file\nsoon,000000500.jpg\n";
  EXPECT_NE(error_of().find("images.csv:2"), std::string::npos) << error_of();
  std::ofstream(run / "images.csv") << "t,file\n,000000500.jpg\n";  // no time at all
  EXPECT_NE(error_of().find("images.csv:2"), std::string::npos) << error_of();
  std::ofstream(run / "images.csv") << "time,name\n0.5000,000000500.jpg\n";
  EXPECT_NE(error_of().find("images.csv:1"), std::string::npos) << error_of();
  std::ofstream(run / "images.csv") << "t,file\n0.5000,000000500.jpg\n2.0,000002000.jpg\n";
  EXPECT_NE(error_of().find("000002000.jpg"), std::string::npos) << error_of();
  fs::remove_all(run);
}

TEST(CampaignPage, ReadsQuotedCsvCells) {
  const auto rows = viewer::csvRows("id,note\nr1,\"a, \"\"b\"\"\nc\"\n\nr2,\r\n");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1], (std::vector<std::string>{"r1", "a, \"b\"\nc"}));
  EXPECT_EQ(rows[2], (std::vector<std::string>{"r2", ""}));
  EXPECT_TRUE(common::isPlainFileName("room_003.fast"));
  for (const char* bad : {"", "..", ".hidden", "a/b", "a b", "x<y"}) EXPECT_FALSE(common::isPlainFileName(bad)) << bad;
}

namespace {

// A campaign folder of two fake runs (one ok, with a figure; one failed) and campaign.csv.
fs::path fakeCampaign(const std::string& name) {
  const fs::path folder = freshFolder(name);
  for (const char* id : {"w.ok", "w.bad"}) {
    fs::create_directories(folder / "runs" / id);
    for (const auto& [file, text] : fakeRunFiles()) std::ofstream(folder / "runs" / id / file) << text;
  }
  std::ofstream(folder / "runs" / "w.ok" / "tracking_error.svg") << "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>";
  std::ofstream(folder / "campaign.csv") << "id,world,group,variant,seed,status,exit_code,signal,wall_s,options.x,"
                                            "tracking_error_xy.mean\n"
                                            "w.ok,w,room,default,,ok,0,0,1.500,\"[1,2]\",0.123456\n"
                                            "w.bad,w,room,default,,failed,1,0,0.200,,\n";
  std::ofstream(folder / "error_hist.svg") << "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>";
  return folder;
}

}  // namespace

// The index: a row per campaign.csv run, its name linked as told, numbers shown to 3
// decimals and sorted by their exact text, the run's figures linked, the histogram inlined.
TEST(CampaignPage, ListsEveryRunWithItsFiguresAndLinks) {
  const fs::path folder = fakeCampaign("campaign_index");
  EXPECT_TRUE(viewer::isCampaignFolder(folder.string()));
  EXPECT_FALSE(viewer::isCampaignFolder((folder / "runs" / "w.ok").string()));
  const std::string html = viewer::campaignIndexHtml(
      folder.string(), [](const std::string& id) { return id == "w.ok" ? "runs/w.ok/replay.html" : ""; },
      [](const std::string& id, const std::string& file) { return "runs/" + id + "/" + file; });
  EXPECT_NE(html.find("<td><a href=\"runs/w.ok/replay.html\">w.ok</a></td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>w.bad</td>"), std::string::npos);
  EXPECT_NE(html.find("<td data-value=\"0.123456\">0.123</td>"), std::string::npos);  // after a quoted "[1,2]"
  EXPECT_NE(html.find("<a href=\"runs/w.ok/tracking_error.svg\">tracking_error</a>"), std::string::npos);
  EXPECT_NE(html.find("data:image/svg+xml;base64,"), std::string::npos);
  EXPECT_NE(html.find("2 runs: 1 failed, 1 ok"), std::string::npos);
  fs::remove(folder / "campaign.csv");
  EXPECT_THROW(viewer::campaignIndexHtml(folder.string(), nullptr, nullptr), common::InputError);
  fs::remove_all(folder);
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

// `view CAMPAIGN_DIR` serves the index, each run's replay page and figures, nothing outside
// runs/; --export writes the index with links relative to the file.
TEST(ViewCli, ServesACampaignsIndexItsRunsAndTheirFigures) {
  const fs::path folder = fakeCampaign("campaign_serve");
  ViewProcess server(folder);
  ASSERT_FALSE(server.url.empty()) << server.first_line;
  const std::string url = server.url;
  const std::string index = test::runCommand("curl -s " + url).output;
  EXPECT_NE(index.find("<a href=\"runs/w.ok/\">w.ok</a>"), std::string::npos) << index;
  const std::string replay = test::runCommand("curl -s " + url + "runs/w.ok/").output;
  EXPECT_NE(replay.find("quadtrackViewer"), std::string::npos) << replay.substr(0, 300);
  const std::string figure = test::runCommand("curl -s -i " + url + "runs/w.ok/tracking_error.svg").output;
  EXPECT_NE(figure.find("Content-Type: image/svg+xml"), std::string::npos) << figure;
  for (const char* outside : {"runs/../campaign.csv", "runs/w.ok/world.json", "runs/nowhere/", "campaign.csv"}) {
    EXPECT_EQ(test::runCommand("curl -s -i --path-as-is " + url + outside).output.rfind("HTTP/1.1 404 Not Found\r\n", 0), 0u)
        << outside;
  }
  EXPECT_EQ(index.find("href=\"runs/w.bad/\""), std::string::npos) << "a failed run linked";
  fs::remove(folder / "runs" / "w.bad" / "world.json");  // a run the page cannot show: 500 naming the file
  const std::string broken = test::runCommand("curl -s -i " + url + "runs/w.bad/").output;
  EXPECT_EQ(broken.rfind("HTTP/1.1 500 Internal Server Error\r\n", 0), 0u) << broken;
  EXPECT_NE(broken.find("world.json"), std::string::npos) << broken;
  EXPECT_EQ(server.stop(), 0);

  fs::create_directories(folder / "pages");
  std::ofstream(folder / "runs" / "w.ok" / "replay.html") << "<html></html>";
  const test::CommandOutput exported = test::runCli("view " + folder.string() + " --export " + (folder / "pages" / "index.html").string());
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  const std::string html = test::runCommand("cat " + (folder / "pages" / "index.html").string()).output;
  EXPECT_NE(html.find("<a href=\"../runs/w.ok/replay.html\">w.ok</a>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>w.bad</td>"), std::string::npos);  // no replay file: no link
  fs::remove_all(folder);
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

// A short run of paper_open_room (the tag in view, events, replans, the tag camera's images)
// to look at.
const fs::path& shortRun() {
  static const fs::path folder = [] {
    const fs::path f = freshFolder("run");
    const test::CommandOutput run = test::runCli("run paper_open_room --duration 6 --no-plots --no-mcap --record-images --out " + f.string());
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

// A real campaign (four short runs): the index.html it writes, from a file:// URL with the
// network off, lists campaign.csv's runs, sorts by a heading's click, and opens a run's
// replay page from its link. (ViewCli checks what `view` serves of a campaign.)
TEST(ViewInChromium, ACampaignsIndexListsSortsAndOpensItsRuns) {
  const fs::path folder = freshFolder("campaign_browser");
  std::ofstream(folder / "spec.yaml") << "name: browser\nworlds:\n  - scenario: paper_open_room\n  - generate: {kind: room, first_seed: 3, count: 1}\n"
                                         "seeds: [1, 2]\nvariants:\n  - {name: quick, args: [--target, truth, --odometry, truth, --duration, \"2\"]}\n";
  const test::CommandOutput campaign =
      test::runCli("campaign " + (folder / "spec.yaml").string() + " --out " + (folder / "out").string());
  ASSERT_EQ(campaign.exit_code, 0) << campaign.output;
  const std::string check = "QUADTRACK_VIEWER_NODE_MODULES=" QUADTRACK_VIEWER_NODE_MODULES " node " QUADTRACK_SOURCE_DIR
                            "/tests/viewer/campaign_check.mjs ";
  const test::CommandOutput from_disk =
      test::runCommand(check + "file://" + (folder / "out" / "index.html").string() + " " + (folder / "out").string() + " --offline 2>&1");
  EXPECT_EQ(from_disk.exit_code, 0) << from_disk.output;
  std::printf("%s", from_disk.output.c_str());
  fs::remove_all(folder);
}

// The same checks on the page `quadtrack view` serves, which stops on Ctrl-C with 0.
TEST(ViewInChromium, TheServedPageShowsTheRunAndCtrlCStopsTheServer) {
  ViewProcess server(shortRun());
  ASSERT_FALSE(server.url.empty()) << server.first_line;
  const test::CommandOutput checked = browserCheck(server.url, "");
  EXPECT_EQ(checked.exit_code, 0) << checked.output;
  std::printf("%s", checked.output.c_str());
  EXPECT_EQ(server.stop(), 0);
}
#endif
