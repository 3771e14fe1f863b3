#include <gtest/gtest.h>

#include "common/axis_box.hpp"

namespace quadtrack::common {
namespace {

TEST(AxisBox, ContainsIntersectsAndMeasuresDistance) {
  const AxisBox box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3)};
  EXPECT_TRUE(box.isValid());
  EXPECT_TRUE(box.contains(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(box.contains(Eigen::Vector3d(1.1, 0, 0)));
  EXPECT_TRUE(box.contains(Eigen::Vector3d(1.1, 0, 0), 0.2));
  EXPECT_EQ(box.center(), Eigen::Vector3d(0.5, 1, 1.5));
  EXPECT_DOUBLE_EQ(box.distanceTo(Eigen::Vector3d(0.5, 1, 1)), 0.0);
  EXPECT_DOUBLE_EQ(box.distanceTo(Eigen::Vector3d(4, 6, 3)), 5.0);  // 3-4-5 from the corner (1, 2)

  const AxisBox other{Eigen::Vector3d(0.5, -1, 1), Eigen::Vector3d(2, 1, 2)};
  const AxisBox overlap = box.intersection(other);
  EXPECT_TRUE(overlap.isValid());
  EXPECT_EQ(overlap.min, Eigen::Vector3d(0.5, 0, 1));
  EXPECT_EQ(overlap.max, Eigen::Vector3d(1, 1, 2));
  const AxisBox apart{Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(6, 6, 6)};
  EXPECT_FALSE(box.intersection(apart).isValid());
  EXPECT_TRUE(box.contains(overlap));
  EXPECT_FALSE(overlap.contains(box));
}

}  // namespace
}  // namespace quadtrack::common
