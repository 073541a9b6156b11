// Experiment E2's cells (docs/design.md, "Purpose"): the infeasibility rule (sigma* would pass
// L_max), the classification by walks without and with help, and bad grids refused before any walk.
#include <gtest/gtest.h>

#include <stdexcept>

#include "exorehab/sim/stability_map.hpp"

namespace {

using namespace exorehab;

TEST(StabilityMap, SquareExceedsThePathWhenThePatientWouldFinishDuringIt) {
  // Nominal single support 0.9 s: at ratio m over D seconds the patient's clock reaches m D.
  EXPECT_FALSE(sim::squareExceedsPath(1.0, 0.9, 0.9));  // exactly at the end: not beyond
  EXPECT_TRUE(sim::squareExceedsPath(1.0, 0.91, 0.9));
  EXPECT_TRUE(sim::squareExceedsPath(1.6, 0.6, 0.9));   // 0.96 s of path in 0.6 s
  EXPECT_FALSE(sim::squareExceedsPath(1.6, 0.5, 0.9));  // 0.8 s
  EXPECT_FALSE(sim::squareExceedsPath(0.4, 2.0, 0.9));  // 0.8 s
}

TEST(StabilityMap, InfeasibleCellRunsNoWalkAndBadInputIsRefused) {
  sim::WalkSetup walk;
  const sim::StabilityCell cell =
      sim::runStabilityCell(walk, control::Strategy::online_planning, 2.0, 0.6, 20.0);
  EXPECT_EQ(cell.outcome, sim::CellOutcome::infeasible);
  EXPECT_EQ(cell.steps_completed, 0);
  EXPECT_THROW(sim::runStabilityCell(walk, control::Strategy::online_planning, 0.0, 0.6, 20.0),
               std::invalid_argument);
  EXPECT_THROW(sim::runStabilityCell(walk, control::Strategy::online_planning, 1.0, -1.0, 20.0),
               std::invalid_argument);
  sim::StabilityMapSetup map;
  map.walk = walk;
  EXPECT_THROW(sim::runStabilityMap(map), std::invalid_argument);  // empty grid
  map.strategies = {control::Strategy::online_planning};
  map.magnitudes = {1.0, -0.5};
  map.durations = {0.6};
  EXPECT_THROW(sim::runStabilityMap(map), std::invalid_argument);
}

// E1's cell of the map: at 40 % over 600 ms TR falls even with the practitioner's 20 N, OP is
// stable alone. (Walks of 10 steps, default patient and noise.)
TEST(StabilityMap, SlowCellFallsWithTimeRescalingAndIsStableWithOnlinePlanning) {
  sim::WalkSetup walk;
  const sim::StabilityCell tr =
      sim::runStabilityCell(walk, control::Strategy::time_rescaling, 0.4, 0.6, 20.0);
  EXPECT_EQ(tr.outcome, sim::CellOutcome::fall) << sim::toString(tr.outcome);
  EXPECT_GT(tr.max_help_force, 0.0) << "the help was tried";
  EXPECT_LT(tr.steps_completed_alone, 10);
  const sim::StabilityCell op =
      sim::runStabilityCell(walk, control::Strategy::online_planning, 0.4, 0.6, 20.0);
  EXPECT_EQ(op.outcome, sim::CellOutcome::stable) << sim::toString(op.outcome);
  EXPECT_EQ(op.steps_completed, 10);
  EXPECT_EQ(op.max_help_force, 0.0);
  EXPECT_GT(op.mean_single_support, 1.0) << "[s]: slower than the nominal 0.9 s";
}

}  // namespace
