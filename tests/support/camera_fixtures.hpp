#pragma once
// Cameras and poses that several test suites use.

#include <Eigen/Geometry>

#include "common/pinhole_camera.hpp"

namespace quadtrack::test {

/// EuRoC MAV0's cam0 (752 × 480, global shutter): strong barrel distortion.
inline common::PinholeCamera euRocCam0() {
  common::PinholeCamera camera;
  camera.fx = 458.654;
  camera.fy = 457.296;
  camera.cx = 367.215;
  camera.cy = 248.375;
  camera.k1 = -0.28340811;
  camera.k2 = 0.07395907;
  camera.p1 = 0.00019359;
  camera.p2 = 1.76187114e-05;
  return camera;
}

/// The rigid transform with translation t and rotation axis_angle (axis × angle, rad).
inline Eigen::Isometry3d poseAt(const Eigen::Vector3d& t, const Eigen::Vector3d& axis_angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (axis_angle.norm() > 0.0) T.linear() = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

}  // namespace quadtrack::test
