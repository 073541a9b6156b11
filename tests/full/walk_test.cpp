// Closed-loop walks on the simulated patient-exoskeleton (MuJoCo plant, real contacts).
#include <gtest/gtest.h>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

sim::WalkResult walk(control::Strategy strategy, const std::string& pace) {
  sim::WalkSetup setup;
  setup.controller.strategy = strategy;
  setup.pace = sim::parsePace(pace);
  return sim::runWalk(setup);
}

// Nominal-pace 10-step walks with OP and with TR complete without a fall and without the
// practitioner's help, and end standing still.
TEST(Walk, NominalPaceTenStepsWithOnlinePlanning) {
  const sim::WalkResult r = walk(control::Strategy::online_planning, "nominal");
  EXPECT_TRUE(r.completed) << "fell: " << sim::toString(r.fall) << " at " << r.fall_time
                           << " s after " << r.steps_completed << " steps";
  EXPECT_EQ(r.steps_completed, 10);
  EXPECT_EQ(r.max_help_force, 0.0);
  EXPECT_EQ(r.max_reference_cop_outside, 0.0) << "OP keeps u* inside the sole";
  for (const double e : r.end_of_step_com_errors) EXPECT_LT(e, 0.05);
}

TEST(Walk, NominalPaceTenStepsWithTimeRescaling) {
  const sim::WalkResult r = walk(control::Strategy::time_rescaling, "nominal");
  EXPECT_TRUE(r.completed) << "fell: " << sim::toString(r.fall) << " at " << r.fall_time
                           << " s after " << r.steps_completed << " steps";
  EXPECT_EQ(r.steps_completed, 10);
  EXPECT_EQ(r.max_help_force, 0.0);
}

// E1 in miniature: the patient holds the leg back at 60 % of the nominal pace for the first
// 0.9 s of every step. OP re-plans the balance and walks; its CoP reference never leaves the
// sole. (TR at this pace is reported by the experiments, not asserted here.)
TEST(Walk, SlowPaceWithOnlinePlanningCompletes) {
  const sim::WalkResult r = walk(control::Strategy::online_planning, "square:0.6,900");
  EXPECT_TRUE(r.completed) << "fell: " << sim::toString(r.fall) << " at " << r.fall_time
                           << " s after " << r.steps_completed << " steps";
  EXPECT_EQ(r.max_reference_cop_outside, 0.0);
  // Slower steps: single supports longer than the nominal 0.9 s.
  for (std::size_t i = 1; i + 1 < r.single_support_durations.size(); ++i) {
    EXPECT_GT(r.single_support_durations[i], 1.1);
  }
}

TEST(Walk, BadPaceIsRefusedBeforeAnythingRuns) {
  EXPECT_THROW(sim::parsePace("square:abc"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("square:0.5"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("square:-1,100"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("/nonexistent/pace.csv"), std::invalid_argument);
}

}  // namespace
