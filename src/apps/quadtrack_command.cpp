#include "apps/quadtrack_command.hpp"

#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "apps/campaign_command.hpp"
#include "apps/corridor_command.hpp"
#include "apps/detect_command.hpp"
#include "apps/eval_command.hpp"
#include "apps/fly_command.hpp"
#include "apps/generate_command.hpp"
#include "apps/plan_command.hpp"
#include "apps/render_command.hpp"
#include "apps/run_command.hpp"
#include "apps/sitl_command.hpp"
#include "apps/sweep_weights_command.hpp"
#include "apps/vio_command.hpp"
#include "apps/view_command.hpp"
#include "apps/convert_command.hpp"
#include "common/input_error.hpp"
#include "common/output_error.hpp"
#include "common/version.hpp"

namespace quadtrack::apps {

int runQuadtrack(int argc, char** argv) {
  // Over a file-size limit (RLIMIT_FSIZE) a write then fails with EFBIG, as on a full disk,
  // and the command stops with a message, instead of the process dying of SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"quadtrack: a quadrotor that tracks a moving ground robot carrying an AprilTag, around static "
               "obstacles (A* corridor, Bézier QP tracking trajectory, CTRV EKF, stereo-inertial VIO).",
               "quadtrack"};
  app.set_version_flag("--version", common::kVersion);
  app.require_subcommand(1);
  app.footer("Run 'quadtrack SUBCOMMAND --help' for its options. Exit codes: 0 success, 1 the job ran but failed, "
             "2 bad input or usage.");

  RunCommandOptions run_options;
  CLI::App* run = addRunCommand(app, run_options);
  CorridorCommandOptions corridor_options;
  CLI::App* corridor = addCorridorCommand(app, corridor_options);
  PlanCommandOptions plan_options;
  CLI::App* plan = addPlanCommand(app, plan_options);
  DetectCommandOptions detect_options;
  CLI::App* detect = addDetectCommand(app, detect_options);
  RenderCommandOptions render_options;
  CLI::App* render = addRenderCommand(app, render_options);
  SweepWeightsCommandOptions sweep_options;
  CLI::App* sweep = addSweepWeightsCommand(app, sweep_options);
  EvalCommandOptions eval_options;
  CLI::App* eval = addEvalCommand(app, eval_options);
  VioCommandOptions vio_options;
  CLI::App* vio = addVioCommand(app, vio_options);
  ConvertCommandOptions convert_options;
  CLI::App* convert = addConvertCommand(app, convert_options);
  GenerateCommandOptions generate_options;
  CLI::App* generate = addGenerateCommand(app, generate_options);
  CampaignCommandOptions campaign_options;
  CLI::App* campaign = addCampaignCommand(app, campaign_options);
  SitlCommandOptions sitl_options;
  CLI::App* sitl = addSitlCommand(app, sitl_options);
  FlyCommandOptions fly_options;
  CLI::App* fly = addFlyCommand(app, fly_options);
  ViewCommandOptions view_options;
  CLI::App* view = addViewCommand(app, view_options);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    // --help and --version exit 0; every other parse error is a usage error: 2.
    return app.exit(error) == 0 ? 0 : 2;
  }
  try {
    if (run->parsed()) return runRunCommand(run_options);
    if (sitl->parsed()) return runSitlCommand(sitl_options);
    if (fly->parsed()) return runFlyCommand(fly_options);
    if (corridor->parsed()) return runCorridorCommand(corridor_options);
    if (plan->parsed()) return runPlanCommand(plan_options);
    if (sweep->parsed()) return runSweepWeightsCommand(sweep_options);
    if (detect->parsed()) return runDetectCommand(detect_options);
    if (render->parsed()) return runRenderCommand(render_options);
    if (eval->parsed()) return runEvalCommand(eval_options);
    if (vio->parsed()) return runVioCommand(vio_options);
    if (convert->parsed()) return runConvertCommand(convert_options);
    if (generate->parsed()) return runGenerateCommand(generate_options);
    if (campaign->parsed()) return runCampaignCommand(campaign_options);
    if (view->parsed()) return runViewCommand(view_options);
  } catch (const common::InputError& error) {
    std::cerr << "quadtrack: error: " << error.what() << "\n";
    return 2;
  } catch (const common::OutputError& error) {
    std::cerr << "quadtrack: error: " << error.what() << "\n";
    return 3;
  } catch (const std::exception& error) {
    std::cerr << "quadtrack: internal error: " << error.what() << "\n";
    return 1;
  }
  return 2;
}

}  // namespace quadtrack::apps
