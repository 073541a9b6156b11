// Late readings on the MuJoCo plant (docs/faults.md, "Latency"): with 2-3 ticks of sensor
// latency the stiff joint PD's derivative term, acting on late readings, makes the joints
// chatter. The controller finds the lag on its own clock (the first reading's time plus one
// period a tick) and halves that damping; physics (the simulator's fall check) is the reference.
#include <gtest/gtest.h>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

/// A 10-step OP walk at the nominal pace with `ticks` of latency on every reading, the late
/// readings' reaction on or off.
sim::WalkResult lateWalk(int ticks, bool react) {
  sim::WalkSetup setup;
  setup.pace = sim::parsePace("nominal");
  setup.keep_log = false;
  setup.simulator.faults.sensors.latency_ticks = ticks;
  if (!react) setup.controller.max_latency_compensation = 0.0;
  return sim::runWalk(setup);
}

TEST(LateReadings, ThreeTicksOfLatencyFellTheWalkUnlessTheDampingIsEased) {
  const sim::WalkResult unaware = lateWalk(3, false);
  EXPECT_NE(unaware.fall, sim::FallReason::none);
  const sim::WalkResult eased = lateWalk(3, true);
  EXPECT_TRUE(eased.completed) << "fell: " << sim::toString(eased.fall) << " at "
                               << eased.fall_time;
}

TEST(LateReadings, OneTickIsNotLateAndChangesNothing) {
  const sim::WalkResult on = lateWalk(1, true);
  const sim::WalkResult off = lateWalk(1, false);
  EXPECT_TRUE(on.completed);
  EXPECT_EQ(on.single_support_durations, off.single_support_durations);
  EXPECT_EQ(on.steps_completed, off.steps_completed);
}

}  // namespace
