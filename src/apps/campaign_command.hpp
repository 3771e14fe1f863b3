#pragma once
// `quadtrack campaign SPEC.yaml -j N --out DIR`: many runs in parallel (campaign module).

#include <string>

#include <CLI/CLI.hpp>

namespace quadtrack::apps {

/// Command-line values of `quadtrack campaign`.
struct CampaignCommandOptions {
  std::string spec;
  std::string out;
  int jobs = 2;
  bool retry_failed = false;
};

/// Adds the `campaign` subcommand to app; options are written into `options`.
CLI::App* addCampaignCommand(CLI::App& app, CampaignCommandOptions& options);

/// Runs the campaign: 0 when every run ended ok, 1 when some did not (or it was
/// interrupted: rerun the same command to resume). Throws common::InputError for bad input.
int runCampaignCommand(const CampaignCommandOptions& options);

}  // namespace quadtrack::apps
