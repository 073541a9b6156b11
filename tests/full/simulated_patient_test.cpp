// The simulated patient's torques on the swing leg: the saturated PD toward their own point of
// the path, checked against the law recomputed here from the nominal trajectory; the reaction
// delay, the effort variations, the adaptive behaviour, the per-joint caps, and the across-path
// torques' directions on the MuJoCo model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulated_patient.hpp"
#include "exorehab/sim/simulator.hpp"

namespace {

using exorehab::control::Side;
using exorehab::guide::ArcLengthPath;
using exorehab::guide::Vector6d;
using exorehab::sim::EffortVariation;
using exorehab::sim::PatientBehaviour;
using exorehab::sim::SimulatedPatient;
using exorehab::sim::SimulatedPatientGains;
using Vector12 = SimulatedPatient::Vector12;

constexpr double kPeriod = 0.001;  // [s], the walk's control period

// A swing of 0.9 s from rest to rest: each joint moves by its amplitude along a raised cosine.
ArcLengthPath swingPath() {
  constexpr int kSamples = 91;
  constexpr double kSamplePeriod = 0.01;  // [s]
  const Vector6d amplitude = (Vector6d() << 0.5, 0.05, -0.03, 0.9, -0.2, 0.02).finished();
  exorehab::guide::JointSamples samples(6, kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const double phase = std::numbers::pi * k / (kSamples - 1);
    samples.col(k) = amplitude * 0.5 * (1.0 - std::cos(phase));
  }
  return ArcLengthPath::fromSamples(kSamplePeriod, samples);
}

// 12-joint vector with `leg` on the joints of `side` and `other` elsewhere.
Vector12 onLeg(Side side, const Vector6d& leg, double other = 0.0) {
  Vector12 all = Vector12::Constant(other);
  all.segment<6>(6 * static_cast<int>(side)) = leg;
  return all;
}

// The state of the leg at tick k of the test sequences: near the path, wobbling.
Vector6d wobblingPosition(const ArcLengthPath& path, int k) {
  return path.trajectory(0.7 * k * kPeriod) + Vector6d::Constant(0.02 * std::sin(0.05 * k));
}
Vector6d wobblingVelocity(int k) {
  return Vector6d::Constant(0.3 * std::cos(0.03 * k));
}

TEST(SimulatedPatient, TorqueLawMatchesTheNominalTrajectoryWithDelayAndAcrossPathTorques) {
  const ArcLengthPath path = swingPath();
  SimulatedPatientGains gains;
  gains.reaction_delay = 0.005;  // 5 ticks
  gains.sideways_torque = 3.0;
  gains.lift_torque = 2.0;
  gains.torque_limit = {40.0, 40.0, 40.0, 12.0, 40.0, 40.0};
  constexpr double kRatio = 0.8;
  constexpr int kDelay = 5;
  SimulatedPatient patient(gains, kPeriod, 1);
  ASSERT_EQ(patient.delayTicks(), kDelay);
  patient.startStep(path, Side::right, kRatio);
  const Vector6d across = (Vector6d() << 2.0, 3.0, 0.0, 2.0, 0.0, 0.0).finished();
  double clock = 0.0;
  int saturated = 0;
  for (int k = 0; k < 1400; ++k) {  // runs past the path's end (0.9 s at 0.8x: 1125 ticks)
    patient.tick(onLeg(Side::right, wobblingPosition(path, k), 9.0),
                 onLeg(Side::right, wobblingVelocity(k), 9.0), true);
    // Independently: the point T_sw(tau_p) of the nominal trajectory and its unit direction.
    clock += kRatio * kPeriod;
    const double tau = std::min(clock, path.duration());
    const Vector6d point = path.trajectory(tau);
    const Vector6d velocity = clock < path.duration()
                                  ? Vector6d(kRatio * path.trajectoryVelocity(tau))
                                  : Vector6d::Zero();
    const int seen = std::max(k - kDelay, 0);
    for (int i = 0; i < 6; ++i) {
      const double raw = gains.stiffness * (point[i] - wobblingPosition(path, seen)[i]) +
                         gains.damping * (velocity[i] - wobblingVelocity(seen)[i]) + across[i];
      const double cap = gains.torque_limit[static_cast<std::size_t>(i)];
      saturated += std::abs(raw) > cap;
      EXPECT_NEAR(patient.torques()[6 + i], std::clamp(raw, -cap, cap), 1e-6) << k << " " << i;
      EXPECT_EQ(patient.torques()[i], 0.0) << "the support leg gets no torque";
    }
    ASSERT_NEAR(patient.clock(), clock, 1e-12);
    EXPECT_EQ(patient.largestTorque(), patient.torques().cwiseAbs().maxCoeff());
  }
  EXPECT_GT(saturated, 0) << "the knee's cap of 12 N m was never reached: the test is too soft";
  patient.tick(Vector12::Zero(), Vector12::Zero(), false);
  EXPECT_EQ(patient.largestTorque(), 0.0) << "no torque when not driving";
}

// Each joint saturates at its own cap, with the sign of the PD's pull.
TEST(SimulatedPatient, EachJointSaturatesAtItsOwnCap) {
  const ArcLengthPath path = swingPath();
  SimulatedPatientGains gains;
  gains.stiffness = 1e5;
  gains.torque_limit = {30.0, 5.0, 7.0, 25.0, 11.0, 3.0};
  SimulatedPatient patient(gains, kPeriod, 1);
  patient.startStep(path, Side::left, 1.0);
  // The leg 1 rad off the start of the path on every joint, alternately above and below.
  const Vector6d off = (Vector6d() << 1, -1, 1, -1, 1, -1).finished();
  for (int k = 0; k < 3; ++k) patient.tick(onLeg(Side::left, off), Vector12::Zero(), true);
  for (int i = 0; i < 6; ++i) {
    const double cap = gains.torque_limit[static_cast<std::size_t>(i)];
    EXPECT_EQ(patient.torques()[i], -off[i] * cap) << "joint " << i;
  }
  EXPECT_EQ(patient.largestTorque(), 30.0);
}

// Once the patient's point rests at the path's end, a delayed patient's torques are the prompt
// patient's, exactly `delay` ticks later.
TEST(SimulatedPatient, ReactionDelayShiftsTheTorquesByItsTicks) {
  const ArcLengthPath path = swingPath();
  SimulatedPatientGains prompt_gains;
  SimulatedPatientGains delayed_gains;
  delayed_gains.reaction_delay = 0.023;
  constexpr int kDelay = 23;
  SimulatedPatient prompt(prompt_gains, kPeriod, 1);
  SimulatedPatient delayed(delayed_gains, kPeriod, 1);
  ASSERT_EQ(delayed.delayTicks(), kDelay);
  constexpr double kFastRatio = 100.0;  // the point reaches the path's end in 9 ticks
  prompt.startStep(path, Side::left, kFastRatio);
  delayed.startStep(path, Side::left, kFastRatio);
  std::vector<Vector12> prompt_torques, delayed_torques;
  for (int k = 0; k < 300; ++k) {
    const Vector12 q = onLeg(Side::left, wobblingPosition(path, k));
    const Vector12 v = onLeg(Side::left, wobblingVelocity(k));
    prompt.tick(q, v, true);
    delayed.tick(q, v, true);
    prompt_torques.push_back(prompt.torques());
    delayed_torques.push_back(delayed.torques());
  }
  const int at_rest = static_cast<int>(std::ceil(path.duration() / (kFastRatio * kPeriod)));
  int compared = 0;
  for (int k = at_rest + kDelay; k < 300; ++k) {
    EXPECT_EQ(delayed_torques[static_cast<std::size_t>(k)],
              prompt_torques[static_cast<std::size_t>(k - kDelay)])
        << k;
    ++compared;
  }
  EXPECT_GT(compared, 200);
  // And it is a real shift: the prompt sequence is not constant over the delay.
  EXPECT_NE(prompt_torques[200], prompt_torques[200 - kDelay]);
}

// Ramp: the ratio is R - ramp / 2 at take-off and R + ramp / 2 at the path's end; the clock
// obeys dtau/dt = b + a tau (a = ramp / T, b = R - ramp / 2), so it reaches T at
// t = ln(1 + a T / b) / a.
TEST(SimulatedPatient, RampGoesFromBelowToAboveTheStepRatio) {
  const ArcLengthPath path = swingPath();
  SimulatedPatientGains gains;
  gains.effort_variation = EffortVariation::ramp;
  gains.effort_ramp = 0.6;
  constexpr double kRatio = 1.1;
  SimulatedPatient patient(gains, kPeriod, 1);
  patient.startStep(path, Side::left, kRatio);
  patient.tick(Vector12::Zero(), Vector12::Zero(), true);
  EXPECT_DOUBLE_EQ(patient.paceRatio(), kRatio - 0.3) << "at take-off";
  int ticks = 1;
  double last_ratio = patient.paceRatio();
  while (patient.clock() < path.duration() && ticks < 10000) {
    last_ratio = patient.paceRatio();
    patient.tick(Vector12::Zero(), Vector12::Zero(), true);
    ++ticks;
  }
  const double slope_per_tick = gains.effort_ramp * (kRatio + 0.3) * kPeriod / path.duration();
  EXPECT_NEAR(last_ratio, kRatio + 0.3, 2 * slope_per_tick) << "at the path's end";
  const double a = gains.effort_ramp / path.duration();
  const double b = kRatio - 0.3;
  const double reach = std::log(1.0 + a * path.duration() / b) / a;  // [s]
  EXPECT_NEAR(ticks * kPeriod, reach, 2 * kPeriod);

  // A ramp reaching below the minimum ratio is held at it.
  SimulatedPatient slow(gains, kPeriod, 1);
  slow.startStep(path, Side::left, 0.2);
  slow.tick(Vector12::Zero(), Vector12::Zero(), true);
  EXPECT_EQ(slow.paceRatio(), SimulatedPatient::kMinimumPaceRatio);
}

// The pace ratios of `ticks` driving ticks of one step.
std::vector<double> walkRatios(std::uint64_t seed, double ratio, int ticks) {
  static const ArcLengthPath path = swingPath();
  SimulatedPatientGains gains;
  gains.effort_variation = EffortVariation::random_walk;
  gains.effort_walk_std = 0.5;
  SimulatedPatient patient(gains, kPeriod, seed);
  patient.startStep(path, Side::left, ratio);
  std::vector<double> ratios;
  for (int k = 0; k < ticks; ++k) {
    patient.tick(Vector12::Zero(), Vector12::Zero(), true);
    ratios.push_back(patient.paceRatio());
  }
  return ratios;
}

TEST(SimulatedPatient, RandomWalkIsSeededAndSpreadsLikeTheSquareRootOfTime) {
  EXPECT_EQ(walkRatios(3, 1.0, 500), walkRatios(3, 1.0, 500));
  EXPECT_NE(walkRatios(3, 1.0, 500), walkRatios(4, 1.0, 500));
  // Over many seeds, the standard deviation of r - R at t is effort_walk_std sqrt(t). A ratio of
  // 5 keeps the walk away from the minimum ratio.
  constexpr int kSeeds = 400;
  constexpr int kEarly = 50, kLate = 200;  // [ticks]
  double sum_early = 0.0, sum_late = 0.0;
  for (std::uint64_t seed = 0; seed < kSeeds; ++seed) {
    const std::vector<double> r = walkRatios(seed, 5.0, kLate);
    sum_early += std::pow(r[kEarly - 1] - 5.0, 2);
    sum_late += std::pow(r[kLate - 1] - 5.0, 2);
  }
  const double spread_early = std::sqrt(sum_early / kSeeds);
  const double spread_late = std::sqrt(sum_late / kSeeds);
  // 400 samples: the estimated deviation is within about 3.5 % (1 sigma) of the true one.
  EXPECT_NEAR(spread_early, 0.5 * std::sqrt(kEarly * kPeriod), 0.15 * spread_early);
  EXPECT_NEAR(spread_late, 0.5 * std::sqrt(kLate * kPeriod), 0.15 * spread_late);
  EXPECT_NEAR(spread_late / spread_early, 2.0, 0.3);
}

// Held back at the take-off posture, the adaptive patient's clock falls behind the insistent
// one's; with the leg ahead of their point (no lag) the two are the same patient.
TEST(SimulatedPatient, AdaptivePatientEasesOnlyWhileTheLegLags) {
  const ArcLengthPath path = swingPath();
  SimulatedPatientGains insistent_gains;
  SimulatedPatientGains adaptive_gains;
  adaptive_gains.behaviour = PatientBehaviour::adaptive;
  SimulatedPatient insistent(insistent_gains, kPeriod, 1);
  SimulatedPatient adaptive(adaptive_gains, kPeriod, 1);
  insistent.startStep(path, Side::right, 1.0);
  adaptive.startStep(path, Side::right, 1.0);
  const Vector12 held = onLeg(Side::right, path.trajectory(0.0));
  for (int k = 0; k < 300; ++k) {
    insistent.tick(held, Vector12::Zero(), true);
    adaptive.tick(held, Vector12::Zero(), true);
  }
  EXPECT_GT(adaptive.lag(), 0.0);
  EXPECT_LT(adaptive.paceRatio(), 1.0);
  EXPECT_LT(adaptive.clock(), 0.9 * insistent.clock());

  // The easing follows its first-order recursion toward 1 / (1 + gain lag), lag of each tick.
  const double smoothing = kPeriod / (adaptive_gains.adaptive_time + kPeriod);
  double easing = adaptive.paceRatio();
  for (int k = 0; k < 100; ++k) {
    easing += smoothing * (1.0 / (1.0 + adaptive_gains.adaptive_gain * adaptive.lag()) - easing);
    adaptive.tick(held, Vector12::Zero(), true);
    ASSERT_NEAR(adaptive.paceRatio(), easing, 1e-12) << k;
  }

  insistent.startStep(path, Side::right, 1.0);
  adaptive.startStep(path, Side::right, 1.0);
  constexpr double kLead = 0.05;  // the leg 50 ms of nominal time ahead of the point [s]
  for (int k = 1; k * kPeriod < path.duration() - kLead; ++k) {
    const Vector12 ahead = onLeg(Side::right, path.trajectory(k * kPeriod + kLead));
    insistent.tick(ahead, Vector12::Zero(), true);
    adaptive.tick(ahead, Vector12::Zero(), true);
    ASSERT_EQ(adaptive.lag(), 0.0) << k;
    ASSERT_EQ(adaptive.clock(), insistent.clock()) << k;
    ASSERT_EQ(adaptive.torques(), insistent.torques()) << k;
  }
}

// Every option at once (delay, random walk, adaptive, across-path torques): tick() and
// startStep() allocate nothing.
TEST(SimulatedPatient, TicksAllocateNothing) {
  const ArcLengthPath path = swingPath();
  SimulatedPatientGains gains;
  gains.behaviour = PatientBehaviour::adaptive;
  gains.reaction_delay = 0.2;
  gains.effort_variation = EffortVariation::random_walk;
  gains.effort_walk_std = 0.3;
  gains.sideways_torque = 2.0;
  gains.lift_torque = 1.0;
  SimulatedPatient patient(gains, kPeriod, 5);
  double sink = 0.0;
  exorehab::testing::CountAllocations count;
  for (int step = 0; step < 3; ++step) {
    patient.startStep(path, step % 2 == 0 ? Side::left : Side::right, 0.9);
    for (int k = 0; k < 1000; ++k) {
      const Vector12 q = Vector12::Constant(0.01 * std::sin(0.01 * k));
      patient.tick(q, Vector12::Zero(), k % 100 != 0);
      sink += patient.largestTorque();
    }
  }
  const long news = count.news();
  const long mallocs = count.mallocs();
  count.pause();
  EXPECT_EQ(news, 0);
  EXPECT_EQ(mallocs, 0);
  EXPECT_GT(sink, 0.0);
}

TEST(SimulatedPatient, RefusesBadGainsNamingTheField) {
  const std::pair<void (*)(SimulatedPatientGains&), const char*> cases[] = {
      {[](SimulatedPatientGains& g) { g.reaction_delay = -0.1; }, "reaction_delay"},
      {[](SimulatedPatientGains& g) { g.reaction_delay = 100.0; }, "reaction_delay"},
      {[](SimulatedPatientGains& g) { g.torque_limit[3] = -1.0; }, "torque_limit"},
      {[](SimulatedPatientGains& g) { g.adaptive_time = std::nan(""); }, "adaptive_time"},
      {[](SimulatedPatientGains& g) { g.sideways_torque = INFINITY; }, "sideways_torque"},
  };
  for (const auto& [spoil, field] : cases) {
    SimulatedPatientGains gains;
    spoil(gains);
    try {
      SimulatedPatient patient(gains, kPeriod, 1);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

// On the MuJoCo model, held in the air with no exoskeleton torque: the sideways torque alone
// moves the swing sole outward (away from the pelvis, +y on the left, -y on the right), the lift
// torque alone flexes the hip and the knee and raises the sole, each relative to the same plant
// with no patient torque.
struct SwingLeg {
  double lateral = 0.0;      // sole y - pelvis y [m]
  double vertical = 0.0;     // sole z - pelvis z [m]
  double hip_flexion = 0.0;  // [rad]
  double knee = 0.0;         // [rad]
};

SwingLeg swingLegAfterPatientTorque(Side swing, double sideways, double lift) {
  exorehab::model::ModelParameters parameters;
  exorehab::sim::SimulatorConfig config;
  config.noise = exorehab::sim::SensorNoise::none(1);
  exorehab::sim::Simulator simulator(parameters, config);
  Eigen::VectorXd q = exorehab::model::standingConfiguration(parameters);
  constexpr double kInTheAir = 0.5;  // [m] above the standing height: no contact for 0.3 s
  q[2] += kInTheAir;
  simulator.reset(q, Eigen::VectorXd::Zero(18));
  SimulatedPatientGains gains;
  gains.stiffness = 0.0;  // the across-path torques only
  gains.damping = 0.0;
  gains.sideways_torque = sideways;
  gains.lift_torque = lift;
  SimulatedPatient patient(gains, config.control_period, 1);
  const ArcLengthPath path = swingPath();
  patient.startStep(path, swing, 1.0);
  constexpr int kTicks = 200;  // 0.2 s
  for (int k = 0; k < kTicks; ++k) {
    const auto& truth = simulator.truth();
    patient.tick(truth.q.segment<12>(7), truth.v.segment<12>(6), true);
    simulator.setPatientTorques(patient.torques());
    simulator.step();
  }
  const auto& truth = simulator.truth();
  const int side = static_cast<int>(swing);
  const Eigen::Vector3d sole = truth.sole_position[static_cast<std::size_t>(side)];
  return {sole.y() - truth.q[1], sole.z() - truth.q[2], truth.q[7 + 6 * side],
          truth.q[7 + 6 * side + 3]};
}

TEST(SimulatedPatient, SidewaysTorqueMovesTheFootOutwardAndLiftTorqueMovesItUp) {
  constexpr double kTorque = 10.0;  // [N m]
  for (const Side side : {Side::left, Side::right}) {
    const double outward = side == Side::left ? 1.0 : -1.0;  // world y of "outward"
    const SwingLeg rest = swingLegAfterPatientTorque(side, 0.0, 0.0);
    const SwingLeg sideways = swingLegAfterPatientTorque(side, kTorque, 0.0);
    const SwingLeg lifted = swingLegAfterPatientTorque(side, 0.0, kTorque);
    EXPECT_GT(outward * (sideways.lateral - rest.lateral), 0.01) << static_cast<int>(side);
    EXPECT_GT(lifted.hip_flexion - rest.hip_flexion, 0.05) << static_cast<int>(side);
    EXPECT_GT(lifted.knee - rest.knee, 0.05) << static_cast<int>(side);
    EXPECT_GT(lifted.vertical - rest.vertical, 0.005) << static_cast<int>(side);
  }
}

}  // namespace
