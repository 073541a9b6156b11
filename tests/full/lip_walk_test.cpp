// The nominal LIP walk is an exact periodic solution of eq. (3) with its CoP in the sole, and
// its query stream is what a 1 kHz controller would issue along the planner's answers.
#include "exorehab/gait/lip_walk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace exorehab::gait {
namespace {

/// Independent reference: RK4 on c'' = w^2 (c - u(t)) with a CoP linear in time.
lip::AxisState integrateLinearCop(lip::AxisState s, double u0, double u1, double duration,
                                  double omega) {
  constexpr int kSteps = 20000;
  const double h = duration / kSteps;
  const auto cop = [&](double t) { return u0 + (u1 - u0) * t / duration; };
  const auto acc = [&](double c, double t) { return omega * omega * (c - cop(t)); };
  double c = s.position;
  double v = s.velocity;
  for (int i = 0; i < kSteps; ++i) {
    const double t = i * h;
    const double k1c = v, k1v = acc(c, t);
    const double k2c = v + 0.5 * h * k1v, k2v = acc(c + 0.5 * h * k1c, t + 0.5 * h);
    const double k3c = v + 0.5 * h * k2v, k3v = acc(c + 0.5 * h * k2c, t + 0.5 * h);
    const double k4c = v + h * k3v, k4v = acc(c + h * k3c, t + h);
    c += h / 6.0 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  return {c, v};
}

TEST(LipWalk, SingleSupportReachesTheGoalUnderTheNominalCop) {
  const LipWalk walk = makeLipWalk();
  ASSERT_EQ(walk.steps.size(), 10u);
  EXPECT_NEAR(walk.omega, std::sqrt(9.81 / 0.85), 1e-12);
  const double T = walk.parameters.single_support;
  for (const LipWalkStep& step : walk.steps) {
    const lip::AxisState ex =
        integrateLinearCop(step.start.x, step.cop_start_x, step.cop_end_x, T, walk.omega);
    const lip::AxisState ey =
        integrateLinearCop(step.start.y, step.cop_y, step.cop_y, T, walk.omega);
    EXPECT_NEAR(ex.position, step.goal.x.position, 1e-9);
    EXPECT_NEAR(ex.velocity, step.goal.x.velocity, 1e-9);
    EXPECT_NEAR(ey.position, step.goal.y.position, 1e-9);
    EXPECT_NEAR(ey.velocity, step.goal.y.velocity, 1e-9);
    const lip::PlanarState end = nominalState(walk, step, T);
    EXPECT_NEAR(end.x.position, step.goal.x.position, 1e-12);
    EXPECT_NEAR(end.y.velocity, step.goal.y.velocity, 1e-12);
  }
}

TEST(LipWalk, DoubleSupportLeadsToTheNextTouchDown) {
  const LipWalk walk = makeLipWalk();
  const auto& p = walk.parameters;
  for (std::size_t k = 0; k + 1 < walk.steps.size(); ++k) {
    const LipWalkStep& a = walk.steps[k];
    const LipWalkStep& b = walk.steps[k + 1];
    // World frame: CoP from the toe of sole a to the heel of sole b.
    const lip::AxisState ex = integrateLinearCop({a.goal.x.position + a.sole_x, a.goal.x.velocity},
                                                 a.sole_x + a.cop_end_x, b.sole_x + b.cop_start_x,
                                                 p.double_support, walk.omega);
    const lip::AxisState ey =
        integrateLinearCop({a.goal.y.position + a.sole_y, a.goal.y.velocity}, a.sole_y + a.cop_y,
                           b.sole_y + b.cop_y, p.double_support, walk.omega);
    EXPECT_NEAR(ex.position, b.start.x.position + b.sole_x, 1e-9) << "step " << k;
    EXPECT_NEAR(ex.velocity, b.start.x.velocity, 1e-9) << "step " << k;
    EXPECT_NEAR(ey.position, b.start.y.position + b.sole_y, 1e-9) << "step " << k;
    EXPECT_NEAR(ey.velocity, b.start.y.velocity, 1e-9) << "step " << k;
  }
}

TEST(LipWalk, AlternatesFeetAndMirrorsTheLateralMotion) {
  const LipWalk walk = makeLipWalk();
  const LipWalkStep& left = walk.steps[0];
  const LipWalkStep& right = walk.steps[1];
  EXPECT_EQ(left.side, SupportSide::left);
  EXPECT_EQ(right.side, SupportSide::right);
  EXPECT_NEAR(right.sole_x - left.sole_x, 0.20, 1e-15);
  EXPECT_NEAR(left.sole_y - right.sole_y, 0.20, 1e-15);
  EXPECT_NEAR(left.start.x.position, right.start.x.position, 1e-12);
  EXPECT_NEAR(left.start.y.position, -right.start.y.position, 1e-12);
  EXPECT_NEAR(left.goal.y.velocity, -right.goal.y.velocity, 1e-12);
  // The body walks forward and, at the end of a left support, heads toward the right foot.
  EXPECT_GT(left.start.x.velocity, 0.0);
  EXPECT_GT(left.goal.x.position, left.start.x.position);
  EXPECT_LT(left.goal.y.velocity, 0.0);
}

TEST(LipWalk, RejectsBadParameters) {
  LipWalkParameters p;
  p.cop_toe_x = 0.4;
  EXPECT_THROW(makeLipWalk(p), std::invalid_argument);
  p = {};
  p.single_support = 0.0;
  EXPECT_THROW(makeLipWalk(p), std::invalid_argument);
  p = {};
  p.com_height = std::nan("");
  EXPECT_THROW(makeLipWalk(p), std::invalid_argument);
  const LipWalk walk = makeLipWalk();
  EXPECT_THROW(makeQueryStream(walk, std::vector<double>{}), std::invalid_argument);
  EXPECT_THROW(makeQueryStream(walk, std::vector<double>{1.0, -0.5}), std::invalid_argument);
}

TEST(QueryStream, AtNominalPaceEveryTickIsGrantedAndStepsLastTheirNominalTime) {
  LipWalkParameters p;
  p.steps = 3;
  const LipWalk walk = makeLipWalk(p);
  const std::vector<double> pace{1.0};
  const QueryStream stream = makeQueryStream(walk, pace);
  ASSERT_EQ(stream.steps.size(), 3u);
  ASSERT_EQ(stream.requests.size(), stream.answers.size());
  for (const QueryStreamStep& s : stream.steps) {
    EXPECT_NEAR(s.query_count, 900, 1) << "step " << s.step;
    EXPECT_EQ(s.granted, s.query_count) << "step " << s.step;
    EXPECT_NEAR(s.planned_duration, 0.9, 1e-12);
    EXPECT_NEAR(s.realised_duration, 0.9, 1e-6);
    const LipWalkStep& step = walk.steps[static_cast<std::size_t>(s.step)];
    const planning::PlanRequest& first = stream.requests[static_cast<std::size_t>(s.first_query)];
    EXPECT_EQ(first.start.x.position, step.start.x.position);
    EXPECT_EQ(first.start.y.velocity, step.start.y.velocity);
    EXPECT_NEAR(first.remaining_path, 1.0, 1e-15);
    EXPECT_NEAR(s.end_state.x.position, step.goal.x.position, 1e-8);
    EXPECT_NEAR(s.end_state.y.velocity, step.goal.y.velocity, 1e-8);
    ASSERT_GT(s.band_at_start.count, 0);
  }
}

TEST(QueryStream, ASlowPaceIsGrantedUntilTheEnd) {
  LipWalkParameters p;
  p.steps = 2;
  const LipWalk walk = makeLipWalk(p);
  const std::vector<double> pace{0.3};
  const QueryStream stream = makeQueryStream(walk, pace);
  for (const QueryStreamStep& s : stream.steps) {
    // From the nominal touch-down the sole allows any longer duration up to the horizon.
    EXPECT_EQ(s.granted, s.query_count) << "step " << s.step;
    EXPECT_NEAR(s.requested_duration, 3.0, 1e-12);
    EXPECT_NEAR(s.realised_duration, 3.0, 1e-6);
    for (int i = 1; i < s.query_count; ++i) {
      const auto& prev = stream.requests[static_cast<std::size_t>(s.first_query + i - 1)];
      const auto& cur = stream.requests[static_cast<std::size_t>(s.first_query + i)];
      EXPECT_GT(cur.target_time, 0.0);
      EXPECT_LT(cur.target_time, prev.target_time);
      EXPECT_LT(cur.remaining_path, prev.remaining_path);
    }
  }
}

TEST(QueryStream, AFastPaceIsOverriddenToTheShortestFeasibleDuration) {
  LipWalkParameters p;
  p.steps = 2;
  const LipWalk walk = makeLipWalk(p);
  const std::vector<double> pace{2.0};
  const QueryStream stream = makeQueryStream(walk, pace);
  for (const QueryStreamStep& s : stream.steps) {
    EXPECT_NEAR(s.requested_duration, 0.45, 1e-12);
    EXPECT_EQ(stream.answers[static_cast<std::size_t>(s.first_query)].status,
              planning::PlanStatus::overridden);
    EXPECT_GT(s.planned_duration, s.requested_duration);
    EXPECT_LT(s.planned_duration, 0.9);
    ASSERT_GT(s.feasible_at_start.count, 0);
    EXPECT_EQ(s.planned_duration, s.feasible_at_start.interval[0].lower);
    // The band's fastest velocity is the path over the shortest duration.
    ASSERT_GT(s.band_at_start.count, 0);
    const auto& fastest =
        s.band_at_start.range[static_cast<std::size_t>(s.band_at_start.count - 1)];
    EXPECT_NEAR(fastest.upper, 1.0 / s.planned_duration, 1e-9);
  }
}

// Following the shortest feasible plan, its remainder stays feasible tick after tick, so a
// patient pushing at twice the nominal pace ends the step when the first plan said, never later.
TEST(QueryStream, AFastPaceFollowsItsShortestPlanToTheEnd) {
  LipWalkParameters p;
  p.steps = 2;
  const LipWalk walk = makeLipWalk(p);
  const std::vector<double> pace{2.0};
  const QueryStream stream = makeQueryStream(walk, pace);
  for (const QueryStreamStep& s : stream.steps) {
    EXPECT_LE(s.realised_duration, s.planned_duration + 1e-6)
        << "step " << s.step << ": the plan's continuation T_opt - k tick was dropped from TT";
    EXPECT_EQ(s.kept, 0) << "step " << s.step;
  }
}

TEST(QueryStream, ReplayOnAFreshPlannerReproducesTheAnswers) {
  LipWalkParameters p;
  p.steps = 4;
  const LipWalk walk = makeLipWalk(p);
  const std::vector<double> paces{1.0, 0.5, 1.7, 0.4};
  const QueryStream stream = makeQueryStream(walk, paces);
  planning::OnlinePlanner planner(planning::PlannerModel{walk.omega, 5.0});
  for (std::size_t i = 0; i < stream.requests.size(); ++i) {
    const planning::PlanResult& r = planner.solve(stream.requests[i]);
    ASSERT_EQ(r.status, stream.answers[i].status) << "query " << i;
    ASSERT_EQ(r.time, stream.answers[i].time) << "query " << i;
  }
}

}  // namespace
}  // namespace exorehab::gait
