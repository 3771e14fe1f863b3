#pragma once
// Plain arrays to and from the fields of ROS messages and Eigen types, for the ROS layer's
// translation units (rosbag_io.cpp and node_io.cpp fill messages; the recorders and the node
// fill the plain types): x, y, z of a geometry_msgs Point or Vector3, x, y, z, w of a
// Quaternion, whatever the message type, since they share the field names.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadtrack::ros {

/// {x, y, z} of a message's Point or Vector3.
template <typename Vector3>
std::array<double, 3> xyzOf(const Vector3& v) {
  return {v.x, v.y, v.z};
}

/// {x, y, z, w} of a message's Quaternion.
template <typename Quaternion>
std::array<double, 4> xyzwOf(const Quaternion& q) {
  return {q.x, q.y, q.z, q.w};
}

/// Sets a message's Point or Vector3 from {x, y, z}.
template <typename Vector3>
void assignXyz(Vector3& out, const std::array<double, 3>& v) {
  out.x = v[0], out.y = v[1], out.z = v[2];
}

/// Sets a message's Quaternion from {x, y, z, w}.
template <typename Quaternion>
void assignXyzw(Quaternion& out, const std::array<double, 4>& q) {
  out.x = q[0], out.y = q[1], out.z = q[2], out.w = q[3];
}

/// {x, y, z} of an Eigen vector.
inline std::array<double, 3> arrayOf(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// {x, y, z, w} of an Eigen quaternion (ROS's order; Eigen's coeffs() is the same).
inline std::array<double, 4> arrayOf(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

}  // namespace quadtrack::ros
