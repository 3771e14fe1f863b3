#include "sim/render_world.hpp"

#include <cmath>
#include <optional>

#include "common/validation.hpp"
#include "sim/texture.hpp"

namespace quadtrack::sim {
namespace {

using common::reportInvalid;

/// True when lo <= hi and both lie in [0, 1].
bool isAlbedoRange(double lo, double hi) { return lo >= 0.0 && hi <= 1.0 && lo <= hi; }

/// Checks the UGV body and its tag.
bool ugvIsValid(const UgvAppearance& ugv, const TagAppearance& tag, std::string* error) {
  if (!ugv.body_size_m.allFinite() || !(ugv.body_size_m.minCoeff() > 0.0)) {
    return reportInvalid(error, "ugv.body_size_m must be finite and > 0 on every axis");
  }
  if (!isAlbedoRange(ugv.albedo_min, ugv.albedo_max)) {
    return reportInvalid(error, "ugv.albedo_min/albedo_max must satisfy 0 <= min <= max <= 1");
  }
  const std::optional<int> codes = tagFamilyCodeCount(tag.family);
  if (!codes) return reportInvalid(error, "tag.family: not a square family the renderer can draw: " + tag.family);
  if (tag.id < 0 || tag.id >= *codes) {
    return reportInvalid(error, "tag.id must be in [0, " + std::to_string(*codes) + ") for " + tag.family);
  }
  if (!std::isfinite(tag.size_m) || !(tag.size_m > 0.0)) return reportInvalid(error, "tag.size_m must be > 0");
  if (!isRigidTransform(tag.T_ugv_tag)) return reportInvalid(error, "tag.T_ugv_tag must be a rigid transform");
  if (!isAlbedoRange(tag.black_albedo, tag.white_albedo)) {
    return reportInvalid(error, "tag.black_albedo/white_albedo must satisfy 0 <= black <= white <= 1");
  }
  return true;
}

}  // namespace

// 1e-9 lies far above the rounding of composed rotations (~1e-15) and far below any
// intended deviation from a rotation.
bool isRigidTransform(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  return T.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
         std::abs(R.determinant() - 1.0) < 1e-9;
}

Eigen::Isometry3d flatTagOnUgv(double height_m) {
  Eigen::Isometry3d T_ugv_tag = Eigen::Isometry3d::Identity();
  T_ugv_tag.linear().col(0) = -Eigen::Vector3d::UnitY();
  T_ugv_tag.linear().col(1) = -Eigen::Vector3d::UnitX();
  T_ugv_tag.linear().col(2) = -Eigen::Vector3d::UnitZ();
  T_ugv_tag.translation() = Eigen::Vector3d(0.0, 0.0, height_m);
  return T_ugv_tag;
}

bool RenderWorld::isValid(std::string* error) const {
  if (!bounds.isValid() || !(bounds.size().minCoeff() > 0.0)) {
    return reportInvalid(error, "bounds must be finite with min < max on every axis");
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (!obstacles[i].isValid()) {
      return reportInvalid(error, "obstacles[" + std::to_string(i) + "] must be finite with min <= max");
    }
  }
  if (!(plain_albedo >= 0.0 && plain_albedo <= 1.0)) return reportInvalid(error, "plain_albedo must be in [0, 1]");
  if (!isAlbedoRange(albedo_min, albedo_max)) {
    return reportInvalid(error, "albedo_min/albedo_max must satisfy 0 <= min <= max <= 1");
  }
  if (!light_direction_world.allFinite() || !(light_direction_world.norm() > 0.0)) {
    return reportInvalid(error, "light_direction_world must be finite and non-zero");
  }
  if (!(ambient >= 0.0 && ambient <= 1.0)) return reportInvalid(error, "ambient must be in [0, 1]");
  return !ugv_present || ugvIsValid(ugv, tag, error);
}

}  // namespace quadtrack::sim
