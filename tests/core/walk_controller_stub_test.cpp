// The walk controller on the stub robot of stub_robot.hpp and the closed-form walk of
// synthetic_walk.hpp, its plant a perfect follower of the targets (no simulator): the phase
// machine's transitions (touch-down, the wait without one, the longest step), the continuity of
// the reference across phase switches, the configuration checks, and ticks that allocate nothing
// in every strategy.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "allocation_counter.hpp"
#include "exorehab/control/walk_controller.hpp"
#include "stub_robot.hpp"
#include "synthetic_walk.hpp"

namespace {

using namespace exorehab::control;
using exorehab::testing::StubRobot;
using exorehab::testing::SyntheticWalk;
namespace planning = exorehab::planning;

/// How the stub plant's swing sole meets the ground.
enum class Landing {
  at_path_end,   ///< loaded from the tick after sigma* reaches L_max
  never,         ///< never loaded (the controller must end the step by itself)
  with_patient,  ///< loaded from the tick after the patient's sigma reaches L_max, with sigma*
                 ///< at 90 % of it or more (a plant whose legs are longer than the model's)
};

/// A controller on two stubs, and the loop of a plant that follows its targets.
struct StubLoop {
  WalkReference walk = exorehab::testing::makeSyntheticWalk();
  StubRobot estimation_robot, target_robot;
  WalkController controller;
  Landing landing = Landing::at_path_end;
  std::optional<Side> last_support;  ///< the support foot of the last single support ticked
  double time = 0.0;
  std::vector<TickLog> logs;
  std::optional<std::array<double, 2>> forces_override;  ///< the soles' forces, when set [N]
  double imu_roll = 0.0;  ///< the IMU's attitude turned this far about its forward axis [rad]

  static WalkControllerConfig configFor(Strategy strategy) {
    WalkControllerConfig config;
    config.strategy = strategy;
    // The synthetic walk's CoP path was laid out for soles shrunk by 1 cm (the default before
    // 3 cm): with 3 cm its lateral swing reaches the planner's edges and OP's take-off plans start
    // further from xi*, which the continuity bounds below are not about.
    config.polygon_margin = {.forward = 0.01, .lateral = 0.01};
    // The stub's sole forces do not answer the holds, so a force loop on them only winds up to
    // its limits: the foot force control is off while walking here (tested on its own).
    config.foot_force.enabled = false;
    return config;
  }
  explicit StubLoop(const WalkControllerConfig& config)
      : controller(config, estimation_robot, target_robot, walk,
                   exorehab::testing::syntheticStart()) {}

  /// The soles' vertical forces the plant reads: the weight on the support sole, shared in
  /// double support; the swing sole loaded once sigma* is at L_max (Landing::at_path_end).
  std::array<double, 2> soleForces() const {
    if (forces_override) return *forces_override;
    const double weight = StubRobot::kMass * StubRobot::kGravity;
    const TickLog& last = controller.log();
    if (landing == Landing::never && last_support && last.phase == PhaseKind::double_support) {
      std::array<double, 2> force{};  // the swung sole never carries anything
      force[static_cast<int>(*last_support)] = weight;
      return force;
    }
    if (last.phase != PhaseKind::single_support || last.step < 0) return {weight / 2, weight / 2};
    std::array<double, 2> force{};
    force[static_cast<int>(last.support)] = weight;
    const double length = walk.steps[last.step].swing_path.length();
    const bool at_path_end = landing != Landing::never && last.sigma_ref >= length * (1.0 - 1e-9);
    const bool with_patient = landing == Landing::with_patient &&
                              last.sigma >= length * (1.0 - 1e-9) && last.sigma_ref >= 0.9 * length;
    if (at_path_end) force[static_cast<int>(opposite(last.support))] = weight / 2;
    if (with_patient) force = {weight / 2, weight / 2};  // the landed sole takes half the weight
    return force;
  }
  SensorReadings sensors() const {
    SensorReadings readings = exorehab::testing::sensorsFollowingTargets(
        controller.targetConfiguration(), controller.data().v_target, time, soleForces(),
        controller.data().joint_torques);
    readings.imu_orientation = readings.imu_orientation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                              imu_roll, Eigen::Vector3d::UnitX()));
    return readings;
  }
  void run(double duration, double pace_ratio, bool keep_logs = true) {
    const int ticks = static_cast<int>(std::lround(duration / SyntheticWalk::kPeriod));
    for (int i = 0; i < ticks; ++i) {
      controller.tick(sensors(), pace_ratio);
      if (controller.log().phase == PhaseKind::single_support) {
        last_support = controller.log().support;
      }
      if (keep_logs) logs.push_back(controller.log());
      time += SyntheticWalk::kPeriod;
    }
  }
};

/// Index of the first log whose phase or step differs from the one before, from `from`.
std::vector<std::size_t> phaseSwitches(const std::vector<TickLog>& logs) {
  std::vector<std::size_t> switches;
  for (std::size_t i = 1; i < logs.size(); ++i) {
    if (logs[i].phase != logs[i - 1].phase || logs[i].step != logs[i - 1].step) {
      switches.push_back(i);
    }
  }
  return switches;
}

// Double support, step 0, double support, step 1, final double support, then standing: each
// single support ends at the touch-down that follows sigma* = L_max. TR at the nominal pace
// takes the nominal durations; OP grants or overrides durations near them (shorter here: the
// patient's v_t starts saturated at pace_min where the nominal swing is at rest).
TEST(WalkControllerPhases, StepsFollowTheTimelineAndEndAtTouchDown) {
  for (const Strategy strategy : {Strategy::time_rescaling, Strategy::online_planning}) {
    StubLoop loop(StubLoop::configFor(strategy));
    loop.run(2.3, 1.0);
    const char* name = toString(strategy);
    const std::vector<std::size_t> switches = phaseSwitches(loop.logs);
    ASSERT_EQ(switches.size(), 4u) << name;
    const std::vector<TickLog>& logs = loop.logs;
    EXPECT_EQ(logs[switches[0]].step, 0) << name;
    EXPECT_EQ(logs[switches[0]].support, Side::left) << name;
    EXPECT_EQ(logs[switches[1]].phase, PhaseKind::double_support) << name;
    EXPECT_EQ(logs[switches[2]].step, 1) << name;
    EXPECT_EQ(logs[switches[2]].support, Side::right) << name;
    EXPECT_EQ(logs[switches[3]].phase, PhaseKind::double_support) << name;
    // The double supports keep their nominal duration (the moved nominal transfer).
    EXPECT_NEAR(logs[switches[0]].time, SyntheticWalk::takeOff(0), 1.5e-3) << name;
    EXPECT_NEAR(logs[switches[2]].time - logs[switches[1]].time, SyntheticWalk::kDoubleSupport,
                1.5e-3)
        << name;
    EXPECT_EQ(loop.controller.stepsCompleted(), 2) << name;
    ASSERT_EQ(loop.controller.singleSupportDurations().size(), 2u) << name;
    for (const double d : loop.controller.singleSupportDurations()) {
      if (strategy == Strategy::time_rescaling) {
        EXPECT_NEAR(d, SyntheticWalk::kSingleSupport, 2.5e-3) << name;
      } else {
        EXPECT_GT(d, 0.8 * SyntheticWalk::kSingleSupport) << name;
        EXPECT_LT(d, 1.1 * SyntheticWalk::kSingleSupport) << name;
      }
    }
    EXPECT_TRUE(loop.controller.finished()) << name;
    EXPECT_EQ(logs.back().status, TickStatus::finished) << name;
    for (const TickLog& log : logs) ASSERT_TRUE(log.com_ref.allFinite() && log.dcm_ref.allFinite());
  }
}

// Without a touch-down the single support ends touch_down_wait after sigma* = L_max; and a
// patient too slow to finish ends it at max_step_extension x its nominal duration.
TEST(WalkControllerPhases, WithoutTouchDownTheStepEndsAfterTheWaitOrTheLongestStep) {
  WalkControllerConfig config = StubLoop::configFor(Strategy::time_rescaling);
  {
    StubLoop loop(config);
    loop.landing = Landing::never;
    loop.run(1.0, 1.0);
    ASSERT_GE(loop.controller.singleSupportDurations().size(), 1u);
    EXPECT_NEAR(loop.controller.singleSupportDurations()[0],
                SyntheticWalk::kSingleSupport + config.touch_down_wait, 2.5e-3);
  }
  {
    StubLoop loop(config);
    loop.run(0.4 + config.max_step_extension * SyntheticWalk::kSingleSupport + 0.05, 0.1);
    ASSERT_GE(loop.controller.singleSupportDurations().size(), 1u);
    EXPECT_NEAR(loop.controller.singleSupportDurations()[0],
                config.max_step_extension * SyntheticWalk::kSingleSupport, 2.5e-3);
  }
}

// The take-off weighs the DCM's error but a lead along the walk up to the allowance: the DCM
// ahead of xi* is the next step's to carry (a backward push leaves it ahead after the landing).
// Against the distances written out by hand.
TEST(WalkControllerPhases, TheTakeOffDiscountsOnlyTheDcmsLeadUpToTheAllowance) {
  constexpr double kAllowance = 0.1;  // [m]
  // A lead within the allowance counts nothing; beyond it only the excess.
  EXPECT_DOUBLE_EQ(takeOffDcmError({0.08, 0.0}, kAllowance), 0.0);
  EXPECT_NEAR(takeOffDcmError({0.14, 0.0}, kAllowance), 0.04, 1e-15);
  // A lag counts whole, and so does the lateral error: sqrt(0.03^2 + 0.04^2) = 0.05.
  EXPECT_DOUBLE_EQ(takeOffDcmError({-0.03, 0.04}, kAllowance), 0.05);
  EXPECT_NEAR(takeOffDcmError({0.13, 0.04}, kAllowance), 0.05, 1e-15);
  EXPECT_DOUBLE_EQ(takeOffDcmError({0.05, -0.02}, kAllowance), 0.02);
  // Without an allowance it is the plain distance |xi - xi*|.
  EXPECT_DOUBLE_EQ(takeOffDcmError({0.03, 0.04}, 0.0), 0.05);
}

// OP slows the swing where the patient pushes, so that the patient's sigma reaches the path's
// end before sigma*. A sole loaded then, before sigma* = L_max, has landed (patient_landing):
// the single support ends at the first tick that reads it, sigma* short of L_max; without the
// rule it goes on until sigma* reaches L_max, the landed sole held in the air by the plan.
TEST(WalkControllerPhases, ALoadedLandingThePatientHasMadeEndsTheSingleSupport) {
  for (const bool enabled : {true, false}) {
    WalkControllerConfig config = StubLoop::configFor(Strategy::online_planning);
    config.patient_landing.enabled = enabled;
    StubLoop loop(config);
    loop.landing = Landing::with_patient;
    loop.run(1.5, 1.4);
    const std::vector<std::size_t> switches = phaseSwitches(loop.logs);
    ASSERT_GE(switches.size(), 2u) << enabled;
    const std::size_t end = switches[1];  // the first tick of the double support after step 0
    const TickLog& last_single = loop.logs[end - 1];
    ASSERT_EQ(last_single.phase, PhaseKind::single_support);
    const double length = loop.walk.steps[0].swing_path.length();
    // The first tick whose forces carry the landing: the one after the patient's sigma reached
    // L_max with sigma* past 90 % (Landing::with_patient, written out again).
    std::size_t landed = 0;
    for (std::size_t i = switches[0]; i < end && landed == 0; ++i) {
      const TickLog& log = loop.logs[i];
      if (log.sigma >= length * (1.0 - 1e-9) && log.sigma_ref >= 0.9 * length) landed = i + 1;
    }
    ASSERT_GT(landed, 0u) << "the patient never got ahead of sigma*: the test walks nothing";
    ASSERT_LT(loop.logs[landed - 1].sigma_ref, length * (1.0 - 1e-6));
    if (enabled) {
      EXPECT_EQ(end, landed) << "the step ends at the tick that reads the loaded sole";
      EXPECT_LT(last_single.sigma_ref, length * (1.0 - 1e-6));
      EXPECT_GE(loop.controller.patientLandings(), 1);
    } else {
      EXPECT_EQ(loop.controller.patientLandings(), 0);
      EXPECT_GT(end, landed);
      EXPECT_GE(last_single.sigma_ref, length * (1.0 - 1e-9));
    }
  }
}

/// A stub loop in the double support after step 0 whose swing sole did not land at the path's
/// end (the support sole carrying the weight), its IMU turned by `roll` [rad] about the forward
/// axis from 0.3 s into the step: the estimate has the swing sole roll x 0.2 m (the soles'
/// spacing) from the target model's.
void toAnUnlandedDoubleSupport(StubLoop& loop, double roll) {
  std::array<double, 2> on_support{};
  on_support[static_cast<int>(SyntheticWalk::support(0))] = StubRobot::kMass * StubRobot::kGravity;
  loop.run(SyntheticWalk::takeOff(0) + 0.3, 1.0, false);  // step 0, past 0.6 of its path
  ASSERT_EQ(loop.controller.log().phase, PhaseKind::single_support);
  loop.forces_override = on_support;
  loop.imu_roll = roll;
  while (loop.controller.log().phase == PhaseKind::single_support && loop.time < 1.5) {
    loop.run(SyntheticWalk::kPeriod, 1.0, false);
  }
  ASSERT_EQ(loop.controller.log().phase, PhaseKind::double_support);
}

// The swing height's press of the landed sole (swing_height) in the double support after a
// step, the estimate 5 mm from the target model's sole: the press follows that gap while the
// sole carries nothing, is kept, unchanged to the bit, while it carries touch_down_force, and
// follows the gap again when the sole bounces off the ground (it has not landed yet; a press
// kept through such bounces lost nine of TR's holding-back walks of the robustness campaign).
// Once the safety monitor distrusts the IMU's attitude (here its disagreement with the
// odometry, its threshold lowered under the turn), the gap is no longer measured: a larger turn
// then moves it no more. A sole loaded from the double support's start is never pressed.
TEST(WalkControllerPhases, TheLandingPressFollowsTheGapWhileTheLandedSoleCarriesNothing) {
  WalkControllerConfig config = StubLoop::configFor(Strategy::time_rescaling);
  config.imu_tilt_correction_time = 0.0;  // the turned IMU is not levelled away
  constexpr double kRoll = 0.025;  // [rad]: 5 mm over the soles' 0.2 m, within max_support_tilt
  const double weight = StubRobot::kMass * StubRobot::kGravity;
  const int landed = static_cast<int>(opposite(SyntheticWalk::support(0)));
  {
    StubLoop loop(config);
    toAnUnlandedDoubleSupport(loop, kRoll);
    const std::array<double, 2> on_support = *loop.forces_override;
    loop.run(0.03, 1.0, false);  // the landed sole still in the air
    const double pressed = loop.controller.data().landing_press[landed];
    EXPECT_GT(std::abs(pressed), 2e-3) << "the gap of ~5 mm is not being pressed";
    EXPECT_LE(std::abs(pressed), config.swing_height.max_correction);
    loop.forces_override = std::array<double, 2>{weight / 2, weight / 2};
    loop.run(0.01, 1.0, false);  // the landing: the sole carries half the weight
    const double kept = loop.controller.data().landing_press[landed];
    loop.imu_roll = 0.0;  // the gap gone while it is loaded: the press stays
    loop.run(0.02, 1.0, false);
    EXPECT_EQ(loop.controller.data().landing_press[landed], kept);
    loop.forces_override = on_support;  // it bounces off the ground
    loop.run(0.05, 1.0, false);
    ASSERT_EQ(loop.controller.log().phase, PhaseKind::double_support);
    ASSERT_FALSE(loop.controller.stopping());
    // The gap back to 0 and the press after it (at most max_rate): 50 ms move it at least the
    // 20 ms low-pass's share of the way.
    EXPECT_LT(std::abs(loop.controller.data().landing_press[landed]), std::abs(kept) - 1e-3);
  }
  {
    WalkControllerConfig distrusting = config;
    distrusting.safety.imu_disagreement = 0.5 * kRoll;  // [rad]: the turn is a disagreement
    StubLoop loop(distrusting);
    toAnUnlandedDoubleSupport(loop, kRoll);
    ASSERT_NE(loop.controller.safety().seen & bit(Hazard::imu_odometry_disagreement), 0u);
    const double frozen = loop.controller.data().swing_height_gap;
    loop.imu_roll = 2.0 * kRoll;
    loop.run(0.05, 1.0, false);
    EXPECT_EQ(loop.controller.data().swing_height_gap, frozen);
  }
  StubLoop loaded(config);  // the swing sole lands at the path's end
  loaded.run(SyntheticWalk::takeOff(0) + 0.3, 1.0, false);
  loaded.imu_roll = kRoll;
  while (loaded.controller.log().phase == PhaseKind::single_support && loaded.time < 1.5) {
    loaded.run(SyntheticWalk::kPeriod, 1.0, false);
  }
  loaded.run(0.03, 1.0, false);
  EXPECT_EQ(loaded.controller.data().landing_press[landed], 0.0);
}

// After a landing before sigma* = L_max, OP's plan had time left. With
// finish_plan_after_landing the double support plays that rest first, so that c* and xi* go on
// from where they were (without it they jump to the nominal end-of-step state), and the
// transfer's clock starts where the plan ends: the double support lasts the plan's time left
// longer, and c* does not step where the transfer takes over (the plan ends at the nominal
// end-of-step state, where the moved nominal transfer starts).
TEST(WalkControllerPhases, AfterAnEarlyLandingTheRestOfThePlanIsPlayedFirst) {
  struct Seen {
    double time_left = 0.0;    // the last single-support tick's T_opt [s]
    double dcm_jump = 0.0;     // |xi*| change into the double support [m]
    double largest_com = 0.0;  // largest per-tick |c*| change in the double support [m]
    double duration = 0.0;     // of the double support after step 0 [s]
  };
  const auto walk = [](bool finish_plan) {
    WalkControllerConfig config = StubLoop::configFor(Strategy::online_planning);
    config.finish_plan_after_landing = finish_plan;
    StubLoop loop(config);
    loop.landing = Landing::with_patient;
    loop.run(2.0, 1.4);
    const std::vector<std::size_t> switches = phaseSwitches(loop.logs);
    EXPECT_GE(switches.size(), 3u);
    Seen seen;
    if (switches.size() < 3u) return seen;
    const std::vector<TickLog>& logs = loop.logs;
    const std::size_t begin = switches[1], end = switches[2];
    seen.time_left = logs[begin - 1].planned_time;
    seen.dcm_jump = (logs[begin].dcm_ref - logs[begin - 1].dcm_ref).norm();
    for (std::size_t i = begin + 1; i < end; ++i) {
      seen.largest_com = std::max(seen.largest_com, (logs[i].com_ref - logs[i - 1].com_ref).norm());
    }
    seen.duration = logs[end].time - logs[begin].time;
    EXPECT_GE(loop.controller.patientLandings(), 1) << finish_plan;
    return seen;
  };
  const Seen off = walk(false);
  const Seen on = walk(true);
  ASSERT_GT(on.time_left, 0.02) << "the landing must leave the plan time to play";
  EXPECT_NEAR(on.time_left, off.time_left, 1e-9) << "the single supports are the same walk";
  // One tick of the plan moves xi* by at most xi*' dt (a few tenths of a millimetre at these
  // speeds); the jump to the nominal end-of-step state is the plan's time left of motion.
  EXPECT_LT(on.dcm_jump, 1e-3);
  EXPECT_GT(off.dcm_jump, 5.0 * on.dcm_jump + 1e-3);
  EXPECT_LT(on.largest_com, 1e-3) << "c* steps where the transfer takes over";
  EXPECT_NEAR(on.duration - off.duration, on.time_left, 0.002);
}

/// Largest per-tick change of c* and xi* away from the phase switches [m].
struct InPhaseSteps {
  double com = 0.0, dcm = 0.0;
};
InPhaseSteps inPhaseSteps(const std::vector<TickLog>& logs,
                          const std::vector<std::size_t>& switches) {
  InPhaseSteps steps;
  for (std::size_t i = 1; i < logs.size(); ++i) {
    bool near_switch = false;
    for (const std::size_t s : switches) near_switch = near_switch || (i >= s && i <= s + 1);
    if (near_switch || logs[i].status == TickStatus::finished) continue;
    steps.com = std::max(steps.com, (logs[i].com_ref - logs[i - 1].com_ref).norm());
    steps.dcm = std::max(steps.dcm, (logs[i].dcm_ref - logs[i - 1].dcm_ref).norm());
  }
  return steps;
}

// Across the switches between steps (into and out of each single support), c* moves by no more
// per tick than inside the phases, for both strategies. xi* steps where the transfer between the
// steps starts (and, for TR, where it ends), by the rate of its blend of landing errors over
// omega, |d_to - d_from| / (T_ds omega): the moved nominal transfer's velocity has that step by
// design.
// And the final transfer starts with a step of c* by half the difference of the last two landing
// errors (its shift to the feet's midpoint is not blended in): a known discontinuity, pinned here
// so that a change to it is seen.
TEST(WalkControllerPhases, ReferenceAcrossPhaseSwitches) {
  for (const Strategy strategy : {Strategy::time_rescaling, Strategy::online_planning}) {
    StubLoop loop(StubLoop::configFor(strategy));
    loop.run(2.0, 1.0);
    const std::vector<TickLog>& logs = loop.logs;
    const char* name = toString(strategy);
    const std::vector<std::size_t> switches = phaseSwitches(logs);
    ASSERT_EQ(switches.size(), 4u) << name;
    const InPhaseSteps in_phase = inPhaseSteps(logs, switches);
    EXPECT_LT(in_phase.com, 1e-3) << name << ": the nominal CoM moves < 0.3 mm per tick";
    const auto jump = [&](std::size_t i, auto member) {
      return (logs[i].*member - logs[i - 1].*member).norm();
    };
    // Landing errors: the right sole in step 0 (step 1's support), the left in step 1 (final).
    const WalkReference& walk = loop.walk;
    const auto& soles = loop.controller.data().held_soles;
    const Eigen::Vector2d right_error =
        (soles[static_cast<int>(Side::right)].position - walk.steps[1].support_sole).head<2>();
    const Eigen::Vector2d left_error =
        (soles[static_cast<int>(Side::left)].position - walk.final_soles[0]).head<2>();
    EXPECT_GT(right_error.norm(), 1e-3) << name << ": the test needs a landing error";
    const double blend_step = right_error.norm() / (SyntheticWalk::kDoubleSupport * walk.omega);
    for (int k = 0; k < 3; ++k) {
      const std::size_t s = switches[static_cast<std::size_t>(k)];
      EXPECT_LT(jump(s, &TickLog::com_ref), 2.0 * in_phase.com + 1e-4)
          << name << " at " << logs[s].time << " s";
      // Into the transfer, xi* steps by the blend rate; out of it into the next step, for TR
      // (which replays the nominal velocity) too. OP's first plan of a step starts from the
      // reference of the tick before (planning_start previous), the transfer's last sample
      // with the blend's velocity, so its xi* is continuous at a take-off.
      const bool steps = k == 1 || (k == 2 && strategy == Strategy::time_rescaling);
      const double expected_dcm_step = steps ? blend_step : 0.0;
      EXPECT_NEAR(jump(s, &TickLog::dcm_ref), expected_dcm_step, 2.0 * in_phase.dcm + 1e-4)
          << name << " at " << logs[s].time << " s";
    }
    const std::size_t final_start = switches[3];
    EXPECT_NEAR(jump(final_start, &TickLog::com_ref), 0.5 * (left_error - right_error).norm(),
                2.0 * in_phase.com + 1e-4)
        << name;
  }
}

// The tick allocates nothing and never leaves its numbers finite-less, in every strategy:
// TR, OP from the previous plan or from the estimate, OP with the planned transfer; also while
// the IMU and a sole's readings are coasted and while an encoder's NaN holds the torques.
TEST(WalkControllerTick, AllocatesNothingInEveryStrategy) {
  std::vector<WalkControllerConfig> configs(4, StubLoop::configFor(Strategy::online_planning));
  configs[0].strategy = Strategy::time_rescaling;
  configs[2].planning_start = PlanningStart::estimated_state;
  configs[3].double_support = DoubleSupportReference::planned;
  for (const WalkControllerConfig& config : configs) {
    StubLoop loop(config);
    loop.run(0.1, 1.0, /*keep_logs=*/false);  // warm-up in the first double support
    long allocations = 0;
    {
      exorehab::testing::CountAllocations count;
      for (int i = 0; i < 2000; ++i) {
        count.pause();
        SensorReadings sensors = loop.sensors();
        // 30 ticks of the IMU and a sole lost (coasted), then 5 of an encoder (torques held).
        constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
        if (i >= 1000 && i < 1030) {
          sensors.imu_angular_velocity.x() = kNan;
          sensors.sole[1].torque.y() = kNan;
        }
        if (i >= 1500 && i < 1505) sensors.joint_position[4] = kNan;
        count.resume();
        const Vector12& torque = loop.controller.tick(sensors, 1.0);
        count.pause();
        ASSERT_TRUE(torque.allFinite());
        loop.time += SyntheticWalk::kPeriod;
        count.resume();
      }
      allocations = count.news() + count.mallocs();
    }
    EXPECT_EQ(allocations, 0) << toString(config.strategy);
    EXPECT_GE(loop.controller.stepsCompleted(), 1) << "the window covers a single support";
  }
}

// A NaN reading: the last safe torques are held and said so; the next good reading resumes.
TEST(WalkControllerTick, InvalidSensorsHoldTheLastTorques) {
  StubLoop loop(StubLoop::configFor(Strategy::online_planning));
  loop.run(0.5, 1.0);
  const Vector12 before = loop.controller.log().status == TickStatus::ok
                              ? loop.controller.tick(loop.sensors(), 1.0)
                              : Vector12::Zero();
  SensorReadings broken = loop.sensors();
  broken.joint_velocity[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(loop.controller.tick(broken, 1.0), before);
  EXPECT_EQ(loop.controller.log().status, TickStatus::held_invalid_sensors);
  loop.controller.tick(loop.sensors(), 1.0);
  EXPECT_EQ(loop.controller.log().status, TickStatus::ok);
}

// A sole's force reading NaN, the encoders good: the tick runs on the soles' last plausible
// readings (safety.force_coast_time): the same estimated sole forces and torques as a tick given
// those readings (the fresh ones, but for the NaN, read 100 N more on that sole); the NaN is
// recorded as sensor_invalid. With the coast off, the torques are held.
TEST(WalkControllerTick, ASoleReadingLostAloneIsCoastedOnItsLastOne) {
  for (const bool coast : {true, false}) {
    WalkControllerConfig config = StubLoop::configFor(Strategy::online_planning);
    if (!coast) config.safety.force_coast_time = 0.0;
    StubLoop loop(config);
    StubLoop twin(config);  // the same walk, given the soles' last readings instead of the NaN
    loop.run(0.5, 1.0);
    twin.run(0.5, 1.0);
    const SensorReadings good = loop.sensors();
    const Vector12 before = loop.controller.tick(good, 1.0);
    twin.controller.tick(good, 1.0);
    SensorReadings next = loop.sensors();
    next.time = good.time + config.period;
    next.sole[0].force.z() += 100.0;  // [N]
    SensorReadings broken = next;
    broken.sole[0].force.x() = std::numeric_limits<double>::quiet_NaN();
    SensorReadings held_soles = next;
    held_soles.sole = good.sole;
    const Vector12 torques = loop.controller.tick(broken, 1.0);
    if (coast) {
      EXPECT_EQ(loop.controller.log().status, TickStatus::ok);
      EXPECT_EQ(torques, twin.controller.tick(held_soles, 1.0));
      EXPECT_EQ(loop.controller.data().estimator.state.normal_force,
                twin.controller.data().estimator.state.normal_force);
      EXPECT_NE(loop.controller.log().hazards & bit(Hazard::sensor_invalid), 0u);
    } else {
      EXPECT_EQ(loop.controller.log().status, TickStatus::held_invalid_sensors);
      EXPECT_EQ(torques, before);
    }
  }
}

/// The point the robot rests over after a walk or a safe stop: the nominal final CoM moved
/// with the feet's midpoint (independent of the controller's reference code).
Eigen::Vector2d restPoint(const WalkReference& walk, const std::array<FramePlacement, 2>& feet) {
  const Eigen::Vector2d nominal_end = walk.com.col(walk.com.cols() - 1);
  const Eigen::Vector2d nominal_mid = 0.5 * (walk.final_soles[0] + walk.final_soles[1]).head<2>();
  return nominal_end - nominal_mid + 0.5 * (feet[0].position + feet[1].position).head<2>();
}

// A stop asked in single support: that step ends, no further step starts, the transfer brings
// the reference to rest over both feet and the controller says it stopped, for both strategies.
// Asked in the first double support: no step at all.
TEST(WalkControllerSafeStop, ARequestedStopEndsTheStepAndRestsOverBothFeet) {
  for (const Strategy strategy : {Strategy::time_rescaling, Strategy::online_planning}) {
    for (const double asked_at : {SyntheticWalk::takeOff(0) + 0.2, 0.1}) {
      StubLoop loop(StubLoop::configFor(strategy));
      loop.run(asked_at, 1.0);
      loop.controller.requestStop();
      loop.run(3.0, 1.0);
      const char* name = toString(strategy);
      const int steps = asked_at > SyntheticWalk::takeOff(0) ? 1 : 0;
      EXPECT_EQ(loop.controller.stepsCompleted(), steps) << name << " " << asked_at;
      for (const TickLog& log : loop.logs) {
        if (log.time > asked_at) {
          ASSERT_LE(log.step, steps - 1) << name << " at " << log.time;
        }
      }
      ASSERT_TRUE(loop.controller.stopped()) << name;
      EXPECT_EQ(loop.controller.stopReason(), Hazard::stop_requested);
      EXPECT_NEAR(loop.controller.stopTime(), asked_at, 1.5e-3) << name;
      EXPECT_EQ(loop.logs.back().status, TickStatus::stopped) << name;
      const auto& feet = loop.controller.data().held_soles;
      const Eigen::Vector2d rest = restPoint(loop.walk, feet);
      const TickLog& last = loop.logs.back();
      EXPECT_LT((last.com_ref - rest).norm(), 1e-6) << name << " " << last.com_ref.transpose();
      EXPECT_LT((last.dcm_ref - rest).norm(), 1e-6) << name;
      // The stop's transfer starts from the estimated CoM state (its plan's start) and moves
      // the reference continuously from there.
      std::size_t start = 0;
      const double stop_decided = loop.controller.stopTime() + 0.5 * SyntheticWalk::kPeriod;
      while (start < loop.logs.size() && (loop.logs[start].time <= stop_decided ||
                                          loop.logs[start].phase != PhaseKind::double_support)) {
        ++start;
      }
      ASSERT_LT(start, loop.logs.size()) << name;
      EXPECT_LT((loop.logs[start].com_ref - loop.logs[start].com).norm(), 1e-3) << name;
      for (std::size_t i = start + 1; i < loop.logs.size(); ++i) {
        ASSERT_LT((loop.logs[i].com_ref - loop.logs[i - 1].com_ref).norm(), 2e-3)
            << name << " at " << loop.logs[i].time;
      }
    }
  }
}

// In a stop's double support the leg odometry moves its anchor to the loaded sole once the
// anchor carries nothing, and takes that sole where the estimate had it (no jump); walking, a
// double support keeps its anchor until the take-off.
TEST(WalkControllerSafeStop, AStopsOdometryMovesToTheLoadedSole) {
  StubLoop loop(StubLoop::configFor(Strategy::online_planning));
  loop.run(0.1, 1.0);  // standing in the first double support
  const auto anchor = [&] { return loop.controller.data().estimator.anchor_side; };
  const Side first = anchor();
  const Side other = opposite(first);
  std::array<double, 2> on_other{};
  on_other[static_cast<int>(other)] = StubRobot::kMass * StubRobot::kGravity;
  loop.forces_override = on_other;
  loop.run(0.02, 1.0);
  EXPECT_EQ(anchor(), first) << "walking: the anchor waits for the take-off";
  loop.forces_override.reset();
  loop.controller.requestStop();
  loop.run(0.02, 1.0);
  ASSERT_TRUE(loop.controller.stopping());
  EXPECT_EQ(anchor(), first) << "both soles loaded: the anchor stays";
  const Eigen::Vector3d other_sole =
      loop.controller.estimate().sole[static_cast<int>(other)].position;
  loop.forces_override = on_other;
  loop.run(SyntheticWalk::kPeriod, 1.0);  // that tick's estimate sees the anchor unloaded
  loop.run(SyntheticWalk::kPeriod, 1.0);
  EXPECT_EQ(anchor(), other);
  EXPECT_LT((loop.controller.data().estimator.anchor - other_sole).norm(), 1e-6);
}

// The foot force control turned off while walking (`foot_force.enabled: false`) still acts in a
// stop's double support (`in_stops`): soles loaded 80/20 where the command shares them evenly
// move the holds' height difference; walking, or with in_stops off, the holds stay as they are.
// On while walking (the default), the same loads move them in the walk's first double support.
TEST(WalkControllerSafeStop, TheFootForceControlActsInStopsOnlyWhenOffWhileWalking) {
  {
    WalkControllerConfig config = StubLoop::configFor(Strategy::online_planning);
    config.foot_force.enabled = WalkControllerConfig{}.foot_force.enabled;
    ASSERT_TRUE(config.foot_force.enabled);
    StubLoop loop(config);
    const double weight = StubRobot::kMass * StubRobot::kGravity;
    loop.forces_override = std::array<double, 2>{0.8 * weight, 0.2 * weight};
    loop.run(0.1, 1.0);
    EXPECT_GT(std::abs(loop.controller.data().foot_force.height_difference), 1e-5);
  }
  for (const bool in_stops : {true, false}) {
    WalkControllerConfig config = StubLoop::configFor(Strategy::online_planning);
    config.foot_force.enabled = false;
    config.foot_force.in_stops = in_stops;
    StubLoop loop(config);
    const double weight = StubRobot::kMass * StubRobot::kGravity;
    loop.forces_override = std::array<double, 2>{0.8 * weight, 0.2 * weight};
    loop.run(0.1, 1.0);  // walking, in the first double support
    EXPECT_EQ(loop.controller.data().foot_force.height_difference, 0.0) << in_stops;
    loop.controller.requestStop();
    loop.run(0.05, 1.0);
    ASSERT_TRUE(loop.controller.stopping());
    const double moved = std::abs(loop.controller.data().foot_force.height_difference);
    if (in_stops) {
      EXPECT_GT(moved, 1e-5) << "the uneven load moves the holds";
    } else {
      EXPECT_EQ(moved, 0.0);
    }
  }
}

// The IMU turned by `angle` about x in the first double support, the soles loaded 80/20 where
// the command shares them otherwise. 0.08 rad is past max_imu_offset (0.05) and short of the
// 10 deg of the disagreement: imu_offset is raised (the tilted estimate also finds the start's
// ground too steep: either stops the walk), the foot force control's height difference keeps
// following the loads, and the soles' tilts leak back toward zero (the holds tilt in the
// estimate's frame; the loads are swapped then). 0.25 rad: the IMU and the leg odometry disagree,
// and from then on the control no longer moves the holds.
TEST(WalkControllerSafeStop, AnImuOffsetEndsTheSoleTiltsAndADisagreementTheFootForceControl) {
  for (const double angle : {0.08, 0.25}) {
    WalkControllerConfig config = StubLoop::configFor(Strategy::online_planning);
    config.foot_force.enabled = true;
    StubLoop loop(config);
    const double weight = StubRobot::kMass * StubRobot::kGravity;
    loop.forces_override = std::array<double, 2>{0.8 * weight, 0.2 * weight};
    loop.run(0.05, 1.0);
    const FootForceState& offsets = loop.controller.data().foot_force;
    const auto tilts = [&] { return offsets.tilt[0].norm() + offsets.tilt[1].norm(); };
    ASSERT_GT(tilts(), 1e-3) << "the soles tilt first";
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()));
    std::optional<FootForceState> at_disagreement;  // the offsets when it was found
    double tilts_at_offset = -1.0;                  // their size when imu_offset was raised
    double difference_at_offset = 0.0;              // and the height difference then [m]
    for (int i = 0; i < 1500; ++i) {
      SensorReadings sensors = loop.sensors();
      sensors.imu_orientation = turn * sensors.imu_orientation;
      loop.controller.tick(sensors, 1.0);
      const HazardSet seen = loop.controller.safety().seen;
      if ((seen & bit(Hazard::imu_odometry_disagreement)) != 0 && !at_disagreement) {
        at_disagreement = offsets;
      }
      if ((seen & bit(Hazard::imu_offset)) != 0 && tilts_at_offset < 0.0) {
        tilts_at_offset = tilts();
        difference_at_offset = offsets.height_difference;
        loop.forces_override = std::array<double, 2>{0.2 * weight, 0.8 * weight};  // swapped
      }
      loop.time += SyntheticWalk::kPeriod;
    }
    ASSERT_TRUE(loop.controller.stopping()) << angle;
    if (angle < config.safety.imu_disagreement) {
      ASSERT_GT(tilts_at_offset, 0.0) << "imu_offset is raised";
      EXPECT_EQ(loop.controller.safety().seen & bit(Hazard::imu_odometry_disagreement), 0u);
      // Only the leak acts on the tilts from then on: down by e^(-t / T_l) or more.
      EXPECT_LT(tilts(), 1e-3 * tilts_at_offset);
      EXPECT_GT(std::abs(offsets.height_difference - difference_at_offset), 1e-3)
          << "the loads, then swapped, still move it";
    } else {
      ASSERT_TRUE(at_disagreement.has_value());
      EXPECT_EQ(offsets.height_difference, at_disagreement->height_difference);
      EXPECT_EQ(offsets.tilt, at_disagreement->tilt);
    }
  }
}

// A swing sole that never lands: the step ends after its wait, the landing is missed after
// safety.touch_down_deadline (here shorter than the double support), and the walk stops there;
// with safe_stop off it is only logged. With a deadline past the double support, the landing
// is missed at the next take-off.
// Drives that deliver `shortfall` [N m] less than each command: beyond actuator_deficit for
// actuator_deficit_time the controller stops the walk (standing, in the first double support);
// within it, nothing is raised.
TEST(WalkControllerSafeStop, DrivesShortOfTheirCommandsStopTheWalk) {
  const WalkControllerConfig config = StubLoop::configFor(Strategy::online_planning);
  const double period = SyntheticWalk::kPeriod;
  const auto run = [&](double shortfall) {
    StubLoop loop(config);
    double first = -1.0;  // first tick the hazard is raised [s]
    for (int i = 0; i < 200; ++i) {
      SensorReadings sensors = loop.sensors();
      sensors.joint_torque.array() -= shortfall;
      loop.controller.tick(sensors, 1.0);
      if ((loop.controller.log().hazards & bit(Hazard::actuator_deficit)) != 0 && first < 0.0) {
        first = loop.time;
      }
      loop.time += period;
    }
    return std::make_pair(
        first, loop.controller.stopping() ? loop.controller.stopReason() : Hazard::stop_requested);
  };
  const auto [found_at, reason] = run(2.0 * config.safety.actuator_deficit);
  EXPECT_NEAR(found_at, config.safety.actuator_deficit_time + period, 1.5 * period);
  EXPECT_EQ(reason, Hazard::actuator_deficit);
  const auto [never, none] = run(0.5 * config.safety.actuator_deficit);
  EXPECT_LT(never, 0.0);
  EXPECT_EQ(none, Hazard::stop_requested) << "not stopping";
}

TEST(WalkControllerSafeStop, AMissedTouchDownStopsTheWalk) {
  constexpr double kShortDeadline = 0.1;  // [s], a third of the double support
  for (const bool safe_stop : {true, false}) {
    WalkControllerConfig config = StubLoop::configFor(Strategy::time_rescaling);
    config.safety.safe_stop = safe_stop;
    config.safety.touch_down_deadline = kShortDeadline;
    StubLoop loop(config);
    loop.landing = Landing::never;
    loop.run(2.5, 1.0);
    double missed_at = -1.0;
    for (const TickLog& log : loop.logs) {
      if ((log.hazards & bit(Hazard::missed_touch_down)) != 0 && missed_at < 0.0) {
        missed_at = log.time;
      }
    }
    const double step_end =
        SyntheticWalk::takeOff(0) + SyntheticWalk::kSingleSupport + config.touch_down_wait;
    EXPECT_NEAR(missed_at, step_end + config.safety.touch_down_deadline, 3e-3) << safe_stop;
    EXPECT_EQ(loop.controller.stopping(), safe_stop);
    if (safe_stop) {
      EXPECT_EQ(loop.controller.stopReason(), Hazard::missed_touch_down);
      EXPECT_EQ(loop.controller.stepsCompleted(), 1);
    } else {
      EXPECT_GT(loop.controller.stepsCompleted(), 1);
    }
  }
  WalkControllerConfig config = StubLoop::configFor(Strategy::time_rescaling);
  config.safety.touch_down_deadline = 1.0;
  StubLoop loop(config);
  loop.landing = Landing::never;
  loop.run(2.5, 1.0);
  double missed_at = -1.0, second_take_off = -1.0;
  for (const TickLog& log : loop.logs) {
    if ((log.hazards & bit(Hazard::missed_touch_down)) != 0 && missed_at < 0.0) {
      missed_at = log.time;
    }
    if (log.step == 1 && second_take_off < 0.0) second_take_off = log.time;
  }
  ASSERT_GT(second_take_off, 0.0);
  EXPECT_NEAR(missed_at, second_take_off, 1.5e-3);
}

// The stop's ticks allocate nothing either, in both strategies and with the planned transfer.
TEST(WalkControllerSafeStop, StoppingAllocatesNothing) {
  std::vector<WalkControllerConfig> configs(3, StubLoop::configFor(Strategy::online_planning));
  configs[0].strategy = Strategy::time_rescaling;
  configs[2].double_support = DoubleSupportReference::planned;
  for (const WalkControllerConfig& config : configs) {
    StubLoop loop(config);
    loop.run(SyntheticWalk::takeOff(0) + 0.1, 1.0, /*keep_logs=*/false);
    exorehab::testing::CountAllocations count;
    loop.controller.requestStop();
    for (int i = 0; i < 2000; ++i) {
      count.pause();
      const SensorReadings sensors = loop.sensors();
      count.resume();
      loop.controller.tick(sensors, 1.0);
      count.pause();
      loop.time += SyntheticWalk::kPeriod;
      count.resume();
    }
    EXPECT_EQ(count.news() + count.mallocs(), 0) << toString(config.strategy);
    EXPECT_TRUE(loop.controller.stopped());
  }
}

// The configuration is checked when the controller is built.
TEST(WalkControllerConfigChecks, RefusesBadSettings) {
  const WalkReference walk = exorehab::testing::makeSyntheticWalk();
  StubRobot a, b;
  const Eigen::VectorXd start = exorehab::testing::syntheticStart();
  const auto builds = [&](const WalkControllerConfig& config) {
    try {
      WalkController controller(config, a, b, walk, start);
      return true;
    } catch (const std::invalid_argument&) {
      return false;
    }
  };
  EXPECT_TRUE(builds(WalkControllerConfig{}));
  WalkControllerConfig config;
  config.planned_transfer.corridor_half_width = 0.0;
  EXPECT_FALSE(builds(config));
  config = {};
  config.planned_transfer.pace_max = config.planned_transfer.pace_min;
  EXPECT_FALSE(builds(config));
  config = {};
  config.feedforward_min_load_share = 0.6;
  EXPECT_FALSE(builds(config));
  config = {};
  config.pace_min = 0.0;
  EXPECT_FALSE(builds(config));
  WalkReference empty = walk;
  empty.phases.clear();
  EXPECT_THROW(WalkController(WalkControllerConfig{}, a, b, empty, start), std::invalid_argument);
}

}  // namespace
