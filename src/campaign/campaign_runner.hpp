#pragma once
// `quadtrack campaign`: writes the campaign's generated worlds, runs every planned run as a
// `quadtrack run` process (runProcesses), resumes an interrupted campaign without redoing
// the runs that ended, and writes the table and the report (campaign_report).
//
// Output folder:
//   worlds/WORLD.yaml          the generated worlds (a resumed campaign checks they match)
//   faults/SET.yaml            the fault sets, for `run --faults` (checked likewise)
//   runs/ID/                   the run's own output (summary.json, time series, ...)
//   runs/ID/campaign_log.txt   its stdout and stderr
//   runs/ID/campaign_result.json  how it ended; written last, so its presence means done
//   runs/ID/replay.html        its replay page (spec `replays`, for the runs that ended ok)
//   campaign.csv, report.md, error_hist.svg, visible_hist.svg
//   index.html                 the runs, sortable, linked to their replays (quadtrack view)

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "campaign/campaign_spec.hpp"

namespace quadtrack::campaign {

/// How to run a campaign.
struct CampaignOptions {
  std::string out_dir;
  int jobs = 2;               ///< runs at once, >= 1
  std::string self_binary;    ///< the quadtrack that runs variants naming no binary
  bool retry_failed = false;  ///< also redo the runs that ended in a failure
  bool progress = false;      ///< a progress line on stdout (for a terminal)

  /// False, with a message naming the option, for an empty folder or binary or jobs < 1.
  bool isValid(std::string* error) const;
};

/// One run of the campaign as it ended (or "pending" when it has not).
struct RunRecord {
  std::string id;
  std::string world;
  std::string group;    ///< the generated world's kind, or the scenario's name
  std::string variant;
  std::string fault_set;  ///< the fault set's name; empty without a fault axis
  std::optional<std::uint64_t> seed;
  /// ok | failed (exit code != 0) | crashed (a signal) | timed_out | not_started |
  /// no_world (its world could not be generated) | pending
  std::string status = "pending";
  int exit_code = -1;
  int signal = 0;
  double wall_s = 0.0;
  std::string message;      ///< the log's last line for a failure, or why the world is missing
  std::string replay_note;  ///< why a run that ended ok has no replay page; empty when it has one
  nlohmann::json summary;   ///< the run's summary.json; null when it wrote none
};

/// What a campaign did.
struct CampaignResult {
  std::vector<RunRecord> runs;  ///< every planned run, in plan order
  int ran = 0;                  ///< runs this call ran
  int reused = 0;               ///< runs found finished from an earlier call
  bool interrupted = false;     ///< stopped through `stop` before every run ended
};

/// Runs the campaign (see the header comment). `stop`, when set, stops it as runProcesses
/// does; the report is written either way, the replay pages only when no run was interrupted. Throws common::InputError for invalid options, a
/// generated world that differs from the one already in the folder, or a folder it cannot
/// write.
CampaignResult runCampaign(const CampaignSpec& spec, const CampaignOptions& options,
                           const std::atomic<bool>* stop = nullptr);

}  // namespace quadtrack::campaign
