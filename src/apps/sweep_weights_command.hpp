#pragma once
// `quadtrack sweep-weights`: the simulation of paper section IV, Fig. 4. One replan on a
// scenario with each of the paper's six weight pairs (λ1, λ2), reporting the trajectory's
// length and its mean distance to the target reference.

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"

namespace quadtrack::apps {

/// One weight pair of eq. (10).
struct WeightPair {
  double lambda1 = 0.0;  ///< tracking error
  double lambda2 = 0.0;  ///< length (velocity)
};

/// The pairs of Fig. 4 (a)-(f), in the paper's order.
std::vector<WeightPair> paperWeightPairs();

/// Where and how the sweep plans: the same state and settings for every pair.
struct SweepSettings {
  double time = 0.0;                        ///< s on the target's path
  std::optional<Eigen::Vector3d> from;      ///< UAV position at rest; default the scenario's start
  /// s. Longer than the tracker's 3 s: the snap term scales as T^-7 against T for the
  /// others, so over 3 s the paper's weights (<= 2) barely move the trajectory, while over
  /// 8 s, as in Fig. 4 where the trajectory reaches the target, they do.
  double horizon = 8.0;
  int degree = 7;
};

/// The outcome of one weight pair.
struct SweepCase {
  WeightPair weights;
  planning::PlanResult plan;
  double length = 0.0;         ///< arc length of the trajectory, m
  double mean_distance = 0.0;  ///< mean ‖f(t) - (target(t) + offset)‖ over the trajectory, m
};

/// Plans once per pair from the same state. Throws common::InputError for bad settings
/// (e.g. a start outside the map).
std::vector<SweepCase> sweepWeights(const scenario::Scenario& scenario, const SweepSettings& settings,
                                    const std::vector<WeightPair>& pairs);

/// Command-line values of `quadtrack sweep-weights`.
struct SweepWeightsCommandOptions {
  std::string scenario;
  double time = 0.0;
  std::optional<std::string> from;  ///< "X,Y,Z"
  std::optional<std::string> json_path;
  double horizon = SweepSettings{}.horizon;
  int degree = 7;
};

/// Adds the `sweep-weights` subcommand to app; options are written into `options`.
CLI::App* addSweepWeightsCommand(CLI::App& app, SweepWeightsCommandOptions& options);

/// Runs the sweep: 0 when every pair planned, 1 otherwise. Throws common::InputError for bad input.
int runSweepWeightsCommand(const SweepWeightsCommandOptions& options);

}  // namespace quadtrack::apps
