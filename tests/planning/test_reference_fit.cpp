#include <gtest/gtest.h>

#include "planning/bernstein.hpp"
#include "planning/reference_fit.hpp"

namespace quadtrack::planning {
namespace {

TEST(ReferenceFit, InterpolatesSamplesAndReproducesLines) {
  SampledPath path{{0.0, 1.0, 3.0}, {{0, 0, 0.2}, {1, 0, 0.2}, {1, 2, 0.2}}};
  EXPECT_TRUE(path.at(0.5).isApprox(Eigen::Vector3d(0.5, 0, 0.2)));
  EXPECT_TRUE(path.at(2.0).isApprox(Eigen::Vector3d(1, 1, 0.2)));
  EXPECT_TRUE(path.at(-1.0).isApprox(Eigen::Vector3d(0, 0, 0.2)));
  EXPECT_TRUE(path.at(9.0).isApprox(Eigen::Vector3d(1, 2, 0.2)));
  EXPECT_EQ(SampledPath{}.at(1.0), Eigen::Vector3d::Zero());

  // Segments aligned with the path's corners: each linear piece is fitted exactly.
  const Eigen::Vector3d offset(0, 0, 0.8);
  const auto reference = fitReference(path, offset, 0.0, {1.0, 2.0}, 7);
  ASSERT_EQ(reference.size(), 2u);
  for (double tau : {0.0, 0.3, 0.75, 1.0}) {
    EXPECT_LT((deCasteljau(reference[0], tau) - (path.at(tau) + offset)).norm(), 1e-12);
    EXPECT_LT((deCasteljau(reference[1], tau) - (path.at(1.0 + 2.0 * tau) + offset)).norm(), 1e-12);
  }
}

TEST(SampledPath, InterpolatesSigmasAndHasNoneWithoutThem) {
  SampledPath path{{0.0, 1.0, 3.0}, {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}}, {0.1, 0.3, 0.7}};
  EXPECT_DOUBLE_EQ(path.sigmaAt(0.5), 0.2);
  EXPECT_DOUBLE_EQ(path.sigmaAt(2.0), 0.5);
  EXPECT_DOUBLE_EQ(path.sigmaAt(-1.0), 0.1);
  EXPECT_DOUBLE_EQ(path.sigmaAt(9.0), 0.7);
  path.sigmas_m.pop_back();  // not one per sample: unknown
  EXPECT_EQ(path.sigmaAt(0.5), 0.0);
  path.sigmas_m.clear();
  EXPECT_EQ(path.sigmaAt(0.5), 0.0);
}

TEST(ReferenceFit, ACornerInsideASegmentIsApproximatedCloselyInTheMean) {
  // A 90° corner in the middle of one segment: no polynomial is exact, the L2 fit is close.
  SampledPath path{{0.0, 1.0, 2.0}, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}};
  const auto reference = fitReference(path, Eigen::Vector3d::Zero(), 0.0, {2.0}, 7);
  double mean_error = 0.0;
  for (int k = 0; k <= 100; ++k) mean_error += (deCasteljau(reference[0], k / 100.0) - path.at(2.0 * k / 100.0)).norm();
  EXPECT_LT(mean_error / 101.0, 0.02);
}

}  // namespace
}  // namespace quadtrack::planning
