// What a walk reports besides its outcome, checked against its own tick log: the step-timed
// push, the CoP tracking error, the overridden share and the solve-time percentile; and the
// prepared patient shared by walks gives the walk of runWalk(setup) exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

sim::WalkSetup threeSteps(control::Strategy strategy) {
  sim::WalkSetup setup;
  setup.controller.strategy = strategy;
  setup.gait.footsteps.steps = 3;
  setup.keep_log = true;
  return setup;
}

// Take-off of single support `step` in the log [s].
double takeOff(const sim::WalkResult& r, int step) {
  for (const sim::TickRow& row : r.rows) {
    if (row.log.phase == control::PhaseKind::single_support && row.log.step == step) {
      return row.log.time;
    }
  }
  return -1.0;
}

TEST(WalkFigures, StepPushStartsAtItsPhaseOfTheStepAndActsOnThePelvis) {
  sim::WalkSetup setup = threeSteps(control::Strategy::online_planning);
  sim::StepPush push;
  push.step = 1;
  push.phase = 0.4;
  push.duration = 0.1;
  push.force = Eigen::Vector3d(0.0, 60.0, 0.0);
  setup.step_pushes = {push};
  const sim::WalkResult pushed = sim::runWalk(setup);
  const double expected = takeOff(pushed, 1) + push.phase * setup.gait.timing.single_support;
  ASSERT_GT(takeOff(pushed, 1), 0.0);
  EXPECT_NEAR(pushed.push_time, expected, 1.5 * setup.simulator.control_period);
  // The push moves the CoM sideways against the walk without it (the plant's truth).
  const sim::WalkResult quiet = sim::runWalk(threeSteps(control::Strategy::online_planning));
  EXPECT_LT(quiet.push_time, 0.0);
  const auto at = [](const sim::WalkResult& r, double t) {
    for (const sim::TickRow& row : r.rows) {
      if (row.log.time >= t) return row.com_truth;
    }
    return r.rows.back().com_truth;
  };
  // A free body of the plant's mass under the push, then coasting for `coast`, moves by
  // F / M (d^2 / 2 + d coast); the controller resists, so the CoM moves less, but not nothing.
  const double coast = 0.1;  // [s]
  const sim::Simulator plant(setup.plant_model, setup.simulator);
  const double mass = mj_getTotalmass(&plant.mujocoModel());
  const double d = push.duration;
  const double free_body = push.force.y() / mass * (d * d / 2 + d * coast);
  const double t = expected + d + coast;
  const double moved = at(pushed, t).y() - at(quiet, t).y();
  EXPECT_GT(moved, 0.3 * free_body) << "free body " << free_body << " m, mass " << mass;
  EXPECT_LT(moved, 1.2 * free_body) << "free body " << free_body << " m, mass " << mass;
}

TEST(WalkFigures, FiguresAgreeWithTheTickLog) {
  const sim::WalkResult r = sim::runWalk(threeSteps(control::Strategy::online_planning));
  double cop_error = 0.0;
  int single = 0, overridden = 0;
  std::vector<double> solves;
  for (const sim::TickRow& row : r.rows) {
    if (row.log.status == control::TickStatus::ok) {
      cop_error = std::max(cop_error, (row.log.cop - row.log.cop_cmd).norm());
    }
    if (row.log.phase == control::PhaseKind::single_support) {
      ++single;
      overridden += row.log.planner_status == planning::PlanStatus::overridden;
    }
    if (row.log.solve_us > 0.0) solves.push_back(row.log.solve_us);
  }
  EXPECT_EQ(r.max_cop_tracking_error, cop_error);
  ASSERT_GT(single, 0);
  EXPECT_DOUBLE_EQ(r.overridden_share, static_cast<double>(overridden) / single);
  ASSERT_FALSE(solves.empty());
  std::sort(solves.begin(), solves.end());
  EXPECT_EQ(r.solve_p99_us, solves[solves.size() * 99 / 100]);
}

TEST(WalkFigures, PreparedPatientGivesTheSameWalkForEveryStrategy) {
  for (const control::Strategy s :
       {control::Strategy::online_planning, control::Strategy::time_rescaling}) {
    sim::WalkSetup setup = threeSteps(s);
    const auto prepared = sim::prepareWalk(setup);
    const sim::WalkResult shared = sim::runWalk(*prepared, setup);
    const sim::WalkResult own = sim::runWalk(setup);
    ASSERT_EQ(shared.rows.size(), own.rows.size());
    for (std::size_t i = 0; i < own.rows.size(); ++i) {
      ASSERT_EQ(shared.rows[i].log.com, own.rows[i].log.com) << "tick " << i;
      ASSERT_EQ(shared.rows[i].com_truth, own.rows[i].com_truth) << "tick " << i;
    }
    // Another patient does not match the prepared one.
    setup.plant_model.patient.mass += 5.0;
    EXPECT_FALSE(prepared->matches(setup));
    EXPECT_THROW(sim::runWalk(*prepared, setup), std::invalid_argument);
  }
}

}  // namespace
