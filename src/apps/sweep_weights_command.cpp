#include "apps/sweep_weights_command.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/cli_parsing.hpp"
#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "planning/trajectory_metrics.hpp"

namespace quadtrack::apps {

std::vector<WeightPair> paperWeightPairs() {
  return {{0.0, 0.0}, {1e-4, 1e-2}, {1e-4, 1.0}, {1e-3, 1e-4}, {1e-1, 1e-2}, {1.0, 2.0}};
}

std::vector<SweepCase> sweepWeights(const scenario::Scenario& scenario, const SweepSettings& settings,
                                    const std::vector<WeightPair>& pairs) {
  if (!std::isfinite(settings.time) || settings.time < 0.0) throw common::InputError("--time: expected a time >= 0");
  const map::VoxelGrid grid = system::buildPlanningMap(scenario);
  planning::PlannerState state;
  state.time = settings.time;
  state.position = settings.from.value_or(scenario.uav.start_position);
  if (!grid.indexOf(state.position)) throw common::InputError("--from: the point lies outside the map");
  const planning::SampledPath target = system::scenarioTargetPath(scenario);

  std::vector<SweepCase> cases;
  for (const WeightPair& weights : pairs) {
    planning::TrackingPlannerOptions options = system::trackingPlannerOptions(scenario);
    options.horizon = settings.horizon;
    options.qp.degree = settings.degree;
    options.qp.weight_tracking = weights.lambda1;
    options.qp.weight_length = weights.lambda2;
    std::string error;
    if (!options.isValid(&error)) throw common::InputError(error);
    planning::TrackingPlanner planner(options);
    SweepCase result{weights, planner.plan(state, target, grid), 0.0, 0.0};
    result.length = planning::arcLength(result.plan.trajectory);
    result.mean_distance = planning::meanDistanceToTarget(result.plan.trajectory, target, options.offset);
    cases.push_back(std::move(result));
  }
  return cases;
}

CLI::App* addSweepWeightsCommand(CLI::App& app, SweepWeightsCommandOptions& options) {
  CLI::App* command = app.add_subcommand(
      "sweep-weights", "Paper Fig. 4: plan once with each of the six weight pairs (lambda1, lambda2) and compare "
                       "trajectory length and mean distance to the target");
  command->footer("Exit codes: 0 every pair planned, 1 some pair did not (its status says why), 2 bad input.");
  command->add_option("scenario", options.scenario, "Scenario file, or the name of a built-in scenario")->required();
  command->add_option("--time", options.time, "Replan time on the target's path, s")->capture_default_str();
  command->add_option("--from", options.from, "UAV position X,Y,Z in m, at rest (default: the scenario's start)");
  command->add_option("--json", options.json_path, "Write {\"cases\": [...]} to this file");
  command->add_option("--horizon", options.horizon, "Prediction horizon planned for, s")->capture_default_str();
  command->add_option("--degree", options.degree, "Bézier degree n, 5..10")->capture_default_str();
  return command;
}

int runSweepWeightsCommand(const SweepWeightsCommandOptions& options) {
  const scenario::Scenario scenario = scenario::resolveScenario(options.scenario);
  SweepSettings settings;
  settings.time = options.time;
  if (options.from) settings.from = parsePoint(*options.from, "--from");
  settings.horizon = options.horizon;
  settings.degree = options.degree;
  const std::vector<SweepCase> cases = sweepWeights(scenario, settings, paperWeightPairs());

  fmt::print("{} at t = {:.2f} s\n{:>4} {:>8} {:>8} {:>10} {:>9} {:>14}\n", scenario.name, settings.time, "case",
             "lambda1", "lambda2", "status", "length_m", "mean_dist_m");
  nlohmann::json json_cases = nlohmann::json::array();
  bool all_ok = true;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const SweepCase& c = cases[k];
    all_ok = all_ok && c.plan.ok();
    fmt::print("{:>4} {:>8g} {:>8g} {:>10} {:>9.4f} {:>14.4f}\n", static_cast<char>('a' + k), c.weights.lambda1,
               c.weights.lambda2, planning::toString(c.plan.status), c.length, c.mean_distance);
    json_cases.push_back({{"lambda1", c.weights.lambda1},
                          {"lambda2", c.weights.lambda2},
                          {"status", planning::toString(c.plan.status)},
                          {"length", c.length},
                          {"mean_distance", c.mean_distance},
                          {"duration", c.plan.trajectory.duration()},
                          {"time_stretches", c.plan.time_stretches},
                          {"cost",
                           {{"snap", c.plan.cost.snap}, {"tracking", c.plan.cost.tracking}, {"length", c.plan.cost.length}}}});
  }
  if (options.json_path) {
    const nlohmann::json document = {{"scenario", scenario.name}, {"time", settings.time}, {"cases", json_cases}};
    common::writeFileAtomic(*options.json_path, document.dump(2) + "\n");
  }
  return all_ok ? 0 : 1;
}

}  // namespace quadtrack::apps
