// Ground the flat gait cannot walk, on the MuJoCo plant (docs/safety.md): a bump under a landing
// (`unexpected_ground`: the swing sole meets it before its path ends; going on to the path's end
// fells the robot, ending the step at that touch-down and stopping leaves it standing on both
// feet, one of them on the bump) and a slope steeper than the walk's limit (`ground_too_steep`:
// found standing before the first step, which is then never taken). Physics is the reference:
// the simulator's contacts, sole frames and CoM.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "exorehab/sim/walk_runner.hpp"
#include "six_step_walk.hpp"

namespace {

using namespace exorehab;
using exorehab::testing::recordLastTick;
using exorehab::testing::sixStepWalk;

/// Height of the bump [m]: the fault campaign's range is 1-2 cm.
constexpr double kBumpHeight = 0.015;

/// A 6-step walk at the nominal pace with the bump under the whole left sole at its first
/// landing (step 1: frame at x 0.4 m, y 0.1 m; the sole reaches 0.057 m behind it, 0.293 m
/// ahead), the detector on or off; `last` gets the walk's last tick.
sim::WalkResult bumpWalk(control::Strategy strategy, bool detector, sim::TickRow& last) {
  sim::WalkSetup setup = sixStepWalk();
  setup.controller.strategy = strategy;
  setup.controller.unexpected_ground.enabled = detector;
  sim::GroundBump& bump = setup.simulator.faults.ground.bump;
  bump = {.height = kBumpHeight, .x = 0.518, .y = 0.1, .length = 0.35, .width = 0.2};
  recordLastTick(setup, last);
  return sim::runWalk(setup);
}

// Without the detector the step goes on to the path's end on the bump: the walk fails (it fell
// until the take-off left the DCM's lead out; since, a sole_rise stop that cannot stand still
// ends it incomplete, its time up).
TEST(UnexpectedGround, ABumpUnderALandingFailsTheWalkWithoutTheDetector) {
  sim::TickRow last;
  const sim::WalkResult r = bumpWalk(control::Strategy::online_planning, false, last);
  EXPECT_FALSE(r.completed);
  EXPECT_FALSE(r.stopped_safely);
  EXPECT_EQ(r.hazards_seen & control::bit(control::Hazard::unexpected_ground), 0u);
}

TEST(UnexpectedGround, ABumpUnderALandingStopsTheWalkOnBothFeet) {
  for (const control::Strategy strategy :
       {control::Strategy::online_planning, control::Strategy::time_rescaling}) {
    const char* name = control::toString(strategy);
    sim::TickRow last;
    const sim::WalkResult r = bumpWalk(strategy, true, last);
    EXPECT_EQ(r.fall, sim::FallReason::none) << name << " fell at " << r.fall_time;
    EXPECT_TRUE(r.stopped_safely) << name;
    EXPECT_EQ(r.stop_reason, control::Hazard::unexpected_ground) << name;
    EXPECT_EQ(r.steps_completed, 2) << name << ": step 1 ends at its touch-down on the bump";
    EXPECT_LT(r.fall_warning_time, 0.0) << name;
    EXPECT_EQ(last.log.status, control::TickStatus::stopped) << name;
    // Standing: both soles in contact, the left one on top of the bump, the CoM over the feet.
    EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]) << name;
    EXPECT_NEAR(last.sole_truth[0].z(), kBumpHeight, 0.005) << name;
    EXPECT_NEAR(last.sole_truth[1].z(), 0.0, 0.005) << name;
    const Eigen::Vector2d com = last.com_truth.head<2>();
    const double x_min = std::min(last.sole_truth[0].x(), last.sole_truth[1].x());
    const double x_max = std::max(last.sole_truth[0].x(), last.sole_truth[1].x());
    EXPECT_GT(com.x(), x_min) << name;
    EXPECT_LT(com.x(), x_max + 0.293) << name;
    EXPECT_GT(com.y(), last.sole_truth[1].y()) << name;
    EXPECT_LT(com.y(), last.sole_truth[0].y()) << name;
  }
}

/// The same walk with a bump whose edge lies under the left sole's inner front part only (the
/// fault campaign's cases 699, 854 and 1577): its top starts 0.21 m ahead of the heel, and its
/// side edge at `edge_y` [m], within the sole's inner edge (y 0.039 m at this landing). The stop
/// rests on the right sole or, without `rest_on_flat_sole`, between both.
sim::WalkResult partialBumpWalk(double edge_y, bool rest_on_flat_sole, sim::TickRow& last) {
  sim::WalkSetup setup = sixStepWalk();
  setup.controller.unexpected_ground.rest_on_flat_sole = rest_on_flat_sole;
  constexpr double kLength = 0.35, kWidth = 0.2;  // [m]
  constexpr double kStartAhead = 0.553;           // 0.21 m ahead of the heel (x 0.343 m) [m]
  setup.simulator.faults.ground.bump = {.height = 0.018,
                                        .x = kStartAhead + 0.5 * kLength,
                                        .y = edge_y - 0.5 * kWidth,
                                        .length = kLength,
                                        .width = kWidth};
  recordLastTick(setup, last);
  return sim::runWalk(setup);
}

// Standing with the landed sole across the bump's edge, its real support is only what of it is
// on the bump, and a rest over both feet commands the CoP where the sole has none: the robot
// tips slowly over that edge until the walk's time is up (incomplete). Resting on the flat sole
// stands still on it.
TEST(UnexpectedGround, ABumpUnderPartOfALandingStopsOnTheFlatSole) {
  for (const double edge_y : {0.045, 0.1}) {
    sim::TickRow last;
    const sim::WalkResult r = partialBumpWalk(edge_y, true, last);
    EXPECT_EQ(r.fall, sim::FallReason::none) << edge_y << ": fell at " << r.fall_time;
    EXPECT_TRUE(r.stopped_safely) << edge_y;
    EXPECT_EQ(r.stop_reason, control::Hazard::unexpected_ground) << edge_y;
    EXPECT_LT(r.fall_warning_time, 0.0) << edge_y;
    EXPECT_EQ(last.log.status, control::TickStatus::stopped) << edge_y;
    // The CoM over the right sole's rectangle (frame 0.057 m ahead of its heel, 0.061 m across).
    const Eigen::Vector3d& right = last.sole_truth[1];
    const Eigen::Vector2d com = last.com_truth.head<2>();
    EXPECT_GT(com.x(), right.x() - 0.057) << edge_y;
    EXPECT_LT(com.x(), right.x() + 0.293) << edge_y;
    EXPECT_LT(std::abs(com.y() - right.y()), 0.061) << edge_y;
    EXPECT_TRUE(last.contact_truth[1]) << edge_y;
    sim::TickRow between;
    const sim::WalkResult over_both = partialBumpWalk(edge_y, false, between);
    EXPECT_FALSE(over_both.stopped_safely) << edge_y << ": the rest over both feet tips";
  }
}

/// A 6-step OP walk at the nominal pace on a floor pitched `pitch_deg` (> 0 uphill), with the
/// default ground-tilt limits or none; `last` gets the walk's last tick.
sim::WalkResult slopeWalk(double pitch_deg, bool tilt_limits, sim::TickRow& last) {
  sim::WalkSetup setup = sixStepWalk();
  if (!tilt_limits) {
    constexpr double kNoLimit = 1.5;  // [rad]
    setup.controller.safety.max_ground_tilt = kNoLimit;
    setup.controller.safety.max_uphill_tilt = kNoLimit;
  }
  setup.simulator.faults.ground.slope_pitch_deg = pitch_deg;
  recordLastTick(setup, last);
  return sim::runWalk(setup);
}

TEST(GroundTooSteep, AThreeDegreeUphillFellsTheWalkUnlessItIsFoundAtTheStart) {
  const control::SafetyConfig defaults;
  sim::TickRow last;
  const sim::WalkResult walked = slopeWalk(3.0, false, last);
  EXPECT_NE(walked.fall, sim::FallReason::none);
  const sim::WalkResult stopped = slopeWalk(3.0, true, last);
  EXPECT_EQ(stopped.fall, sim::FallReason::none) << "fell at " << stopped.fall_time;
  EXPECT_TRUE(stopped.stopped_safely);
  EXPECT_EQ(stopped.stop_reason, control::Hazard::ground_too_steep);
  EXPECT_EQ(stopped.steps_completed, 0);
  EXPECT_NEAR(stopped.stop_time, defaults.ground_tilt_time, 0.01);
  EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]);
  EXPECT_EQ(last.log.status, control::TickStatus::stopped);
}

// Between the uphill limit (1.35 deg) and the whole tilt's (1.5 deg): uphill is refused at the
// start, the same slope downhill is walked (the sole has its room ahead of its frame).
TEST(GroundTooSteep, UphillPastItsLimitIsRefusedAndTheSameDownhillWalked) {
  sim::TickRow last;
  const sim::WalkResult up = slopeWalk(1.45, true, last);
  EXPECT_TRUE(up.stopped_safely);
  EXPECT_EQ(up.stop_reason, control::Hazard::ground_too_steep);
  EXPECT_EQ(up.steps_completed, 0);
  const sim::WalkResult down = slopeWalk(-1.45, true, last);
  EXPECT_TRUE(down.completed);
  EXPECT_EQ(down.hazards_seen & control::bit(control::Hazard::ground_too_steep), 0u);
}

TEST(GroundTooSteep, AOneDegreeSlopeIsWalked) {
  for (const double pitch : {1.0, -1.0}) {
    sim::TickRow last;
    const sim::WalkResult r = slopeWalk(pitch, true, last);
    EXPECT_TRUE(r.completed) << pitch << " deg";
    EXPECT_EQ(r.hazards_seen & control::bit(control::Hazard::ground_too_steep), 0u) << pitch;
  }
}

}  // namespace
