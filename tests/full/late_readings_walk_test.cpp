// Late readings on the MuJoCo plant (docs/faults.md, "Latency"): with 2-3 ticks of sensor
// latency the stiff joint PD's derivative term, acting on late readings, makes the joints
// chatter. The controller finds the lag on its own clock (the first reading's time plus one
// period a tick) and halves that damping; a lag that lasts stops the walk (hazard
// late_readings). Physics (the simulator's fall check and CoM) is the reference.
#include <gtest/gtest.h>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

/// A 10-step OP walk at the nominal pace with `ticks` of latency on every reading, the late
/// readings' reaction (the clock and the eased damping) on or off, the stop after `stop_after`
/// [s] of late readings (0: walked on), and the swing height (docs/design.md) on or off.
sim::WalkResult lateWalk(int ticks, bool react, double stop_after = 0.0, bool swing_height = true) {
  sim::WalkSetup setup;
  setup.controller.swing_height.enabled = swing_height;
  setup.pace = sim::parsePace("nominal");
  setup.keep_log = false;
  setup.simulator.faults.sensors.latency_ticks = ticks;
  if (!react) setup.controller.max_latency_compensation = 0.0;
  setup.controller.safety.late_readings_time = stop_after;
  return sim::runWalk(setup);
}

TEST(LateReadings, ThreeTicksOfLatencyFellTheWalkUnlessTheDampingIsEased) {
  // Without the swing height, the walk in which the easing was measured: with it, the unaware
  // walk completes too (the fault campaign's latency cases measure both together).
  const sim::WalkResult unaware = lateWalk(3, false, 0.0, false);
  EXPECT_NE(unaware.fall, sim::FallReason::none);
  const sim::WalkResult eased = lateWalk(3, true, 0.0, false);
  EXPECT_TRUE(eased.completed) << "fell: " << sim::toString(eased.fall) << " at "
                               << eased.fall_time;
  const sim::WalkResult defaults = lateWalk(3, true);
  EXPECT_TRUE(defaults.completed) << "defaults, fell: " << sim::toString(defaults.fall) << " at "
                                  << defaults.fall_time;
}

// With the default stop, a latency present from the start is found a late_readings_time after
// the first late reading (the third tick), before the first step: the robot stays standing.
TEST(LateReadings, ALastingLatencyStopsTheWalkBeforeItsFirstStep) {
  const control::SafetyConfig defaults;
  ASSERT_GT(defaults.late_readings_time, 0.0);
  const sim::WalkResult r = lateWalk(3, true, defaults.late_readings_time);
  EXPECT_TRUE(r.stopped_safely) << "fell: " << sim::toString(r.fall) << " at " << r.fall_time;
  EXPECT_EQ(r.stop_reason, control::Hazard::late_readings);
  EXPECT_EQ(r.steps_completed, 0);
  constexpr double kFirstLateTick = 0.003;  // [s]: three ticks behind the controller's clock
  EXPECT_NEAR(r.stop_time, kFirstLateTick + defaults.late_readings_time, 2.5e-3);
}

TEST(LateReadings, OneTickIsNotLateAndChangesNothing) {
  const sim::WalkResult on = lateWalk(1, true);
  const sim::WalkResult off = lateWalk(1, false);
  EXPECT_TRUE(on.completed);
  EXPECT_EQ(on.single_support_durations, off.single_support_durations);
  EXPECT_EQ(on.steps_completed, off.steps_completed);
}

}  // namespace
