#pragma once
// The IMU reading passed between the simulator, datasets and the VIO.

#include <cstdint>

#include <Eigen/Core>

namespace quadtrack::common {

/// One 6-axis reading in the IMU frame at t_ns (EuRoC's a_RS_S, w_RS_S).
struct ImuSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d accel_imu = Eigen::Vector3d::Zero();  ///< specific force, m/s²
  Eigen::Vector3d gyro_imu = Eigen::Vector3d::Zero();   ///< angular rate, rad/s
};

}  // namespace quadtrack::common
