#include <gtest/gtest.h>

#include <ceres/autodiff_cost_function.h>

#include <random>
#include <vector>

#include "common/rotation.hpp"
#include "vio/pose_manifold.hpp"
#include "vio/reprojection_factor.hpp"

namespace quadtrack::vio {
namespace {

using Eigen::Vector3d;

// eq. (7) written once more, templated, as the reference for automatic differentiation.
struct ReferenceResidual {
  ReprojectionGeometry g;
  template <typename T>
  bool operator()(const T* pose_h, const T* pose_i, const T* inverse_depth, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Vec3 p_host_cam = Vec3(T(g.xy_host_norm.x()), T(g.xy_host_norm.y()), T(1)) / inverse_depth[0];
    const Vec3 p_host_body = g.T_body_host_cam.linear().cast<T>() * p_host_cam + g.T_body_host_cam.translation().cast<T>();
    const Eigen::Map<const Eigen::Quaternion<T>> q_world_h(pose_h + 3), q_world_i(pose_i + 3);
    const Vec3 p_world = q_world_h * p_host_body + Eigen::Map<const Vec3>(pose_h);
    const Vec3 p_body = q_world_i.conjugate() * (p_world - Eigen::Map<const Vec3>(pose_i));
    const Vec3 p_cam = g.T_body_target_cam.linear().transpose().cast<T>() * (p_body - g.T_body_target_cam.translation().cast<T>());
    residual[0] = T(g.scale) * (T(g.xy_observed_norm.x()) - p_cam.x() / p_cam.z());
    residual[1] = T(g.scale) * (T(g.xy_observed_norm.y()) - p_cam.y() / p_cam.z());
    return true;
  }
};

Eigen::Isometry3d cameraInBody(const Vector3d& rotation_vector, const Vector3d& translation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = common::expSO3(rotation_vector);
  T.translation() = translation;
  return T;
}

struct Scene {
  ReprojectionGeometry geometry;
  double pose_h[kPoseSize], pose_i[kPoseSize], inverse_depth = 0.25;
  Scene() {
    geometry.xy_host_norm = Eigen::Vector2d(0.1, -0.05);
    geometry.xy_observed_norm = Eigen::Vector2d(0.12, -0.02);
    geometry.T_body_host_cam = cameraInBody(Vector3d(-1.2, 0.05, -1.5), Vector3d(-0.02, -0.06, 0.01));
    geometry.T_body_target_cam = cameraInBody(Vector3d(-1.2, 0.03, -1.5), Vector3d(-0.02, 0.05, 0.01));
    geometry.scale = 460.0;
    setPose(pose_h, Vector3d(0.3, -0.1, 1.0), Vector3d(0.05, -0.1, 0.4));
    setPose(pose_i, Vector3d(0.5, 0.1, 1.1), Vector3d(0.02, -0.12, 0.5));
  }
  static void setPose(double* pose, const Vector3d& p, const Vector3d& rotation_vector) {
    Eigen::Map<Vector3d> position(pose);
    Eigen::Map<Eigen::Quaterniond> rotation(pose + 3);
    position = p;
    rotation = common::expQuaternion(rotation_vector);
  }
};

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Evaluates both costs (2 residuals) at `parameters` and expects the same residual and
/// Jacobians, the first `pose_blocks` blocks compared on their tangent (ambient Jacobians
/// differ along the quaternion's normal); returns the analytic Jacobians, one per block.
std::vector<RowMajorMatrix> expectSameJacobians(const ceres::CostFunction& analytic,
                                                const ceres::CostFunction& reference, const double* const* parameters,
                                                std::size_t pose_blocks) {
  const std::vector<int32_t>& sizes = analytic.parameter_block_sizes();
  std::vector<RowMajorMatrix> J(sizes.size()), J_ref(sizes.size());
  std::vector<double*> pointers, pointers_ref;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    J[k].resize(2, sizes[k]), J_ref[k].resize(2, sizes[k]);
    pointers.push_back(J[k].data()), pointers_ref.push_back(J_ref[k].data());
  }
  Eigen::Vector2d r, r_ref;
  EXPECT_TRUE(analytic.Evaluate(parameters, r.data(), pointers.data()));
  EXPECT_TRUE(reference.Evaluate(parameters, r_ref.data(), pointers_ref.data()));
  EXPECT_LT((r - r_ref).norm(), 1e-10);
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const Eigen::MatrixXd tangent = k < pose_blocks ? Eigen::MatrixXd(posePlusJacobian(parameters[k]))
                                                    : Eigen::MatrixXd::Identity(sizes[k], sizes[k]);
    EXPECT_TRUE((J[k] * tangent).isApprox(J_ref[k] * tangent, 1e-10)) << "block " << k;
  }
  return J;
}

TEST(ReprojectionFactor, JacobiansMatchAutomaticDifferentiation) {
  const Scene scene;
  const ReprojectionFactor analytic(scene.geometry);
  ceres::AutoDiffCostFunction<ReferenceResidual, 2, kPoseSize, kPoseSize, 1> reference(new ReferenceResidual{scene.geometry});
  const double* parameters[] = {scene.pose_h, scene.pose_i, &scene.inverse_depth};
  expectSameJacobians(analytic, reference, parameters, 2);
}

// The time-offset variants: the reference is ReferenceResidual with both points moved by
// δt·v, differentiated automatically in every block, δt included; and at δt = 0 the residual
// is the plain factor's.
struct TimeOffsetReference {
  ReprojectionGeometry g;
  ObservationVelocity v;
  template <typename T>
  bool operator()(const T* pose_h, const T* pose_i, const T* inverse_depth, const T* dt, T* residual) const {
    using Vec2 = Eigen::Matrix<T, 2, 1>;
    const Vec2 xy_host = g.xy_host_norm.cast<T>() + dt[0] * v.host_norm_s.cast<T>();
    const Vec2 xy_observed = g.xy_observed_norm.cast<T>() + dt[0] * v.observed_norm_s.cast<T>();
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Vec3 p_host_cam = Vec3(xy_host.x(), xy_host.y(), T(1)) / inverse_depth[0];
    const Vec3 p_host_body =
        g.T_body_host_cam.linear().cast<T>() * p_host_cam + g.T_body_host_cam.translation().cast<T>();
    const Eigen::Map<const Eigen::Quaternion<T>> q_world_h(pose_h + 3), q_world_i(pose_i + 3);
    const Vec3 p_world = q_world_h * p_host_body + Eigen::Map<const Vec3>(pose_h);
    const Vec3 p_body = q_world_i.conjugate() * (p_world - Eigen::Map<const Vec3>(pose_i));
    const Vec3 p_cam =
        g.T_body_target_cam.linear().transpose().cast<T>() * (p_body - g.T_body_target_cam.translation().cast<T>());
    residual[0] = T(g.scale) * (xy_observed.x() - p_cam.x() / p_cam.z());
    residual[1] = T(g.scale) * (xy_observed.y() - p_cam.y() / p_cam.z());
    return true;
  }
};

// The velocities are those of a camera turning at ~1 rad/s (~1 normalised unit per s), δt of
// a D435i-like offset; the target camera is the host's right camera for the stereo variant.
TEST(ReprojectionFactor, TimeOffsetJacobiansMatchAutomaticDifferentiation) {
  const Scene scene;
  const ObservationVelocity velocity{Eigen::Vector2d(0.8, -0.3), Eigen::Vector2d(0.7, -0.45)};
  double dt_s = 0.004;
  const TimeOffsetReprojectionFactor analytic(scene.geometry, velocity);
  ceres::AutoDiffCostFunction<TimeOffsetReference, 2, kPoseSize, kPoseSize, 1, 1> reference(
      new TimeOffsetReference{scene.geometry, velocity});
  const double* parameters[] = {scene.pose_h, scene.pose_i, &scene.inverse_depth, &dt_s};
  const Eigen::Vector2d J_t = expectSameJacobians(analytic, reference, parameters, 2)[3];
  // Not vanishing: the observation's part alone is scale·|v_o| = 386, the host's partly cancels it.
  EXPECT_GT(J_t.norm(), 10.0);

  double zero = 0.0;
  const double* at_zero[] = {scene.pose_h, scene.pose_i, &scene.inverse_depth, &zero};
  const double* plain[] = {scene.pose_h, scene.pose_i, &scene.inverse_depth};
  Eigen::Vector2d r_zero, r_plain;
  ASSERT_TRUE(analytic.Evaluate(at_zero, r_zero.data(), nullptr));
  ASSERT_TRUE(ReprojectionFactor(scene.geometry).Evaluate(plain, r_plain.data(), nullptr));
  EXPECT_EQ(r_zero, r_plain);

  // Stereo: the host's own right camera, λ and δt the parameters; central differences.
  const TimeOffsetStereoReprojectionFactor stereo(scene.geometry, velocity);
  const double* stereo_parameters[] = {&scene.inverse_depth, &dt_s};
  Eigen::Vector2d r, J_sd, J_st;
  double* stereo_jacobians[] = {J_sd.data(), J_st.data()};
  ASSERT_TRUE(stereo.Evaluate(stereo_parameters, r.data(), stereo_jacobians));
  const auto residual_at = [&](double inverse_depth, double dt) {
    const double* at[] = {&inverse_depth, &dt};
    Eigen::Vector2d out;
    EXPECT_TRUE(stereo.Evaluate(at, out.data(), nullptr));
    return out;
  };
  // Step sizes where the O(h²) truncation and the rounding (1e-16 · |r| / h) are both small.
  const double h_depth = 1e-6;
  const double h_time = 1e-6;
  const double depth = scene.inverse_depth;
  const Eigen::Vector2d J_sd_numeric =
      (residual_at(depth + h_depth, dt_s) - residual_at(depth - h_depth, dt_s)) / (2 * h_depth);
  const Eigen::Vector2d J_st_numeric =
      (residual_at(depth, dt_s + h_time) - residual_at(depth, dt_s - h_time)) / (2 * h_time);
  EXPECT_LT((J_sd - J_sd_numeric).norm(), 1e-6 * std::max(1.0, J_sd.norm()));
  EXPECT_LT((J_st - J_st_numeric).norm(), 1e-6 * std::max(1.0, J_st.norm()));
  const double* stereo_zero[] = {&scene.inverse_depth, &zero};
  const double* stereo_plain[] = {&scene.inverse_depth};
  ASSERT_TRUE(stereo.Evaluate(stereo_zero, r_zero.data(), nullptr));
  ASSERT_TRUE(StereoReprojectionFactor(scene.geometry).Evaluate(stereo_plain, r_plain.data(), nullptr));
  EXPECT_EQ(r_zero, r_plain);
}

// A landmark placed exactly where the observation says has zero residual, in both factors.
TEST(ReprojectionFactor, VanishesForAConsistentObservation) {
  Scene scene;
  const Eigen::Isometry3d T_world_h = [&] {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = poseRotation(scene.pose_h).toRotationMatrix();
    T.translation() = posePosition(scene.pose_h);
    return T;
  }();
  Eigen::Isometry3d T_world_i = Eigen::Isometry3d::Identity();
  T_world_i.linear() = poseRotation(scene.pose_i).toRotationMatrix();
  T_world_i.translation() = posePosition(scene.pose_i);
  const Vector3d p_host_cam = Vector3d(scene.geometry.xy_host_norm.x(), scene.geometry.xy_host_norm.y(), 1.0) / scene.inverse_depth;
  const Vector3d p_world = T_world_h * scene.geometry.T_body_host_cam * p_host_cam;
  const Vector3d p_target = (T_world_i * scene.geometry.T_body_target_cam).inverse() * p_world;
  scene.geometry.xy_observed_norm = p_target.head<2>() / p_target.z();
  const double* parameters[] = {scene.pose_h, scene.pose_i, &scene.inverse_depth};
  Eigen::Vector2d r;
  ASSERT_TRUE(ReprojectionFactor(scene.geometry).Evaluate(parameters, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-9);

  const Vector3d p_right = scene.geometry.T_body_target_cam.inverse() * scene.geometry.T_body_host_cam * p_host_cam;
  scene.geometry.xy_observed_norm = p_right.head<2>() / p_right.z();
  const double* depth_only[] = {&scene.inverse_depth};
  Eigen::Vector2d J;
  double* jacobians[] = {J.data()};
  ASSERT_TRUE(StereoReprojectionFactor(scene.geometry).Evaluate(depth_only, r.data(), jacobians));
  EXPECT_LT(r.norm(), 1e-9);
  // Central difference of the stereo residual in λ (error O(h²)).
  const double h = 1e-7;
  double plus = scene.inverse_depth + h, minus = scene.inverse_depth - h;
  Eigen::Vector2d r_plus, r_minus;
  const double* at_plus[] = {&plus};
  const double* at_minus[] = {&minus};
  StereoReprojectionFactor(scene.geometry).Evaluate(at_plus, r_plus.data(), nullptr);
  StereoReprojectionFactor(scene.geometry).Evaluate(at_minus, r_minus.data(), nullptr);
  EXPECT_LT(((r_plus - r_minus) / (2 * h) - J).norm(), 1e-5 * std::max(1.0, J.norm()));
}

TEST(ReprojectionFactor, RefusesAPointOnTheCameraPlane) {
  Scene scene;
  scene.geometry.T_body_target_cam = scene.geometry.T_body_host_cam;
  std::copy(scene.pose_h, scene.pose_h + kPoseSize, scene.pose_i);
  scene.inverse_depth = 1e30;  // the point sits at the host camera's centre
  const double* parameters[] = {scene.pose_h, scene.pose_i, &scene.inverse_depth};
  Eigen::Vector2d r;
  EXPECT_FALSE(ReprojectionFactor(scene.geometry).Evaluate(parameters, r.data(), nullptr));
}

}  // namespace
}  // namespace quadtrack::vio
