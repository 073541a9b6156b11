// The unexpected-ground detector's two functions, against geometry written out here: the lowest
// corner of a turned sole, and the thresholds of a touch-down on higher ground.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "exorehab/control/unexpected_ground.hpp"

namespace {

using namespace exorehab::control;

/// A sole 0.35 m long (0.057 m behind its frame), 0.122 m wide, as the model's.
exorehab::lip::SupportPolygon sole() {
  return {.x_min = -0.057, .x_max = 0.293, .y_min = -0.061, .y_max = 0.061};
}

TEST(UnexpectedGround, AFlatSolesLowestCornerIsItsFrameHeight) {
  FramePlacement flat;
  flat.position = {0.4, 0.1, 0.02};
  flat.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // yaw
  EXPECT_NEAR(lowestCornerHeight(flat, sole()), 0.02, 1e-15);
}

TEST(UnexpectedGround, ATurnedSolesLowestCornerIsTheOneTurnedDown) {
  // R = R_y(p) R_x(r): its last row is (-sin p, cos p sin r, cos p cos r), so a corner (x, y, 0)
  // lies at z = -x sin p + y cos p sin r. With p, r > 0 the toe (x_max) on the right edge (y_min
  // < 0) is lowest; pitched the other way, the heel (x_min < 0) on that edge.
  const double p = 0.1, r = 0.05;
  FramePlacement turned;
  turned.position = {0.3, -0.1, 0.05};
  turned.rotation = (Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  EXPECT_NEAR(lowestCornerHeight(turned, sole()),
              0.05 - 0.293 * std::sin(p) - 0.061 * std::cos(p) * std::sin(r), 1e-15);
  turned.rotation = (Eigen::AngleAxisd(-p, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  EXPECT_NEAR(lowestCornerHeight(turned, sole()),
              0.05 - 0.057 * std::sin(p) - 0.061 * std::cos(p) * std::sin(r), 1e-15);
}

TEST(UnexpectedGround, ATouchDownCountsOnlyLoadedLateEnoughAndClearlyHigher) {
  const UnexpectedGroundConfig c;  // 0.6 of the path, 5 mm
  EXPECT_TRUE(raisedTouchDown(c, 0.88, true, 0.020, 0.0));
  EXPECT_TRUE(raisedTouchDown(c, 0.6, true, 0.0051, 0.0));
  EXPECT_FALSE(raisedTouchDown(c, 0.88, false, 0.020, 0.0)) << "not loaded";
  EXPECT_FALSE(raisedTouchDown(c, 0.59, true, 0.020, 0.0)) << "a stumble early in the swing";
  EXPECT_FALSE(raisedTouchDown(c, 1.0, true, 0.020, 0.0)) << "the path is over: a landing";
  EXPECT_FALSE(raisedTouchDown(c, 0.88, true, 0.0049, 0.0)) << "level within the odometry";
  EXPECT_FALSE(raisedTouchDown(c, 0.88, true, 0.020, 0.016)) << "level with a raised support";
  EXPECT_FALSE(raisedTouchDown(c, 0.88, true, -0.020, 0.0)) << "lower ground";
  EXPECT_FALSE(raisedTouchDown(c, std::nan(""), true, 0.020, 0.0)) << "no path share";
}

}  // namespace
