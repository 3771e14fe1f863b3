#pragma once
// Alignment of an estimated trajectory to ground truth before its error is measured
// (Umeyama 1991, "Least-squares estimation of transformation parameters between two point
// patterns"): the transform T minimising Σ‖p_gt,i − T(p_est,i)‖² over matched positions.
//  - se3: rotation and translation (evo's default);
//  - sim3: also a scale (monocular estimates);
//  - posyaw: translation and a rotation about gravity only, the four directions a
//    visual-inertial estimator cannot observe (rpg_trajectory_evaluation's choice for VIO);
//  - none: the identity.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace quadtrack::vio {

/// Which transform the alignment may use.
enum class AlignmentKind { kSe3, kSim3, kPosYaw, kNone };

/// Stable lower-case name ("se3", "sim3", "posyaw", "none").
const char* toString(AlignmentKind kind);
/// The kind of a name, or nullopt for an unknown one.
std::optional<AlignmentKind> alignmentKindFromString(const std::string& name);

/// p_gt ≈ scale · R_gt_est · p_est + t_gt_est.
struct Alignment {
  double scale = 1.0;
  Eigen::Matrix3d R_gt_est = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_gt_est = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p_est) const { return scale * R_gt_est * p_est + t_gt_est; }
};

/// Matched pairs the alignment needs at least: one for none, two for posyaw, three for se3
/// and sim3.
std::size_t minimumPairs(AlignmentKind kind);

/// The least-squares alignment of p_est onto p_gt (equal sizes). Needs minimumPairs(kind)
/// pairs, non-collinear for se3 and sim3; nullopt when the points do not determine it.
std::optional<Alignment> alignTrajectories(const std::vector<Eigen::Vector3d>& p_est,
                                           const std::vector<Eigen::Vector3d>& p_gt, AlignmentKind kind);

}  // namespace quadtrack::vio
