#include "mavlink/ned_enu.hpp"

#include <cmath>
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

namespace {

// WGS-84: semi-major axis and first eccentricity squared.
constexpr double kEquatorialRadius_m = 6378137.0;
constexpr double kEccentricitySquared = 6.69437999014e-3;

// Metres per radian of latitude (meridian) and of longitude (prime vertical × cos φ).
Eigen::Vector2d metresPerRadian(double lat_deg) {
  const double phi = lat_deg * std::numbers::pi / 180.0;
  const double w = 1.0 - kEccentricitySquared * std::sin(phi) * std::sin(phi);
  const double meridian = kEquatorialRadius_m * (1.0 - kEccentricitySquared) / (w * std::sqrt(w));
  const double prime_vertical = kEquatorialRadius_m / std::sqrt(w);
  return {meridian, prime_vertical * std::cos(phi)};
}

}  // namespace

GeodeticPosition GeodeticOrigin::fromNed(const Eigen::Vector3d& p_ned) const {
  const Eigen::Vector2d scale = metresPerRadian(lat_deg);
  constexpr double kDegE7 = 180.0 / std::numbers::pi * 1e7;
  return {static_cast<std::int32_t>(std::llround(lat_deg * 1e7 + p_ned.x() / scale.x() * kDegE7)),
          static_cast<std::int32_t>(std::llround(lon_deg * 1e7 + p_ned.y() / scale.y() * kDegE7)),
          static_cast<std::int32_t>(std::llround((alt_m - p_ned.z()) * 1e3))};
}

Eigen::Vector3d GeodeticOrigin::toNed(const GeodeticPosition& position) const {
  const Eigen::Vector2d scale = metresPerRadian(lat_deg);
  constexpr double kRadPerDegE7 = std::numbers::pi / 180.0 * 1e-7;
  return {(position.lat_e7 - lat_deg * 1e7) * kRadPerDegE7 * scale.x(), (position.lon_e7 - lon_deg * 1e7) * kRadPerDegE7 * scale.y(),
          alt_m - position.alt_mm * 1e-3};
}

}  // namespace quadtrack::mavlink
