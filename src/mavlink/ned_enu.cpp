#include "mavlink/ned_enu.hpp"

#include <numbers>

#include "common/angles.hpp"

namespace quadtrack::mavlink {
namespace {

// R_NED_ENU (= R_ENU_NED): swaps x and y, negates z.
Eigen::Matrix3d nedEnuRotation() {
  Eigen::Matrix3d R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return R;
}

// R_FLU_FRD (= R_FRD_FLU): 180° about x.
Eigen::Matrix3d fluFrdRotation() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

}  // namespace

Eigen::Vector3d nedFromEnu(const Eigen::Vector3d& v_enu) { return {v_enu.y(), v_enu.x(), -v_enu.z()}; }
Eigen::Vector3d enuFromNed(const Eigen::Vector3d& v_ned) { return {v_ned.y(), v_ned.x(), -v_ned.z()}; }

Eigen::Vector3d frdFromFlu(const Eigen::Vector3d& v_flu) { return {v_flu.x(), -v_flu.y(), -v_flu.z()}; }
Eigen::Vector3d fluFromFrd(const Eigen::Vector3d& v_frd) { return {v_frd.x(), -v_frd.y(), -v_frd.z()}; }

// q_ned_frd = R_NED_ENU · q_enu_flu · R_FLU_FRD.
Eigen::Quaterniond nedFrdFromEnuFlu(const Eigen::Quaterniond& q_enu_flu) {
  return Eigen::Quaterniond(nedEnuRotation() * q_enu_flu.toRotationMatrix() * fluFrdRotation()).normalized();
}

Eigen::Quaterniond enuFluFromNedFrd(const Eigen::Quaterniond& q_ned_frd) {
  return Eigen::Quaterniond(nedEnuRotation() * q_ned_frd.toRotationMatrix() * fluFrdRotation()).normalized();
}

double yawNedFromEnu(double yaw_enu_rad) { return common::wrapAngle(std::numbers::pi / 2.0 - yaw_enu_rad); }
double yawEnuFromNed(double yaw_ned_rad) { return common::wrapAngle(std::numbers::pi / 2.0 - yaw_ned_rad); }

}  // namespace quadtrack::mavlink
