// The push margin on the MuJoCo model (README, "Push margin"; `exorehab bench push` measures
// it by bisection): a 100 ms pelvis push at mid single support of step 3 of a nominal 10-step OP
// walk. Physics (the simulator's fall check) is the reference. The walk must survive (complete
// or stop safely, never fall) a push of 85 % of the margin measured in each direction, so a
// change that loses robustness fails here; and a right push well above both strategies' margins
// must fall, so the test can fail.
#include <gtest/gtest.h>

#include <array>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

/// The nominal OP walk pushed by `force` [N] (world x forward, y left) for 100 ms at mid single
/// support of step 3.
sim::WalkResult pushedWalk(const Eigen::Vector3d& force) {
  sim::WalkSetup setup;
  setup.controller.strategy = control::Strategy::online_planning;
  setup.gait.footsteps.steps = 10;
  setup.keep_log = false;
  sim::StepPush push;
  push.step = 3;
  push.phase = 0.5;
  push.duration = 0.1;
  push.force = force;
  setup.step_pushes = {push};
  return sim::runWalk(setup);
}

/// 85 % of OP's measured margins [N] (README: forward 338, backward 241, left 319, right 178).
/// The bisection's edge is not a guarantee below it (a 320 N left push stops safely in step 8
/// while 300 and 340 N complete), so the test asks for no fall, not for completion.
constexpr double kShare = 0.85;
constexpr std::array<double, 4> kMargin = {338.0, 241.0, 319.0, 178.0};
const std::array<Eigen::Vector3d, 4> kDirection = {
    Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
    -Eigen::Vector3d::UnitY()};

TEST(PushMargin, OpSurvivesPushesBelowItsMeasuredMarginInEveryDirection) {
  for (std::size_t i = 0; i < kMargin.size(); ++i) {
    const sim::WalkResult r = pushedWalk(kShare * kMargin[i] * kDirection[i]);
    EXPECT_EQ(r.fall, sim::FallReason::none)
        << "direction " << i << ": fell at " << r.fall_time << " s";
    EXPECT_TRUE(r.completed || r.stopped_safely) << "direction " << i;
  }
}

TEST(PushMargin, ARightPushAboveBothStrategiesMarginsFalls) {
  constexpr double kAboveMargins = 250.0;  // [N]: OP 175, TR 216 (README)
  const sim::WalkResult r = pushedWalk(-kAboveMargins * Eigen::Vector3d::UnitY());
  EXPECT_NE(r.fall, sim::FallReason::none);
}

}  // namespace
