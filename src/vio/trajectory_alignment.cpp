#include "vio/trajectory_alignment.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace quadtrack::vio {
namespace {

Eigen::Matrix3Xd columns(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd matrix(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) matrix.col(static_cast<Eigen::Index>(i)) = points[i];
  return matrix;
}

// Whether the centred points span at least a plane, so that a rotation is determined: the
// scatter matrix's second singular value (the points' second one, squared) is not rounding
// noise. The 3 × 3 SVD is the one umeyama() instantiates; an SVD of the 3 × N points
// instantiates Eigen's dynamic-size SVD, which tripled this file's compile time.
bool spansAPlane(const Eigen::Matrix3Xd& points) {
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::Matrix3d scatter = centred * centred.transpose();
  const Eigen::Vector3d singular = Eigen::JacobiSVD<Eigen::Matrix3d>(scatter).singularValues();
  return singular[0] > 0.0 && singular[1] > 1e-12 * singular[0];
}

// The rotation about z and translation minimising Σ‖p_gt − (R_z(θ) p_est + t)‖²: with the
// centroids removed, θ = atan2(Σ (x_e y_g − y_e x_g), Σ (x_e x_g + y_e y_g)).
std::optional<Alignment> alignPositionAndYaw(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& gt) {
  const Eigen::Vector3d mean_est = est.rowwise().mean();
  const Eigen::Vector3d mean_gt = gt.rowwise().mean();
  double sine_sum = 0.0;
  double cosine_sum = 0.0;
  for (Eigen::Index i = 0; i < est.cols(); ++i) {
    const Eigen::Vector3d e = est.col(i) - mean_est;
    const Eigen::Vector3d g = gt.col(i) - mean_gt;
    sine_sum += e.x() * g.y() - e.y() * g.x();
    cosine_sum += e.x() * g.x() + e.y() * g.y();
  }
  if (std::hypot(sine_sum, cosine_sum) <= 1e-12 * (1.0 + est.squaredNorm())) return std::nullopt;  // no xy spread
  Alignment alignment;
  alignment.R_gt_est = Eigen::AngleAxisd(std::atan2(sine_sum, cosine_sum), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  alignment.t_gt_est = mean_gt - alignment.R_gt_est * mean_est;
  return alignment;
}

}  // namespace

const char* toString(AlignmentKind kind) {
  switch (kind) {
    case AlignmentKind::kSe3: return "se3";
    case AlignmentKind::kSim3: return "sim3";
    case AlignmentKind::kPosYaw: return "posyaw";
    case AlignmentKind::kNone: return "none";
  }
  return "unknown";
}

std::optional<AlignmentKind> alignmentKindFromString(const std::string& name) {
  for (const AlignmentKind kind : {AlignmentKind::kSe3, AlignmentKind::kSim3, AlignmentKind::kPosYaw, AlignmentKind::kNone}) {
    if (name == toString(kind)) return kind;
  }
  return std::nullopt;
}

std::size_t minimumPairs(AlignmentKind kind) {
  switch (kind) {
    case AlignmentKind::kNone: return 1;
    case AlignmentKind::kPosYaw: return 2;
    case AlignmentKind::kSe3:
    case AlignmentKind::kSim3: return 3;
  }
  return 3;
}

std::optional<Alignment> alignTrajectories(const std::vector<Eigen::Vector3d>& p_est,
                                           const std::vector<Eigen::Vector3d>& p_gt, AlignmentKind kind) {
  if (p_est.size() != p_gt.size() || p_est.size() < minimumPairs(kind)) return std::nullopt;
  if (kind == AlignmentKind::kNone) return Alignment{};
  const Eigen::Matrix3Xd est = columns(p_est);
  const Eigen::Matrix3Xd gt = columns(p_gt);
  if (kind == AlignmentKind::kPosYaw) return alignPositionAndYaw(est, gt);
  if (!spansAPlane(est) || !spansAPlane(gt)) return std::nullopt;
  const Eigen::Matrix4d T = Eigen::umeyama(est, gt, kind == AlignmentKind::kSim3);
  Alignment alignment;
  alignment.scale = kind == AlignmentKind::kSim3 ? std::cbrt(T.topLeftCorner<3, 3>().determinant()) : 1.0;
  alignment.R_gt_est = T.topLeftCorner<3, 3>() / alignment.scale;
  alignment.t_gt_est = T.topRightCorner<3, 1>();
  return alignment;
}

}  // namespace quadtrack::vio
