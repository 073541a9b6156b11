// The safe stop on the MuJoCo plant (docs/safety.md): a practitioner presses stop in the middle
// of a single support; the step ends, the robot comes to rest over both feet and stands, for
// both strategies. Physics is the reference: the simulator's CoM, contacts and sole frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "exorehab/control/joint_names.hpp"
#include "exorehab/sim/walk_runner.hpp"
#include "six_step_walk.hpp"

namespace {

using namespace exorehab;
using exorehab::testing::recordLastTick;
using exorehab::testing::sixStepWalk;

/// How far (m) the point p lies outside the box covering both soles' frames (sole half-length
/// and half-width taken generously: the frames are the soles' reference points).
double outsideFeet(const Eigen::Vector2d& p, const std::array<Eigen::Vector3d, 2>& soles) {
  constexpr double kRoom = 0.15;  // the soles' extent around their frames [m]
  const double x_min = std::min(soles[0].x(), soles[1].x()) - kRoom;
  const double x_max = std::max(soles[0].x(), soles[1].x()) + kRoom;
  const double y_min = std::min(soles[0].y(), soles[1].y()) - kRoom;
  const double y_max = std::max(soles[0].y(), soles[1].y()) + kRoom;
  const double dx = std::max({x_min - p.x(), 0.0, p.x() - x_max});
  const double dy = std::max({y_min - p.y(), 0.0, p.y() - y_max});
  return std::hypot(dx, dy);
}

TEST(SafeStop, AStopPressedInTheFourthStepEndsItAndTheRobotStandsOnBothFeet) {
  for (const control::Strategy strategy :
       {control::Strategy::online_planning, control::Strategy::time_rescaling}) {
    sim::WalkSetup setup;
    setup.controller.strategy = strategy;
    setup.pace = sim::parsePace("nominal");
    setup.keep_log = false;
    constexpr int kStoppedStep = 3;        // the fourth single support
    constexpr double kIntoTheStep = 0.45;  // [s] after its take-off: mid single support
    double step_start = -1.0;
    double pressed_at = -1.0;
    sim::TickRow last;
    setup.on_tick = [&](const sim::TickRow& row, sim::WalkInput& input) {
      const bool in_step =
          row.log.phase == control::PhaseKind::single_support && row.log.step == kStoppedStep;
      if (in_step && step_start < 0.0) step_start = row.log.time;
      if (in_step && pressed_at < 0.0 && row.log.time - step_start >= kIntoTheStep) {
        input.stop = true;
        pressed_at = row.log.time;
      }
      last = row;
      return true;
    };
    const sim::WalkResult r = sim::runWalk(setup);
    const char* name = control::toString(strategy);
    ASSERT_GT(pressed_at, 0.0) << name;
    EXPECT_EQ(r.fall, sim::FallReason::none) << name << " fell at " << r.fall_time;
    EXPECT_TRUE(r.stopped_safely) << name;
    EXPECT_FALSE(r.completed) << name;
    EXPECT_EQ(r.steps_completed, kStoppedStep + 1) << name;
    EXPECT_EQ(r.stop_reason, control::Hazard::stop_requested) << name;
    EXPECT_NEAR(r.stop_time, pressed_at, 2.5e-3) << name;
    EXPECT_LT(r.fall_warning_time, 0.0) << name << ": a pressed stop warns of no fall";
    // Standing at the end: both soles on the ground, the CoM over them and still.
    EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]) << name;
    EXPECT_LT(outsideFeet(last.com_truth.head<2>(), last.sole_truth), 1e-9) << name;
    EXPECT_EQ(last.log.status, control::TickStatus::stopped) << name;
  }
}

/// That walk with the sensor faults `faults`.
sim::WalkResult faultyWalk(const sim::SensorFaults& faults) {
  sim::WalkSetup setup = sixStepWalk();
  setup.simulator.faults.sensors = faults;
  return sim::runWalk(setup);
}

// NaN readings: a burst shorter than safety.sensor_hold_time is bridged by the last safe
// torques and the walk completes; a longer one loses the sensors, warns of a fall, and the walk
// stops once the readings are back. A tilted IMU attitude (0.25 rad, past the 10 deg the
// support sole may tilt) stops the walk and disagrees with the leg odometry.
TEST(SafeStop, SensorFaultsAreBridgedOrStopTheWalk) {
  constexpr double kStart = 3.0;  // [s], the second single support
  const control::SafetyConfig safety;
  sim::SensorFaults brief;
  brief.nan_burst.window = {kStart, 0.5 * safety.sensor_hold_time};
  const sim::WalkResult bridged = faultyWalk(brief);
  EXPECT_TRUE(bridged.completed);
  EXPECT_EQ(bridged.hazards_seen, control::bit(control::Hazard::sensor_invalid));

  sim::SensorFaults lasting;
  lasting.nan_burst.window = {kStart, 2.5 * safety.sensor_hold_time};
  const sim::WalkResult lost = faultyWalk(lasting);
  EXPECT_TRUE(lost.stopped_safely) << "fell: " << sim::toString(lost.fall);
  EXPECT_EQ(lost.stop_reason, control::Hazard::sensors_lost);
  EXPECT_NEAR(lost.stop_time, kStart + safety.sensor_hold_time, 2.5e-3);
  EXPECT_NEAR(lost.fall_warning_time, lost.stop_time, 1e-9);

  sim::SensorFaults tilted;
  tilted.imu_bias = {0.25, sim::FaultAxis::x, kStart};
  const sim::WalkResult disagreeing = faultyWalk(tilted);
  EXPECT_TRUE(disagreeing.stopped_safely) << "fell: " << sim::toString(disagreeing.fall);
  // Both IMU detectors find it: the offset learning the tilt moves past max_imu_offset_change
  // (imu_offset), and the support sole seen through the attitude tilts past 10 deg (the
  // disagreement, and with it the fall warning). Which is first is a matter of milliseconds:
  // imu_offset before the foot force control acted in the walking double supports, the
  // disagreement since.
  EXPECT_TRUE(disagreeing.stop_reason == control::Hazard::imu_offset ||
              disagreeing.stop_reason == control::Hazard::imu_odometry_disagreement)
      << control::toString(disagreeing.stop_reason);
  EXPECT_NE(disagreeing.hazards_seen & control::bit(control::Hazard::imu_odometry_disagreement),
            0u);
  EXPECT_NE(disagreeing.hazards_seen & control::bit(control::Hazard::imu_offset), 0u);
  EXPECT_GT(disagreeing.fall_warning_time, kStart + safety.imu_disagreement_time);
  EXPECT_GT(disagreeing.stop_time, kStart);
  EXPECT_LT(disagreeing.stop_time, kStart + 0.2);
}

/// A 6-step OP walk whose `group` of sensors alone reads NaN for `duration` [s] from `start`
/// [s], that group coasted at most `coast_time` [s] (the other group at its default).
sim::WalkResult burstWalk(sim::SensorGroup group, double start, double duration,
                          double coast_time) {
  sim::WalkSetup setup = sixStepWalk();
  setup.simulator.faults.sensors.nan_burst = {group, {start, duration}};
  control::SafetyConfig& safety = setup.controller.safety;
  (group == sim::SensorGroup::imu ? safety.imu_coast_time : safety.force_coast_time) = coast_time;
  return sim::runWalk(setup);
}

// The IMU, or the soles' force/torque sensors, alone lost for 150 ms: coasted on their last
// readings (the defaults), the walk completes with sensor_invalid its only finding (the soles'
// burst spans the touch-down of step 1, at about 3.16 s: the single support ends at the path's
// end without it, and the landing is read when the readings return, within
// touch_down_deadline); without coasting the burst outlasts the torque hold,
// loses the sensors and stops the walk (or fells it); with a coast shorter than the burst, the
// readings count as implausible once it ends, and the sensors are lost sensor_hold_time later.
TEST(SafeStop, AnImuOrSoleSensorBurstIsCoastedOnItsLastReadings) {
  constexpr double kDuration = 0.15;  // [s]
  const control::SafetyConfig safety;
  ASSERT_GE(safety.imu_coast_time, kDuration);
  ASSERT_GE(safety.force_coast_time, kDuration);
  // The second single support (2.24-3.16 s); for the soles, from its end into the transfer.
  for (const auto& [group, start] :
       {std::pair{sim::SensorGroup::imu, 3.0}, std::pair{sim::SensorGroup::force, 3.1}}) {
    const char* name = sim::toString(group);
    const sim::WalkResult coasted = burstWalk(group, start, kDuration, kDuration + 0.05);
    EXPECT_TRUE(coasted.completed) << name << " fell: " << sim::toString(coasted.fall);
    EXPECT_EQ(coasted.hazards_seen, control::bit(control::Hazard::sensor_invalid)) << name;

    const sim::WalkResult held = burstWalk(group, start, kDuration, 0.0);
    EXPECT_FALSE(held.completed) << name;
    EXPECT_EQ(held.stop_reason, control::Hazard::sensors_lost) << name;
    EXPECT_NEAR(held.stop_time, start + safety.sensor_hold_time, 2.5e-3) << name;

    constexpr double kShortCoast = 0.05;  // [s]
    const sim::WalkResult short_coast = burstWalk(group, start, kDuration, kShortCoast);
    EXPECT_FALSE(short_coast.completed) << name;
    EXPECT_EQ(short_coast.stop_reason, control::Hazard::sensors_lost) << name;
    // Each of the three thresholds (the burst's start, the coast's end, the hold's end) is
    // passed at the tick after it: 3 ms late at most.
    EXPECT_NEAR(short_coast.stop_time, start + kShortCoast + safety.sensor_hold_time, 3.5e-3)
        << name;
  }
}

/// A 6-step OP walk at the nominal pace with `joint`'s drive limited to half its torque, the
/// support-tracking detector at `tracking_error` [rad], the drives' deficit detector at
/// `deficit` [N m] and their capacity check at `capacity_margin` [-] (0: off).
sim::WalkResult halfTorqueWalk(int joint, double tracking_error, double deficit, sim::TickRow& last,
                               double capacity_margin = 0.0) {
  sim::WalkSetup setup = sixStepWalk();
  setup.simulator.faults.actuators.torque_limit = {.joint = joint, .fraction = 0.5};
  setup.controller.safety.support_tracking_error = tracking_error;
  setup.controller.safety.actuator_deficit = deficit;
  setup.controller.safety.drive_capacity_margin = capacity_margin;
  recordLastTick(setup, last);
  return sim::runWalk(setup);
}

// A hip abduction at half its torque cannot hold the pelvis over one leg: with the detectors
// off the walk falls in its first single supports (the swing sole dragged on the ground while
// the step goes on). With the support leg's tracking alone, its lag past support_tracking_error
// stops the walk, the sagging body's touch-down ends that step at once, and the robot stands on
// both feet: the physics (the simulator's contacts and CoM) says so, for either hip. With the
// drives' deficit detector (the defaults), the drive's own reading of what it delivers stops
// the walk sooner, before the joint lags that far, and the robot stands on both feet too. (The
// drives' capacity check is off here: it would stop these walks before their first step.)
TEST(SafeStop, AHipAbductionAtHalfItsTorqueStopsTheWalkInsteadOfFalling) {
  const control::SafetyConfig defaults;
  ASSERT_GT(defaults.support_tracking_error, 0.0);
  ASSERT_GT(defaults.actuator_deficit, 0.0);
  for (const std::size_t side : {std::size_t{0}, std::size_t{1}}) {
    const int joint = static_cast<int>(side * control::kLegJointNames.size() + 1);
    const std::string name = control::jointName(static_cast<std::size_t>(joint));
    ASSERT_NE(name.find("hip_abduction"), std::string::npos);
    sim::TickRow last;
    const sim::WalkResult unwatched = halfTorqueWalk(joint, 0.0, 0.0, last);
    EXPECT_NE(unwatched.fall, sim::FallReason::none) << name;
    const sim::WalkResult tracked =
        halfTorqueWalk(joint, defaults.support_tracking_error, 0.0, last);
    EXPECT_EQ(tracked.fall, sim::FallReason::none) << name << " fell at " << tracked.fall_time;
    EXPECT_TRUE(tracked.stopped_safely) << name;
    EXPECT_EQ(tracked.stop_reason, control::Hazard::support_tracking) << name;
    EXPECT_LT(tracked.steps_completed, 3) << name;
    EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]) << name;
    EXPECT_LT(outsideFeet(last.com_truth.head<2>(), last.sole_truth), 1e-9) << name;

    const sim::WalkResult watched =
        halfTorqueWalk(joint, defaults.support_tracking_error, defaults.actuator_deficit, last);
    EXPECT_EQ(watched.fall, sim::FallReason::none) << name << " fell at " << watched.fall_time;
    EXPECT_TRUE(watched.stopped_safely) << name;
    EXPECT_EQ(watched.stop_reason, control::Hazard::actuator_deficit) << name;
    EXPECT_LT(watched.stop_time, tracked.stop_time) << name;
    EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]) << name;
    EXPECT_LT(outsideFeet(last.com_truth.head<2>(), last.sole_truth), 1e-9) << name;
  }
}

// A drive that loses its torque for 30 ms (within the fault campaign's 5-50 ms) is ridden
// through: the walk completes and no deficit is raised, the joint PD taking the load up again.
TEST(SafeStop, AShortTorqueLossIsRiddenThrough) {
  sim::WalkSetup setup = sixStepWalk();
  setup.simulator.faults.actuators.torque_loss.joint = 3;             // left knee
  setup.simulator.faults.actuators.torque_loss.window = {1.4, 0.03};  // carrying the body
  const sim::WalkResult walk = sim::runWalk(setup);
  EXPECT_TRUE(walk.completed) << sim::toString(walk.fall);
  EXPECT_EQ(walk.hazards_seen & control::bit(control::Hazard::actuator_deficit), 0u);
  // The loss is a deficit all the same: a detector that waited only 20 ms finds it.
  setup.controller.safety.actuator_deficit_time = 0.02;
  const sim::WalkResult impatient = sim::runWalk(setup);
  EXPECT_NE(impatient.hazards_seen & control::bit(control::Hazard::actuator_deficit), 0u);
}

// A knee at half its torque (a drive that reports it derates to 100 of its 200 N m) cannot
// carry a single support at the gait's stance knee flexion: with every other detector on
// (the defaults) but the capacity check, its deficit is found and the walk still falls, the
// stop's transfer loading it further. With the capacity check (the defaults) the walk stops
// before the first step (a left one: the right knee's first single support is the second
// step, yet no step is taken toward it), standing on both feet. A hip flexion at half its torque
// (its single supports need about 40 N m of it) walks to the end, the check never raised.
TEST(SafeStop, ADriveReportingLessThanItsStepNeedsStopsTheWalkBeforeTheStep) {
  const control::SafetyConfig defaults;
  ASSERT_GT(defaults.drive_capacity_margin, 0.0);
  constexpr int kRightKnee = 9;
  ASSERT_EQ(control::jointName(kRightKnee), "right_knee");
  sim::TickRow last;
  const sim::WalkResult unchecked = halfTorqueWalk(kRightKnee, defaults.support_tracking_error,
                                                   defaults.actuator_deficit, last, 0.0);
  EXPECT_NE(unchecked.fall, sim::FallReason::none);
  EXPECT_NE(unchecked.hazards_seen & control::bit(control::Hazard::actuator_deficit), 0u);

  const sim::WalkResult checked =
      halfTorqueWalk(kRightKnee, defaults.support_tracking_error, defaults.actuator_deficit, last,
                     defaults.drive_capacity_margin);
  EXPECT_EQ(checked.fall, sim::FallReason::none) << "fell at " << checked.fall_time;
  EXPECT_TRUE(checked.stopped_safely);
  EXPECT_EQ(checked.stop_reason, control::Hazard::drive_capacity);
  EXPECT_LT(checked.stop_time, 0.01) << "found at the first ticks: the limit is reported";
  EXPECT_EQ(checked.steps_completed, 0);
  EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]);
  EXPECT_LT(outsideFeet(last.com_truth.head<2>(), last.sole_truth), 1e-9);

  constexpr int kLeftHipFlexion = 0;
  const sim::WalkResult strong_enough =
      halfTorqueWalk(kLeftHipFlexion, defaults.support_tracking_error, defaults.actuator_deficit,
                     last, defaults.drive_capacity_margin);
  EXPECT_TRUE(strong_enough.completed) << sim::toString(strong_enough.fall);
  EXPECT_EQ(strong_enough.hazards_seen & control::bit(control::Hazard::drive_capacity), 0u);
}

// A left knee encoder stuck for 2 s from 3 s (the position and rate readings held) is found
// within 21 ms. Read as stuck, the stop cannot be made: the estimator and the joint PD believe
// the knee is where it stuck, and the walk falls (before this release; now it is still not at
// rest when the walk's time is up, `incomplete`). Solved from the loaded sole lying flat
// (safety.solve_stuck_joints, the default), the stop is made and the robot stands on both feet.
TEST(SafeStop, AStuckKneeEncoderIsSolvedFromTheFlatSoleAndTheWalkStops) {
  sim::WalkSetup setup = sixStepWalk();
  setup.simulator.faults.sensors.encoder.joint = 3;  // left knee
  setup.simulator.faults.sensors.encoder.mode = sim::EncoderFaultMode::stuck;
  setup.simulator.faults.sensors.encoder.window = {3.0, 2.0};
  setup.controller.safety.solve_stuck_joints = false;
  sim::TickRow last;
  recordLastTick(setup, last);
  const sim::WalkResult read = sim::runWalk(setup);
  EXPECT_FALSE(read.stopped_safely || read.completed);
  EXPECT_EQ(read.stop_reason, control::Hazard::encoder_stuck);

  setup.controller.safety.solve_stuck_joints = true;
  const sim::WalkResult solved = sim::runWalk(setup);
  EXPECT_EQ(solved.fall, sim::FallReason::none) << "fell at " << solved.fall_time;
  EXPECT_TRUE(solved.stopped_safely);
  EXPECT_EQ(solved.stop_reason, control::Hazard::encoder_stuck);
  EXPECT_LT(solved.stop_time, 3.0 + 0.03);
  EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]);
  EXPECT_LT(outsideFeet(last.com_truth.head<2>(), last.sole_truth), 1e-9);
}

// A slow joint's encoder stuck for 2 s from 3 s (hip abduction, hip rotation, ankle inversion:
// their targets turn at 0.05-0.15 rad/s) is found within 21 ms and the walk stops safely,
// the robot standing. With the former moving speed of 0.3 rad/s none was found so soon (the hip
// rotation not at all: that walk fell).
TEST(SafeStop, ASlowJointsStuckEncoderIsFoundAtOnceAndTheWalkStops) {
  constexpr int kLeftHipAbduction = 1, kLeftHipRotation = 2, kLeftAnkleInversion = 5;
  for (const int joint : {kLeftHipAbduction, kLeftHipRotation, kLeftAnkleInversion}) {
    sim::WalkSetup setup = sixStepWalk();
    setup.simulator.faults.sensors.encoder.joint = joint;
    setup.simulator.faults.sensors.encoder.mode = sim::EncoderFaultMode::stuck;
    setup.simulator.faults.sensors.encoder.window = {3.0, 2.0};
    sim::TickRow last;
    recordLastTick(setup, last);
    const sim::WalkResult found = sim::runWalk(setup);
    const std::string name = control::jointName(static_cast<std::size_t>(joint));
    EXPECT_EQ(found.fall, sim::FallReason::none) << name << " fell at " << found.fall_time;
    EXPECT_TRUE(found.stopped_safely) << name;
    EXPECT_EQ(found.stop_reason, control::Hazard::encoder_stuck) << name;
    EXPECT_LT(found.stop_time, 3.0 + 0.022) << name;
    EXPECT_TRUE(last.contact_truth[0] && last.contact_truth[1]) << name;
    EXPECT_LT(outsideFeet(last.com_truth.head<2>(), last.sole_truth), 1e-9) << name;

    setup.controller.safety.encoder_moving_speed = 0.3;
    const sim::WalkResult former = sim::runWalk(setup);
    EXPECT_FALSE(former.stop_reason == control::Hazard::encoder_stuck &&
                 former.stop_time < 3.0 + 0.03)
        << name << ": found at " << former.stop_time;
  }
}

// A 40 ms glitch of the left knee's encoder: found, the walk stops safely, and once the
// reading has changed at every tick for encoder_recovery_time the knee is read again (its
// distrusted bit is clear at the end). With encoder_recovery_time = 0 it stays distrusted.
TEST(SafeStop, AnEncoderThatComesBackIsReadAgain) {
  constexpr int kLeftKnee = 3;
  for (const double recovery : {0.02, 0.0}) {
    sim::WalkSetup setup = sixStepWalk();
    setup.simulator.faults.sensors.encoder.joint = kLeftKnee;
    setup.simulator.faults.sensors.encoder.mode = sim::EncoderFaultMode::stuck;
    setup.simulator.faults.sensors.encoder.window = {3.0, 0.04};
    setup.controller.safety.encoder_recovery_time = recovery;
    sim::SteppedWalk walk(sim::prepareWalk(setup), setup);
    bool distrusted = false;
    double read_again_at = -1.0;
    while (walk.running()) {
      walk.tick();
      const unsigned stuck = walk.controller().data().safety.stuck_encoders;
      distrusted = distrusted || stuck != 0;
      if (distrusted && stuck == 0 && read_again_at < 0.0) {
        read_again_at = walk.simulator().sensors().time;
      }
    }
    const sim::WalkResult r = walk.result();
    EXPECT_EQ(r.fall, sim::FallReason::none) << recovery << ": fell at " << r.fall_time;
    EXPECT_TRUE(r.stopped_safely) << recovery;
    EXPECT_EQ(r.stop_reason, control::Hazard::encoder_stuck) << recovery;
    EXPECT_TRUE(distrusted) << recovery;
    if (recovery > 0.0) {
      // Back at 3.04 s; changing at every tick from the first reading after it.
      EXPECT_GT(read_again_at, 3.04 + recovery - 2e-3);
      EXPECT_LT(read_again_at, 3.04 + recovery + 3e-3);
    } else {
      EXPECT_LT(read_again_at, 0.0) << "read again at " << read_again_at;
    }
  }
}

// A drifting IMU: the estimator's tilt offset levels the support sole and follows the drift,
// and once it turns the attitude by more than max_imu_offset the walk stops (imu_offset). The
// drift's own angle, rate x t, passes the limit at max_imu_offset / rate; the offset follows it
// with a lag of about imu_tilt_correction_time, so the stop comes within that (and a tick) of
// it, and the robot stands. The offset's change since the first take-off (max_imu_offset_change,
// off for that timing) stops the same drift sooner. Without either detector the same walk
// completes on the offset alone.
TEST(SafeStop, ADriftingImuStopsTheWalkOnceItsCorrectionPassesTheLimit) {
  constexpr double kRate = 0.02;  // [rad/s], pitch: the fault campaign's largest
  const control::SafetyConfig safety;
  const double reached = safety.max_imu_offset / kRate;                     // [s]
  const double lag = sim::WalkSetup{}.controller.imu_tilt_correction_time;  // [s]
  const auto driftingWalk = [](double rate, bool change_checked) {
    sim::WalkSetup setup = sixStepWalk();
    setup.simulator.faults.sensors.imu_drift = {rate, sim::FaultAxis::y, 0.0};
    if (!change_checked) setup.controller.safety.max_imu_offset_change = 0.0;
    return sim::runWalk(setup);
  };
  for (const double rate : {kRate, -kRate}) {
    const sim::WalkResult r = driftingWalk(rate, false);
    EXPECT_TRUE(r.stopped_safely) << rate << " fell: " << sim::toString(r.fall);
    EXPECT_EQ(r.stop_reason, control::Hazard::imu_offset) << rate;
    EXPECT_GT(r.stop_time, reached) << rate;
    EXPECT_LT(r.stop_time, reached + lag + 0.2) << rate;
    const sim::WalkResult sooner = driftingWalk(rate, true);
    EXPECT_TRUE(sooner.stopped_safely) << rate << " fell: " << sim::toString(sooner.fall);
    EXPECT_EQ(sooner.stop_reason, control::Hazard::imu_offset) << rate;
    EXPECT_LT(sooner.stop_time, r.stop_time) << rate;
  }
  sim::WalkSetup unchecked = sixStepWalk();
  unchecked.simulator.faults.sensors.imu_drift = {kRate, sim::FaultAxis::y, 0.0};
  unchecked.controller.safety.max_imu_offset = 0.0;
  unchecked.controller.safety.max_imu_offset_change = 0.0;
  EXPECT_TRUE(sim::runWalk(unchecked).completed);
}

// An IMU bias step during the walk (a pitch of 1.5 max_imu_offset_change at 3 s, under
// max_imu_offset): the offset learns it (time constant imu_tilt_correction_time), and once it
// has turned by max_imu_offset_change from the first take-off's the walk stops (imu_offset)
// and the robot stands. Without that check the same walk walks on with the corrected attitude
// and nothing found.
TEST(SafeStop, AnImuBiasStepDuringTheWalkStopsItOnceTheCorrectionHasMoved) {
  constexpr double kStart = 3.0;  // [s], the second single support
  const control::SafetyConfig safety;
  const double angle = 1.5 * safety.max_imu_offset_change;  // [rad]
  ASSERT_LT(angle, safety.max_imu_offset);
  const double lag = sim::WalkSetup{}.controller.imu_tilt_correction_time;  // [s]
  for (const double sign : {1.0, -1.0}) {
    sim::SensorFaults bias;
    bias.imu_bias = {sign * angle, sim::FaultAxis::y, kStart};
    const sim::WalkResult r = faultyWalk(bias);
    EXPECT_TRUE(r.stopped_safely) << sign << " fell: " << sim::toString(r.fall);
    EXPECT_EQ(r.stop_reason, control::Hazard::imu_offset) << sign;
    // A first-order approach to the step passes 2/3 of it after ln 3 time constants (1.1),
    // later where the learning waits for a flat loaded sole.
    EXPECT_GT(r.stop_time, kStart + 0.5 * lag) << sign;
    EXPECT_LT(r.stop_time, kStart + 4.0 * lag) << sign;
  }
  sim::WalkSetup unchecked = sixStepWalk();
  unchecked.simulator.faults.sensors.imu_bias = {angle, sim::FaultAxis::y, kStart};
  unchecked.controller.safety.max_imu_offset_change = 0.0;
  const sim::WalkResult walked_on = sim::runWalk(unchecked);
  EXPECT_TRUE(walked_on.completed);
  EXPECT_EQ(walked_on.hazards_seen & control::bit(control::Hazard::imu_offset), 0u);
}

}  // namespace
