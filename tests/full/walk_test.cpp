// Closed-loop walks on the simulated patient-exoskeleton (MuJoCo plant, real contacts).
#include <gtest/gtest.h>

#include <algorithm>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

sim::WalkResult walk(control::Strategy strategy, const std::string& pace) {
  sim::WalkSetup setup;
  setup.controller.strategy = strategy;
  setup.pace = sim::parsePace(pace);
  return sim::runWalk(setup);
}

// What the log says each phase planned. OP's single supports solve every tick (their status is
// their own); the default double support replays the moved nominal transfer and plans nothing,
// so its status is not the last single support's (the log writes "none"). A band of two ranges
// keeps its gap, inside the band's hull.
TEST(Walk, TheLogKeepsEachPhasesOwnPlanAndTheBandsGap) {
  const sim::WalkResult r = walk(control::Strategy::online_planning, "nominal");
  ASSERT_TRUE(r.completed);
  int split_bands = 0;
  for (const sim::TickRow& row : r.rows) {
    const control::TickLog& log = row.log;
    const bool single = log.phase == control::PhaseKind::single_support;
    ASSERT_EQ(log.planned, single) << "t = " << log.time;
    if (log.band_count < 2) {
      EXPECT_EQ(log.band_gap_min, 0.0);
      EXPECT_EQ(log.band_gap_max, 0.0);
      continue;
    }
    ++split_bands;
    EXPECT_LE(log.band_min, log.band_gap_min) << "t = " << log.time;
    EXPECT_LT(log.band_gap_min, log.band_gap_max) << "t = " << log.time;
    EXPECT_LE(log.band_gap_max, log.band_max) << "t = " << log.time;
  }
  EXPECT_GT(split_bands, 0) << "no band of two ranges in the nominal walk (98 ticks when written)";
}

// In double support u_d may use the whole soles, as in single support: the polygon margin keeps
// only the references (u*) off the edges, so that the admittance has that room. The log's
// polygon in double support is the bounding box of both whole soles (straight walk: the soles
// are not turned, so the hull of the soles shrunk by the margin lies inside that box shrunk by
// it). u_d never leaves the box, and the nominal walk's first weight shifts use the room: u_d
// more than 5 mm beyond the shrunk box (217 ticks when written; 0 while double support clamped
// u_d into the shrunk hull).
TEST(Walk, DoubleSupportLetsTheAdmittanceUseTheWholeSoles) {
  const sim::WalkResult r = walk(control::Strategy::online_planning, "nominal");
  ASSERT_TRUE(r.completed);
  const control::SoleMargin margin = control::WalkControllerConfig{}.polygon_margin;
  constexpr double kUsedRoom = 0.005;  // [m] beyond the shrunk box
  constexpr double kRounding = 1e-9;   // [m]
  int beyond_margin = 0;
  for (const sim::TickRow& row : r.rows) {
    const control::TickLog& log = row.log;
    if (log.phase != control::PhaseKind::double_support) continue;
    const planning::SupportPolygon& box = log.polygon;
    const Eigen::Vector2d& u = log.cop_cmd;
    EXPECT_GE(u.x(), box.x_min - kRounding) << "t = " << log.time;
    EXPECT_LE(u.x(), box.x_max + kRounding) << "t = " << log.time;
    EXPECT_GE(u.y(), box.y_min - kRounding) << "t = " << log.time;
    EXPECT_LE(u.y(), box.y_max + kRounding) << "t = " << log.time;
    const bool beyond = u.x() < box.x_min + margin.forward - kUsedRoom ||
                        u.x() > box.x_max - margin.forward + kUsedRoom ||
                        u.y() < box.y_min + margin.lateral - kUsedRoom ||
                        u.y() > box.y_max - margin.lateral + kUsedRoom;
    if (beyond) ++beyond_margin;
  }
  EXPECT_GT(beyond_margin, 0) << "u_d never used the room the margin leaves in double support";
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

int overriddenSingleSupportTicks(const sim::WalkResult& r) {
  int overridden = 0;
  for (const sim::TickRow& row : r.rows) {
    overridden += row.log.phase == control::PhaseKind::single_support &&
                  row.log.planner_status == planning::PlanStatus::overridden;
  }
  return overridden;
}

/// The planner's side of a fast pace: v_t saturated at 3x the mean nominal speed, as these
/// tests were written for (the default 1.4 slows the swing at mid-path, next test).
constexpr double kUncappedPaceMax = 3.0;

sim::WalkResult fastPaceWalk(control::SoleMargin margin, double pace_max = kUncappedPaceMax,
                             bool foot_force_while_walking = true) {
  sim::WalkSetup setup;
  setup.controller.strategy = control::Strategy::online_planning;
  setup.controller.foot_force.enabled = foot_force_while_walking;
  setup.controller.polygon_margin = margin;
  setup.controller.pace_max = pace_max;
  setup.pace = sim::parsePace("square:1.3,400");
  return sim::runWalk(setup);
}

// The default saturation of v_t (pace_max 1.4 x the step's mean nominal speed) lies below the
// 1.3x request at mid-path, where the nominal speed profile peaks at about 1.8x its mean: the
// same walk completes, in steps longer than the uncapped walk's (0.84-0.87 s against 0.78-0.81
// s when measured) and still shorter than the nominal 0.9 s.
TEST(Walk, DefaultPaceSaturationSlowsTheFastestSwings) {
  const control::WalkControllerConfig defaults;
  ASSERT_LT(defaults.pace_max, kUncappedPaceMax);
  const sim::WalkResult capped = fastPaceWalk(defaults.polygon_margin, defaults.pace_max);
  const sim::WalkResult uncapped = fastPaceWalk(defaults.polygon_margin);
  ASSERT_TRUE(capped.completed) << "fell: " << sim::toString(capped.fall) << " at "
                                << capped.fall_time << " s";
  ASSERT_TRUE(uncapped.completed);
  ASSERT_EQ(capped.single_support_durations.size(), uncapped.single_support_durations.size());
  for (std::size_t i = 2; i + 1 < capped.single_support_durations.size(); ++i) {
    EXPECT_GT(capped.single_support_durations[i], uncapped.single_support_durations[i] + 0.02)
        << "step " << i;
    EXPECT_LT(capped.single_support_durations[i], 0.9) << "step " << i;
  }
}

// The patient pushes the leg at 1.3x for the first 0.4 s of every step. With the nominal-profile
// target time the shorter step it asks for is feasible: OP grants it (few overridden ticks,
// where the paper's target time overrode more than 1000) and walks in shorter steps. With the
// default 3 cm margin (the sole's rear 3 cm are not planned on) one step is partly overridden:
// thresholds loosened from "< 500 overridden ticks, every step < 0.85 s" (1 cm margin, pinned
// in the next test) when the default margin went from 1 to 3 cm (README, the margin ablation).
// Pinned with the foot force control off while walking, as when the thresholds were set: with
// it on (the default since) the same walk is overridden in 2059 single-support ticks instead of
// 855, its steps 0.79-0.83 s against 0.79-0.86 s (README, "This release: the foot force control").
TEST(Walk, FastPaceWithOnlinePlanningIsGrantedAndCompletes) {
  const sim::WalkResult r = fastPaceWalk(control::WalkControllerConfig{}.polygon_margin,
                                         kUncappedPaceMax, /*foot_force_while_walking=*/false);
  EXPECT_TRUE(r.completed) << "fell: " << sim::toString(r.fall) << " at " << r.fall_time
                           << " s after " << r.steps_completed << " steps";
  EXPECT_EQ(r.max_reference_cop_outside, 0.0);
  EXPECT_LT(overriddenSingleSupportTicks(r), 1000) << "a feasible faster pace was fought";
  // Shorter steps than the nominal 0.9 s (the nominal-pace walk's last 0.91-0.93 s), most of
  // them by more than 5 %.
  int short_steps = 0;
  for (std::size_t i = 1; i + 1 < r.single_support_durations.size(); ++i) {
    EXPECT_LT(r.single_support_durations[i], 0.9);
    short_steps += r.single_support_durations[i] < 0.85;
  }
  EXPECT_GE(short_steps, static_cast<int>(r.single_support_durations.size()) - 3);
}

// What the polygon margin trades: with 1 cm of it, the same fast pace is granted in every step.
TEST(Walk, FastPaceWithASmallMarginIsGrantedInEveryStep) {
  const sim::WalkResult r = fastPaceWalk({.forward = 0.01, .lateral = 0.01});
  EXPECT_TRUE(r.completed) << "fell: " << sim::toString(r.fall) << " at " << r.fall_time
                           << " s after " << r.steps_completed << " steps";
  EXPECT_LT(overriddenSingleSupportTicks(r), 500) << "a feasible faster pace was fought";
  for (std::size_t i = 1; i + 1 < r.single_support_durations.size(); ++i) {
    EXPECT_LT(r.single_support_durations[i], 0.85);
  }
}

// OP's double support planned once at the phase start (docs/design.md, "Double support"),
// selectable: it finds a plan in most transfers and walks at the nominal pace.
TEST(Walk, PlannedDoubleSupportFindsPlansAndWalks) {
  sim::WalkSetup setup;
  setup.controller.strategy = control::Strategy::online_planning;
  setup.controller.double_support = control::DoubleSupportReference::planned;
  // The planned transfer's CoP corridor is the soles inside the margin: at the default 3 cm it
  // is too narrow for most transfers (1 planned, 9 replayed), so this mode is pinned at the
  // 1 cm it was measured with (README, Known limits).
  setup.controller.polygon_margin = {.forward = 0.01, .lateral = 0.01};
  const sim::WalkResult r = sim::runWalk(setup);
  EXPECT_TRUE(r.completed) << "fell: " << sim::toString(r.fall) << " at " << r.fall_time
                           << " s after " << r.steps_completed << " steps";
  int planned = 0, replayed = 0;
  for (std::size_t i = 1; i < r.rows.size(); ++i) {
    const control::TickLog& now = r.rows[i].log;
    const control::TickLog& before = r.rows[i - 1].log;
    if (now.phase == control::PhaseKind::double_support) {
      EXPECT_TRUE(now.planned) << "a planned transfer's status is its own, t = " << now.time;
    }
    if (now.phase != control::PhaseKind::double_support ||
        before.phase != control::PhaseKind::single_support) {
      continue;  // phase starts only
    }
    const bool ok = now.planner_status == planning::PlanStatus::granted ||
                    now.planner_status == planning::PlanStatus::overridden;
    (ok ? planned : replayed) += 1;
  }
  EXPECT_GT(planned, replayed) << planned << " planned, " << replayed << " replayed transfers";
}

// Both planning starts run; `previous_plan` is the default because it walks and
// `estimated_state` does not (README, "Where OP plans from"): this pins that evidence.
TEST(Walk, PlanningFromTheEstimateIsTheWeakerSetting) {
  sim::WalkSetup setup;
  setup.controller.strategy = control::Strategy::online_planning;
  setup.controller.planning_start = control::PlanningStart::estimated_state;
  setup.pace = sim::parsePace("square:0.6,900");
  const sim::WalkResult estimated = sim::runWalk(setup);
  int solved = 0;
  for (const sim::TickRow& row : estimated.rows) {
    solved += row.log.phase == control::PhaseKind::single_support &&
              (row.log.planner_status == planning::PlanStatus::granted ||
               row.log.planner_status == planning::PlanStatus::overridden);
  }
  EXPECT_GT(solved, 500) << "OP planned from the estimated state";
  setup.controller.planning_start = control::PlanningStart::previous_plan;
  const sim::WalkResult previous = sim::runWalk(setup);
  EXPECT_TRUE(previous.completed);
  EXPECT_LT(estimated.steps_completed, previous.steps_completed)
      << "planning from the estimate walked as far: revisit the default and the README";
}

// A simulated patient drives the swing leg (a saturated PD toward their own point of the path)
// and eq. (2) reads their pace from the leg: holding back at 60 % gives long steps, the
// nominal pace nominal ones; OP walks both.
TEST(Walk, SimulatedPatientSetsThePaceThroughTheVirtualGuide) {
  const sim::WalkResult slow = walk(control::Strategy::online_planning, "patient:0.6");
  EXPECT_TRUE(slow.completed) << "fell: " << sim::toString(slow.fall) << " after "
                              << slow.steps_completed << " steps";
  const sim::WalkResult nominal = walk(control::Strategy::online_planning, "patient:1.0");
  EXPECT_TRUE(nominal.completed) << "fell: " << sim::toString(nominal.fall) << " after "
                                 << nominal.steps_completed << " steps";
  double patient_torque = 0.0;
  for (const sim::TickRow& row : slow.rows) {
    patient_torque = std::max(patient_torque, row.patient_torque);
  }
  EXPECT_GT(patient_torque, 5.0) << "[N m]: the patient did push";
  for (std::size_t i = 1; i + 1 < slow.single_support_durations.size(); ++i) {
    EXPECT_GT(slow.single_support_durations[i], 1.2);
    EXPECT_LT(nominal.single_support_durations[i], 0.95);
    EXPECT_GT(nominal.single_support_durations[i], 0.75);
  }
}

TEST(Walk, BadPaceIsRefusedBeforeAnythingRuns) {
  EXPECT_THROW(sim::parsePace("square:abc"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("square:0.5"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("square:-1,100"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("/nonexistent/pace.csv"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("patient:"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("patient:0.8,abc"), std::invalid_argument);
  EXPECT_THROW(sim::parsePace("patient:0.8,-1"), std::invalid_argument);
  EXPECT_EQ(sim::parsePace("patient:0.6,1.2").step_ratios.size(), 2u);
  EXPECT_EQ(sim::parsePositiveList("0.4,2.5", "--magnitudes"), (std::vector<double>{0.4, 2.5}));
  EXPECT_THROW(sim::parsePositiveList("", "--magnitudes"), std::invalid_argument);
  EXPECT_THROW(sim::parsePositiveList("0.4,0", "--magnitudes"), std::invalid_argument);
  EXPECT_THROW(sim::parsePositiveList("0.4x", "--magnitudes"), std::invalid_argument);
  try {
    (void)sim::parsePositiveList("1,nan", "--durations");
    ADD_FAILURE() << "accepted nan";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--durations: 'nan'"), std::string::npos) << e.what();
  }
}

}  // namespace
