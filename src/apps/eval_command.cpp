#include "apps/eval_command.hpp"

#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "vio/trajectory_evaluation.hpp"

namespace quadtrack::apps {
namespace {

nlohmann::json toJson(const vio::TrajectoryEvaluation& e, const EvalCommandOptions& options,
                      const vio::TrajectoryReadStats& estimate_read, const vio::TrajectoryReadStats& ground_truth_read) {
  nlohmann::json relative = nlohmann::json::array();
  for (const vio::RelativeError& r : e.relative) {
    relative.push_back({{"distance_m", r.distance_m},
                        {"pairs", r.pairs},
                        {"translation_rmse_m", r.translation_rmse_m},
                        {"translation_mean_percent", r.translation_mean_percent},
                        {"rotation_mean_deg", r.rotation_mean_deg}});
  }
  const Eigen::Quaterniond q(e.alignment.R_gt_est);
  const Eigen::Vector3d& t = e.alignment.t_gt_est;
  return {{"estimate", options.estimate_path},
          {"ground_truth", options.ground_truth_path},
          {"status", vio::toString(e.status)},
          {"align", vio::toString(e.align)},
          {"matched", e.matched},
          {"ate_rmse", e.ate_rmse_m},
          {"ate_mean", e.ate_mean_m},
          {"ate_median", e.ate_median_m},
          {"ate_max", e.ate_max_m},
          {"rotation_rmse_deg", e.rotation_rmse_deg},
          {"path_length", e.path_length_m},
          {"alignment", {{"scale", e.alignment.scale}, {"q_gt_est", {q.w(), q.x(), q.y(), q.z()}}, {"t_gt_est", {t.x(), t.y(), t.z()}}}},
          {"relative", relative},
          {"repeated_stamps_dropped",
           {{"estimate", estimate_read.repeated_stamps_dropped}, {"ground_truth", ground_truth_read.repeated_stamps_dropped}}}};
}

// Says what the reader left out of a file, if anything.
void printDropped(const std::string& what, const vio::TrajectoryReadStats& read) {
  if (read.repeated_stamps_dropped == 0) return;
  fmt::print("{}: {} poses with a repeated time stamp dropped (the first pose of each stamp kept)\n", what,
             read.repeated_stamps_dropped);
}

void printEvaluation(const vio::TrajectoryEvaluation& e) {
  fmt::print("matched {} poses, {} alignment, ground-truth path {:.3f} m\n", e.matched, vio::toString(e.align), e.path_length_m);
  fmt::print("ATE RMSE {:.4f} m (mean {:.4f}, median {:.4f}, max {:.4f}), rotation RMSE {:.3f} deg\n", e.ate_rmse_m,
             e.ate_mean_m, e.ate_median_m, e.ate_max_m, e.rotation_rmse_deg);
  if (e.alignment.scale != 1.0) fmt::print("scale {:.5f}\n", e.alignment.scale);
  for (const vio::RelativeError& r : e.relative) {
    fmt::print("relative over {:.3f} m: {} pairs, translation RMSE {:.4f} m ({:.2f} % mean), rotation {:.3f} deg mean\n",
               r.distance_m, r.pairs, r.translation_rmse_m, r.translation_mean_percent, r.rotation_mean_deg);
  }
}

}  // namespace

CLI::App* addEvalCommand(CLI::App& app, EvalCommandOptions& options) {
  CLI::App* command = app.add_subcommand("eval", "Accuracy of an estimated trajectory against ground truth (ATE, RPE)");
  command->footer(
      "ESTIMATE and GROUNDTRUTH are TUM files (t x y z qx qy qz qw, t in s), EuRoC ground-truth .csv files or EuRoC "
      "folders. Each estimate pose is matched with the ground-truth pose nearest in time. posyaw aligns position and "
      "yaw (the VIO's unobservable directions, as rpg_trajectory_evaluation), se3 and sim3 as evo. Exit codes: 0 "
      "evaluated, 1 too few matches or degenerate geometry, 2 bad input.");
  command->add_option("estimate", options.estimate_path, "Estimated trajectory")->required();
  command->add_option("groundtruth", options.ground_truth_path, "Ground-truth trajectory")->required();
  command->add_option("--align", options.align, "Alignment: se3|sim3|posyaw|none")
      ->check(CLI::IsMember({"se3", "sim3", "posyaw", "none"}))
      ->capture_default_str();
  command->add_option("--max-dt", options.max_time_difference_s, "Association window, s")->capture_default_str();
  command->add_option("--rpe-distances", options.relative_distances_m,
                      "Sub-trajectory lengths of the relative error, m (default 10-50 % of the path)")
      ->delimiter(',');
  command->add_option("--json", options.json_path, "Write the figures to this JSON file");
  return command;
}

int runEvalCommand(const EvalCommandOptions& options) {
  vio::EvaluationOptions evaluation;
  evaluation.align = *vio::alignmentKindFromString(options.align);  // checked by CLI11
  evaluation.max_time_difference_s = options.max_time_difference_s;
  evaluation.relative_distances_m = options.relative_distances_m;
  std::string error;
  if (!evaluation.isValid(&error)) throw common::InputError(error);
  vio::TrajectoryReadStats estimate_read;
  vio::TrajectoryReadStats ground_truth_read;
  const std::vector<vio::StampedPose> estimate = vio::readTrajectory(options.estimate_path, &estimate_read);
  const std::vector<vio::StampedPose> ground_truth = vio::readTrajectory(options.ground_truth_path, &ground_truth_read);
  printDropped(options.estimate_path, estimate_read);
  printDropped(options.ground_truth_path, ground_truth_read);
  const vio::TrajectoryEvaluation result = vio::evaluateTrajectory(estimate, ground_truth, evaluation);
  if (options.json_path) {
    common::writeFileAtomic(*options.json_path,
                            toJson(result, options, estimate_read, ground_truth_read).dump(2) + "\n");
  }
  if (!result.ok()) {
    fmt::print(stderr, "quadtrack eval: {} ({} estimate poses, {} ground-truth poses)\n", result.message,
               estimate.size(), ground_truth.size());
    return 1;
  }
  printEvaluation(result);
  return 0;
}

}  // namespace quadtrack::apps
