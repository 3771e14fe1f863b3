#include "apps/campaign_command.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "campaign/campaign_runner.hpp"
#include "common/input_error.hpp"

namespace quadtrack::apps {

namespace {

// Set by SIGINT/SIGTERM: a signal handler can only reach a flag of static storage.
std::atomic<bool> g_campaign_stop{false};

extern "C" void requestCampaignStop(int /*signal*/) { g_campaign_stop.store(true); }

}  // namespace

CLI::App* addCampaignCommand(CLI::App& app, CampaignCommandOptions& options) {
  CLI::App* command = app.add_subcommand(
      "campaign", "Run scenario files or generated worlds x seeds x variants as parallel processes and report");
  command->footer("Each run is a `quadtrack run` process with a time limit; a crash or a hang is recorded and the "
                  "campaign goes on. Rerun the same command to resume an interrupted campaign. Output: "
                  "campaign.csv, report.md, error_hist.svg, visible_hist.svg, worlds/, runs/. Exit codes: 0 every "
                  "run ok, 1 some runs failed or the campaign was interrupted, 2 bad input.");
  command->add_option("spec", options.spec, "Campaign file (YAML)")->required()->check(CLI::ExistingFile);
  command->add_option("--out", options.out, "Output folder")->required();
  command->add_option("-j,--jobs", options.jobs, "Runs at once")->capture_default_str();
  command->add_flag("--retry-failed", options.retry_failed, "Also redo the runs that failed in an earlier call");
  return command;
}

int runCampaignCommand(const CampaignCommandOptions& options) {
  const campaign::CampaignSpec spec = campaign::loadCampaignSpecFile(options.spec);
  campaign::CampaignOptions run_options;
  run_options.out_dir = options.out;
  run_options.jobs = options.jobs;
  run_options.retry_failed = options.retry_failed;
  run_options.progress = isatty(fileno(stdout)) != 0;
  std::error_code error;
  run_options.self_binary = std::filesystem::read_symlink("/proc/self/exe", error).string();
  if (error) throw common::InputError("cannot find this quadtrack's own binary (/proc/self/exe): " + error.message());
  g_campaign_stop.store(false);
  const auto previous_int = std::signal(SIGINT, requestCampaignStop);
  const auto previous_term = std::signal(SIGTERM, requestCampaignStop);
  const campaign::CampaignResult result = campaign::runCampaign(spec, run_options, &g_campaign_stop);
  std::signal(SIGINT, previous_int);
  std::signal(SIGTERM, previous_term);
  int ok = 0;
  for (const campaign::RunRecord& run : result.runs) ok += run.status == "ok" ? 1 : 0;
  fmt::print("campaign {}: {} runs, {} ok ({} run now, {} from before){}\nreport: {}/report.md\n", spec.name,
             result.runs.size(), ok, result.ran, result.reused,
             result.interrupted ? "; interrupted: rerun to resume" : "", options.out);
  return ok == static_cast<int>(result.runs.size()) ? 0 : 1;
}

}  // namespace quadtrack::apps
