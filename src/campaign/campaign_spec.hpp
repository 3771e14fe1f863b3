#pragma once
// A campaign: many `quadtrack run`s over worlds × seeds × variants, described by one YAML
// file (campaigns/*.yaml):
//
//   name: generated_100
//   time_limit: 600              # optional, s of wall time per run (default 600)
//   plots: false                 # optional, draw each run's figures (default false)
//   replays: true                # optional, write each run's replay page (default true)
//   worlds:
//     - generate: {kind: forest, first_seed: 1, count: 25, speed: [0.2, 1.5], height: [0.8, 2.0]}
//     - scenario: paper_obstacles    # a built-in name, or a file relative to this one
//   seeds: [1, 2]                # optional: each run's --seed; default the world's own seed
//   variants:                    # optional: default one variant "default" with no arguments
//     - name: tag_truth
//       args: [--target, tag, --odometry, truth]
//       binary: ../build-before/bin/quadtrack   # optional, relative to this file
//   faults:                      # optional: fault sets, an axis (each replaces the scenario's `faults:`)
//     - name: none               # no `faults` and no `file`: no faults
//     - name: camera
//       faults: {camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5]]}}
//     - name: all
//       file: faults/all.yaml    # a file holding a `faults:` section, relative to this one
//
// Unknown keys are errors naming the file, line and key, as in scenario files.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "worldgen/world_generator.hpp"

namespace quadtrack::campaign {

/// One world of the campaign: generated, or a scenario file or built-in name.
struct CampaignWorld {
  std::string name;  ///< unique in the campaign: the scenario's name, or KIND_SEED
  std::string group; ///< the kind of a generated world, the name of a scenario
  std::optional<worldgen::GeneratorOptions> generate;  ///< set for a generated world
  std::string scenario;  ///< a file path (absolute) or a built-in name, when not generated
};

/// One way of running every world: a binary and the arguments added to `run`.
struct CampaignVariant {
  std::string name;
  std::optional<std::string> binary;  ///< absolute path; unset: the campaign's own quadtrack
  std::vector<std::string> args;
};

/// One fault set of the campaign's `faults` axis: `run --faults` with this section.
struct CampaignFaultSet {
  std::string name;
  scenario::FaultSpec faults;  ///< empty: none
};

/// The whole campaign as read from its file, with every world listed.
struct CampaignSpec {
  std::string name;
  double time_limit_s = 600.0;
  bool plots = false;
  /// Each run that ends ok gets runs/ID/replay.html (`quadtrack view`'s page), which report.md
  /// and index.html link to. A page is 0.6 MB of script and the run's data: 1.5 MB for a 6 s
  /// run, 35 MB for a 10-minute one; `replays: false` for a campaign of many long runs
  /// (`quadtrack view` on its folder still serves every run's page, made when opened).
  bool replays = true;
  std::vector<CampaignWorld> worlds;
  std::vector<std::uint64_t> seeds;  ///< empty: each world's own seed
  std::vector<CampaignVariant> variants;
  std::vector<CampaignFaultSet> fault_sets;  ///< empty: no fault axis (the scenarios' own faults)
};

/// One run of the campaign.
struct PlannedRun {
  std::string id;  ///< WORLD.VARIANT[.FAULTS][.sSEED]: a folder name
  std::size_t world = 0;    ///< index into spec.worlds
  std::size_t variant = 0;  ///< index into spec.variants
  std::optional<std::size_t> fault_set;  ///< index into spec.fault_sets, when the spec has them
  std::optional<std::uint64_t> seed;
};

/// Parses a campaign; relative paths are taken from base_dir. Throws common::InputError
/// naming `source`, the line and the key.
CampaignSpec parseCampaignSpec(const std::string& text, const std::string& source, const std::string& base_dir);

/// Loads a campaign file. Throws common::InputError.
CampaignSpec loadCampaignSpecFile(const std::string& path);

/// Every run, worlds outermost, then variants, then fault sets, then seeds.
std::vector<PlannedRun> planRuns(const CampaignSpec& spec);

}  // namespace quadtrack::campaign
