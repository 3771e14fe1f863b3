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
  CLI::App* command = app.add_subcommand("vio", "Stereo-inertial odometry over a EuRoC ASL folder or a ROS 1 bag");
  command->footer(
      "DATASET is a EuRoC ASL folder (mav0/cam0, mav0/cam1, mav0/imu0 with sensor.yaml files; "
      "state_groundtruth_estimate0 optional) or a ROS 1 bag (sensor_msgs/Image mono8 or mono16, CompressedImage, "
      "sensor_msgs/Imu) calibrated by Kalibr's files. The trajectory of the body (IMU) frame is written at the "
      "camera rate. Exit codes: 0 done, 1 never initialised or evaluation failed, 2 bad input.");
  command->add_option("dataset", options.input.path, "EuRoC folder or .bag file")->required();
  addDatasetInputOptions(*command, options.input);
  command->add_option("--config", options.config_path, "YAML file of tracker and estimator options");
  command->add_option("--out", options.output_path, "Write the trajectory here (TUM)");
  command
      ->add_option("--gt", options.ground_truth,
                   "Print the ATE: alone, against the dataset's ground truth (required then; a bag's on the "
                   "gt topic); with a file (TUM, EuRoC data.csv or ASL folder), against it")
      ->expected(0, 1)
      ->default_str("");
  command->add_flag("--verbose", options.verbose, "Print a line per frame (status, landmarks, timing)");
  return command;
}

int runVioCommand(const VioCommandOptions& options) {
  vio::VioOptions vio_options;
  if (options.config_path) vio_options = vio::readVioConfig(*options.config_path);
  DatasetInput input = readDatasetInput(options.input);
  const vio::EurocDataset& dataset = input.dataset;
  for (const std::string& note : input.notes) fmt::print("{}\n", note);
  if (input.is_bag && input.out_of_order != std::vector<std::size_t>{0, 0, 0, 0}) {
    fmt::print(stderr, "quadtrack vio: {}: readings dropped as repeated or out of order: cam0 {}, cam1 {}, imu {}, gt {}\n",
               options.input.path, input.out_of_order[0], input.out_of_order[1], input.out_of_order[2],
               input.out_of_order[3]);
  }
  std::vector<vio::StampedPose> ground_truth = vio::groundTruthTrajectory(dataset);
  if (options.ground_truth && !options.ground_truth->empty()) {
    ground_truth = vio::readTrajectory(*options.ground_truth);
    input.ground_truth_has_orientation = true;
  } else if (options.ground_truth && ground_truth.empty()) {
    throw common::InputError(options.input.path + (input.is_bag ? ": --gt given but the bag has no ground-truth topic (name it with --topics gt=TOPIC)"
                                                                : ": --gt given but mav0/state_groundtruth_estimate0 is absent"));
  }
  if (!input.imu_calibrated) vio_options.imu_noise_from_dataset = false;  // its densities would be zeros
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
  if (ground_truth.empty()) return 0;
  const vio::TrajectoryEvaluation evaluation = vio::evaluateTrajectory(trajectory, ground_truth);
  if (!evaluation.ok()) {
    fmt::print(stderr, "quadtrack vio: evaluation failed: {}\n", evaluation.message);
    return 1;
  }
  const std::string rotation = input.ground_truth_has_orientation
                                   ? fmt::format("rotation RMSE {:.3f} deg", evaluation.rotation_rmse_deg)
                                   : std::string("no rotation error (the ground truth has positions only)");
  fmt::print("ATE RMSE {:.4f} m ({} alignment, {} poses, ground-truth path {:.3f} m, {:.2f} % of it), {}\n",
             evaluation.ate_rmse_m, vio::toString(evaluation.align), evaluation.matched, evaluation.path_length_m,
             evaluation.path_length_m > 0 ? 100.0 * evaluation.ate_rmse_m / evaluation.path_length_m : 0.0, rotation);
  return 0;
}

}  // namespace quadtrack::apps
