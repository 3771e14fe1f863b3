#include "target/tag_measurement.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::target {
namespace {

bool isRigid(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  return T.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0.0;
}

}  // namespace

Eigen::Isometry3d flatTagMount(double height) {
  Eigen::Matrix3d R_ugv_tag;
  R_ugv_tag.col(0) = -Eigen::Vector3d::UnitY();
  R_ugv_tag.col(1) = -Eigen::Vector3d::UnitX();
  R_ugv_tag.col(2) = -Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_ugv_tag;
  T.translation() = Eigen::Vector3d(0.0, 0.0, height);
  return T;
}

bool TagMeasurementOptions::isValid(std::string* error) const {
  if (!isRigid(T_ugv_tag)) return common::reportInvalid(error, "target.T_ugv_tag must be a rigid transform");
  if (!(max_tilt > 0.0 && max_tilt <= M_PI)) return common::reportInvalid(error, "target.max_tilt must lie in (0, pi]");
  return true;
}

TagMeasurement measurementFromTag(const Eigen::Isometry3d& T_world_body, const Eigen::Isometry3d& T_body_cam,
                                  const Eigen::Isometry3d& T_cam_tag, const TagMeasurementOptions& options) {
  TagMeasurement m;
  if (!options.isValid(&m.message)) return m;
  if (!isRigid(T_world_body) || !isRigid(T_body_cam) || !isRigid(T_cam_tag)) {
    m.message = "the UAV pose, camera mounting and tag pose must be finite rigid transforms";
    return m;
  }
  m.T_world_ugv = T_world_body * T_body_cam * T_cam_tag * options.T_ugv_tag.inverse();
  const Eigen::Matrix3d R = m.T_world_ugv.linear();
  m.tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  if (m.tilt > options.max_tilt) {
    m.message = fmt::format("the UGV would be tilted {:.2f} rad (limit {:.2f} rad)", m.tilt, options.max_tilt);
    return m;
  }
  // Eq. (3): the heading is the direction of the UGV's x axis on the ground plane.
  m.z = Eigen::Vector3d(m.T_world_ugv.translation().x(), m.T_world_ugv.translation().y(), std::atan2(R(1, 0), R(0, 0)));
  m.ok = true;
  return m;
}

Eigen::Vector3d expectedTagNormalCam(const Eigen::Isometry3d& T_world_body, const Eigen::Isometry3d& T_body_cam,
                                     const Eigen::Isometry3d& T_ugv_tag, double ugv_heading) {
  const Eigen::Matrix3d R_world_ugv = Eigen::AngleAxisd(ugv_heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R_world_cam = T_world_body.linear() * T_body_cam.linear();
  return R_world_cam.transpose() * R_world_ugv * T_ugv_tag.linear().col(2);
}

}  // namespace quadtrack::target
