// Step adaptation on the MuJoCo model (docs/design.md, "Step adaptation"): a forward pelvis push
// at mid single support that the ankle cannot absorb is caught by a longer step, and a walk
// whose DCM stays within the deadband is the walk without the adaptation, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

sim::WalkSetup tenSteps(bool adaptation) {
  sim::WalkSetup setup;
  setup.controller.strategy = control::Strategy::online_planning;
  setup.controller.step_adaptation.enabled = adaptation;
  setup.gait.footsteps.steps = 10;
  setup.keep_log = true;
  return setup;
}

// 390 N for 100 ms at mid single support of step 3: the push margin's forward push, above the
// 373 N a walk without adaptation survives (README, "Push margin"; 365 N until the swing height
// raised that margin from 345 N).
sim::WalkSetup pushedForward(bool adaptation) {
  sim::WalkSetup setup = tenSteps(adaptation);
  sim::StepPush push;
  push.step = 3;
  push.phase = 0.5;
  push.duration = 0.1;
  push.force = Eigen::Vector3d(390.0, 0.0, 0.0);
  setup.step_pushes = {push};
  return setup;
}

TEST(StepAdaptationWalk, AForwardPushTheAnkleCannotAbsorbIsCaughtByALongerStep) {
  const sim::WalkResult without = sim::runWalk(pushedForward(false));
  EXPECT_FALSE(without.completed) << "the push no longer tests the adaptation";
  const sim::WalkResult with = sim::runWalk(pushedForward(true));
  EXPECT_TRUE(with.completed);
  double forward = 0.0, sideways = 0.0;  // largest offsets in the pushed step [m]
  for (const sim::TickRow& row : with.rows) {
    sideways = std::max(sideways, std::abs(row.log.landing_offset.y()));
    if (row.log.step == 3) forward = std::max(forward, row.log.landing_offset.x());
  }
  EXPECT_GT(forward, 0.01) << "the pushed step did not land further forward";
  EXPECT_EQ(sideways, 0.0) << "the default adaptation is sagittal";
}

TEST(StepAdaptationWalk, AWalkWithinTheDeadbandIsTheWalkWithoutIt) {
  const sim::WalkResult without = sim::runWalk(tenSteps(false));
  const sim::WalkResult with = sim::runWalk(tenSteps(true));
  ASSERT_TRUE(with.completed);
  ASSERT_EQ(with.rows.size(), without.rows.size());
  for (std::size_t i = 0; i < with.rows.size(); ++i) {
    ASSERT_EQ(with.rows[i].log.landing_offset, Eigen::Vector2d::Zero()) << "tick " << i;
    ASSERT_EQ(with.rows[i].com_truth, without.rows[i].com_truth) << "tick " << i;
  }
}

}  // namespace
