#include "vio/trajectory_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::vio {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double rotationAngleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * kRadToDeg; }

double rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(values.size()));
}

double mean(const std::vector<double>& values) {
  return values.empty() ? 0.0 : std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  return 0.5 * (*middle + *std::max_element(values.begin(), middle));
}

// A pose as a 4 × 4 transform, its translation scaled (sim3 estimates).
Eigen::Isometry3d transformOf(const StampedPose& pose, double scale) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = pose.q_world_body.toRotationMatrix();
  T.translation() = scale * pose.p_world_body;
  return T;
}

// The relative error over sub-trajectories of length distance_m: from each matched pose i to
// the first later one j the ground truth reached distance_m of travel after, the error of
// the estimate's motion (T_est,i⁻¹ T_est,j) against the truth's (T_gt,i⁻¹ T_gt,j).
RelativeError relativeError(const std::vector<StampedPose>& est, const std::vector<StampedPose>& gt,
                            const std::vector<double>& travelled_m, double scale, double distance_m) {
  RelativeError error;
  error.distance_m = distance_m;
  std::vector<double> translation;
  std::vector<double> rotation_deg;
  std::size_t j = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    j = std::max(j, i);
    while (j < gt.size() && travelled_m[j] - travelled_m[i] < distance_m) ++j;
    if (j == gt.size()) break;
    const Eigen::Isometry3d motion_gt = transformOf(gt[i], 1.0).inverse() * transformOf(gt[j], 1.0);
    const Eigen::Isometry3d motion_est = transformOf(est[i], scale).inverse() * transformOf(est[j], scale);
    const Eigen::Isometry3d delta = motion_gt.inverse() * motion_est;
    translation.push_back(delta.translation().norm());
    rotation_deg.push_back(rotationAngleDeg(delta.linear()));
  }
  error.pairs = static_cast<int>(translation.size());
  if (translation.empty()) return error;
  error.translation_rmse_m = rms(translation);
  error.translation_mean_percent = 100.0 * mean(translation) / distance_m;
  error.rotation_mean_deg = mean(rotation_deg);
  return error;
}

}  // namespace

bool EvaluationOptions::isValid(std::string* error) const {
  if (!(max_time_difference_s >= 0.0) || !std::isfinite(max_time_difference_s)) {
    return common::reportInvalid(error, "the association window (max time difference) must be finite and >= 0");
  }
  for (const double d : relative_distances_m) {
    if (!(d > 0.0) || !std::isfinite(d)) return common::reportInvalid(error, "relative-error distances must be > 0");
  }
  return true;
}

const char* toString(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::kOk: return "ok";
    case EvaluationStatus::kInvalidInput: return "invalid_input";
    case EvaluationStatus::kTooFewMatches: return "too_few_matches";
    case EvaluationStatus::kDegenerate: return "degenerate";
  }
  return "unknown";
}

std::vector<std::pair<std::size_t, std::size_t>> associateByTime(const std::vector<StampedPose>& estimate,
                                                                 const std::vector<StampedPose>& ground_truth,
                                                                 double max_time_difference_s) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  const auto window_ns = static_cast<std::int64_t>(std::llround(max_time_difference_s * 1e9));
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const std::int64_t t = estimate[i].t_ns;
    const auto later = std::lower_bound(ground_truth.begin(), ground_truth.end(), t,
                                        [](const StampedPose& pose, std::int64_t time) { return pose.t_ns < time; });
    auto nearest = later;
    if (later == ground_truth.end() || (later != ground_truth.begin() && t - (later - 1)->t_ns < later->t_ns - t)) {
      if (later == ground_truth.begin()) continue;  // empty ground truth
      nearest = later - 1;
    }
    if (std::abs(nearest->t_ns - t) <= window_ns) pairs.emplace_back(i, static_cast<std::size_t>(nearest - ground_truth.begin()));
  }
  return pairs;
}

TrajectoryEvaluation evaluateTrajectory(const std::vector<StampedPose>& estimate,
                                        const std::vector<StampedPose>& ground_truth, const EvaluationOptions& options) {
  TrajectoryEvaluation result;
  result.align = options.align;
  if (!options.isValid(&result.message)) return result;
  std::vector<StampedPose> est;
  std::vector<StampedPose> gt;
  for (const auto& [i, j] : associateByTime(estimate, ground_truth, options.max_time_difference_s)) {
    est.push_back(estimate[i]);
    gt.push_back(ground_truth[j]);
  }
  result.matched = static_cast<int>(est.size());
  if (est.size() < minimumPairs(options.align)) {
    result.status = EvaluationStatus::kTooFewMatches;
    result.message = fmt::format("{} poses matched within {} s; {} alignment needs at least {}", est.size(),
                                 options.max_time_difference_s, toString(options.align), minimumPairs(options.align));
    return result;
  }
  std::vector<Eigen::Vector3d> p_est;
  std::vector<Eigen::Vector3d> p_gt;
  for (std::size_t k = 0; k < est.size(); ++k) {
    p_est.push_back(est[k].p_world_body);
    p_gt.push_back(gt[k].p_world_body);
  }
  const std::optional<Alignment> alignment = alignTrajectories(p_est, p_gt, options.align);
  if (!alignment) {
    result.status = EvaluationStatus::kDegenerate;
    result.message = fmt::format("the matched positions do not determine a {} alignment (collinear or coincident)",
                                 toString(options.align));
    return result;
  }
  result.alignment = *alignment;
  std::vector<double> position_errors;
  std::vector<double> rotation_errors;
  std::vector<double> travelled_m{0.0};
  for (std::size_t k = 0; k < est.size(); ++k) {
    position_errors.push_back((p_gt[k] - alignment->apply(p_est[k])).norm());
    const Eigen::Matrix3d R_gt_body_est = alignment->R_gt_est * est[k].q_world_body.toRotationMatrix();
    rotation_errors.push_back(rotationAngleDeg(gt[k].q_world_body.toRotationMatrix().transpose() * R_gt_body_est));
    if (k > 0) travelled_m.push_back(travelled_m.back() + (p_gt[k] - p_gt[k - 1]).norm());
  }
  result.ate_rmse_m = rms(position_errors);
  result.ate_mean_m = mean(position_errors);
  result.ate_median_m = median(position_errors);
  result.ate_max_m = *std::max_element(position_errors.begin(), position_errors.end());
  result.rotation_rmse_deg = rms(rotation_errors);
  result.path_length_m = travelled_m.back();
  std::vector<double> distances = options.relative_distances_m;
  if (distances.empty() && result.path_length_m > 0.0) {
    for (const double fraction : {0.1, 0.2, 0.3, 0.4, 0.5}) distances.push_back(fraction * result.path_length_m);
  }
  for (const double d : distances) result.relative.push_back(relativeError(est, gt, travelled_m, alignment->scale, d));
  result.status = EvaluationStatus::kOk;
  return result;
}

}  // namespace quadtrack::vio
