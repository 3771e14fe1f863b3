#pragma once
// The one place where quadtrack's frames meet MAVLink's. Inside quadtrack the world is ENU
// (x east, y north, z up) and the body FLU (x forward, y left, z up), as in ROS (REP 103);
// on the wire, as in PX4, the local frame is NED (x north, y east, z down) and the body FRD
// (x forward, y right, z down). Both changes are proper rotations by 180°, each its own
// inverse: ENU ↔ NED about (1, 1, 0)/√2, FLU ↔ FRD about x.

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadtrack::mavlink {

/// A position, velocity or acceleration from ENU to NED (and back: the same map).
Eigen::Vector3d nedFromEnu(const Eigen::Vector3d& v_enu);
Eigen::Vector3d enuFromNed(const Eigen::Vector3d& v_ned);

/// A body vector (angular rate, specific force) from FLU to FRD (and back).
Eigen::Vector3d frdFromFlu(const Eigen::Vector3d& v_flu);
Eigen::Vector3d fluFromFrd(const Eigen::Vector3d& v_frd);

/// An attitude: q_ned_frd from q_enu_flu, and back.
Eigen::Quaterniond nedFrdFromEnuFlu(const Eigen::Quaterniond& q_enu_flu);
Eigen::Quaterniond enuFluFromNedFrd(const Eigen::Quaterniond& q_ned_frd);

/// A heading: ENU yaw is counter-clockwise from east, NED yaw clockwise from north; the
/// result is wrapped to (-π, π]. A yaw rate only changes sign.
double yawNedFromEnu(double yaw_enu_rad);
double yawEnuFromNed(double yaw_ned_rad);
inline double yawRateNedFromEnu(double yaw_rate_enu_rad_s) { return -yaw_rate_enu_rad_s; }
inline double yawRateEnuFromNed(double yaw_rate_ned_rad_s) { return -yaw_rate_ned_rad_s; }

/// A position as HIL_STATE_QUATERNION carries it: latitude and longitude in 1e-7 degrees and
/// altitude in mm, about a home point, on a locally flat Earth (WGS-84's radii of curvature
/// at the home latitude; the step of 1e-7° is 1.1 cm, and the flat Earth adds under 0.02 %
/// of the distance from home within 1 km).
struct GeodeticPosition {
  std::int32_t lat_e7 = 0;
  std::int32_t lon_e7 = 0;
  std::int32_t alt_mm = 0;
};

/// The home point of those positions (PX4 SITL's default: Zürich, 488 m).
struct GeodeticOrigin {
  double lat_deg = 47.397742;
  double lon_deg = 8.545594;
  double alt_m = 488.0;

  GeodeticPosition fromNed(const Eigen::Vector3d& p_ned) const;
  Eigen::Vector3d toNed(const GeodeticPosition& position) const;
};

}  // namespace quadtrack::mavlink
