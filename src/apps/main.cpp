// The quadtrack command line. Exit codes: 0 success, 1 the job ran but failed (no path),
// 2 bad input or usage.

#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "apps/corridor_command.hpp"
#include "apps/detect_command.hpp"
#include "apps/eval_command.hpp"
#include "apps/plan_command.hpp"
#include "apps/render_command.hpp"
#include "apps/run_command.hpp"
#include "apps/sweep_weights_command.hpp"
#include "apps/vio_command.hpp"
#include "common/input_error.hpp"
#include "common/version.hpp"

int main(int argc, char** argv) {
  using namespace quadtrack;
  CLI::App app{"quadtrack: a quadrotor that tracks a moving ground robot carrying an AprilTag, around static "
               "obstacles (A* corridor, Bézier QP tracking trajectory, CTRV EKF, stereo-inertial VIO).",
               "quadtrack"};
  app.set_version_flag("--version", common::kVersion);
  app.require_subcommand(1);
  app.footer("Run 'quadtrack SUBCOMMAND --help' for its options. Exit codes: 0 success, 1 the job ran but failed, "
             "2 bad input or usage.");

  apps::RunCommandOptions run_options;
  CLI::App* run = apps::addRunCommand(app, run_options);
  apps::CorridorCommandOptions corridor_options;
  CLI::App* corridor = apps::addCorridorCommand(app, corridor_options);
  apps::PlanCommandOptions plan_options;
  CLI::App* plan = apps::addPlanCommand(app, plan_options);
  apps::DetectCommandOptions detect_options;
  CLI::App* detect = apps::addDetectCommand(app, detect_options);
  apps::RenderCommandOptions render_options;
  CLI::App* render = apps::addRenderCommand(app, render_options);
  apps::SweepWeightsCommandOptions sweep_options;
  CLI::App* sweep = apps::addSweepWeightsCommand(app, sweep_options);
  apps::EvalCommandOptions eval_options;
  CLI::App* eval = apps::addEvalCommand(app, eval_options);
  apps::VioCommandOptions vio_options;
  CLI::App* vio = apps::addVioCommand(app, vio_options);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    // --help and --version exit 0; every other parse error is a usage error: 2.
    return app.exit(error) == 0 ? 0 : 2;
  }
  try {
    if (run->parsed()) return apps::runRunCommand(run_options);
    if (corridor->parsed()) return apps::runCorridorCommand(corridor_options);
    if (plan->parsed()) return apps::runPlanCommand(plan_options);
    if (sweep->parsed()) return apps::runSweepWeightsCommand(sweep_options);
    if (detect->parsed()) return apps::runDetectCommand(detect_options);
    if (render->parsed()) return apps::runRenderCommand(render_options);
    if (eval->parsed()) return apps::runEvalCommand(eval_options);
    if (vio->parsed()) return apps::runVioCommand(vio_options);
  } catch (const common::InputError& error) {
    std::cerr << "quadtrack: error: " << error.what() << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "quadtrack: internal error: " << error.what() << "\n";
    return 1;
  }
  return 2;
}
