// The IMU spike filter: a clean stream passes exactly, an isolated spike is dropped, and a
// real step (two readings that agree) passes one reading late.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "vio/imu_spike_filter.hpp"

namespace quadtrack::vio {
namespace {

common::ImuSample reading(int k, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro) {
  common::ImuSample sample;
  sample.t_ns = 5'000'000LL * k;
  sample.accel_imu = accel;
  sample.gyro_imu = gyro;
  return sample;
}

// A hovering vehicle's readings with rotor vibration of 3 m/s² and 0.3 rad/s amplitude.
common::ImuSample vibrating(int k) {
  const double phase = 0.9 * k;
  return reading(k, Eigen::Vector3d(3.0 * std::sin(phase), 3.0 * std::cos(phase), 9.81 + 3.0 * std::sin(2 * phase)),
                 Eigen::Vector3d(0.3 * std::sin(phase), -0.3 * std::cos(phase), 0.1));
}

TEST(ImuSpikeFilter, PassesACleanStreamExactlyAndAtOnce) {
  ImuSpikeFilter filter;
  for (int k = 0; k < 1000; ++k) {
    const std::vector<common::ImuSample> out = filter.push(vibrating(k));
    ASSERT_EQ(out.size(), 1U) << k;
    EXPECT_EQ(out[0].t_ns, vibrating(k).t_ns);
    EXPECT_EQ(out[0].accel_imu, vibrating(k).accel_imu);
    EXPECT_EQ(out[0].gyro_imu, vibrating(k).gyro_imu);
  }
  EXPECT_EQ(filter.rejected(), 0);
}

TEST(ImuSpikeFilter, DropsIsolatedSpikesOfEitherSensor) {
  ImuSpikeFilter filter;
  int passed = 0;
  for (int k = 0; k < 300; ++k) {
    common::ImuSample sample = vibrating(k);
    if (k % 50 == 10) sample.accel_imu += Eigen::Vector3d(40.0, -30.0, 25.0);  // 56 m/s²
    if (k % 50 == 30) sample.gyro_imu.z() += 4.0;
    for (const common::ImuSample& out : filter.push(sample)) {
      EXPECT_NE(out.t_ns % (50 * 5'000'000LL), 10 * 5'000'000LL) << "the accelerometer's spike passed";
      EXPECT_NE(out.t_ns % (50 * 5'000'000LL), 30 * 5'000'000LL) << "the gyroscope's spike passed";
      ++passed;
    }
  }
  EXPECT_EQ(filter.rejected(), 12);
  EXPECT_EQ(passed, 300 - 12);
}

TEST(ImuSpikeFilter, PassesARealStepOneReadingLate) {
  ImuSpikeFilter filter;
  for (int k = 0; k < 10; ++k) filter.push(reading(k, Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d::Zero()));
  // An impact: the specific force steps by 30 m/s² and stays.
  const common::ImuSample first_after = reading(10, Eigen::Vector3d(30, 0, 9.81), Eigen::Vector3d::Zero());
  EXPECT_TRUE(filter.push(first_after).empty());
  const std::vector<common::ImuSample> out = filter.push(reading(11, Eigen::Vector3d(30.5, 0, 9.81), Eigen::Vector3d::Zero()));
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].t_ns, first_after.t_ns);
  EXPECT_EQ(out[0].accel_imu, first_after.accel_imu);
  EXPECT_EQ(out[1].t_ns, 11 * 5'000'000LL);
  EXPECT_EQ(filter.rejected(), 0);
  EXPECT_EQ(filter.push(reading(12, Eigen::Vector3d(30.2, 0, 9.81), Eigen::Vector3d::Zero())).size(), 1U);
}

TEST(ImuSpikeFilter, TwoSpikesInARowAreBothDropped) {
  ImuSpikeFilter filter;
  for (int k = 0; k < 5; ++k) filter.push(reading(k, Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d::Zero()));
  EXPECT_TRUE(filter.push(reading(5, Eigen::Vector3d(60, 0, 9.81), Eigen::Vector3d::Zero())).empty());
  EXPECT_TRUE(filter.push(reading(6, Eigen::Vector3d(-60, 0, 9.81), Eigen::Vector3d::Zero())).empty());
  const std::vector<common::ImuSample> out = filter.push(reading(7, Eigen::Vector3d(0, 0, 9.8), Eigen::Vector3d::Zero()));
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].t_ns, 7 * 5'000'000LL);
  EXPECT_EQ(filter.rejected(), 2);
}

TEST(ImuSpikeFilter, RejectsThresholdsThatAreNotPositive) {
  std::string error;
  ImuSpikeFilterOptions options;
  EXPECT_TRUE(options.isValid(&error));
  options.max_accel_step_m_s2 = 0.0;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("max_accel_step_m_s2"), std::string::npos);
  EXPECT_THROW(ImuSpikeFilter{options}, std::invalid_argument);
  options = {};
  options.max_gyro_step_rad_s = NAN;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("max_gyro_step_rad_s"), std::string::npos);
}

}  // namespace
}  // namespace quadtrack::vio
