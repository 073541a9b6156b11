// Hazard detectors of the walk controller (docs/safety.md).
#include "exorehab/control/safety_monitor.hpp"

#include "exorehab/control/joint_names.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace exorehab::control {
namespace {

/// A unit quaternion read with a norm outside this band is not an attitude [-].
constexpr double kQuaternionNormMin = 0.5;
constexpr double kQuaternionNormMax = 1.5;

/// Whether a condition that holds at `now` (or not) has held for longer than `duration`;
/// `since` keeps when it started (< 0: it does not hold).
bool heldFor(bool holds, double now, double duration, double& since) noexcept {
  if (!holds) {
    since = -1.0;
    return false;
  }
  if (since < 0.0) since = now;
  return now - since > duration;
}

bool imuFinite(const SensorReadings& s) noexcept {
  return s.imu_orientation.coeffs().allFinite() && s.imu_angular_velocity.allFinite() &&
         s.imu_linear_acceleration.allFinite();
}

bool imuInRange(const SafetyConfig& config, const SensorReadings& s) noexcept {
  const double norm = s.imu_orientation.norm();
  return s.imu_angular_velocity.norm() <= config.max_imu_rate &&
         s.imu_linear_acceleration.norm() <= config.max_specific_force &&
         norm >= kQuaternionNormMin && norm <= kQuaternionNormMax;
}

bool solesFinite(const SensorReadings& s) noexcept {
  return s.sole[0].force.allFinite() && s.sole[0].torque.allFinite() &&
         s.sole[1].force.allFinite() && s.sole[1].torque.allFinite();
}

bool solesInRange(const SafetyConfig& config, const SensorReadings& s) noexcept {
  return s.sole[0].force.norm() <= config.max_sole_force &&
         s.sole[1].force.norm() <= config.max_sole_force;
}

bool allFinite(const SensorReadings& s) noexcept {
  return s.joint_position.allFinite() && s.joint_velocity.allFinite() && imuFinite(s) &&
         solesFinite(s) && s.joint_torque.allFinite() &&
         !s.joint_torque_limit.hasNaN();  // +infinity: a drive that reports no limit
}

bool inRange(const SafetyConfig& config, const SensorReadings& s) noexcept {
  return s.joint_velocity.cwiseAbs().maxCoeff() <= config.max_joint_speed &&
         imuInRange(config, s) && solesInRange(config, s);
}

/// A group's check from its two tests.
ReadingCheck checkOf(bool finite, bool in_range) noexcept {
  if (!finite) return ReadingCheck::non_finite;
  return in_range ? ReadingCheck::plausible : ReadingCheck::out_of_range;
}

}  // namespace

ReadingCheck checkImu(const SafetyConfig& config, const SensorReadings& sensors) noexcept {
  const bool finite = imuFinite(sensors);
  return checkOf(finite, finite && imuInRange(config, sensors));
}

ReadingCheck checkSoles(const SafetyConfig& config, const SensorReadings& sensors) noexcept {
  const bool finite = solesFinite(sensors);
  return checkOf(finite, finite && solesInRange(config, sensors));
}

Hazard hazardOf(ReadingCheck check) noexcept {
  return check == ReadingCheck::non_finite ? Hazard::sensor_invalid : Hazard::sensor_out_of_range;
}

const char* toString(Hazard hazard) noexcept {
  switch (hazard) {
    case Hazard::sensor_invalid:
      return "sensor_invalid";
    case Hazard::sensor_out_of_range:
      return "sensor_out_of_range";
    case Hazard::sensors_lost:
      return "sensors_lost";
    case Hazard::encoder_stuck:
      return "encoder_stuck";
    case Hazard::imu_odometry_disagreement:
      return "imu_odometry_disagreement";
    case Hazard::planner_infeasible:
      return "planner_infeasible";
    case Hazard::dcm_unrecoverable:
      return "dcm_unrecoverable";
    case Hazard::missed_touch_down:
      return "missed_touch_down";
    case Hazard::tick_over_budget:
      return "tick_over_budget";
    case Hazard::stop_requested:
      return "stop_requested";
    case Hazard::support_tracking:
      return "support_tracking";
    case Hazard::unexpected_ground:
      return "unexpected_ground";
    case Hazard::ground_too_steep:
      return "ground_too_steep";
    case Hazard::actuator_deficit:
      return "actuator_deficit";
    case Hazard::drive_capacity:
      return "drive_capacity";
    case Hazard::late_readings:
      return "late_readings";
    case Hazard::imu_offset:
      return "imu_offset";
    case Hazard::sole_rise:
      return "sole_rise";
  }
  return "sensor_invalid";
}

Hazard firstHazard(HazardSet set) noexcept {
  return static_cast<Hazard>(std::countr_zero(set));
}

void resetSafetyMonitor(SafetyMonitorData& data) noexcept {
  data = SafetyMonitorData{};
}

bool readingsPlausible(const SafetyConfig& config, const SensorReadings& sensors, double now,
                       SafetyMonitorData& data) noexcept {
  const bool finite = allFinite(sensors);
  const ReadingCheck check = checkOf(finite, finite && inRange(config, sensors));
  const bool plausible = check == ReadingCheck::plausible;
  if (!plausible) raise(hazardOf(check), data);
  if (heldFor(!plausible, now, config.sensor_hold_time, data.implausible_since)) {
    raise(Hazard::sensors_lost, data);
  }
  return plausible;
}

void checkEncoders(const SafetyConfig& config, const SensorReadings& sensors,
                   const Eigen::Matrix<double, 12, 1>& target_joint_velocity, double now,
                   SafetyMonitorData& data) noexcept {
  bool stuck = false;
  for (int j = 0; j < 12; ++j) {
    const double speed =
        std::max(std::abs(sensors.joint_velocity[j]), std::abs(target_joint_velocity[j]));
    const bool repeats = sensors.joint_position[j] == data.last_joint_position[j];
    const std::size_t k = static_cast<std::size_t>(j);
    if (repeats) data.changing_since[k] = now;
    const unsigned joint_bit = 1U << j;
    if ((data.stuck_encoders & joint_bit) != 0 && config.encoder_recovery_time > 0.0 &&
        now - data.changing_since[k] >= config.encoder_recovery_time) {
      data.stuck_encoders &= ~joint_bit;  // alive again: read from the next tick
    }
    // A repeated reading only counts while the joint moves; standing still it is expected.
    if (!repeats || speed <= config.encoder_moving_speed) {
      data.unchanged_since[k] = now;
    } else if (now - data.unchanged_since[k] > config.encoder_stuck_time) {
      stuck = true;
      data.stuck_encoders |= joint_bit;
    }
  }
  data.last_joint_position = sensors.joint_position;
  if (stuck) raise(Hazard::encoder_stuck, data);
}

void recordTorqueCommand(const Eigen::Matrix<double, 12, 1>& command,
                         const Eigen::Matrix<double, 12, 1>& rated_limit,
                         SafetyMonitorData& data) noexcept {
  TorqueCommandHistory& history = data.torque_commands;
  history.command.col(history.next) = command.cwiseMax(-rated_limit).cwiseMin(rated_limit);
  history.next = (history.next + 1) % kTorqueHistoryTicks;
  history.count = std::min(history.count + 1, kTorqueHistoryTicks);
}

double torqueDeficit(double lowest, double highest, double delivered) noexcept {
  return std::max({lowest - delivered, delivered - highest, 0.0});
}

void checkActuators(const SafetyConfig& config,
                    const Eigen::Matrix<double, 12, 1>& delivered_torque, double now,
                    SafetyMonitorData& data) noexcept {
  const TorqueCommandHistory& history = data.torque_commands;
  if (!(config.actuator_deficit > 0.0) || history.count == 0) return;
  const auto filled = history.command.leftCols(history.count);
  const Eigen::Matrix<double, 12, 1> lowest = filled.rowwise().minCoeff();
  const Eigen::Matrix<double, 12, 1> highest = filled.rowwise().maxCoeff();
  double largest = 0.0;  // [N m]
  for (int j = 0; j < 12; ++j) {
    largest = std::max(largest, torqueDeficit(lowest[j], highest[j], delivered_torque[j]));
  }
  if (heldFor(largest > config.actuator_deficit, now, config.actuator_deficit_time,
              data.deficit_since)) {
    raise(Hazard::actuator_deficit, data);
  }
}

void checkDriveCapacity(const SafetyConfig& config,
                        const Eigen::Matrix<double, 12, 1>& reported_limit,
                        const Eigen::Matrix<double, 12, 1>& rated_limit,
                        const Eigen::Matrix<double, 12, 1>& need,
                        SafetyMonitorData& data) noexcept {
  if (!(config.drive_capacity_margin > 0.0)) return;
  const auto derated = reported_limit.array() < rated_limit.array();
  const auto too_weak = reported_limit.array() < config.drive_capacity_margin * need.array();
  if ((derated && too_weak).any()) raise(Hazard::drive_capacity, data);
}

void checkImuOffset(const SafetyConfig& config, double offset_angle, double offset_change_angle,
                    SafetyMonitorData& data) noexcept {
  const bool large = config.max_imu_offset > 0.0 && offset_angle > config.max_imu_offset;
  const bool changed =
      config.max_imu_offset_change > 0.0 && offset_change_angle > config.max_imu_offset_change;
  if (large || changed) raise(Hazard::imu_offset, data);
}

void checkSoleRise(const SafetyConfig& config, double height_difference,
                   double held_height_difference, bool double_support, double now,
                   SafetyMonitorData& data) noexcept {
  if (!(config.max_sole_rise > 0.0)) return;
  const bool risen =
      double_support && std::abs(height_difference - held_height_difference) > config.max_sole_rise;
  if (heldFor(risen, now, config.sole_rise_time, data.rise_since)) raise(Hazard::sole_rise, data);
}

void checkLateReadings(const SafetyConfig& config, bool late, double now,
                       SafetyMonitorData& data) noexcept {
  if (!(config.late_readings_time > 0.0)) return;
  if (heldFor(late, now, config.late_readings_time, data.late_since)) {
    raise(Hazard::late_readings, data);
  }
}

void checkImuOdometry(const SafetyConfig& config, const Eigen::Matrix3d& support_sole_rotation,
                      bool support_loaded, double now, SafetyMonitorData& data) noexcept {
  const double tilt = std::acos(std::clamp(support_sole_rotation(2, 2), -1.0, 1.0));  // [rad]
  const bool disagrees = support_loaded && tilt > config.imu_disagreement;
  if (heldFor(disagrees, now, config.imu_disagreement_time, data.disagreement_since)) {
    raise(Hazard::imu_odometry_disagreement, data);
  }
}

void checkGroundTilt(const SafetyConfig& config, const Eigen::Matrix3d& sole_rotation,
                     bool sole_loaded, bool standing_at_start, double now,
                     SafetyMonitorData& data) noexcept {
  const double tilt = std::acos(std::clamp(sole_rotation(2, 2), -1.0, 1.0));    // [rad]
  const double uphill = std::asin(std::clamp(sole_rotation(2, 0), -1.0, 1.0));  // toe up [rad]
  const bool steep = standing_at_start && sole_loaded &&
                     (tilt > config.max_ground_tilt || uphill > config.max_uphill_tilt);
  if (heldFor(steep, now, config.ground_tilt_time, data.steep_since)) {
    raise(Hazard::ground_too_steep, data);
  }
}

void checkPlanner(const SafetyConfig& config, planning::PlanStatus status, bool single_support,
                  double now, SafetyMonitorData& data) noexcept {
  const bool infeasible = config.planner_infeasible_time > 0.0 && single_support &&
                          status == planning::PlanStatus::infeasible;
  if (heldFor(infeasible, now, config.planner_infeasible_time, data.infeasible_since)) {
    raise(Hazard::planner_infeasible, data);
  }
}

void checkDcm(const SafetyConfig& config, const Eigen::Vector2d& dcm, const SupportHull& reach,
              SafetyMonitorData& data) noexcept {
  if ((dcm - projectOntoHull(reach, dcm)).norm() > config.dcm_margin) {
    raise(Hazard::dcm_unrecoverable, data);
  }
}

void checkSupportTracking(const SafetyConfig& config,
                          const Eigen::Matrix<double, 12, 1>& target_joint_position,
                          const Eigen::Matrix<double, 12, 1>& joint_position, unsigned loaded_legs,
                          double now, SafetyMonitorData& data) noexcept {
  constexpr int kLegJoints = static_cast<int>(kLegJointNames.size());
  const Eigen::Matrix<double, 12, 1> error = (target_joint_position - joint_position).cwiseAbs();
  double largest = 0.0;  // [rad]
  for (int leg = 0; leg < static_cast<int>(kSideNames.size()); ++leg) {
    if ((loaded_legs & (1U << leg)) == 0) continue;
    largest = std::max(largest, error.segment<kLegJoints>(kLegJoints * leg).maxCoeff());
  }
  const bool lags = config.support_tracking_error > 0.0 && largest > config.support_tracking_error;
  if (heldFor(lags, now, config.support_tracking_time, data.tracking_since)) {
    raise(Hazard::support_tracking, data);
  }
}

void checkTickTime(const SafetyConfig& config, double tick_seconds,
                   SafetyMonitorData& data) noexcept {
  data.overruns = tick_seconds > config.tick_budget ? data.overruns + 1 : 0;
  if (data.overruns >= config.tick_overruns) raise(Hazard::tick_over_budget, data);
}

void raise(Hazard hazard, SafetyMonitorData& data) noexcept {
  data.active |= bit(hazard);
}

HazardSet closeTick(double now, SafetyMonitorData& data) noexcept {
  const HazardSet found = data.active;
  data.seen |= found;
  if ((found & kFallWarningHazards) != 0 && data.fall_warning_time < 0.0) {
    data.fall_warning_time = now;
  }
  data.active = 0;
  return found;
}

}  // namespace exorehab::control
