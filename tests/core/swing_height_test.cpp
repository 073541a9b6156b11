// The swing height's blocks against their equations written out here: the gap's first-order
// low-pass, and the correction's weight along the path, gain and clamp.
#include <gtest/gtest.h>

#include <cmath>

#include "exorehab/control/step_adaptation.hpp"
#include "exorehab/control/swing_height.hpp"

namespace {

using namespace exorehab::control;

TEST(SwingHeight, TheGapFollowsAFirstOrderLowPass) {
  SwingHeightConfig c;
  c.filter_time = 0.019;
  const double dt = 0.001;  // a = dt / (T + dt) = 0.05
  EXPECT_NEAR(filteredSwingHeightGap(c, dt, 0.0, -0.01), -0.0005, 1e-15);
  // After n ticks of a constant gap g from 0: g (1 - (1 - a)^n).
  double e = 0.0;
  for (int n = 0; n < 40; ++n) e = filteredSwingHeightGap(c, dt, e, -0.01);
  EXPECT_NEAR(e, -0.01 * (1.0 - std::pow(0.95, 40)), 1e-12);
  EXPECT_EQ(filteredSwingHeightGap(c, dt, -0.004, std::nan("")), -0.004) << "a NaN gap is skipped";
  c.filter_time = 0.0;
  EXPECT_EQ(filteredSwingHeightGap(c, dt, 0.0, -0.007), -0.007) << "no filter: the gap itself";
}

TEST(SwingHeightCorrection, RampsInAlongThePathAndIsClamped) {
  SwingHeightConfig c;  // from 0.6 of the path, whole at 0.8, gain 1, at most 2 cm
  EXPECT_EQ(swingHeightCorrection(c, 0.5, -0.01), 0.0) << "before the descent";
  EXPECT_EQ(swingHeightCorrection(c, 0.6, -0.01), 0.0) << "the ramp's start";
  EXPECT_NEAR(swingHeightCorrection(c, 0.7, -0.01), -0.005, 1e-15) << "half the weight";
  EXPECT_NEAR(swingHeightCorrection(c, 0.8, -0.01), -0.01, 1e-15);
  EXPECT_NEAR(swingHeightCorrection(c, 1.0, 0.006), 0.006, 1e-15) << "upward too";
  EXPECT_NEAR(swingHeightCorrection(c, 1.0, -0.05), -0.02, 1e-15) << "clamped at 2 cm";
  EXPECT_NEAR(swingHeightCorrection(c, 1.0, 0.05), 0.02, 1e-15);
  c.gain = 0.5;
  EXPECT_NEAR(swingHeightCorrection(c, 1.0, -0.01), -0.005, 1e-15);
  EXPECT_NEAR(swingHeightCorrection(c, 1.0, -0.05), -0.01, 1e-15) << "gain times the clamp";
  c.ramp_share = 0.0;
  EXPECT_EQ(swingHeightCorrection(c, 0.59, -0.01), 0.0) << "no ramp: a step at the start";
  EXPECT_NEAR(swingHeightCorrection(c, 0.6, -0.01), -0.005, 1e-15);
  EXPECT_EQ(swingHeightCorrection(c, std::nan(""), -0.01), 0.0) << "no path share";
  EXPECT_EQ(swingHeightCorrection(c, 1.0, std::nan("")), 0.0) << "no gap";
  c.enabled = false;
  EXPECT_EQ(swingHeightCorrection(c, 1.0, -0.01), 0.0) << "disabled";
}

TEST(SwingHeightCorrection, MovesAtMostItsRate) {
  SwingHeightConfig c;
  c.max_rate = 0.1;         // [m/s]
  const double dt = 0.001;  // at most 0.1 mm a tick
  EXPECT_NEAR(rateLimitedSwingHeight(c, dt, 0.0, -0.01), -1e-4, 1e-15);
  EXPECT_NEAR(rateLimitedSwingHeight(c, dt, -0.005, 0.0), -0.0049, 1e-15) << "back up as well";
  EXPECT_EQ(rateLimitedSwingHeight(c, dt, -0.005, -0.00505), -0.00505) << "within a tick's move";
  double dz = 0.0;  // 0.3 s toward -2 cm: 3 cm allowed, so it arrives (after 0.2 s)
  for (int n = 0; n < 300; ++n) dz = rateLimitedSwingHeight(c, dt, dz, -0.02);
  EXPECT_NEAR(dz, -0.02, 1e-12);
}

TEST(SwingHeight, TrustsTheEstimateOnlyWithTheSupportSoleTiltedWithinTheLimit) {
  SwingHeightConfig c;
  c.max_support_tilt = 0.12;  // [rad]
  EXPECT_TRUE(supportTiltTrusted(c, 1.0)) << "flat";
  EXPECT_TRUE(supportTiltTrusted(c, std::cos(0.119)));
  EXPECT_FALSE(supportTiltTrusted(c, std::cos(0.121)));
  EXPECT_FALSE(supportTiltTrusted(c, std::cos(0.25))) << "an IMU 14 deg off";
  EXPECT_FALSE(supportTiltTrusted(c, std::nan(""))) << "no attitude";
}

TEST(SwingHeightCorrection, MovesTheSoleStraightDownThroughTheLegsJacobian) {
  // A leg whose Jacobian is known: J dq = (0, 0, dz, 0, 0, 0) solved, then checked by product.
  Matrix6 jacobian;
  jacobian << 0.1, 0.4, 0.0, 0.2, 0.0, 0.1,  //
      0.0, 0.3, 0.5, 0.0, 0.1, 0.0,          //
      0.6, 0.0, 0.1, 0.3, 0.0, 0.2,          //
      1.0, 0.0, 0.0, 0.1, 0.2, 0.0,          //
      0.0, 1.0, 0.0, 0.0, 0.3, 0.1,          //
      0.0, 0.0, 1.0, 0.2, 0.0, 1.0;
  const Vector6 dq = legOffset(jacobian, Eigen::Vector3d(0.0, 0.0, -0.006));
  const Vector6 twist = jacobian * dq;
  EXPECT_NEAR(twist[2], -0.006, 1e-12);
  for (int i : {0, 1, 3, 4, 5}) EXPECT_NEAR(twist[i], 0.0, 1e-12) << "row " << i;
  EXPECT_EQ(legOffset(jacobian, Eigen::Vector2d(0.01, -0.02)),
            legOffset(jacobian, Eigen::Vector3d(0.01, -0.02, 0.0)))
      << "the horizontal offset is the 3-D one with dz = 0";
}

}  // namespace
