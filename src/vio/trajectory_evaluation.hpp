#pragma once
// Accuracy of an estimated trajectory against ground truth, as evo and
// rpg_trajectory_evaluation measure it: poses associated by time, the estimate aligned
// (trajectory_alignment.hpp), then the absolute trajectory error (ATE) of positions, the
// rotation error, and the relative error over sub-trajectories of fixed travelled distance.

#include <string>
#include <utility>
#include <vector>

#include "vio/trajectory_alignment.hpp"
#include "vio/trajectory_file.hpp"

namespace quadtrack::vio {

/// Options of evaluateTrajectory.
struct EvaluationOptions {
  AlignmentKind align = AlignmentKind::kPosYaw;  ///< rpg_trajectory_evaluation's for VIO
  double max_time_difference_s = 0.01;           ///< association window
  /// Sub-trajectory lengths of the relative error, m; empty: 10, 20, 30, 40 and 50 % of
  /// the ground truth's path length (as rpg_trajectory_evaluation).
  std::vector<double> relative_distances_m;

  /// False, with a message naming the option, for a negative window or a distance ≤ 0.
  bool isValid(std::string* error) const;
};

/// Relative error over sub-trajectories of one length.
struct RelativeError {
  double distance_m = 0.0;
  int pairs = 0;                          ///< sub-trajectories measured
  double translation_rmse_m = 0.0;
  double translation_mean_percent = 0.0;  ///< mean translation error / distance · 100
  double rotation_mean_deg = 0.0;
};

/// Outcome of an evaluation.
enum class EvaluationStatus {
  kOk,
  kInvalidInput,   ///< see EvaluationOptions::isValid
  kTooFewMatches,  ///< fewer associated poses than the alignment needs
  kDegenerate,     ///< the matched positions do not determine the alignment (e.g. collinear)
};

/// Stable lower-case name of a status.
const char* toString(EvaluationStatus status);

/// The figures of one evaluation (meaningful when ok()).
struct TrajectoryEvaluation {
  EvaluationStatus status = EvaluationStatus::kInvalidInput;
  std::string message;
  AlignmentKind align = AlignmentKind::kPosYaw;
  Alignment alignment;
  int matched = 0;
  double ate_rmse_m = 0.0;
  double ate_mean_m = 0.0;
  double ate_median_m = 0.0;
  double ate_max_m = 0.0;
  double rotation_rmse_deg = 0.0;
  double path_length_m = 0.0;  ///< of the matched ground truth
  std::vector<RelativeError> relative;

  bool ok() const { return status == EvaluationStatus::kOk; }
};

/// Index pairs (estimate, ground truth): each estimate pose with the ground-truth pose
/// nearest in time, when within max_time_difference_s. Both inputs in time order.
std::vector<std::pair<std::size_t, std::size_t>> associateByTime(const std::vector<StampedPose>& estimate,
                                                                 const std::vector<StampedPose>& ground_truth,
                                                                 double max_time_difference_s);

/// Evaluates `estimate` against `ground_truth` (both in time order).
TrajectoryEvaluation evaluateTrajectory(const std::vector<StampedPose>& estimate,
                                        const std::vector<StampedPose>& ground_truth,
                                        const EvaluationOptions& options = {});

}  // namespace quadtrack::vio
