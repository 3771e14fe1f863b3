#include "apps/plan_command.hpp"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/cli_parsing.hpp"
#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "planning/corridor_json.hpp"
#include "planning/qp/qp_json.hpp"

namespace quadtrack::apps {
namespace {

nlohmann::json planToJson(const planning::PlanResult& result) {
  nlohmann::json solver = {{"status", nlohmann::json::array()}, {"iterations", nlohmann::json::array()},
                           {"primal_residual", nlohmann::json::array()}, {"dual_residual", nlohmann::json::array()}};
  for (const planning::qp::QpResult& axis : result.solver) {
    solver["status"].push_back(planning::qp::toString(axis.status));
    solver["iterations"].push_back(axis.iterations);
    solver["primal_residual"].push_back(axis.primal_residual);
    solver["dual_residual"].push_back(axis.dual_residual);
  }
  solver["time_stretches"] = result.time_stretches;
  solver["qp_attempts"] = result.qp_attempts;
  solver["qp_refits"] = result.qp_refits;
  return {{"status", planning::toString(result.status)},
          {"message", result.message},
          {"start_time", result.trajectory.startTime()},
          {"segments", planning::segmentsToJson(result.trajectory, result.segment_cubes)},
          {"corridor", planning::corridorToJson(result.corridor)},
          {"path", planning::pointsToJson(result.path.points_world)},
          {"cost", {{"snap", result.cost.snap}, {"tracking", result.cost.tracking}, {"length", result.cost.length}}},
          {"visibility",
           {{"band_samples", result.qp_input.visibility ? result.qp_input.visibility->times.size() : 0},
            {"excess_m", result.visibility_excess_m},
            {"goal_relocated", result.goal_relocated}}},
          {"solver", solver},
          {"timing_ms",
           {{"astar", result.timing_ms.astar},
            {"corridor", result.timing_ms.corridor},
            {"qp", result.timing_ms.qp},
            {"total", result.timing_ms.total}}}};
}

}  // namespace

CLI::App* addPlanCommand(CLI::App& app, PlanCommandOptions& options) {
  CLI::App* command = app.add_subcommand(
      "plan", "Plan one tracking trajectory (A*, corridor, Bézier QP) towards the UGV's nominal path at time T");
  command->footer("Exit codes: 0 planned, 1 fallback or failure (the JSON says why), 2 bad input.");
  command->add_option("scenario", options.scenario, "Scenario file, or the name of a built-in scenario")->required();
  command->add_option("--time", options.time, "Replan time on the target's path, s")->capture_default_str();
  command->add_option("--from", options.from, "UAV position X,Y,Z in m, at rest (default: the scenario's start)");
  command->add_option("--json", options.json_path, "Write the trajectory, corridor, costs and timings to this file");
  command->add_option("--dump-qp", options.dump_qp_folder,
                      "Write each axis's QP in OSQP form (qp_x.json, qp_y.json, qp_z.json; variables are each segment's power coefficients) into this folder");
  command->add_option("--horizon", options.horizon,
                      "Prediction horizon planned for, s (default: the scenario's planner.horizon, else 3 s)");
  command->add_option("--degree", options.degree, "Bézier degree n, 5..10")->capture_default_str();
  command->add_flag("--free-end", options.free_end,
                    "Leave the end state free, pulled to the target by the tracking weight only (default: end at the "
                    "predicted target plus offset with its velocity, eq. 15)");
  return command;
}

int runPlanCommand(const PlanCommandOptions& options) {
  if (!std::isfinite(options.time) || options.time < 0.0) throw common::InputError("--time: expected a time >= 0");
  const scenario::Scenario scenario = scenario::resolveScenario(options.scenario);
  const map::VoxelGrid grid = system::buildPlanningMap(scenario);
  planning::TrackingPlannerOptions planner_options = system::trackingPlannerOptions(scenario);
  if (options.horizon) planner_options.horizon = *options.horizon;
  planner_options.qp.degree = options.degree;
  if (options.free_end) planner_options.end_condition = planning::EndCondition::kFree;
  std::string error;
  if (!planner_options.isValid(&error)) throw common::InputError(error);

  planning::PlannerState state;
  state.time = options.time;
  state.position = options.from ? parsePoint(*options.from, "--from") : scenario.uav.start_position;
  if (!grid.indexOf(state.position)) throw common::InputError("--from: the point lies outside the map");
  planning::TrackingPlanner planner(planner_options);
  const planning::PlanResult result = planner.plan(state, system::scenarioTargetPath(scenario), grid);

  fmt::print("{} at t = {:.2f} s: {}{}\n", scenario.name, state.time, planning::toString(result.status),
             result.message.empty() ? "" : " (" + result.message + ")");
  if (!result.trajectory.empty()) {
    fmt::print("trajectory: {} segments of degree {}, {:.2f} s; cost snap {:.4g}, tracking {:.4g}, length {:.4g}\n",
               result.trajectory.segments().size(), result.trajectory.degree(), result.trajectory.duration(),
               result.cost.snap, result.cost.tracking, result.cost.length);
  }
  fmt::print("timing: A* {:.3f} ms, corridor {:.3f} ms, QP {:.3f} ms, total {:.3f} ms\n", result.timing_ms.astar,
             result.timing_ms.corridor, result.timing_ms.qp, result.timing_ms.total);

  if (options.json_path) common::writeFileAtomic(*options.json_path, planToJson(result).dump(2) + "\n");
  if (options.dump_qp_folder && !result.qp_input.boxes.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(*options.dump_qp_folder, ec);
    if (ec) throw common::InputError(fmt::format("--dump-qp: cannot create {}: {}", *options.dump_qp_folder, ec.message()));
    for (int axis = 0; axis < 3; ++axis) {
      const std::string file = (std::filesystem::path(*options.dump_qp_folder) / fmt::format("qp_{}.json", "xyz"[axis])).string();
      common::writeFileAtomic(file, planning::qp::qpToOsqpJson(planning::buildAxisQp(result.qp_input, planner_options.qp, axis)).dump() + "\n");
    }
  }
  return result.ok() ? 0 : 1;
}

}  // namespace quadtrack::apps
