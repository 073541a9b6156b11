// The safe stop on the MuJoCo plant (docs/safety.md): a practitioner presses stop in the middle
// of a single support; the step ends, the robot comes to rest over both feet and stands, for
// both strategies. Physics is the reference: the simulator's CoM, contacts and sole frames.
#include <gtest/gtest.h>

#include <algorithm>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

/// How far (m) the point p lies outside the box covering both soles' frames (sole half-length
/// and half-width taken generously: the frames are the soles' reference points).
double outsideFeet(const Eigen::Vector2d& p, const std::array<Eigen::Vector3d, 2>& soles) {
  constexpr double kRoom = 0.15;  // the soles' extent around their frames [m]
  const double x_min = std::min(soles[0].x(), soles[1].x()) - kRoom;
  const double x_max = std::max(soles[0].x(), soles[1].x()) + kRoom;
  const double y_min = std::min(soles[0].y(), soles[1].y()) - kRoom;
  const double y_max = std::max(soles[0].y(), soles[1].y()) + kRoom;
  const double dx = std::max({x_min - p.x(), 0.0, p.x() - x_max});
  const double dy = std::max({y_min - p.y(), 0.0, p.y() - y_max});
  return std::hypot(dx, dy);
}

TEST(SafeStop, AStopPressedInTheFourthStepEndsItAndTheRobotStandsOnBothFeet) {
  for (const control::Strategy strategy :
       {control::Strategy::online_planning, control::Strategy::time_rescaling}) {
    sim::WalkSetup setup;
    setup.controller.strategy = strategy;
    setup.pace = sim::parsePace("nominal");
    setup.keep_log = false;
    constexpr int kStoppedStep = 3;        // the fourth single support
    constexpr double kIntoTheStep = 0.45;  // [s] after its take-off: mid single support
    double step_start = -1.0;
    double pressed_at = -1.0;
    sim::TickRow last;
    setup.on_tick = [&](const sim::TickRow& row, sim::WalkInput& input) {
      const bool in_step =
          row.log.phase == control::PhaseKind::single_support && row.log.step == kStoppedStep;
      if (in_step && step_start < 0.0) step_start = row.log.time;
      if (in_step && pressed_at < 0.0 && row.log.time - step_start >= kIntoTheStep) {
        input.stop = true;
        pressed_at = row.log.time;
      }
      last = row;
      return true;
    };
    const sim::WalkResult r = sim::runWalk(setup);
    const char* name = control::toString(strategy);
    ASSERT_GT(pressed_at, 0.0) << name;
    EXPECT_EQ(r.fall, sim::FallReason::none) << name << " fell at " << r.fall_time;
    EXPECT_TRUE(r.stopped_safely) << name;
    EXPECT_FALSE(r.completed) << name;
    EXPECT_EQ(r.steps_completed, kStoppedStep + 1) << name;
    EXPECT_EQ(r.stop_reason, control::Hazard::stop_requested) << name;
    EXPECT_NEAR(r.stop_time, pressed_at, 2.5e-3) << name;
    EXPECT_LT(r.fall_warning_time, 0.0) << name << ": a pressed stop warns of no fall";
    // Standing at the end: both soles on the ground, the CoM over them and still.
    EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]) << name;
    EXPECT_LT(outsideFeet(last.com_truth.head<2>(), last.sole_truth), 1e-9) << name;
    EXPECT_EQ(last.log.status, control::TickStatus::stopped) << name;
  }
}

}  // namespace
