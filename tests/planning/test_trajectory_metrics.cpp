#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "planning/trajectory_metrics.hpp"

namespace quadtrack::planning {
namespace {

// Control points of the straight segment from a to b with uniform speed (degree n): equally
// spaced points along the line.
BezierSegment straightSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double duration, int n) {
  BezierSegment segment{duration, Eigen::Matrix<double, 3, Eigen::Dynamic>(3, n + 1)};
  for (int i = 0; i <= n; ++i) segment.control_points.col(i) = a + (b - a) * (static_cast<double>(i) / n);
  return segment;
}

TEST(TrajectoryMetrics, ArcLengthOfAPolylineIsExact) {
  const Eigen::Vector3d a(0, 0, 0), b(3, 4, 0), c(3, 4, 2);
  const BezierTrajectory trajectory(1.0, {straightSegment(a, b, 2.0, 7), straightSegment(b, c, 0.5, 7)});
  // Constant speed on each piece: Simpson is exact up to rounding.
  EXPECT_NEAR(arcLength(trajectory), 5.0 + 2.0, 1e-12);
}

TEST(TrajectoryMetrics, ArcLengthOfAQuarterCircle) {
  // A cubic Bézier approximating a unit quarter circle (k = 0.5523, radial error < 3e-4):
  // its length is π/2 to about that relative accuracy.
  constexpr double k = 0.5522847498;
  BezierSegment arc{1.0, Eigen::Matrix<double, 3, Eigen::Dynamic>(3, 4)};
  arc.control_points << 1, 1, k, 0, 0, k, 1, 1, 0, 0, 0, 0;
  // Not an initializer list: GCC 12 at -O1 takes its copy of a dynamic matrix for a read of
  // uninitialised memory (-Wmaybe-uninitialized).
  const BezierTrajectory trajectory(0.0, std::vector<BezierSegment>(1, arc));
  EXPECT_NEAR(arcLength(trajectory), M_PI / 2.0, 5e-4);
  // Refinement converges at Simpson's rate: the error bound h⁴/180·max|s⁗| is 3e-10·max|s⁗|
  // for h = 1/64, and the speed's fourth derivative is of order 10 here.
  EXPECT_NEAR(arcLength(trajectory, 64), arcLength(trajectory, 256), 1e-8);
  EXPECT_THROW(arcLength(trajectory, 3), std::invalid_argument);
}

TEST(TrajectoryMetrics, MeanDistanceToAMovingTarget) {
  // The UAV flies the target's straight path 1 m higher and 0.5 m behind in x; with the
  // offset (0, 0, 1) the error is a constant 0.5 m.
  const Eigen::Vector3d a(0, 0, 1), b(2, 0, 1);
  const BezierTrajectory trajectory(0.0, {straightSegment(a, b, 2.0, 7)});
  SampledPath target;
  for (int k = 0; k <= 30; ++k) {
    target.times.push_back(0.1 * k);
    target.positions.emplace_back(0.5 + 0.1 * k, 0.0, 0.0);
  }
  EXPECT_NEAR(meanDistanceToTarget(trajectory, target, Eigen::Vector3d(0, 0, 1)), 0.5, 1e-12);
  EXPECT_NEAR(meanDistanceToTarget(trajectory, target, Eigen::Vector3d(0.5, 0, 1)), 1.0, 1e-12);
  EXPECT_EQ(meanDistanceToTarget(BezierTrajectory{}, target, Eigen::Vector3d::Zero()), 0.0);
}

}  // namespace
}  // namespace quadtrack::planning
