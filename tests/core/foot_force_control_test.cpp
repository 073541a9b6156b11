// Foot force control against its two equations, written out here: one explicit-Euler period of
// dz' = -K_f [(2 s_L - 1) F - (F_L - F_R)] - dz / T_l and of the sole tilts
// theta' = K_c F_i (-e_y, e_x) - theta / T_l, their saturation, their leaks in single support, and
// the holds they move.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "exorehab/control/foot_force_control.hpp"

namespace {

using namespace exorehab::control;
using exorehab::lip::SupportPolygon;

struct Scene {
  FootForceControlConfig config;
  std::array<FramePlacement, 2> soles;
  SupportPolygon sole{-0.05, 0.20, -0.06, 0.06};  // sole frame [m]
  EstimatedState estimate;
  Eigen::Vector2d cop_command{0.10, 0.0};
  double period = 0.001;

  Scene() {
    config.enabled = true;
    soles[0].position = {0.0, 0.1, 0.0};  // left sole, sole frames aligned with the world
    soles[1].position = {0.3, -0.1, 0.0};
    estimate.normal_force = {600.0, 150.0};
    estimate.loaded = {true, true};
    estimate.sole_cop = {Eigen::Vector2d(0.02, 0.1), Eigen::Vector2d(0.27, -0.1)};
  }
  FootForceInput input(bool double_support, double left_share) const {
    return {.double_support = double_support,
            .soles = soles,
            .sole = sole,
            .estimate = estimate,
            .left_share = left_share,
            .cop_command = cop_command,
            .margin = {.forward = 0.01, .lateral = 0.01}};
  }
};

TEST(FootForceControl, OnePeriodFollowsBothEquations) {
  Scene scene;
  scene.config.cop_from_weight_split = false;  // the targets: u_d clamped into each sole
  FootForceState state;
  state.height_difference = 0.004;
  state.tilt[0] = {0.01, -0.02};
  const double left_share = 0.3;
  updateFootForceControl(scene.config, scene.period, scene.input(true, left_share), state);
  const double kf = scene.config.force_difference_admittance, kc = scene.config.cop_admittance;
  const double leak = scene.config.leak_time, dt = scene.period;
  // Wanted difference (2 * 0.3 - 1) * 750 = -300 N, measured 450 N: the left sole must unload.
  const double dz_rate = -kf * (-300.0 - 450.0) - 0.004 / leak;
  EXPECT_NEAR(state.height_difference, 0.004 + dt * dz_rate, 1e-15);
  EXPECT_GT(dz_rate, 0.0) << "a sole asked for less load is raised";
  // Left: u_d (0.10, 0) clamped into the left sole shrunk by 1 cm: (0.10, 0.05); the measured CoP
  // is (0.02, 0.1), so e = (0.08, -0.05): the toes pitch down (+e_x), the sole rolls by -e_y.
  const Eigen::Vector2d left_rate =
      kc * 600.0 * Eigen::Vector2d(0.05, 0.08) - Eigen::Vector2d(0.01, -0.02) / leak;
  EXPECT_NEAR(state.tilt[0].x(), 0.01 + dt * left_rate.x(), 1e-15);
  EXPECT_NEAR(state.tilt[0].y(), -0.02 + dt * left_rate.y(), 1e-15);
  // Right: u_d clamped into the right sole: (0.26, -0.05); measured (0.27, -0.1): e = (-0.01,
  // 0.05).
  const Eigen::Vector2d right_rate = kc * 150.0 * Eigen::Vector2d(-0.05, -0.01);
  EXPECT_NEAR(state.tilt[1].x(), dt * right_rate.x(), 1e-15);
  EXPECT_NEAR(state.tilt[1].y(), dt * right_rate.y(), 1e-15);
}

// With cop_from_weight_split each sole's target is its centre moved by what the weight split
// leaves of u_d. Scene: left centre (0.075, 0.1), right (0.375, -0.1); s_L = 0.5 puts the split
// at (0.225, 0); u_d (0.10, 0) leaves (-0.125, 0), so the targets are (-0.05, 0.1) and (0.25,
// -0.1), then clamped into the soles shrunk by 1 cm: (-0.04, 0.1) and (0.26, -0.1). Neither is
// sent to an edge across the stance, which the nearest-point targets of the test above are.
TEST(FootForceControl, WeightSplitTargetsAreTheCentresMovedByWhatTheSplitLeaves) {
  Scene scene;
  scene.config.cop_from_weight_split = true;
  const FootForceInput input = scene.input(true, 0.5);
  const Eigen::Vector2d left = footForceCopTarget(scene.config, input, Side::left);
  const Eigen::Vector2d right = footForceCopTarget(scene.config, input, Side::right);
  EXPECT_NEAR(left.x(), -0.04, 1e-12);
  EXPECT_NEAR(left.y(), 0.1, 1e-12);
  EXPECT_NEAR(right.x(), 0.26, 1e-12);
  EXPECT_NEAR(right.y(), -0.1, 1e-12);
  // Unclamped, the shares' mean of the targets is u_d: u_d moved into both soles' reach.
  scene.cop_command = {0.24, 0.01};
  const FootForceInput inside = scene.input(true, 0.3);
  const Eigen::Vector2d mean = 0.3 * footForceCopTarget(scene.config, inside, Side::left) +
                               0.7 * footForceCopTarget(scene.config, inside, Side::right);
  EXPECT_NEAR((mean - scene.cop_command).norm(), 0.0, 1e-12);
  // The default is the sole's point nearest u_d: the left sole's inner edge, shrunk.
  scene.config.cop_from_weight_split = false;
  EXPECT_NEAR(footForceCopTarget(scene.config, inside, Side::left).y(), 0.05, 1e-12);
  // The tilt follows the target: the left sole, loaded 600 N with its CoP measured at (0.02,
  // 0.1), now pitches toward its target and does not roll.
  scene.config.cop_from_weight_split = true;
  FootForceState state;
  updateFootForceControl(scene.config, scene.period, inside, state);
  const Eigen::Vector2d target = footForceCopTarget(scene.config, inside, Side::left);
  const Eigen::Vector2d error = target - Eigen::Vector2d(0.02, 0.1);
  EXPECT_NEAR(state.tilt[0].x(), scene.period * scene.config.cop_admittance * 600.0 * -error.y(),
              1e-15);
  EXPECT_NEAR(state.tilt[0].y(), scene.period * scene.config.cop_admittance * 600.0 * error.x(),
              1e-15);
}

TEST(FootForceControl, ALandedSoleCarryingNothingIsPushedDownButNotTilted) {
  Scene scene;
  scene.estimate.normal_force = {0.0, 750.0};
  scene.estimate.loaded = {false, true};
  FootForceState state;
  updateFootForceControl(scene.config, scene.period, scene.input(true, 0.5), state);
  // Wanted 0 N, measured -750 N: dz' = -K_f * 750 < 0, the left sole goes down.
  EXPECT_NEAR(state.height_difference,
              -scene.period * scene.config.force_difference_admittance * 750.0, 1e-15);
  EXPECT_EQ(state.tilt[0], Eigen::Vector2d::Zero());
}

// Without tilt_soles (the IMU's attitude distrusted), the foot damping only leaks its tilts to
// zero, and the force difference control moves the height difference as it would with it.
TEST(FootForceControl, WithoutSoleTiltsOnlyTheHeightDifferenceActs) {
  Scene scene;
  FootForceState tilting, level;
  tilting.tilt[0] = level.tilt[0] = {0.01, -0.02};
  FootForceInput input = scene.input(true, 0.3);
  updateFootForceControl(scene.config, scene.period, input, tilting);
  input.tilt_soles = false;
  updateFootForceControl(scene.config, scene.period, input, level);
  const double decay = 1.0 - scene.period / scene.config.leak_time;
  EXPECT_NEAR(level.tilt[0].x(), 0.01 * decay, 1e-15);
  EXPECT_NEAR(level.tilt[0].y(), -0.02 * decay, 1e-15);
  EXPECT_EQ(level.tilt[1], Eigen::Vector2d::Zero());
  EXPECT_NE(tilting.tilt[1], Eigen::Vector2d::Zero()) << "with them, the loaded right sole tilts";
  // dz' = -K_f [(2 * 0.3 - 1) 750 - 450] from zero, in both.
  const double dz = scene.period * scene.config.force_difference_admittance * 750.0;
  EXPECT_NEAR(level.height_difference, dz, 1e-15);
  EXPECT_EQ(level.height_difference, tilting.height_difference);
}

TEST(FootForceControl, SingleSupportOnlyLeaksAndLimitsHold) {
  Scene scene;
  FootForceState state;
  state.height_difference = 0.01;
  state.tilt[1] = {0.02, 0.0};
  updateFootForceControl(scene.config, scene.period, scene.input(false, 0.5), state);
  const double decay = 1.0 - scene.period / scene.config.leak_time;
  EXPECT_NEAR(state.height_difference, 0.01 * decay, 1e-15);
  EXPECT_NEAR(state.tilt[1].x(), 0.02 * decay, 1e-15);
  // A huge force error for a long time saturates at the configured limits.
  scene.estimate.normal_force = {0.0, 5000.0};
  scene.estimate.loaded = {false, true};
  scene.estimate.sole_cop[1] = {0.5, 0.5};
  for (int i = 0; i < 5000; ++i) {
    updateFootForceControl(scene.config, scene.period, scene.input(true, 0.5), state);
  }
  EXPECT_DOUBLE_EQ(state.height_difference, -scene.config.max_height_difference);
  EXPECT_DOUBLE_EQ(std::abs(state.tilt[1].x()), scene.config.max_tilt);
  EXPECT_DOUBLE_EQ(std::abs(state.tilt[1].y()), scene.config.max_tilt);
}

TEST(FootForceControl, AdjustedSolesMoveByHalfTheDifferenceAndTiltAboutTheirAxes) {
  FramePlacement held;
  held.position = {0.3, 0.1, 0.02};
  held.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  FootForceState state;
  state.height_difference = 0.006;
  state.tilt[0] = {0.0, 0.05};  // pitch only
  const FramePlacement left = adjustedSole(held, Side::left, state);
  const FramePlacement right = adjustedSole(held, Side::right, state);
  EXPECT_NEAR(left.position.z(), 0.023, 1e-15);
  EXPECT_NEAR(right.position.z(), 0.017, 1e-15);
  // Pitching by +0.05 about the sole's y axis lowers its toes: the x axis points 0.05 rad down.
  const Eigen::Vector3d toes = left.rotation.col(0);
  EXPECT_NEAR(std::asin(-toes.z()), 0.05, 1e-12);
  EXPECT_NEAR(right.rotation.col(0).z(), 0.0, 1e-15);
}

}  // namespace
