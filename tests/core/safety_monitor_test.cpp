// The safety monitor's detectors (include/exorehab/control/safety_monitor.hpp), each against
// the condition it names, computed here: when it fires, when it must not, and that a tick of
// them allocates nothing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <vector>

#include "allocation_counter.hpp"
#include "exorehab/control/safety_monitor.hpp"

namespace {

using namespace exorehab::control;
namespace planning = exorehab::planning;

constexpr double kPeriod = 0.001;  // [s]

/// Readings of a robot standing still: every number plausible.
SensorReadings standingReadings(double time) {
  SensorReadings s;
  s.time = time;
  s.imu_linear_acceleration = {0.0, 0.0, 9.81};
  s.sole[0].force.z() = 400.0;
  s.sole[1].force.z() = 400.0;
  return s;
}

/// Whether `hazard` is among the findings of the tick just closed.
bool found(HazardSet set, Hazard hazard) {
  return (set & bit(hazard)) != 0;
}

TEST(SafetyMonitor, NamesEveryHazardAndFindsTheFirst) {
  for (int i = 0; i < kHazardCount; ++i) {
    const auto hazard = static_cast<Hazard>(i);
    EXPECT_EQ(firstHazard(bit(hazard)), hazard);
    EXPECT_GT(std::string(toString(hazard)).size(), 3u);
  }
  EXPECT_EQ(firstHazard(bit(Hazard::missed_touch_down) | bit(Hazard::encoder_stuck)),
            Hazard::encoder_stuck);
  EXPECT_STREQ(toString(Hazard::imu_odometry_disagreement), "imu_odometry_disagreement");
}

TEST(SafetyMonitor, NanAndOutOfRangeReadingsAreImplausible) {
  const SafetyConfig config;
  SafetyMonitorData data;
  EXPECT_TRUE(readingsPlausible(config, standingReadings(0.0), 0.0, data));
  EXPECT_EQ(closeTick(0.0, data), 0u);

  SensorReadings nan = standingReadings(kPeriod);
  nan.joint_position[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(readingsPlausible(config, nan, kPeriod, data));
  EXPECT_TRUE(found(closeTick(kPeriod, data), Hazard::sensor_invalid));
  SensorReadings nan_torque = standingReadings(kPeriod);
  nan_torque.joint_torque[9] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(readingsPlausible(config, nan_torque, kPeriod, data)) << "a drive's torque";

  struct Case {
    const char* what;
    void (*spoil)(SensorReadings&, const SafetyConfig&);
  };
  const Case cases[] = {
      {"joint rate",
       [](SensorReadings& s, const SafetyConfig& c) {
         s.joint_velocity[7] = -1.01 * c.max_joint_speed;
       }},
      {"gyroscope",
       [](SensorReadings& s, const SafetyConfig& c) {
         s.imu_angular_velocity.y() = 1.01 * c.max_imu_rate;
       }},
      {"accelerometer",
       [](SensorReadings& s, const SafetyConfig& c) {
         s.imu_linear_acceleration.z() = 1.01 * c.max_specific_force;
       }},
      {"sole force", [](SensorReadings& s,
                        const SafetyConfig& c) { s.sole[1].force.z() = 1.01 * c.max_sole_force; }},
      {"quaternion",
       [](SensorReadings& s, const SafetyConfig&) { s.imu_orientation.coeffs() *= 0.3; }},
  };
  for (const Case& c : cases) {
    SafetyMonitorData fresh;
    SensorReadings s = standingReadings(0.0);
    c.spoil(s, config);
    EXPECT_FALSE(readingsPlausible(config, s, 0.0, fresh)) << c.what;
    const HazardSet set = closeTick(0.0, fresh);
    EXPECT_TRUE(found(set, Hazard::sensor_out_of_range)) << c.what;
    EXPECT_FALSE(found(set, Hazard::sensor_invalid)) << c.what;
  }
}

// A burst is bridged for sensor_hold_time; the tick after that, the sensors are lost, and the
// fall warning's time is that tick's. A good reading ends the burst.
TEST(SafetyMonitor, ABurstLongerThanTheHoldTimeLosesTheSensors) {
  const SafetyConfig config;
  SafetyMonitorData data;
  SensorReadings nan = standingReadings(0.0);
  nan.sole[0].torque.x() = std::numeric_limits<double>::infinity();
  const int hold_ticks = static_cast<int>(std::lround(config.sensor_hold_time / kPeriod));
  double lost_at = -1.0;
  for (int k = 0; k <= hold_ticks + 1; ++k) {
    const double now = 1.0 + k * kPeriod;
    readingsPlausible(config, nan, now, data);
    if (found(closeTick(now, data), Hazard::sensors_lost) && lost_at < 0.0) lost_at = now;
  }
  // Lost at the first tick more than the hold time after the burst's first tick (one tick of
  // slack for the rounding of the times' difference).
  EXPECT_GT(lost_at - 1.0, config.sensor_hold_time - 1e-9);
  EXPECT_LT(lost_at - 1.0, config.sensor_hold_time + 1.5 * kPeriod);
  EXPECT_NEAR(data.fall_warning_time, lost_at, 1e-12);
  EXPECT_TRUE(readingsPlausible(config, standingReadings(2.0), 2.0, data));
  EXPECT_EQ(closeTick(2.0, data), 0u);
  EXPECT_TRUE(found(data.seen, Hazard::sensors_lost));
}

// An encoder that repeats its reading while its joint turns is stuck once that has lasted
// encoder_stuck_time; repeating while still, or changing while turning, is not.
TEST(SafetyMonitor, AStuckEncoderIsFoundOnlyWhileItsJointMoves) {
  const SafetyConfig config;
  const Eigen::Matrix<double, 12, 1> still = Eigen::Matrix<double, 12, 1>::Zero();
  const int stuck_ticks = static_cast<int>(std::lround(config.encoder_stuck_time / kPeriod));
  // Joint 2 reads 0.5 rad forever while it turns at 1 rad/s (its rate sensor says so).
  SafetyMonitorData data;
  int first = -1;
  for (int k = 0; k < stuck_ticks + 5; ++k) {
    SensorReadings s = standingReadings(k * kPeriod);
    s.joint_position[2] = 0.5;
    s.joint_velocity[2] = 1.0;
    checkEncoders(config, s, still, k * kPeriod, data);
    if (found(closeTick(k * kPeriod, data), Hazard::encoder_stuck) && first < 0) first = k;
  }
  EXPECT_GE(first, stuck_ticks);  // not before it has lasted encoder_stuck_time
  EXPECT_LE(first, stuck_ticks + 1);
  EXPECT_EQ(data.stuck_encoders, 1U << 2) << "the stuck joint is named, and only it";
  // The same repeated reading standing still; then a joint that moves as its rate says.
  SafetyMonitorData idle, moving;
  for (int k = 0; k < 4 * stuck_ticks; ++k) {
    const double now = k * kPeriod;
    SensorReadings s = standingReadings(now);
    s.joint_position[2] = 0.5;
    checkEncoders(config, s, still, now, idle);
    s.joint_velocity[2] = 1.0;
    s.joint_position[2] = 0.5 + 1.0 * now;
    checkEncoders(config, s, still, now, moving);
    closeTick(now, idle);
    closeTick(now, moving);
  }
  EXPECT_EQ(idle.seen, 0u);
  EXPECT_EQ(moving.seen, 0u);
  EXPECT_EQ(idle.stuck_encoders | moving.stuck_encoders, 0u);
  // A target rate counts as moving too (a stuck encoder may also freeze its rate reading).
  SafetyMonitorData targeted;
  Eigen::Matrix<double, 12, 1> target = still;
  target[9] = -0.5;
  for (int k = 0; k < stuck_ticks + 5; ++k) {
    checkEncoders(config, standingReadings(k * kPeriod), target, k * kPeriod, targeted);
    closeTick(k * kPeriod, targeted);
  }
  EXPECT_TRUE(found(targeted.seen, Hazard::encoder_stuck));
}

// A slow joint counts as moving from encoder_moving_speed on: a reading repeated while the
// target turns at twice that speed is stuck, at half of it is not (standing-still repetition).
TEST(SafetyMonitor, ASlowJointsStuckEncoderIsFoundAboveTheMovingSpeedOnly) {
  const SafetyConfig config;
  const int stuck_ticks = static_cast<int>(std::lround(config.encoder_stuck_time / kPeriod));
  const auto found_with_target_rate = [&](double rate) {
    Eigen::Matrix<double, 12, 1> target = Eigen::Matrix<double, 12, 1>::Zero();
    target[2] = rate;  // left hip rotation
    SafetyMonitorData data;
    for (int k = 0; k < 3 * stuck_ticks; ++k) {
      checkEncoders(config, standingReadings(k * kPeriod), target, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return data.stuck_encoders;
  };
  EXPECT_EQ(found_with_target_rate(2.0 * config.encoder_moving_speed), 1U << 2);
  EXPECT_EQ(found_with_target_rate(-2.0 * config.encoder_moving_speed), 1U << 2);
  EXPECT_EQ(found_with_target_rate(0.5 * config.encoder_moving_speed), 0U);
}

// A stuck encoder that comes back (its reading changes at every tick again) is read again once
// that has lasted encoder_recovery_time; a single changed reading between repetitions is not a
// recovery, and with encoder_recovery_time = 0 the joint stays distrusted.
TEST(SafetyMonitor, AStuckEncoderIsReadAgainOnceItHasChangedAtEveryTickForTheRecoveryTime) {
  const auto run = [](const SafetyConfig& config, int glitch_tick, int end_tick, int& cleared_at) {
    Eigen::Matrix<double, 12, 1> target = Eigen::Matrix<double, 12, 1>::Zero();
    target[3] = 1.0;  // the left knee turns at 1 rad/s
    SafetyMonitorData data;
    const int stuck_until = 40;  // ticks: the reading is held at 0.5 rad before this tick
    cleared_at = -1;
    for (int k = 0; k < end_tick; ++k) {
      const double now = k * kPeriod;
      SensorReadings s = standingReadings(now);
      s.joint_position[3] = k < stuck_until && k != glitch_tick ? 0.5 : 0.5 + 1.0 * now;
      checkEncoders(config, s, target, now, data);
      closeTick(now, data);
      if (k > stuck_until / 2 && data.stuck_encoders == 0 && cleared_at < 0) cleared_at = k;
    }
    return data;
  };
  SafetyConfig config;
  config.encoder_recovery_time = 0.02;
  const int recovery_ticks = static_cast<int>(std::lround(config.encoder_recovery_time / kPeriod));
  int cleared_at = -1;
  const SafetyMonitorData recovered = run(config, -1, 100, cleared_at);
  EXPECT_TRUE(found(recovered.seen, Hazard::encoder_stuck));
  EXPECT_EQ(recovered.stuck_encoders, 0U);
  EXPECT_GE(cleared_at, 40 + recovery_ticks - 1);  // not before the changes lasted that long
  EXPECT_LE(cleared_at, 40 + recovery_ticks + 1);
  // One changed reading inside the stuck window (tick 35) does not bring it back before 40.
  const SafetyMonitorData glitched = run(config, 35, 40, cleared_at);
  EXPECT_EQ(glitched.stuck_encoders, 1U << 3);
  config.encoder_recovery_time = 0.0;
  const SafetyMonitorData latched = run(config, -1, 100, cleared_at);
  EXPECT_EQ(latched.stuck_encoders, 1U << 3) << "0: distrusted for the rest of the walk";
}

// The ground's tilt before the first step: a loaded sole turned by theta about a horizontal axis
// has R_zz = cos(theta); beyond max_ground_tilt for ground_tilt_time it is too steep.
TEST(SafetyMonitor, ASoleTiltedPastTheLimitAtTheStartIsGroundTooSteep) {
  const SafetyConfig config;
  const auto tilted = [](double angle) {
    return Eigen::AngleAxisd(angle, Eigen::Vector3d(0.6, -0.8, 0.0)).toRotationMatrix();
  };
  const int ticks = static_cast<int>(std::lround(config.ground_tilt_time / kPeriod)) + 3;
  const auto run = [&](double angle, bool loaded, bool at_start, int count) {
    SafetyMonitorData data;
    for (int k = 0; k < count; ++k) {
      checkGroundTilt(config, tilted(angle), loaded, at_start, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::ground_too_steep);
  };
  const double three_degrees = 3.0 * std::numbers::pi / 180.0;
  EXPECT_TRUE(run(three_degrees, true, true, ticks));
  EXPECT_TRUE(run(config.max_ground_tilt + 0.002, true, true, ticks));
  EXPECT_FALSE(run(config.max_ground_tilt - 0.002, true, true, ticks));
  EXPECT_FALSE(run(three_degrees, false, true, ticks)) << "a sole in the air tilts freely";
  EXPECT_FALSE(run(three_degrees, true, false, ticks)) << "only standing before the first step";
  EXPECT_FALSE(run(three_degrees, true, true, ticks - 5)) << "shorter than ground_tilt_time";
  EXPECT_FALSE(found(kFallWarningHazards, Hazard::ground_too_steep));
  EXPECT_TRUE(found(kStoppingHazards, Hazard::ground_too_steep));
}

// Uphill the limit is max_uphill_tilt on the rise of the sole's forward axis, asin(R_zx): a
// sole pitched about y by -theta (toe up) has R_zx = sin(theta); pitched toe down, or rolled,
// only max_ground_tilt applies.
TEST(SafetyMonitor, ASoleRisingUphillPastItsOwnLimitIsGroundTooSteep) {
  const SafetyConfig config;
  ASSERT_LT(config.max_uphill_tilt, config.max_ground_tilt - 0.001);
  const auto steep = [&](const Eigen::Vector3d& axis, double angle) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    SafetyMonitorData data;
    const int ticks = static_cast<int>(std::lround(config.ground_tilt_time / kPeriod)) + 3;
    for (int k = 0; k < ticks; ++k) {
      checkGroundTilt(config, r, true, true, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::ground_too_steep);
  };
  const double between = 0.5 * (config.max_uphill_tilt + config.max_ground_tilt);
  const Eigen::Vector3d toe_up = -Eigen::Vector3d::UnitY();
  EXPECT_NEAR(Eigen::AngleAxisd(between, toe_up).toRotationMatrix()(2, 0), std::sin(between),
              1e-15);
  EXPECT_TRUE(steep(toe_up, between)) << "uphill past its limit";
  EXPECT_FALSE(steep(toe_up, config.max_uphill_tilt - 0.002)) << "uphill within it";
  EXPECT_FALSE(steep(-toe_up, between)) << "downhill: the toe has room";
  EXPECT_FALSE(steep(Eigen::Vector3d::UnitX(), between)) << "rolled: max_ground_tilt";
}

// The deficit of a drive, max(lowest - delivered, delivered - highest, 0), written out.
TEST(SafetyMonitor, TorqueDeficitIsTheDistanceFromTheAskedInterval) {
  EXPECT_DOUBLE_EQ(torqueDeficit(90.0, 110.0, 100.0), 0.0);
  EXPECT_DOUBLE_EQ(torqueDeficit(130.0, 137.0, 100.0), 30.0);  // saturated below the command
  EXPECT_DOUBLE_EQ(torqueDeficit(-137.0, -130.0, -100.0), 30.0);
  EXPECT_DOUBLE_EQ(torqueDeficit(-20.0, -5.0, 5.0), 10.0);  // pushing the wrong way
  EXPECT_DOUBLE_EQ(torqueDeficit(40.0, 40.0, 0.0), 40.0);   // no power
}

// A drive asked for 137 N m that delivers 100 (a knee at half its 200 N m rating) falls short
// by 37 N m: found once that lasts actuator_deficit_time. Commands beyond the rating are
// compared clamped to it (a healthy drive delivers its rating), and a reading that reports an
// older command of the history (latency) is no deficit.
TEST(SafetyMonitor, ADriveShortOfItsCommandWithinItsRatingIsADeficitWhenItLasts) {
  const SafetyConfig config;
  const int ticks = static_cast<int>(std::lround(config.actuator_deficit_time / kPeriod)) + 3;
  const Eigen::Matrix<double, 12, 1> rating = Eigen::Matrix<double, 12, 1>::Constant(200.0);
  const auto run = [&](double asked, double delivered, int count) {
    SafetyMonitorData data;
    Eigen::Matrix<double, 12, 1> command = Eigen::Matrix<double, 12, 1>::Constant(20.0);
    Eigen::Matrix<double, 12, 1> reading = command;
    command[3] = asked;
    reading[3] = delivered;
    for (int k = 0; k < count; ++k) {
      checkActuators(config, reading, k * kPeriod, data);
      recordTorqueCommand(command, rating, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::actuator_deficit);
  };
  EXPECT_TRUE(run(137.0, 100.0, ticks));
  EXPECT_TRUE(run(-137.0, -100.0, ticks));
  EXPECT_TRUE(run(40.0, 0.0, ticks)) << "a drive without power";
  EXPECT_FALSE(run(137.0, 100.0, ticks - 5)) << "shorter than actuator_deficit_time";
  EXPECT_FALSE(run(137.0, 137.0 - 0.9 * config.actuator_deficit, ticks)) << "within the margin";
  EXPECT_FALSE(run(300.0, 200.0, ticks)) << "asked beyond the rating, delivered the rating";
  EXPECT_TRUE(run(300.0, 150.0, ticks)) << "short of the rating";

  // Late readings: the reading reports the command of 3 ticks ago, which ramps by 5 N m a tick
  // up to 190 N m (15 N m between the command and the reading, more than actuator_deficit).
  const auto ramp = [](int k) { return std::min(5.0 * std::max(k, 0), 190.0); };
  SafetyMonitorData late;
  Eigen::Matrix<double, 12, 1> command = Eigen::Matrix<double, 12, 1>::Zero();
  for (int k = 0; k < 3 * ticks; ++k) {
    const Eigen::Matrix<double, 12, 1> reading =
        Eigen::Matrix<double, 12, 1>::Constant(ramp(k - 3));
    command.setConstant(ramp(k));
    checkActuators(config, reading, k * kPeriod, late);
    recordTorqueCommand(command, rating, late);
    closeTick(k * kPeriod, late);
  }
  EXPECT_FALSE(found(late.seen, Hazard::actuator_deficit));

  SafetyConfig off = config;
  off.actuator_deficit = 0.0;
  SafetyMonitorData data;
  Eigen::Matrix<double, 12, 1> asked = Eigen::Matrix<double, 12, 1>::Constant(100.0);
  for (int k = 0; k < ticks; ++k) {
    checkActuators(off, Eigen::Matrix<double, 12, 1>::Zero(), k * kPeriod, data);
    recordTorqueCommand(asked, rating, data);
    closeTick(k * kPeriod, data);
  }
  EXPECT_FALSE(found(data.seen, Hazard::actuator_deficit)) << "0: never a hazard";
  EXPECT_FALSE(found(kFallWarningHazards, Hazard::actuator_deficit));
  EXPECT_TRUE(found(kStoppingHazards, Hazard::actuator_deficit));
}

// A drive is too weak for the step when it reports less than its rating and less than the
// margin times the step's need of it: a knee reporting 100 of its 200 N m where the step needs
// 182 is; the same knee where the step needs 90 (or the swing leg's, need 0) is not; a healthy
// drive (limit = rating) never is, even below the need; NaN limits are implausible readings;
// +infinity (not reported) is plausible and never too weak.
TEST(SafetyMonitor, ADriveReportingLessThanTheStepNeedsIsTooWeakAtOnce) {
  const SafetyConfig config;
  ASSERT_GT(config.drive_capacity_margin, 0.0);
  using Vector12 = Eigen::Matrix<double, 12, 1>;
  const Vector12 rating = Vector12::Constant(200.0);
  const auto weak = [&](double limit, double need, const SafetyConfig& c) {
    SafetyMonitorData data;
    Vector12 reported = rating;
    Vector12 needs = Vector12::Constant(30.0);
    reported[3] = limit;
    needs[3] = need;
    checkDriveCapacity(c, reported, rating, needs, data);
    return found(closeTick(0.0, data), Hazard::drive_capacity);
  };
  const double margin = config.drive_capacity_margin;
  EXPECT_TRUE(weak(100.0, 182.0, config));
  EXPECT_TRUE(weak(100.0, 1.001 * 100.0 / margin, config));
  EXPECT_FALSE(weak(100.0, 0.999 * 100.0 / margin, config));
  EXPECT_FALSE(weak(100.0, 0.0, config)) << "a joint the step does not load";
  EXPECT_FALSE(weak(200.0, 250.0, config)) << "a healthy drive";
  EXPECT_FALSE(weak(std::numeric_limits<double>::infinity(), 250.0, config)) << "not reported";
  SafetyConfig off = config;
  off.drive_capacity_margin = 0.0;
  EXPECT_FALSE(weak(100.0, 182.0, off)) << "0: never a hazard";
  EXPECT_TRUE(found(kStoppingHazards, Hazard::drive_capacity));
  EXPECT_FALSE(found(kFallWarningHazards, Hazard::drive_capacity));

  SafetyMonitorData data;
  SensorReadings readings = standingReadings(0.0);
  EXPECT_TRUE(readingsPlausible(config, readings, 0.0, data)) << "+infinity: none reported";
  readings.joint_torque_limit[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(readingsPlausible(config, readings, 0.0, data));
  EXPECT_TRUE(found(closeTick(0.0, data), Hazard::sensor_invalid));
}

TEST(SafetyMonitor, ATiltedLoadedSupportSoleIsADisagreementOnlyWhenItLasts) {
  const SafetyConfig config;
  const auto tilted = [](double angle) {
    return Eigen::AngleAxisd(angle, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()).toRotationMatrix();
  };
  const int ticks = static_cast<int>(std::lround(config.imu_disagreement_time / kPeriod)) + 3;
  const auto run = [&](double angle, bool loaded) {
    SafetyMonitorData data;
    for (int k = 0; k < ticks; ++k) {
      checkImuOdometry(config, tilted(angle), loaded, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::imu_odometry_disagreement);
  };
  EXPECT_TRUE(run(config.imu_disagreement + 0.01, true));
  EXPECT_FALSE(run(config.imu_disagreement - 0.01, true));
  EXPECT_FALSE(run(config.imu_disagreement + 0.3, false));  // a swinging sole tilts freely
  // Shorter than the time: none.
  SafetyMonitorData brief;
  for (int k = 0; k < ticks - 5; ++k) {
    checkImuOdometry(config, tilted(0.5), true, k * kPeriod, brief);
    closeTick(k * kPeriod, brief);
  }
  EXPECT_EQ(brief.seen, 0u);
}

TEST(SafetyMonitor, PlannerInfeasibleForLongInSingleSupport) {
  SafetyConfig config;
  const int ticks = static_cast<int>(std::lround(config.planner_infeasible_time / kPeriod));
  const auto run = [&](const SafetyConfig& c, bool single, bool interrupted) {
    SafetyMonitorData data;
    for (int k = 0; k < ticks + 3; ++k) {
      const bool granted = interrupted && k == ticks / 2;
      checkPlanner(c, granted ? planning::PlanStatus::granted : planning::PlanStatus::infeasible,
                   single, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::planner_infeasible);
  };
  EXPECT_TRUE(run(config, true, false));
  EXPECT_FALSE(run(config, false, false));  // double support plans nothing each tick
  EXPECT_FALSE(run(config, true, true));    // one plan in between starts the count anew
  config.planner_infeasible_time = 0.0;
  EXPECT_FALSE(run(config, true, false));  // off
}

// The loaded legs' tracking: a lag past support_tracking_error on a joint of a leg that carries
// the robot, held longer than support_tracking_time, is the hazard; the same lag on the swing
// leg, a smaller one, or one interrupted before the time is up is not.
TEST(SafetyMonitor, ALaggingJointOfALoadedLegIsFoundOnlyWhenItLasts) {
  SafetyConfig config;
  const int ticks = static_cast<int>(std::lround(config.support_tracking_time / kPeriod));
  constexpr int kRightKnee = 9;  // model order: left leg 0-5, right leg 6-11
  constexpr unsigned kLeft = 1U, kRight = 2U, kBoth = 3U;
  const auto run = [&](const SafetyConfig& c, double lag, unsigned loaded, bool interrupted) {
    SafetyMonitorData data;
    const Eigen::Matrix<double, 12, 1> target = Eigen::Matrix<double, 12, 1>::Constant(0.3);
    for (int k = 0; k < ticks + 3; ++k) {
      Eigen::Matrix<double, 12, 1> measured = target;
      if (!(interrupted && k == ticks / 2)) measured[kRightKnee] -= lag;
      checkSupportTracking(c, target, measured, loaded, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::support_tracking);
  };
  const double past = 1.2 * config.support_tracking_error;
  EXPECT_TRUE(run(config, past, kRight, false));
  EXPECT_TRUE(run(config, past, kBoth, false));
  EXPECT_TRUE(run(config, -past, kRight, false));  // either sign
  EXPECT_FALSE(run(config, past, kLeft, false));   // the right leg swings
  EXPECT_FALSE(run(config, 0.8 * config.support_tracking_error, kBoth, false));
  EXPECT_FALSE(run(config, past, kBoth, true));  // back on target once: the count starts anew
  config.support_tracking_error = 0.0;
  EXPECT_FALSE(run(config, 1.0, kBoth, false));  // off
}

/// The hull of axis-aligned soles [m], each {x_min, x_max, y_min, y_max}.
SupportHull hullOf(std::initializer_list<std::array<double, 4>> soles) {
  std::vector<Eigen::Vector2d> corners;
  for (const auto& s : soles) {
    corners.insert(corners.end(), {{s[0], s[2]}, {s[1], s[2]}, {s[1], s[3]}, {s[0], s[3]}});
  }
  return convexHull(corners.data(), static_cast<int>(corners.size()));
}

// The DCM against the hull of the reach: its Euclidean distance outside, against the margin.
TEST(SafetyMonitor, DcmBeyondTheReachByMoreThanTheMargin) {
  const SafetyConfig config;
  const SupportHull reach = hullOf({{-0.1, 0.4, -0.2, 0.05}});
  const auto unrecoverable = [&](const Eigen::Vector2d& dcm) {
    SafetyMonitorData data;
    checkDcm(config, dcm, reach, data);
    return found(closeTick(0.0, data), Hazard::dcm_unrecoverable);
  };
  const double m = config.dcm_margin;
  EXPECT_FALSE(unrecoverable({0.1, 0.0}));
  EXPECT_FALSE(unrecoverable({0.4 + 0.99 * m, 0.0}));
  EXPECT_TRUE(unrecoverable({0.4 + 1.01 * m, 0.0}));
  EXPECT_TRUE(unrecoverable({0.0, -0.2 - 1.01 * m}));
  // Past a corner: each axis inside the margin, the distance beyond it (0.8 m on both: 1.13 m).
  EXPECT_TRUE(unrecoverable({0.4 + 0.8 * m, 0.05 + 0.8 * m}));
  EXPECT_FALSE(unrecoverable({0.4 + 0.7 * m, 0.05 + 0.7 * m}));  // 0.99 m
}

// Feet a step apart (case 517 of the fault campaign stopped so, the right sole 20 cm ahead):
// the hull's rear edge runs diagonally from the left sole's rear inner corner (-0.057, 0.039)
// to the right sole's (0.140, -0.157). A DCM 6 cm behind that edge, on its normal, is past what
// any CoP can bring back, though it lies inside the box around both soles, which the check used
// before; 4 cm behind it is not.
TEST(SafetyMonitor, DcmPastTheDiagonalEdgeOfAStaggeredStance) {
  const SafetyConfig config;
  const SupportHull reach = hullOf({{-0.057, 0.293, 0.039, 0.161}, {0.140, 0.490, -0.157, -0.035}});
  const Eigen::Vector2d a(-0.057, 0.039), b(0.140, -0.157);
  const Eigen::Vector2d edge = (b - a).normalized();
  const Eigen::Vector2d outward(edge.y(), -edge.x());  // (-0.71, -0.71): behind and right
  ASSERT_LT(outward.x(), 0.0);
  ASSERT_LT(outward.y(), 0.0);
  const Eigen::Vector2d middle = 0.5 * (a + b);
  const auto unrecoverable = [&](const Eigen::Vector2d& dcm) {
    SafetyMonitorData data;
    checkDcm(config, dcm, reach, data);
    return found(closeTick(0.0, data), Hazard::dcm_unrecoverable);
  };
  const Eigen::Vector2d far = middle + (config.dcm_margin + 0.01) * outward;
  const Eigen::Vector2d near = middle + (config.dcm_margin - 0.01) * outward;
  // Both inside the box of the two soles, x in [-0.057, 0.490], y in [-0.157, 0.161].
  ASSERT_GT(far.x(), -0.057);
  ASSERT_GT(far.y(), -0.157);
  EXPECT_TRUE(unrecoverable(far));
  EXPECT_FALSE(unrecoverable(near));
  EXPECT_FALSE(unrecoverable(middle));
}

TEST(SafetyMonitor, TickOverrunsInARow) {
  const SafetyConfig config;
  SafetyMonitorData data;
  const double over = 1.5 * config.tick_budget, under = 0.5 * config.tick_budget;
  const int n = static_cast<int>(config.tick_overruns);
  for (int k = 0; k < n - 1; ++k) checkTickTime(config, over, data);
  checkTickTime(config, under, data);  // the run is broken
  for (int k = 0; k < n - 1; ++k) checkTickTime(config, over, data);
  EXPECT_EQ(closeTick(0.0, data), 0u);
  checkTickTime(config, over, data);
  EXPECT_TRUE(found(closeTick(0.0, data), Hazard::tick_over_budget));
}

// A loaded sole seen tilted past the limit (the robot rolling over its edge, or an IMU that no
// longer gives the attitude) warns of a fall as it stops the walk.
TEST(SafetyMonitor, ATiltedLoadedSoleWarnsOfAFall) {
  const SafetyConfig config;
  SafetyMonitorData data;
  const Eigen::Matrix3d tilted =
      Eigen::AngleAxisd(2.0 * config.imu_disagreement, Eigen::Vector3d::UnitX()).toRotationMatrix();
  double now = 0.0;
  while (data.fall_warning_time < 0.0 && now < 1.0) {
    checkImuOdometry(config, tilted, true, now, data);
    closeTick(now, data);
    now += 1e-3;
  }
  EXPECT_NEAR(data.fall_warning_time, config.imu_disagreement_time, 1.5e-3);
  EXPECT_TRUE(found(data.seen, Hazard::imu_odometry_disagreement));
  EXPECT_TRUE(found(kStoppingHazards, Hazard::imu_odometry_disagreement));
}

TEST(SafetyMonitor, FallWarningKeepsItsFirstTime) {
  SafetyMonitorData data;
  raise(Hazard::missed_touch_down, data);
  closeTick(1.0, data);
  EXPECT_LT(data.fall_warning_time, 0.0);  // a missed touch-down stops, it does not warn
  raise(Hazard::dcm_unrecoverable, data);
  closeTick(2.0, data);
  raise(Hazard::dcm_unrecoverable, data);
  closeTick(3.0, data);
  EXPECT_EQ(data.fall_warning_time, 2.0);
  EXPECT_EQ(data.seen, bit(Hazard::missed_touch_down) | bit(Hazard::dcm_unrecoverable));
}

// Late readings: readings behind the controller's clock for longer than late_readings_time stop
// the walk; a shorter lag, or one interrupted by a fresh reading, does not; 0 turns it off.
TEST(SafetyMonitor, LateReadingsAreAHazardOnlyWhenTheyLast) {
  SafetyConfig config;
  const int ticks = static_cast<int>(std::lround(config.late_readings_time / kPeriod));
  const auto run = [&](const SafetyConfig& c, int late_ticks, int fresh_tick) {
    SafetyMonitorData data;
    for (int k = 0; k < late_ticks; ++k) {
      checkLateReadings(c, k != fresh_tick, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::late_readings);
  };
  EXPECT_TRUE(run(config, ticks + 2, -1));
  EXPECT_FALSE(run(config, ticks - 2, -1));
  EXPECT_FALSE(run(config, ticks + 2, ticks / 2));  // a fresh reading starts the count anew
  EXPECT_TRUE(found(kStoppingHazards, Hazard::late_readings));
  EXPECT_FALSE(found(kFallWarningHazards, Hazard::late_readings));
  config.late_readings_time = 0.0;
  EXPECT_FALSE(run(config, 10 * ticks, -1));  // off
}

// The IMU offset: the learned correction's angle past max_imu_offset, or its change since the
// first take-off past max_imu_offset_change, is the hazard at once, at or under them none; 0
// turns each off.
TEST(SafetyMonitor, AnImuOffsetPastTheLimitIsFoundAtOnce) {
  SafetyConfig config;
  const auto run = [&](const SafetyConfig& c, double angle, double change) {
    SafetyMonitorData data;
    checkImuOffset(c, angle, change, data);
    return found(closeTick(0.0, data), Hazard::imu_offset);
  };
  EXPECT_TRUE(run(config, config.max_imu_offset + 1e-3, 0.0));
  EXPECT_FALSE(run(config, config.max_imu_offset, 0.0));
  EXPECT_FALSE(run(config, 0.0, 0.0));
  EXPECT_TRUE(run(config, 0.0, config.max_imu_offset_change + 1e-3));  // a step during the walk
  EXPECT_FALSE(run(config, 0.0, config.max_imu_offset_change));
  EXPECT_TRUE(found(kStoppingHazards, Hazard::imu_offset));
  EXPECT_FALSE(found(kFallWarningHazards, Hazard::imu_offset));
  config.max_imu_offset_change = 0.0;
  EXPECT_FALSE(run(config, 0.0, 1.0));  // the change's check off
  config.max_imu_offset = 0.0;
  EXPECT_FALSE(run(config, 1.0, 0.0));  // off
}

// A held sole leaving the ground: the soles' height difference off the held one by more than
// max_sole_rise for longer than sole_rise_time in double support, either sole (the sign does
// not matter), both heights drifting together not (the leg odometry's drift), single support
// never; a fall warning that stops the walk; 0 turns it off.
TEST(SafetyMonitor, AHeldSoleOffTheGroundInDoubleSupportOnlyWhenItLasts) {
  SafetyConfig config;
  const int ticks = static_cast<int>(std::lround(config.sole_rise_time / kPeriod));
  // The left sole at `left` [m], the right at `right`, held at 0.01 and 0 (a sole on a bump).
  const auto run = [&](const SafetyConfig& c, double left, double right, bool double_support,
                       int rising_ticks) {
    SafetyMonitorData data;
    for (int k = 0; k < rising_ticks; ++k) {
      checkSoleRise(c, left - right, 0.01 - 0.0, double_support, k * kPeriod, data);
      closeTick(k * kPeriod, data);
    }
    return found(data.seen, Hazard::sole_rise);
  };
  const double rise = config.max_sole_rise + 0.005;  // [m]
  EXPECT_TRUE(run(config, 0.01 + rise, 0.0, true, ticks + 2));
  EXPECT_TRUE(run(config, 0.01, rise, true, ticks + 2));         // the other sole
  EXPECT_TRUE(run(config, 0.01, -rise, true, ticks + 2));        // the anchor rose: the other sinks
  EXPECT_FALSE(run(config, 0.01 + rise, 0.0, true, ticks - 2));  // not for long enough
  EXPECT_FALSE(run(config, 0.01 + config.max_sole_rise - 0.005, 0.0, true, ticks + 2));
  EXPECT_FALSE(run(config, 0.01 + 0.2, 0.2, true, ticks + 2));    // both drift together
  EXPECT_FALSE(run(config, 0.01 + rise, 0.0, false, ticks + 2));  // single support
  EXPECT_TRUE(found(kStoppingHazards, Hazard::sole_rise));
  EXPECT_TRUE(found(kFallWarningHazards, Hazard::sole_rise));
  config.max_sole_rise = 0.0;
  EXPECT_FALSE(run(config, 1.0, 0.0, true, 10 * ticks));  // off
}

TEST(SafetyMonitor, ATickOfEveryDetectorAllocatesNothing) {
  const SafetyConfig config;
  SafetyMonitorData data;
  const SensorReadings s = standingReadings(0.0);
  const Eigen::Matrix<double, 12, 1> target = Eigen::Matrix<double, 12, 1>::Zero();
  const SupportHull unit_hull = hullOf({{-0.1, 0.1, -0.1, 0.1}});
  exorehab::testing::CountAllocations count;
  for (int k = 0; k < 100; ++k) {
    const double now = k * kPeriod;
    readingsPlausible(config, s, now, data);
    checkTickTime(config, 0.0, data);
    checkEncoders(config, s, target, now, data);
    checkImuOdometry(config, Eigen::Matrix3d::Identity(), true, now, data);
    checkGroundTilt(config, Eigen::Matrix3d::Identity(), true, true, now, data);
    checkPlanner(config, planning::PlanStatus::granted, true, now, data);
    checkDcm(config, Eigen::Vector2d::Zero(), unit_hull, data);
    checkSupportTracking(config, target, s.joint_position, 3U, now, data);
    checkActuators(config, s.joint_torque, now, data);
    recordTorqueCommand(target, target, data);
    checkDriveCapacity(config, s.joint_torque_limit, target, target, data);
    checkLateReadings(config, true, now, data);
    checkImuOffset(config, 0.1, 0.1, data);
    checkSoleRise(config, 0.1, 0.0, true, now, data);
    closeTick(now, data);
  }
  EXPECT_EQ(count.news() + count.mallocs(), 0);
}

}  // namespace
