#include "vio/stereo_inertial_initializer.hpp"

#include <cmath>
#include <optional>
#include <unordered_map>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <opencv2/calib3d.hpp>

#include "common/dense_solvers.hpp"
#include "common/rotation.hpp"
#include "common/validation.hpp"
#include "vio/stereo_triangulation.hpp"

namespace quadtrack::vio {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

using BodyPose = WindowPose;

// The first frame's stereo points in its left camera, by feature id.
std::unordered_map<std::int64_t, Vector3d> triangulateFirstFrame(const TrackedFrame& frame,
                                                                 const Eigen::Isometry3d& T_left_right,
                                                                 const StereoInertialInitializerOptions& o) {
  std::unordered_map<std::int64_t, Vector3d> points;
  for (const TrackedFeature& feature : frame.features) {
    if (!feature.has_right) continue;
    const auto p_left = triangulateStereo(feature.xy_left_norm, feature.xy_right_norm, T_left_right);
    if (p_left && p_left->z() >= o.min_depth_m && p_left->z() <= o.max_depth_m) points.emplace(feature.id, *p_left);
  }
  return points;
}

// T_c_c0 of one frame by PnP on the normalised image plane, or nullopt with too few inliers.
std::optional<Eigen::Isometry3d> cameraPoseByPnp(const TrackedFrame& frame,
                                                 const std::unordered_map<std::int64_t, Vector3d>& points_c0,
                                                 double focal_px, const StereoInertialInitializerOptions& o) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const TrackedFeature& feature : frame.features) {
    const auto point = points_c0.find(feature.id);
    if (point == points_c0.end()) continue;
    object.emplace_back(point->second.x(), point->second.y(), point->second.z());
    image.emplace_back(feature.xy_left_norm.x(), feature.xy_left_norm.y());
  }
  if (static_cast<int>(object.size()) < o.min_pnp_inliers) return std::nullopt;
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  const bool solved = cv::solvePnPRansac(object, image, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, false,
                                         100, static_cast<float>(o.pnp_threshold_px / focal_px), 0.99, inliers,
                                         cv::SOLVEPNP_EPNP);
  if (!solved || static_cast<int>(inliers.size()) < o.min_pnp_inliers) return std::nullopt;
  std::vector<cv::Point3d> object_inliers;
  std::vector<cv::Point2d> image_inliers;
  for (int index : inliers) {
    object_inliers.push_back(object[index]);
    image_inliers.push_back(image[index]);
  }
  cv::solvePnP(object_inliers, image_inliers, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, true,
               cv::SOLVEPNP_ITERATIVE);
  Eigen::Isometry3d T_c_c0 = Eigen::Isometry3d::Identity();
  T_c_c0.linear() = common::expSO3(Vector3d(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)));
  T_c_c0.translation() = Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return T_c_c0;
}

// (Σ JᵀJ)⁻¹ Σ Jᵀ Log(ΔR_ijᵀ R_iᵀ R_j): the gyroscope bias that best explains the images.
Vector3d solveGyroscopeBias(const std::vector<BodyPose>& poses, const std::vector<ImuPreintegration>& preintegrations) {
  Matrix3d A = Matrix3d::Zero();
  Vector3d b = Vector3d::Zero();
  for (std::size_t k = 0; k < preintegrations.size(); ++k) {
    const ImuPreintegration& pre = preintegrations[k];
    const Matrix3d J = pre.biasJacobian().block<3, 3>(kRotation, 0);
    const Vector3d error =
        common::logSO3(pre.deltaRotation().transpose() * poses[k].R_b0_b.transpose() * poses[k + 1].R_b0_b);
    A += J.transpose() * J;
    b += J.transpose() * error;
  }
  return A.ldlt().solve(b) + preintegrations.front().linearisationBias().gyroscope;
}

// Rows of eq. (6)'s position and velocity residuals, linear in x = [v_0 … v_n, g] (body-0
// frame), with g either unknown (3 columns) or g = g_fixed + B w (2 columns of w).
struct VelocityGravitySystem {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
};

VelocityGravitySystem buildSystem(const std::vector<BodyPose>& poses, const std::vector<ImuPreintegration>& pre,
                                  const Vector3d& g_fixed, const Eigen::Matrix<double, 3, Eigen::Dynamic>& B) {
  const int n = static_cast<int>(poses.size());
  const int g_columns = static_cast<int>(B.cols());
  VelocityGravitySystem s;
  s.A = Eigen::MatrixXd::Zero(6 * (n - 1), 3 * n + g_columns);
  s.b = Eigen::VectorXd::Zero(6 * (n - 1));
  for (int i = 0; i + 1 < n; ++i) {
    const double dt = pre[i].deltaTime();
    const Matrix3d Rt = poses[i].R_b0_b.transpose();
    const int row = 6 * i;
    // Position rows, divided by dt so that they weigh like the velocity rows.
    s.A.block<3, 3>(row, 3 * i) = Rt;
    s.A.block(row, 3 * n, 3, g_columns) = 0.5 * Rt * dt * B;
    s.b.segment<3>(row) = (Rt * (poses[i + 1].p_b0_b - poses[i].p_b0_b) - pre[i].deltaPosition() - 0.5 * Rt * g_fixed * dt * dt) / dt;
    // Velocity rows.
    s.A.block<3, 3>(row + 3, 3 * i) = -Rt;
    s.A.block<3, 3>(row + 3, 3 * (i + 1)) = Rt;
    s.A.block(row + 3, 3 * n, 3, g_columns) = -Rt * dt * B;
    s.b.segment<3>(row + 3) = pre[i].deltaVelocity() + Rt * g_fixed * dt;
  }
  return s;
}

// Two unit vectors spanning the plane orthogonal to direction.
Eigen::Matrix<double, 3, 2> tangentBasis(const Vector3d& direction) {
  const Vector3d seed = std::abs(direction.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d b1 = direction.cross(seed).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B << b1, direction.cross(b1);
  return B;
}

}  // namespace

bool StereoInertialInitializerOptions::isValid(std::string* error) const {
  const auto positive = [](double value) { return std::isfinite(value) && value > 0.0; };
  if (window_frames < 3) return common::reportInvalid(error, "window_frames must be >= 3");
  if (min_pnp_inliers < 6) return common::reportInvalid(error, "min_pnp_inliers must be >= 6");
  if (!positive(pnp_threshold_px)) return common::reportInvalid(error, "pnp_threshold_px must be > 0");
  if (!positive(min_depth_m) || !(max_depth_m > min_depth_m)) {
    return common::reportInvalid(error, "min_depth_m must be > 0 and max_depth_m > min_depth_m");
  }
  if (!positive(gravity_m_s2)) return common::reportInvalid(error, "gravity_m_s2 must be > 0");
  if (!positive(max_gravity_mismatch)) return common::reportInvalid(error, "max_gravity_mismatch must be > 0");
  return true;
}

StereoInertialInitialization initializeStereoInertial(const std::deque<TrackedFrame>& frames,
                                                      const std::vector<common::ImuSample>& samples,
                                                      const EurocCamera& left, const EurocCamera& right,
                                                      const ImuNoise& noise,
                                                      const StereoInertialInitializerOptions& options) {
  StereoInertialInitialization result;
  const int n = options.window_frames;
  if (static_cast<int>(frames.size()) < n) {
    result.reason = fmt::format("collecting {} frames for a moving start", n);
    return result;
  }
  const auto first = frames.end() - n;
  const Eigen::Isometry3d T_left_right = left.T_body_cam.inverse() * right.T_body_cam;
  const auto points_c0 = triangulateFirstFrame(*first, T_left_right, options);

  std::vector<BodyPose> poses;
  for (auto frame = first; frame != frames.end(); ++frame) {
    const auto T_c_c0 = cameraPoseByPnp(*frame, points_c0, left.intrinsics.fx, options);
    if (!T_c_c0) {
      result.reason = fmt::format("PnP found fewer than {} inliers", options.min_pnp_inliers);
      return result;
    }
    const Eigen::Isometry3d T_b0_b = left.T_body_cam * T_c_c0->inverse() * left.T_body_cam.inverse();
    poses.push_back({frame->t_ns, T_b0_b.linear(), T_b0_b.translation()});
  }
  return alignInertial(poses, samples, noise, options);
}

StereoInertialInitialization alignInertial(const std::vector<WindowPose>& poses,
                                           const std::vector<common::ImuSample>& samples, const ImuNoise& noise,
                                           const StereoInertialInitializerOptions& options) {
  StereoInertialInitialization result;
  const int n = static_cast<int>(poses.size());
  if (n < 3) {
    result.reason = "the inertial alignment needs at least 3 poses";
    return result;
  }
  std::vector<ImuPreintegration> preintegrations;
  for (int k = 0; k + 1 < n; ++k) {
    auto pre = preintegrate(samples, poses[k].t_ns, poses[k + 1].t_ns, ImuBias{}, noise);
    if (!pre) {
      result.reason = "the IMU does not cover the initialisation window";
      return result;
    }
    preintegrations.push_back(std::move(*pre));
  }

  ImuBias bias;
  bias.gyroscope = solveGyroscopeBias(poses, preintegrations);
  for (ImuPreintegration& pre : preintegrations) pre.repropagate(bias);

  // Unconstrained gravity first, then |g| fixed and its direction refined.
  const Eigen::Matrix3d free_g = Eigen::Matrix3d::Identity();
  VelocityGravitySystem system = buildSystem(poses, preintegrations, Vector3d::Zero(), free_g);
  Eigen::VectorXd x = common::solveLeastSquares(system.A, system.b);
  Vector3d g_b0 = x.tail<3>();
  result.gravity_estimate_m_s2 = g_b0.norm();
  if (!g_b0.allFinite() || std::abs(g_b0.norm() / options.gravity_m_s2 - 1.0) > options.max_gravity_mismatch) {
    result.reason = fmt::format("gravity estimate {:.2f} m/s² is not {:.2f}", g_b0.norm(), options.gravity_m_s2);
    return result;
  }
  Vector3d direction = g_b0.normalized();
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Eigen::Matrix<double, 3, 2> B = options.gravity_m_s2 * tangentBasis(direction);
    system = buildSystem(poses, preintegrations, options.gravity_m_s2 * direction, B);
    x = common::solveLeastSquares(system.A, system.b);
    direction = (options.gravity_m_s2 * direction + B * x.tail<2>()).normalized();
  }
  system = buildSystem(poses, preintegrations, options.gravity_m_s2 * direction, Eigen::Matrix<double, 3, 0>());
  x = common::solveLeastSquares(system.A, system.b);

  // World z against gravity, yaw zero.
  const Eigen::Quaterniond q_level = common::rotationBetween(-direction, Vector3d::UnitZ());
  const Eigen::Quaterniond q_world_b0 = (common::yawQuaternion(-common::yawOf(q_level)) * q_level).normalized();
  const BodyPose& last = poses.back();
  result.state.p_world_body = q_world_b0 * last.p_b0_b;
  result.state.q_world_body = (q_world_b0 * Eigen::Quaterniond(last.R_b0_b)).normalized();
  result.state.v_world = q_world_b0 * x.segment<3>(3 * (n - 1));
  result.state.bias = bias;
  if (!result.state.v_world.allFinite()) {
    result.reason = "the velocity solve is not finite";
    return result;
  }
  result.ok = true;
  return result;
}

}  // namespace quadtrack::vio
