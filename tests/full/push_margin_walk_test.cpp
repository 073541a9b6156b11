// The push margin on the MuJoCo model (README, "Push margin"; `exorehab bench push` measures
// it by bisection): a 100 ms pelvis push at mid single support of step 3 of a nominal 10-step OP
// walk. Physics (the simulator's fall check) is the reference. The walk must survive (complete
// or stop safely, never fall) a push of 85 % of the margin measured in each direction, so a
// change that loses robustness fails here; and a right push well above both strategies' margins
// must not be survived, so the test can fail. The swing height (docs/design.md, "Swing height") is
// what lets a right push's next sole land on time.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

/// The nominal OP walk pushed by `force` [N] (world x forward, y left) for 100 ms at mid single
/// support of step 3.
sim::WalkResult pushedWalk(const Eigen::Vector3d& force, bool swing_height = true,
                           bool keep_log = false) {
  sim::WalkSetup setup;
  setup.controller.strategy = control::Strategy::online_planning;
  setup.controller.swing_height.enabled = swing_height;
  setup.gait.footsteps.steps = 10;
  setup.keep_log = keep_log;
  sim::StepPush push;
  push.step = 3;
  push.phase = 0.5;
  push.duration = 0.1;
  push.force = force;
  setup.step_pushes = {push};
  return sim::runWalk(setup);
}

/// 85 % of OP's measured margins [N] (README: forward 356, backward 378, left 372, right 300).
/// The bisection's edge is not a guarantee below it (a 320 N left push stops safely in step 8
/// while 300 and 340 N complete), so the test asks for no fall, not for completion.
constexpr double kShare = 0.85;
constexpr std::array<double, 4> kMargin = {356.0, 378.0, 372.0, 300.0};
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

TEST(PushMargin, ARightPushWellAboveBothStrategiesMarginsIsNotSurvived) {
  // [N]: OP 300, TR 300 (README). Above the margins the outcome is not always a fall (310 N
  // ends incomplete, standing, when the time is up; 330, 350 and 400 N fall), so the test asks
  // that the walk neither completes nor stops safely.
  constexpr double kAboveMargins = 350.0;
  const sim::WalkResult r = pushedWalk(-kAboveMargins * Eigen::Vector3d::UnitY());
  EXPECT_FALSE(r.completed || r.stopped_safely);
}

/// How long after the pushed step's single support ended (step 3, the left sole swinging) that
/// sole first carried touch_down_force (60 N) in the simulator's own contact [s]; -1: never.
double pushedStepLandingDelay(const sim::WalkResult& walk) {
  double end = -1.0;
  for (std::size_t i = 1; i < walk.rows.size(); ++i) {
    const control::TickLog& previous = walk.rows[i - 1].log;
    const control::TickLog& row = walk.rows[i].log;
    if (end < 0.0 && previous.step == 3 && row.phase == control::PhaseKind::double_support) {
      end = row.time;
    }
    if (end >= 0.0 && walk.rows[i].contact_truth[0] && row.sole_force[0] > 60.0) {
      return row.time - end;
    }
  }
  return -1.0;
}

TEST(PushMargin, ARightPushsNextSoleLandsOnTimeWithTheSwingHeight) {
  // 280 N to the right, above OP's margin without the swing height (272 N on this release,
  // README; 300 N with it): the push rolls the body over the right sole's outer edge, so the
  // left sole ends its path up in the world while it is on the ground in the target model.
  const Eigen::Vector3d push = -280.0 * Eigen::Vector3d::UnitY();
  const sim::WalkResult without = pushedWalk(push, false, true);
  const sim::WalkResult with = pushedWalk(push, true, true);
  const double late = pushedStepLandingDelay(without), on_time = pushedStepLandingDelay(with);
  // Measured: 0.161 s without (the DCM then runs to the left sole's outer edge and the walk
  // falls), 0.093 s with, within the 0.1 s the transfer's clock waits for it (landing_wait).
  EXPECT_GT(late, 0.13) << "without the swing height the sole no longer lands late";
  EXPECT_GE(on_time, 0.0);
  EXPECT_LT(on_time, 0.1);
  EXPECT_NE(without.fall, sim::FallReason::none);
  EXPECT_TRUE(with.completed) << "fell at " << with.fall_time << " s";
}

}  // namespace
