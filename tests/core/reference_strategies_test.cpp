// Each reference strategy on its own, on the closed-form walk of synthetic_walk.hpp: time
// rescaling at the nominal pace replays the nominal reference; online planning grants a
// feasible request and holds the measured state without a plan; the moved nominal transfer
// replays the nominal one with the feet where planned and blends the landing errors otherwise;
// the planned transfer plans from the estimate to the next step's start inside the soles' hull.
// And the contact-wrench split of the feedforward carries the base wrench exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "exorehab/control/online_planning.hpp"
#include "exorehab/control/time_rescaling.hpp"
#include "exorehab/control/transfer_references.hpp"
#include "exorehab/control/walk_controller.hpp"
#include "synthetic_walk.hpp"

namespace {

using namespace exorehab::control;
using exorehab::testing::makeSyntheticWalk;
using exorehab::testing::syntheticFeet;
using exorehab::testing::SyntheticWalk;
namespace planning = exorehab::planning;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Everything a strategy reads, set up for one phase of the synthetic walk.
struct Scene {
  WalkReference walk = makeSyntheticWalk();
  WalkControllerConfig config;
  int phase_index = 1;
  EstimatedState estimate;
  std::array<FramePlacement, 2> soles{};
  SupportHull hull;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double previous_step_pace = 1.0;

  /// Estimate at the nominal state of time t, the soles where the nominal walk has them.
  void nominalAt(double t) {
    estimate.com << SyntheticWalk::com(t), SyntheticWalk::kComHeight;
    estimate.com_velocity << SyntheticWalk::comVelocity(t), 0.0;
    const std::array<Eigen::Vector3d, 2> feet = syntheticFeet(2, t);
    std::array<Eigen::Vector2d, 8> corners;
    for (int s = 0; s < 2; ++s) {
      soles[s].position = feet[s];
      const planning::SupportPolygon u =
          placedSole(walk.sole_polygon, feet[s], config.polygon_margin);
      corners[4 * s] = {u.x_min, u.y_min};
      corners[4 * s + 1] = {u.x_max, u.y_min};
      corners[4 * s + 2] = {u.x_max, u.y_max};
      corners[4 * s + 3] = {u.x_min, u.y_max};
    }
    hull = convexHull(corners.data(), 8);
  }
  /// The reference a single support starts from: the transfer's last sample, which OP's first
  /// plan starts from (planning_start: previous), here the estimate's state.
  LipReference startReference() const {
    LipReference lip;
    lip.com = estimate.com.head<2>();
    lip.com_velocity = estimate.com_velocity.head<2>();
    lip.dcm = lip.com + lip.com_velocity / walk.omega;
    lip.cop = lip.dcm;
    return lip;
  }
  const ReferencePhase& phase() const { return walk.phases[phase_index]; }
  ReferenceInput input(double elapsed, double v_t, double patient_time,
                       double pace_ratio = 1.0) const {
    const ReferencePhase& p = phase();
    return {.phase = p,
            .finished = false,
            .elapsed = elapsed,
            .nominal_time = std::min(p.start + elapsed, p.end),
            .estimate = estimate,
            .soles = soles,
            .feet_hull = hull,
            .support_origin = origin,
            .target_velocity = v_t,
            .pace_ratio = pace_ratio,
            .patient_time = patient_time,
            .previous_step_pace = previous_step_pace};
  }
};

// TR at ratio 1: the patient's clock is the nominal one, so c*, c*', u* are the nominal CoM, its
// velocity and CoP at the nominal time (tau' = 1 and tau'' = 0 to rounding), and sigma* = s(tau).
TEST(TimeRescaling, AtTheNominalPaceReplaysTheNominalReference) {
  Scene scene;
  scene.config.strategy = Strategy::time_rescaling;
  const ReferenceStep& step = scene.walk.steps[0];
  scene.origin = step.support_sole;  // landed where planned
  TimeRescalingReference reference(scene.config, scene.walk);
  ASSERT_TRUE(reference.followsPatientClock());
  ReferenceState state;
  reference.startPhase(scene.input(0.0, 0.0, kNaN), state);
  const double dt = scene.config.period;
  double clock = 0.0;
  for (int i = 0; i < 480; ++i) {
    const double tau = clock;  // the clock the reference replays at this tick
    clock += dt;               // as the controller advances a pre-recorded pace of ratio 1
    reference.update(scene.input(tau, step.swing_path.speed(clock), clock), state);
    const double t = step.take_off + tau;
    const Eigen::Vector2d c = scene.walk.interpolate(scene.walk.com, t);
    const Eigen::Vector2d cd = scene.walk.interpolate(scene.walk.com_velocity, t);
    const Eigen::Vector2d u = scene.walk.interpolate(scene.walk.cop, t);
    ASSERT_LT((state.lip.com - c).norm(), 1e-12) << "tick " << i;
    ASSERT_LT((state.lip.com_velocity - cd).norm(), 1e-9) << "tick " << i;
    ASSERT_LT((state.lip.cop - u).norm(), 1e-9) << "tick " << i;
    ASSERT_LT((state.lip.dcm - (c + cd / scene.walk.omega)).norm(), 1e-9);
    ASSERT_EQ(state.path, step.swing_path.arcLength(clock));
    ASSERT_EQ(state.step_time, clock);
    ASSERT_EQ(state.plan.status, planning::PlanStatus::granted);
  }
}

// OP (the paper's path_speed target) from the nominal take-off state with the nominal pace:
// T_t = T_nominal is feasible, so it is granted, sigma*' = v_t, and the plan leads from the state
// to the step's goal inside the sole.
TEST(OnlinePlanning, GrantsAFeasibleRequestAndReachesTheGoalInsideTheSole) {
  Scene scene;
  scene.config.target_time = TargetTime::path_speed;  // the paper's T_t and sigma*'
  const ReferenceStep& step = scene.walk.steps[0];
  scene.origin = step.support_sole;
  scene.nominalAt(step.take_off);
  OnlinePlanningReference reference(scene.config, scene.walk);
  ReferenceState state;
  state.lip = scene.startReference();
  reference.startPhase(scene.input(0.0, 0.0, kNaN), state);
  const double duration = step.touch_down - step.take_off;
  const double v_t = step.swing_path.length() / duration;
  const double dt = scene.config.period;
  const planning::SupportPolygon sole =
      placedSole(step.polygon, scene.origin, scene.config.polygon_margin);
  const int ticks = static_cast<int>(std::lround(duration / dt));
  for (int i = 0; i < ticks; ++i) {
    state.plan.target_time = (step.swing_path.length() - state.path) / v_t;  // as the controller
    reference.update(scene.input(i * dt, v_t, kNaN), state);
    ASSERT_EQ(state.plan.status, planning::PlanStatus::granted) << "tick " << i;
    ASSERT_NEAR(state.plan.planned_time, state.plan.target_time, 1e-6) << "tick " << i;
    ASSERT_NEAR(state.path_rate, v_t, 1e-6 * v_t) << "tick " << i;
    ASSERT_LT((clampToPolygon(state.lip.cop, sole) - state.lip.cop).norm(), 1e-9) << "tick " << i;
    if (i == 0) {
      EXPECT_LT((state.lip.com - scene.estimate.com.head<2>()).norm(), 1e-9);
      EXPECT_LT((state.lip.com_velocity - scene.estimate.com_velocity.head<2>()).norm(), 1e-9);
    }
  }
  const Eigen::Vector2d goal(step.goal.x.position, step.goal.y.position);
  EXPECT_LT((state.lip.com - (goal + scene.origin.head<2>())).norm(), 2e-3);
  EXPECT_NEAR(state.path, step.swing_path.length(), 1e-6);
}

// OP with target_time: nominal_profile from the nominal take-off state at ratio 1: T_t = T - tau*
// is feasible every tick, so it is granted with r_g = 1, and sigma* follows the nominal speed
// profile itself, sigma* = s(t) (the path's own arc length at the elapsed time), not a uniform
// rate; the plan still ends at the step's goal inside the sole.
TEST(OnlinePlanning, NominalProfileTargetKeepsTheNominalSpeedProfile) {
  Scene scene;
  scene.config.target_time = TargetTime::nominal_profile;
  const ReferenceStep& step = scene.walk.steps[0];
  scene.origin = step.support_sole;
  scene.nominalAt(step.take_off);
  OnlinePlanningReference reference(scene.config, scene.walk);
  ReferenceState state;
  state.lip = scene.startReference();
  reference.startPhase(scene.input(0.0, 0.0, kNaN), state);
  const exorehab::guide::ArcLengthPath& path = step.swing_path;
  const double dt = scene.config.period;
  const planning::SupportPolygon sole =
      placedSole(step.polygon, scene.origin, scene.config.polygon_margin);
  const int ticks = static_cast<int>(std::lround(path.duration() / dt));
  double largest_uniform_gap = 0.0;  // how far a uniform rate would be from the profile [rad]
  for (int i = 0; i < ticks; ++i) {
    state.plan.target_time = path.duration() - state.step_time;  // as the controller, r = 1
    reference.update(scene.input(i * dt, path.speed(state.step_time), kNaN, 1.0), state);
    ASSERT_EQ(state.plan.status, planning::PlanStatus::granted) << "tick " << i;
    const double t = (i + 1) * dt;
    ASSERT_NEAR(state.step_time, t, 1e-6) << "tick " << i;
    ASSERT_NEAR(state.path, path.arcLength(t), 1e-6) << "tick " << i;
    ASSERT_LT((clampToPolygon(state.lip.cop, sole) - state.lip.cop).norm(), 1e-9) << "tick " << i;
    largest_uniform_gap =
        std::max(largest_uniform_gap, std::abs(state.path - path.length() * t / path.duration()));
  }
  // A uniform rate would miss s(t) by 10^4 times the tolerance above: the test tells them apart.
  EXPECT_GT(largest_uniform_gap, 0.01) << "the test's path must not be uniform in time";
  const Eigen::Vector2d goal(step.goal.x.position, step.goal.y.position);
  EXPECT_LT((state.lip.com - (goal + scene.origin.head<2>())).norm(), 2e-3);
  EXPECT_NEAR(state.path, path.length(), 1e-6);
}

// A state the sole cannot bring to the goal: no plan, so the patient's pace is granted and the
// reference is the measured state (its CoP the DCM clamped into the sole).
TEST(OnlinePlanning, WithoutAPlanGrantsThePaceAndHoldsTheMeasuredState) {
  Scene scene;
  scene.config.target_time = TargetTime::path_speed;  // the paper's T_t and sigma*'
  const ReferenceStep& step = scene.walk.steps[0];
  scene.origin = step.support_sole;
  scene.nominalAt(step.take_off);
  scene.estimate.com.x() += 1.0;  // a metre ahead of the sole, running away
  scene.estimate.com_velocity.x() = 2.0;
  OnlinePlanningReference reference(scene.config, scene.walk);
  ReferenceState state;
  state.lip = scene.startReference();
  reference.startPhase(scene.input(0.0, 0.0, kNaN), state);
  const double v_t = 1.5;
  state.plan.target_time = step.swing_path.length() / v_t;
  reference.update(scene.input(0.0, v_t, kNaN), state);
  EXPECT_FALSE(hasPlan(state.plan.status)) << planning::toString(state.plan.status);
  EXPECT_EQ(state.path_rate, v_t);
  EXPECT_EQ(state.lip.com, scene.estimate.com.head<2>());
  const planning::SupportPolygon sole =
      placedSole(step.polygon, scene.origin, scene.config.polygon_margin);
  EXPECT_EQ(state.lip.cop, clampToPolygon(state.lip.dcm, sole));
}

// The step's first plan, with the estimate 1 cm ahead of the reference the step starts from (as
// when the DCM leaves the transfer off its reference): planning_start previous plans from that
// reference, whose state the plan's first sample is; estimated plans from the estimate.
TEST(OnlinePlanning, TheFirstPlanStartsFromTheStepsStartReferenceOrTheEstimate) {
  constexpr double kEstimateLead = 0.01;  // [m]
  for (const PlanningStart start : {PlanningStart::previous_plan, PlanningStart::estimated_state}) {
    Scene scene;
    scene.config.planning_start = start;
    const ReferenceStep& step = scene.walk.steps[0];
    scene.origin = step.support_sole;
    scene.nominalAt(step.take_off);
    const LipReference reference_at_take_off = scene.startReference();
    scene.estimate.com.x() += kEstimateLead;
    OnlinePlanningReference reference(scene.config, scene.walk);
    ReferenceState state;
    state.lip = reference_at_take_off;
    reference.startPhase(scene.input(0.0, 0.0, kNaN), state);
    const exorehab::guide::ArcLengthPath& path = step.swing_path;
    state.plan.target_time = path.duration();
    reference.update(scene.input(0.0, path.speed(0.0), kNaN, 1.0), state);
    ASSERT_TRUE(hasPlan(state.plan.status)) << planning::toString(state.plan.status);
    const Eigen::Vector2d expected = start == PlanningStart::previous_plan
                                         ? reference_at_take_off.com
                                         : Eigen::Vector2d(scene.estimate.com.head<2>());
    EXPECT_LT((state.lip.com - expected).norm(), 1e-9)
        << "planning_start " << static_cast<int>(start);
    EXPECT_LT((state.lip.com_velocity - reference_at_take_off.com_velocity).norm(), 1e-9);
  }
}

// Feet where the nominal walk put them: the moved nominal transfer is the nominal one, to the
// bit. The right sole landed 2 cm ahead: the reference moves from the left sole's error (0) to
// the right's along the phase, and its velocity by the rate of that blend.
TEST(MovedNominalTransfer, ReplaysTheNominalTransferAndBlendsTheLandingErrors) {
  Scene scene;
  scene.phase_index = 2;  // between steps 0 and 1
  const ReferencePhase& phase = scene.phase();
  scene.nominalAt(phase.start);
  MovedNominalTransfer reference(scene.walk);
  ReferenceState state;
  state.phase_duration = phase.end - phase.start;
  reference.startPhase(scene.input(0.0, 0.0, kNaN), state);
  for (const double elapsed : {0.0, 0.1, 0.2, 0.3}) {
    reference.update(scene.input(elapsed, 0.0, kNaN), state);
    const double t = phase.start + elapsed;
    EXPECT_EQ(state.lip.com, scene.walk.interpolate(scene.walk.com, t)) << elapsed;
    EXPECT_EQ(state.lip.com_velocity, scene.walk.interpolate(scene.walk.com_velocity, t));
    EXPECT_EQ(state.lip.cop, scene.walk.interpolate(scene.walk.cop, t));
  }
  const Eigen::Vector2d error(0.02, 0.0);
  scene.soles[static_cast<int>(Side::right)].position.head<2>() += error;
  for (const double share : {0.0, 0.5, 1.0}) {
    const double elapsed = share * state.phase_duration;
    reference.update(scene.input(elapsed, 0.0, kNaN), state);
    const double t = phase.start + elapsed;
    EXPECT_LT((state.lip.com - scene.walk.interpolate(scene.walk.com, t) - share * error).norm(),
              1e-12)
        << share;
    EXPECT_LT((state.lip.cop - scene.walk.interpolate(scene.walk.cop, t) - share * error).norm(),
              1e-12);
    const Eigen::Vector2d blend_rate =
        share < 1.0 ? Eigen::Vector2d(error / state.phase_duration) : Eigen::Vector2d::Zero();
    EXPECT_LT(
        (state.lip.com_velocity - scene.walk.interpolate(scene.walk.com_velocity, t) - blend_rate)
            .norm(),
        1e-12);
  }
}

// From the nominal touch-down state, the planned transfer finds a plan, sets the phase's
// duration to it, starts at the estimate, ends at the next step's start relative to where its
// sole is, and keeps u* inside the soles' hull.
TEST(PlannedTransfer, PlansFromTheEstimateToTheNextStepInsideTheHull) {
  Scene scene;
  scene.config.double_support = DoubleSupportReference::planned;
  scene.phase_index = 2;
  const ReferencePhase& phase = scene.phase();
  scene.nominalAt(phase.start);
  PlannedTransfer reference(scene.config, scene.walk);
  ReferenceState state;
  state.phase_duration = phase.end - phase.start;
  reference.startPhase(scene.input(0.0, 0.0, kNaN), state);
  ASSERT_TRUE(hasPlan(state.plan.status)) << planning::toString(state.plan.status);
  EXPECT_EQ(state.phase_duration, state.plan.planned_time);
  EXPECT_NEAR(state.plan.target_time, phase.end - phase.start, 1e-12);  // previous pace 1
  reference.update(scene.input(0.0, 0.0, kNaN), state);
  EXPECT_LT((state.lip.com - scene.estimate.com.head<2>()).norm(), 1e-9);
  const int ticks = static_cast<int>(state.phase_duration / scene.config.period);
  for (int i = 0; i <= ticks; ++i) {
    reference.update(scene.input(i * scene.config.period, 0.0, kNaN), state);
    ASSERT_LT((projectOntoHull(scene.hull, state.lip.cop) - state.lip.cop).norm(), 1e-9) << i;
  }
  reference.update(scene.input(state.phase_duration, 0.0, kNaN), state);
  const ReferenceStep& next = scene.walk.steps[1];
  const Eigen::Vector2d goal = Eigen::Vector2d(next.start.x.position, next.start.y.position) +
                               scene.soles[static_cast<int>(next.support)].position.head<2>();
  EXPECT_LT((state.lip.com - goal).norm(), 1e-6);
}

// No transfer reaches the goal from a state a metre away: the planned transfer replays the moved
// nominal one, bit for bit.
TEST(PlannedTransfer, WithoutAPlanReplaysTheMovedNominalTransfer) {
  Scene scene;
  scene.config.double_support = DoubleSupportReference::planned;
  scene.phase_index = 2;
  const ReferencePhase& phase = scene.phase();
  scene.nominalAt(phase.start);
  scene.estimate.com.y() += 1.0;
  scene.estimate.com_velocity.y() = 3.0;
  PlannedTransfer planned(scene.config, scene.walk);
  MovedNominalTransfer nominal(scene.walk);
  ReferenceState a, b;
  a.phase_duration = b.phase_duration = phase.end - phase.start;
  planned.startPhase(scene.input(0.0, 0.0, kNaN), a);
  ASSERT_FALSE(hasPlan(a.plan.status));
  EXPECT_EQ(a.phase_duration, phase.end - phase.start);
  for (const double elapsed : {0.0, 0.15, 0.3}) {
    planned.update(scene.input(elapsed, 0.0, kNaN), a);
    nominal.update(scene.input(elapsed, 0.0, kNaN), b);
    EXPECT_EQ(a.lip.com, b.lip.com);
    EXPECT_EQ(a.lip.com_velocity, b.lip.com_velocity);
    EXPECT_EQ(a.lip.cop, b.lip.cop);
    EXPECT_EQ(a.lip.dcm, b.lip.dcm);
  }
}

TEST(ReferenceStrategy, HasPlanOnlyWhenGrantedOrOverridden) {
  EXPECT_TRUE(hasPlan(planning::PlanStatus::granted));
  EXPECT_TRUE(hasPlan(planning::PlanStatus::overridden));
  EXPECT_FALSE(hasPlan(planning::PlanStatus::infeasible));
  EXPECT_FALSE(hasPlan(planning::PlanStatus::invalid));
}

// The wrenches the feedforward gives the feet carry the base rows exactly, A f = (M a + h)_base,
// with one foot or two; with two, in the proportion of the load shares (f = W A^T lambda), and
// a foot not on the ground gets nothing.
TEST(ContactWrenchSplit, SumsToTheBaseWrench) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    ContactJacobian jacobian = ContactJacobian::Zero(12, 18);
    for (int r = 0; r < 12; ++r) {
      for (int c = 0; c < 18; ++c) jacobian(r, c) = u(rng);
    }
    jacobian.block<6, 6>(0, 0) += 3.0 * Eigen::Matrix<double, 6, 6>::Identity();  // well posed
    jacobian.block<6, 6>(6, 0) += 3.0 * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 1> base;
    for (int i = 0; i < 6; ++i) base[i] = 500.0 * u(rng);
    const double share = 0.05 + 0.9 * (0.5 + 0.5 * u(rng));
    const ContactWrenches one = splitContactWrench(jacobian, 1, base, 1.0);
    const Eigen::Matrix<double, 6, 6> a_left = jacobian.block<6, 6>(0, 0).transpose();
    const Eigen::Matrix<double, 6, 6> a_right = jacobian.block<6, 6>(6, 0).transpose();
    EXPECT_LT((a_left * one.head<6>() - base).norm(), 1e-9 * base.norm());
    EXPECT_EQ(one.tail<6>(), (Eigen::Matrix<double, 6, 1>::Zero()));
    const ContactWrenches two = splitContactWrench(jacobian, 2, base, share);
    EXPECT_LT((a_left * two.head<6>() + a_right * two.tail<6>() - base).norm(), 1e-9 * base.norm());
    // f_left = w A_l^T lambda, f_right = (1 - w) A_r^T lambda for one lambda.
    const Eigen::Matrix<double, 6, 1> lambda =
        a_left.transpose().partialPivLu().solve(two.head<6>() / share);
    EXPECT_LT((two.tail<6>() - (1.0 - share) * a_right.transpose() * lambda).norm(),
              1e-8 * (1.0 + two.norm()));
  }
}

}  // namespace
