#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/rotation.hpp"
#include "mavlink/ned_enu.hpp"

namespace quadtrack::mavlink {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(NedEnu, SwapsPositionsVelocitiesAndAccelerations) {
  // 1 m east, 2 m north, 3 m up is 2 m north, 1 m east, 3 m down.
  EXPECT_EQ(nedFromEnu({1, 2, 3}), Eigen::Vector3d(2, 1, -3));
  EXPECT_EQ(enuFromNed({2, 1, -3}), Eigen::Vector3d(1, 2, 3));
  // Gravity's reaction (specific force at rest, up in ENU) points up: negative NED z.
  EXPECT_EQ(nedFromEnu({0, 0, 9.81}), Eigen::Vector3d(0, 0, -9.81));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d v(n(rng), n(rng), n(rng));
    EXPECT_EQ(enuFromNed(nedFromEnu(v)), v);
    EXPECT_EQ(fluFromFrd(frdFromFlu(v)), v);
  }
  // Forward stays forward, left becomes -right, up becomes -down.
  EXPECT_EQ(frdFromFlu({1, 2, 3}), Eigen::Vector3d(1, -2, -3));
}

TEST(NedEnu, HeadingsAndYawRates) {
  EXPECT_NEAR(yawNedFromEnu(0.0), kPi / 2, 1e-15);         // facing east
  EXPECT_NEAR(yawNedFromEnu(kPi / 2), 0.0, 1e-15);         // facing north
  EXPECT_NEAR(yawNedFromEnu(kPi), -kPi / 2, 1e-15);        // facing west
  EXPECT_NEAR(yawNedFromEnu(-kPi / 2), kPi, 1e-15);        // facing south, wrapped to (-π, π]
  for (double yaw = -3.0; yaw <= 3.0; yaw += 0.25) EXPECT_NEAR(yawEnuFromNed(yawNedFromEnu(yaw)), yaw, 1e-12);
  EXPECT_EQ(yawRateNedFromEnu(0.3), -0.3);  // counter-clockwise from above is a negative NED yaw rate
  EXPECT_EQ(yawRateEnuFromNed(-0.3), 0.3);
}

// An attitude means the same physical directions in both conventions: the body's forward
// and down axes, a body rate, and the heading, for random attitudes.
TEST(NedEnu, AttitudesAndBodyRatesDescribeTheSameMotion) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond q_enu_flu = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Eigen::Quaterniond q_ned_frd = nedFrdFromEnuFlu(q_enu_flu);
    const Eigen::Vector3d forward_enu = q_enu_flu * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d down_enu = q_enu_flu * -Eigen::Vector3d::UnitZ();
    EXPECT_LT((q_ned_frd * Eigen::Vector3d::UnitX() - nedFromEnu(forward_enu)).norm(), 1e-12);
    EXPECT_LT((q_ned_frd * Eigen::Vector3d::UnitZ() - nedFromEnu(down_enu)).norm(), 1e-12);
    const Eigen::Vector3d omega_flu(n(rng), n(rng), n(rng));
    EXPECT_LT((q_ned_frd * frdFromFlu(omega_flu) - nedFromEnu(q_enu_flu * omega_flu)).norm(), 1e-12);
    EXPECT_LT(enuFluFromNedFrd(q_ned_frd).angularDistance(q_enu_flu), 1e-12);
    // The heading of the attitude converts as a heading does.
    EXPECT_NEAR(common::yawOf(q_ned_frd), yawNedFromEnu(common::yawOf(q_enu_flu)), 1e-9);
  }
  // Level, facing north: in NED that is the identity.
  const Eigen::Quaterniond facing_north(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(nedFrdFromEnuFlu(facing_north).angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
}

// HIL_STATE_QUATERNION's positions: 1e-7 degree of latitude is 1.1 cm, so a position comes
// back within 0.6 cm horizontally (half a step) and 0.5 mm vertically, and a metre north or
// east is the WGS-84 length of that arc.
TEST(GeodeticOrigin, PositionsRoundTripWithinHalfAStep) {
  const GeodeticOrigin home;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-500.0, 500.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p_ned(u(rng), u(rng), u(rng) / 10.0);
    const Eigen::Vector3d back = home.toNed(home.fromNed(p_ned));
    EXPECT_LT((back - p_ned).head<2>().norm(), 0.006 * std::sqrt(2.0)) << p_ned.transpose();
    EXPECT_LT(std::abs(back.z() - p_ned.z()), 0.0005 + 1e-9);
  }
  const GeodeticPosition at_home = home.fromNed(Eigen::Vector3d::Zero());
  EXPECT_EQ(at_home.lat_e7, 473977420);
  EXPECT_EQ(at_home.lon_e7, 85455940);
  EXPECT_EQ(at_home.alt_mm, 488000);
  // 1 km north at 47.4°: 1/111.1786 km of a degree on WGS-84's meridian there (a sphere of
  // the equatorial radius would give 1/111.3195 km: 1.1e-5° more), within the 1e-7° step.
  EXPECT_NEAR((home.fromNed({1000.0, 0.0, 0.0}).lat_e7 - at_home.lat_e7) * 1e-7, 1000.0 / 111'178.6, 1.5e-7);
  EXPECT_EQ(home.fromNed({0.0, 0.0, -2.0}).alt_mm, 490000);  // 2 m up
}

}  // namespace
}  // namespace quadtrack::mavlink
