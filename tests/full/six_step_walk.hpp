// The short MuJoCo walk the safety tests start from, and a recorder of its last tick.
#pragma once

#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::testing {

/// A 6-step OP walk at the nominal pace, without its tick log: the plant's faults and the
/// controller's settings are the caller's to add.
inline sim::WalkSetup sixStepWalk() {
  sim::WalkSetup setup;
  setup.gait.footsteps.steps = 6;
  setup.pace = sim::parsePace("nominal");
  setup.keep_log = false;
  return setup;
}

/// Makes `setup`'s walk copy each tick's row into `last` (the walk's last tick once it ends).
inline void recordLastTick(sim::WalkSetup& setup, sim::TickRow& last) {
  setup.on_tick = [&last](const sim::TickRow& row, sim::WalkInput&) {
    last = row;
    return true;
  };
}

}  // namespace exorehab::testing
