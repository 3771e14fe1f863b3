#include "apps/vio_command.hpp"


#include <fmt/format.h>

#include "common/input_error.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/stereo_inertial_odometry.hpp"
#include "vio/trajectory_evaluation.hpp"
#include "vio/trajectory_file.hpp"
#include "vio/vio_config.hpp"

namespace quadtrack::apps {
CLI::App* addVioCommand(CLI::App& app, VioCommandOptions& options) {
  CLI::App* command = app.add_subcommand("vio", "Stereo-inertial odometry over a EuRoC-format dataset folder");
  command->footer(
      "DATASET is a EuRoC ASL folder (mav0/cam0, mav0/cam1, mav0/imu0 with sensor.yaml files; "
      "state_groundtruth_estimate0 optional). The trajectory of the body (IMU) frame is written at the camera rate. "
      "Exit codes: 0 done, 1 never initialised or evaluation failed, 2 bad input.");
  command->add_option("dataset", options.dataset_path, "EuRoC folder")->required();
  command->add_option("--config", options.config_path, "YAML file of tracker and estimator options");
  command->add_option("--out", options.output_path, "Write the trajectory here (TUM)");
  command->add_flag("--gt", options.require_ground_truth, "Require ground truth in the folder and print the ATE");
  command->add_flag("--verbose", options.verbose, "Print a line per frame (status, landmarks, timing)");
  return command;
}

int runVioCommand(const VioCommandOptions& options) {
  vio::VioOptions vio_options;
  if (options.config_path) vio_options = vio::readVioConfig(*options.config_path);
  const vio::EurocDataset dataset = vio::readEurocDataset(options.dataset_path);
  if (options.require_ground_truth && dataset.ground_truth.empty()) {
    throw common::InputError(options.dataset_path + ": --gt given but mav0/state_groundtruth_estimate0 is absent");
  }
  const vio::VioRun run = vio::runVio(dataset, vio_options, [&](const vio::VioFrameResult& frame) {
    const vio::EstimatorOutput& e = frame.estimate;
    if (options.verbose) {
      fmt::print("{} {} kf={} landmarks={} tracked={} iterations={} front={:.2f} ms back={:.2f} ms p=({:.3f} {:.3f} {:.3f}) {}\n",
                 e.t_ns, vio::toString(e.status), e.keyframes, e.landmarks, e.tracked_landmarks, e.solver_iterations,
                 frame.front_end_ms, frame.back_end_ms, e.state.p_world_body.x(), e.state.p_world_body.y(),
                 e.state.p_world_body.z(), e.message);
    } else if (e.status == vio::EstimatorStatus::kReset) {
      fmt::print(stderr, "quadtrack vio: reset at {} ns: {}\n", e.t_ns, e.message);
    }
  });
  const std::vector<vio::StampedPose> trajectory = vio::estimatedTrajectory(run);
  const vio::VioTimings timings = vio::summarizeTimings(run);
  if (options.output_path) vio::writeTumTrajectory(*options.output_path, trajectory);
  fmt::print("{} stereo frames ({} unpaired images skipped), {} poses estimated, {} resets\n", run.stereo_pairs,
             run.unpaired_images, trajectory.size(), run.resets);
  fmt::print("time per frame: mean {:.2f} ms, p50 {:.2f} ms, p99 {:.2f} ms (front end mean {:.2f} ms, back end mean {:.2f} ms)\n",
             timings.mean_ms, timings.p50_ms, timings.p99_ms, timings.front_end_mean_ms, timings.back_end_mean_ms);
  if (trajectory.empty()) {
    fmt::print(stderr, "quadtrack vio: the estimator never initialised\n");
    return 1;
  }
  if (dataset.ground_truth.empty()) return 0;
  const vio::TrajectoryEvaluation evaluation = vio::evaluateTrajectory(trajectory, vio::groundTruthTrajectory(dataset));
  if (!evaluation.ok()) {
    fmt::print(stderr, "quadtrack vio: evaluation failed: {}\n", evaluation.message);
    return 1;
  }
  fmt::print("ATE RMSE {:.4f} m ({} alignment, {} poses, ground-truth path {:.3f} m, {:.2f} % of it), rotation RMSE {:.3f} deg\n",
             evaluation.ate_rmse_m, vio::toString(evaluation.align), evaluation.matched, evaluation.path_length_m,
             evaluation.path_length_m > 0 ? 100.0 * evaluation.ate_rmse_m / evaluation.path_length_m : 0.0,
             evaluation.rotation_rmse_deg);
  return 0;
}

}  // namespace quadtrack::apps
