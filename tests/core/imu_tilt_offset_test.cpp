// learnImuTiltOffset against its equation: R_offset <- C^f R_offset, with C the rotation that
// levels the sole and f the first-order fraction, capped by the turn-rate limit.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "exorehab/control/state_estimator.hpp"

namespace exorehab::control {
namespace {

constexpr double kDt = 1e-3;  // [s]

// A sole tilted by theta about x (as the estimate sees it): one update turns the offset by
// a theta, a = dt / (T + dt), about -x (levelling the sole), and nothing about z.
TEST(ImuTiltOffset, TurnsByTheFirstOrderFractionTowardLevel) {
  const double theta = 0.01, time_constant = 0.3;
  const Eigen::Matrix3d sole =
      Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Quaterniond offset = Eigen::Quaterniond::Identity();
  learnImuTiltOffset(sole, kDt, time_constant, 1.0, offset);
  const Eigen::AngleAxisd turned(offset);
  EXPECT_NEAR(turned.angle(), kDt / (time_constant + kDt) * theta, 1e-12);
  EXPECT_NEAR(turned.axis().x(), -1.0, 1e-9);
  EXPECT_NEAR(turned.axis().z(), 0.0, 1e-9);
}

// A large tilt: the turn is capped at max_rate dt.
TEST(ImuTiltOffset, TurnsAtMostAtItsRateLimit) {
  const Eigen::Matrix3d sole = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Quaterniond offset = Eigen::Quaterniond::Identity();
  learnImuTiltOffset(sole, kDt, 0.3, 0.2, offset);
  EXPECT_NEAR(Eigen::AngleAxisd(offset).angle(), 0.2 * kDt, 1e-12);
}

// Repeated on a sole whose tilt is the offset's remaining error (what the estimator sees when
// the IMU is off by a fixed rotation B): the corrected attitude converges, R_offset B -> I, as
// exp(-t / T) while below the rate limit.
TEST(ImuTiltOffset, ConvergesOnAFixedBiasWithItsTimeConstant) {
  const Eigen::Quaterniond bias(Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 1, 0).normalized()));
  Eigen::Quaterniond offset = Eigen::Quaterniond::Identity();
  const double time_constant = 0.3;
  const int ticks = 300;  // one time constant
  for (int k = 0; k < ticks; ++k) {
    learnImuTiltOffset((offset * bias).toRotationMatrix(), kDt, time_constant, 1.0, offset);
  }
  const double left = Eigen::AngleAxisd(offset * bias).angle();
  EXPECT_NEAR(left, 0.02 * std::pow(time_constant / (time_constant + kDt), ticks), 1e-6);
  EXPECT_NEAR(left, 0.02 * std::exp(-1.0), 1e-4);
}

// A level sole leaves the offset as it is.
TEST(ImuTiltOffset, LevelSoleLeavesTheOffset) {
  const Eigen::Quaterniond start(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  Eigen::Quaterniond offset = start;
  learnImuTiltOffset(Eigen::Matrix3d::Identity(), kDt, 0.3, 0.2, offset);
  EXPECT_NEAR(offset.angularDistance(start), 0.0, 1e-15);
}

}  // namespace
}  // namespace exorehab::control
