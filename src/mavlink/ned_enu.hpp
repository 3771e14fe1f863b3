#pragma once
// The one place where quadtrack's frames meet MAVLink's. Inside quadtrack the world is ENU
// (x east, y north, z up) and the body FLU (x forward, y left, z up), as in ROS (REP 103);
// on the wire, as in PX4, the local frame is NED (x north, y east, z down) and the body FRD
// (x forward, y right, z down). Both changes are proper rotations by 180°, each its own
// inverse: ENU ↔ NED about (1, 1, 0)/√2, FLU ↔ FRD about x.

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

}  // namespace quadtrack::mavlink
