#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "campaign/campaign_report.hpp"
#include "campaign/campaign_runner.hpp"
#include "campaign/campaign_spec.hpp"
#include "campaign/process_pool.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"

namespace quadtrack::campaign {
namespace {

namespace fs = std::filesystem;

class CampaignTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("quadtrack_campaign_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  std::string path(const std::string& name) const { return (folder_ / name).string(); }
  std::string write(const std::string& name, const std::string& text, bool executable = false) const {
    std::ofstream(path(name), std::ios::binary) << text;
    if (executable) fs::permissions(path(name), fs::perms::owner_all);
    return path(name);
  }
  std::string errorOf(const std::string& text) const {
    try {
      parseCampaignSpec(text, "spec.yaml", folder_.string());
    } catch (const common::InputError& error) {
      return error.what();
    }
    return "";
  }
  fs::path folder_;
};

TEST_F(CampaignTest, SpecListsEveryWorldVariantAndSeed) {
  write("mine.yaml", common::readFile(std::string(QUADTRACK_SOURCE_DIR) + "/scenarios/paper_open_room.yaml", 1 << 20));
  const CampaignSpec spec = parseCampaignSpec(R"(name: study
time_limit: 30
worlds:
  - generate: {kind: walls, first_seed: 4, count: 3, speed: [0.5, 1.0]}
  - scenario: mine.yaml
  - scenario: paper_obstacles
seeds: [7, 8]
variants:
  - {name: a, args: [--target, truth]}
  - {name: b, binary: bin/old, args: []}
)",
                                              "spec.yaml", folder_.string());
  EXPECT_EQ(spec.time_limit_s, 30.0);
  ASSERT_EQ(spec.worlds.size(), 5U);
  EXPECT_EQ(spec.worlds[0].name, "walls_004");
  EXPECT_EQ(spec.worlds[2].name, "walls_006");
  EXPECT_EQ(spec.worlds[2].group, "walls");
  ASSERT_TRUE(spec.worlds[1].generate.has_value());
  EXPECT_EQ(spec.worlds[1].generate->seed, 5U);
  EXPECT_EQ(spec.worlds[1].generate->min_speed, 0.5);
  EXPECT_EQ(spec.worlds[3].name, "paper_open_room");  // the file's own name
  EXPECT_EQ(spec.worlds[3].scenario, path("mine.yaml"));
  EXPECT_EQ(spec.worlds[4].scenario, "paper_obstacles");
  EXPECT_EQ(spec.variants[1].binary, path("bin/old"));
  const std::vector<PlannedRun> runs = planRuns(spec);
  ASSERT_EQ(runs.size(), 5U * 2U * 2U);
  EXPECT_EQ(runs[0].id, "walls_004.a.s7");
  EXPECT_EQ(runs[1].id, "walls_004.a.s8");
  EXPECT_EQ(runs[2].id, "walls_004.b.s7");
  EXPECT_EQ(runs.back().id, "paper_obstacles.b.s8");
}

// Fault sets are an axis: inline, from a file, or none; each run gets its set's file through
// `run --faults` and the report a row per set.
TEST_F(CampaignTest, FaultSetsAreAnAxisPassedToEachRun) {
  write("blackout.yaml", "faults:\n  camera: {blackouts: [[0.2, 0.4]]}\n");
  const std::string spec_path = write("spec.yaml", R"(name: faulty
worlds:
  - scenario: paper_open_room
seeds: [1, 2]
variants:
  - {name: truth, args: [--target, truth, --odometry, truth, --duration, "1.0"]}
faults:
  - name: none
  - name: ghosts
    faults: {tag: {false_detection_rate: 0.2}}
  - name: blackout
    file: blackout.yaml
)");
  const CampaignSpec spec = loadCampaignSpecFile(spec_path);
  ASSERT_EQ(spec.fault_sets.size(), 3U);
  EXPECT_FALSE(spec.fault_sets[0].faults.any());
  EXPECT_EQ(spec.fault_sets[1].faults.tag.false_detection_rate, 0.2);
  EXPECT_EQ(spec.fault_sets[2].faults.camera.blackouts, (std::vector<scenario::TimeWindow>{{0.2, 0.4}}));
  const std::vector<PlannedRun> plan = planRuns(spec);
  ASSERT_EQ(plan.size(), 6U);
  EXPECT_EQ(plan[0].id, "paper_open_room.truth.none.s1");
  EXPECT_EQ(plan[3].id, "paper_open_room.truth.ghosts.s2");
  EXPECT_EQ(plan[5].id, "paper_open_room.truth.blackout.s2");

  CampaignOptions options;
  options.out_dir = path("out");
  options.self_binary = QUADTRACK_CLI;
  const CampaignResult result = runCampaign(spec, options);
  ASSERT_EQ(result.runs.size(), 6U);
  for (const RunRecord& run : result.runs) ASSERT_EQ(run.status, "ok") << run.id << ": " << run.message;
  // Each run injected its set's faults: summary.json's options repeat them.
  EXPECT_FALSE(result.runs[0].summary.contains("faults"));
  EXPECT_EQ(summaryNumber(result.runs[2].summary, "options.faults.tag.false_detection_rate"), 0.2);
  EXPECT_GT(summaryNumber(result.runs[2].summary, "faults.ghost_tags").value_or(0.0), 0.0);
  EXPECT_EQ(summaryNumber(result.runs[4].summary, "faults.tag_frames_lost"), 6.0);  // 0.2 s at 30 Hz
  EXPECT_EQ(result.runs[4].fault_set, "blackout");
  // The set's file reads back to what the spec said.
  EXPECT_EQ(scenario::loadFaultsFile(path("out/faults/ghosts.yaml")), spec.fault_sets[1].faults);
  const std::string csv = common::readFile(path("out/campaign.csv"), 1 << 24);
  EXPECT_NE(csv.find("\npaper_open_room.truth.blackout.s1,paper_open_room,paper_open_room,truth,blackout,1,ok,"),
            std::string::npos)
      << csv;
  const std::string report = common::readFile(path("out/report.md"), 1 << 24);
  EXPECT_NE(report.find("## Faults"), std::string::npos) << report;
  EXPECT_NE(report.find("| none | paper_open_room | 2 | 2 | 0 | 0 |"), std::string::npos) << report;
  EXPECT_NE(report.find("| blackout | paper_open_room | 2 | 2 | 0 | 0 |"), std::string::npos) << report;
  // A resumed campaign whose fault set changed refuses the folder.
  write("out/faults/ghosts.yaml", "faults: {}\n");
  EXPECT_THROW(runCampaign(spec, options), common::InputError);
}

// A generated world's seed must fit a scenario's (an int64): first_seed + count - 1 overflowed.
TEST_F(CampaignTest, GeneratedSeedsFitAnInt64) {
  const std::string error = errorOf("name: c\nworlds:\n  - generate: {kind: forest, first_seed: 9223372036854775807, count: 2}\n");
  EXPECT_NE(error.find("expected first_seed + count - 1 <= 9223372036854775807"), std::string::npos) << error;
  EXPECT_NE(error.find("worlds[0].generate.first_seed"), std::string::npos) << error;
  const CampaignSpec spec = parseCampaignSpec(
      "name: c\nworlds:\n  - generate: {kind: forest, first_seed: 9223372036854775806, count: 2}\n", "spec.yaml",
      folder_.string());
  ASSERT_EQ(spec.worlds.size(), 2u);
  EXPECT_EQ(spec.worlds[1].generate->seed, 9223372036854775807u);
}

TEST_F(CampaignTest, SpecErrorsNameTheKeyAndLine) {
  const std::string head = "name: x\nworlds:\n";
  EXPECT_NE(errorOf(head + "  - scenario: paper_obstacles\ncolour: red\n").find("colour"), std::string::npos);
  EXPECT_NE(errorOf(head + "  - {scenario: paper_obstacles, generate: {kind: room, first_seed: 1, count: 1}}\n")
                .find("one of 'generate' or 'scenario'"),
            std::string::npos);
  EXPECT_NE(errorOf(head + "  - generate: {kind: castle, first_seed: 1, count: 1}\n").find("kind"), std::string::npos);
  EXPECT_NE(errorOf(head + "  - generate: {kind: room, first_seed: 1, count: 1, speed: [2, 1]}\n").find("min <= max"),
            std::string::npos);
  EXPECT_NE(errorOf(head + "  - scenario: nowhere.yaml\n").find("neither"), std::string::npos);
  EXPECT_NE(errorOf(head + "  - scenario: paper_obstacles\n  - scenario: paper_obstacles\n").find("twice"),
            std::string::npos);
  EXPECT_NE(errorOf(head + "  - scenario: paper_obstacles\nvariants:\n  - {name: v, args: [--out, x]}\n")
                .find("--out and --seed"),
            std::string::npos);
  EXPECT_NE(errorOf("name: a/b\nworlds:\n  - scenario: paper_obstacles\n").find("letters"), std::string::npos);
  const std::string world = head + "  - scenario: paper_obstacles\n";
  EXPECT_NE(errorOf(world + "faults:\n  - {name: a, faults: {}, file: x.yaml}\n").find("not both"), std::string::npos);
  EXPECT_NE(errorOf(world + "faults:\n  - {name: a}\n  - {name: a}\n").find("twice"), std::string::npos);
  EXPECT_NE(errorOf(world + "faults:\n  - {name: a, faults: {camera: {drop_probability: 2}}}\n")
                .find("faults[0].faults.camera.drop_probability"),
            std::string::npos);
  EXPECT_NE(errorOf(world + "faults: []\n").find("at least one fault set"), std::string::npos);
  EXPECT_NE(errorOf(world + "variants:\n  - {name: v, args: [--faults, f.yaml]}\nfaults:\n  - {name: a}\n")
                .find("sets --faults itself"),
            std::string::npos);
  const std::string line = errorOf(head + "  - scenario: paper_obstacles\ntime_limit: -1\n");
  EXPECT_NE(line.find("spec.yaml:4"), std::string::npos) << line;
}

TEST_F(CampaignTest, ProcessesReportExitCodesCrashesTimeOutsAndMissingPrograms) {
  const std::string exit3 = write("exit3.sh", "#!/bin/sh\necho going >&2\nexit 3\n", true);
  const std::string crash = write("crash.sh", "#!/bin/sh\nkill -SEGV $$\n", true);
  const std::string hang = write("hang.sh", "#!/bin/sh\nsleep 30\n", true);
  const std::vector<ProcessJob> jobs{{{exit3}, path("a.log")},
                                     {{crash}, path("b.log")},
                                     {{hang}, path("c.log")},
                                     {{path("missing")}, path("d.log")},
                                     {{"/bin/true"}, path("e.log")}};
  std::vector<ProcessOutcome> outcomes(jobs.size());
  std::vector<bool> done(jobs.size(), false);
  runProcesses(jobs, 2, 0.5, [&](std::size_t job, const ProcessOutcome& outcome) {
    EXPECT_FALSE(done[job]);
    done[job] = true;
    outcomes[job] = outcome;
  });
  for (bool d : done) EXPECT_TRUE(d);
  EXPECT_EQ(outcomes[0].status, ProcessOutcome::Status::kExited);
  EXPECT_EQ(outcomes[0].exit_code, 3);
  EXPECT_EQ(common::readFile(path("a.log"), 100), "going\n");  // stderr goes to the log
  EXPECT_EQ(outcomes[1].status, ProcessOutcome::Status::kSignalled);
  EXPECT_EQ(outcomes[1].signal, SIGSEGV);
  EXPECT_EQ(outcomes[2].status, ProcessOutcome::Status::kTimedOut);
  EXPECT_GE(outcomes[2].wall_s, 0.5);
  EXPECT_EQ(outcomes[3].status, ProcessOutcome::Status::kNotStarted);
  EXPECT_EQ(outcomes[4].status, ProcessOutcome::Status::kExited);
  EXPECT_EQ(outcomes[4].exit_code, 0);
}

TEST_F(CampaignTest, AStopInterruptsTheRunningAndStartsNoMore) {
  const std::string hang = write("hang.sh", "#!/bin/sh\nsleep 30\n", true);
  std::atomic<bool> stop{false};
  std::vector<ProcessOutcome::Status> statuses;
  std::vector<ProcessJob> jobs(3, ProcessJob{{hang}, path("h.log")});
  jobs.insert(jobs.begin(), ProcessJob{{"/bin/true"}, path("t.log")});
  runProcesses(jobs, 2, 60.0, [&](std::size_t, const ProcessOutcome& outcome) {
    statuses.push_back(outcome.status);
    stop.store(true);  // after the first run ends
  }, &stop);
  // /bin/true ended; the hang that started beside it was stopped; the other two never ran.
  ASSERT_EQ(statuses.size(), 2U);
  EXPECT_EQ(statuses[0], ProcessOutcome::Status::kExited);
  EXPECT_EQ(statuses[1], ProcessOutcome::Status::kInterrupted);
}

RunRecord record(const std::string& variant, const std::string& group, double error, double visible, int collisions) {
  RunRecord r;
  r.id = variant + "." + group;
  r.variant = variant;
  r.group = group;
  r.world = group;
  r.status = "ok";
  r.exit_code = 0;
  r.summary = {{"tracking_error_xy", {{"mean", error}}},
               {"target", {{"visible_fraction", visible}}},
               {"collisions", collisions},
               {"scenario", "a,\"b\""},
               {"options", {{"loop", {{"thrust_range", {0.1, 0.9}}}}}}};
  return r;
}

TEST_F(CampaignTest, ReportTakesMediansOverTheRunsThatEndedOk) {
  std::vector<RunRecord> records{record("new", "forest", 0.2, 0.9, 0), record("new", "forest", 0.4, 1.0, 0),
                                 record("new", "forest", 0.9, 0.5, 2), record("new", "room", 0.3, 0.8, 0)};
  RunRecord failed = record("new", "room", 9.0, 0.0, 5);
  failed.status = "timed_out";
  failed.message = "killed";
  records.push_back(failed);
  const std::string report = campaignReportMarkdown(CampaignSpec{}, records);
  // forest: median of 0.2, 0.4, 0.9; 2 of 3 runs at most 0.5 m; 2 collisions in one run.
  EXPECT_NE(report.find("| new | forest | 3 | 3 | 0.400 | 67 % | 0.900 | - | 2 (1 runs) |"), std::string::npos) << report;
  // room: the timed-out run counts as a run, not in the medians.
  EXPECT_NE(report.find("| new | room | 2 | 1 | 0.300 | 100 % | 0.800 | - | 0 (0 runs) |"), std::string::npos) << report;
  EXPECT_NE(report.find("| new | **all** | 5 | 4 | 0.350 | 75 % |"), std::string::npos) << report;
  EXPECT_NE(report.find("`new.room`: timed_out: killed"), std::string::npos) << report;
  // Every run in the runs table: those that ended ok linked to their replay pages.
  EXPECT_NE(report.find("| [new.forest](runs/new.forest/replay.html) | new | - | ok | 0.200 | 0.900 |"), std::string::npos) << report;
  EXPECT_NE(report.find("| `new.room` | new | - | timed_out | 9.000 | 0.000 |"), std::string::npos) << report;
  const std::string csv = campaignCsv(records);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header, "id,world,group,variant,faults,seed,status,exit_code,signal,wall_s,collisions,options.loop.thrust_range,"
                    "scenario,target.visible_fraction,tracking_error_xy.mean");
  EXPECT_NE(csv.find("new.forest,forest,forest,new,,,ok,0,0,0.000,0,\"[0.1,0.9]\",\"a,\"\"b\"\"\",0.9,0.2\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(errorHistogramSvg(records).find("<svg"), std::string::npos);
}

// The whole campaign with the real quadtrack: two short runs, a crashing variant, then a
// resume that redoes nothing, and a world file that no longer matches.
TEST_F(CampaignTest, RunsResumesAndRecordsFailures) {
  const std::string crash = write("crash.sh", "#!/bin/sh\necho about to crash\nkill -SEGV $$\n", true);
  const std::string spec_path = write("spec.yaml", R"(name: tiny
time_limit: 120
worlds:
  - generate: {kind: room, first_seed: 3, count: 1}
  - scenario: paper_open_room
variants:
  - {name: fast, args: [--target, truth, --odometry, truth, --duration, "0.5"]}
  - {name: broken, binary: crash.sh}
)");
  const CampaignSpec spec = loadCampaignSpecFile(spec_path);
  CampaignOptions options;
  options.out_dir = path("out");
  options.self_binary = QUADTRACK_CLI;
  const CampaignResult first = runCampaign(spec, options);
  ASSERT_EQ(first.runs.size(), 4U);
  EXPECT_EQ(first.ran, 4);
  EXPECT_FALSE(first.interrupted);
  EXPECT_EQ(first.runs[0].id, "room_003.fast");
  EXPECT_EQ(first.runs[0].status, "ok");
  EXPECT_EQ(summaryNumber(first.runs[0].summary, "sim_time_s"), 0.5);
  EXPECT_EQ(first.runs[1].status, "crashed");
  EXPECT_EQ(first.runs[1].message, "about to crash");
  EXPECT_EQ(first.runs[2].status, "ok");
  EXPECT_TRUE(fs::exists(path("out/worlds/room_003.yaml")));
  EXPECT_TRUE(fs::exists(path("out/runs/paper_open_room.fast/summary.json")));
  for (const char* file : {"campaign.csv", "report.md", "error_hist.svg", "visible_hist.svg", "index.html"}) {
    EXPECT_TRUE(fs::exists(path(std::string("out/") + file))) << file;
  }
  // The runs that ended ok have replay pages, which the index and the report link to; the
  // crashed ones none.
  EXPECT_TRUE(fs::exists(path("out/runs/room_003.fast/replay.html")));
  EXPECT_TRUE(fs::exists(path("out/runs/paper_open_room.fast/replay.html")));
  EXPECT_FALSE(fs::exists(path("out/runs/room_003.broken/replay.html")));
  const std::string index = common::readFile(path("out/index.html"), 1 << 24);
  EXPECT_NE(index.find("<a href=\"runs/room_003.fast/replay.html\">room_003.fast</a>"), std::string::npos);
  EXPECT_NE(index.find("<td>room_003.broken</td>"), std::string::npos);
  const std::string report = common::readFile(path("out/report.md"), 1 << 24);
  EXPECT_NE(report.find("[paper_open_room.fast](runs/paper_open_room.fast/replay.html)"), std::string::npos) << report;
  const CampaignResult resumed = runCampaign(spec, options);
  EXPECT_EQ(resumed.ran, 0);
  EXPECT_EQ(resumed.reused, 4);
  EXPECT_EQ(resumed.runs[1].status, "crashed");
  options.retry_failed = true;
  EXPECT_EQ(runCampaign(spec, options).ran, 2);  // the two crashes again
  write("out/worlds/room_003.yaml", "# edited\n");
  EXPECT_THROW(runCampaign(spec, options), common::InputError);
}

}  // namespace
}  // namespace quadtrack::campaign
