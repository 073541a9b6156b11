// Step adaptation's equations, written out here: the landing offset k e (1 - d / |e|) beyond the
// deadband and its per-side box, the rate limit, the smoothstep weight, and the swing leg's joint
// offset that moves the sole by (dp, 0) without turning it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "exorehab/control/step_adaptation.hpp"

namespace {

using namespace exorehab::control;

StepAdaptationConfig wideLimits() {
  StepAdaptationConfig c;
  c.gain = 1.5;
  c.deadband = 0.03;
  c.max_forward = 0.10;
  c.max_backward = 0.06;
  c.max_outward = 0.08;
  c.max_inward = 0.02;
  return c;
}

TEST(StepAdaptation, ErrorsInsideTheDeadbandAndNaNsMoveNothing) {
  const StepAdaptationConfig c = wideLimits();
  EXPECT_EQ(landingOffset(c, {0.02, -0.02}, Side::left), Eigen::Vector2d::Zero());  // |e| 2.8 cm
  EXPECT_EQ(landingOffset(c, {0.0, 0.03}, Side::right), Eigen::Vector2d::Zero());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(landingOffset(c, {nan, 0.1}, Side::left), Eigen::Vector2d::Zero());
}

TEST(StepAdaptation, TheOffsetIsTheErrorBeyondTheDeadbandTimesTheGain) {
  const StepAdaptationConfig c = wideLimits();
  const Eigen::Vector2d e(0.04, 0.03);  // |e| = 5 cm: 2 cm beyond the deadband, along e
  const Eigen::Vector2d expected = 1.5 * 0.02 * Eigen::Vector2d(0.8, 0.6);
  // A left swing sole: +y is outward (allowed to 8 cm).
  EXPECT_NEAR((landingOffset(c, e, Side::left) - expected).norm(), 0.0, 1e-15);
  // A right swing sole: +y is inward, cut at 2 cm... here 1.8 cm, within it.
  EXPECT_NEAR((landingOffset(c, e, Side::right) - expected).norm(), 0.0, 1e-15);
}

TEST(StepAdaptation, EachDirectionHasItsOwnLimitAndSidewaysDependsOnTheSwingSide) {
  const StepAdaptationConfig c = wideLimits();
  EXPECT_DOUBLE_EQ(landingOffset(c, {1.0, 0.0}, Side::left).x(), 0.10);
  EXPECT_DOUBLE_EQ(landingOffset(c, {-1.0, 0.0}, Side::left).x(), -0.06);
  EXPECT_DOUBLE_EQ(landingOffset(c, {0.0, 1.0}, Side::left).y(), 0.08);     // outward
  EXPECT_DOUBLE_EQ(landingOffset(c, {0.0, -1.0}, Side::left).y(), -0.02);   // inward
  EXPECT_DOUBLE_EQ(landingOffset(c, {0.0, -1.0}, Side::right).y(), -0.08);  // outward
  EXPECT_DOUBLE_EQ(landingOffset(c, {0.0, 1.0}, Side::right).y(), 0.02);    // inward
  StepAdaptationConfig sagittal = c;
  sagittal.max_outward = sagittal.max_inward = 0.0;
  EXPECT_EQ(landingOffset(sagittal, {0.0, 0.5}, Side::left).y(), 0.0);
  EXPECT_EQ(landingOffset(sagittal, {0.0, -0.5}, Side::right).y(), 0.0);
}

TEST(StepAdaptation, TheRateLimitMovesAtMostMaxRateTimesDtTowardTheTarget) {
  const Eigen::Vector2d from(0.01, 0.0), to(0.01 + 0.03, 0.04);  // 5 cm away
  const Eigen::Vector2d moved = rateLimitedOffset(from, to, 0.5, 0.001);
  EXPECT_NEAR((moved - from).norm(), 0.0005, 1e-15);
  EXPECT_NEAR((moved - from).normalized().dot((to - from).normalized()), 1.0, 1e-12);
  EXPECT_EQ(rateLimitedOffset(from, from + Eigen::Vector2d(0.0003, 0.0), 0.5, 0.001),
            from + Eigen::Vector2d(0.0003, 0.0));  // within reach: the target itself
}

TEST(StepAdaptation, TheWeightRisesSmoothlyFromZeroToOne) {
  EXPECT_EQ(adaptationWeight(0.0), 0.0);
  EXPECT_EQ(adaptationWeight(1.0), 1.0);
  EXPECT_DOUBLE_EQ(adaptationWeight(0.5), 0.5);
  EXPECT_EQ(adaptationWeight(-0.2), 0.0);
  EXPECT_EQ(adaptationWeight(1.3), 1.0);
  const double h = 1e-6;  // zero slope at both ends, rising in between
  EXPECT_NEAR((adaptationWeight(h) - adaptationWeight(0.0)) / h, 0.0, 1e-5);
  EXPECT_NEAR((adaptationWeight(1.0) - adaptationWeight(1.0 - h)) / h, 0.0, 1e-5);
  for (double s = 0.0; s < 1.0; s += 0.01)
    EXPECT_LT(adaptationWeight(s), adaptationWeight(s + 0.01));
}

TEST(StepAdaptation, TheLegOffsetMovesTheSoleByTheOffsetWithoutTurningIt) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> entry(-1.0, 1.0);
  Matrix6 jacobian;
  for (int i = 0; i < 36; ++i) jacobian(i / 6, i % 6) = entry(random);
  jacobian += 2.0 * Matrix6::Identity();  // well conditioned
  const Eigen::Vector2d offset(0.05, -0.02);
  const Vector6 twist = jacobian * legOffset(jacobian, offset);
  EXPECT_NEAR(twist[0], 0.05, 1e-12);
  EXPECT_NEAR(twist[1], -0.02, 1e-12);
  for (int i = 2; i < 6; ++i) EXPECT_NEAR(twist[i], 0.0, 1e-12) << "row " << i;
}

TEST(StepAdaptation, ASingularLegIsNotMoved) {
  Matrix6 jacobian = Matrix6::Identity();
  jacobian.col(3) = jacobian.col(2);  // two joints with the same effect: rank 5
  EXPECT_EQ(legOffset(jacobian, Eigen::Vector2d(0.05, 0.0)), Vector6::Zero());
  EXPECT_EQ(legOffset(Matrix6::Zero(), Eigen::Vector2d(0.05, 0.0)), Vector6::Zero());
}

}  // namespace
