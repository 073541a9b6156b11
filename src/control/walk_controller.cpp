// The walk controller's tick: estimation, phase machine, the patient's pace, the reference of
// the phase's strategy, the DCM admittance and the log. The stack of tasks, the feedforward and
// the torques are in walk_controller_tasks.cpp.
#include "exorehab/control/walk_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "exorehab/control/drive_capacity.hpp"
#include "exorehab/control/joint_names.hpp"

namespace exorehab::control {

const char* toString(Strategy strategy) noexcept {
  return strategy == Strategy::time_rescaling ? "tr" : "op";
}

const char* toString(PhaseKind phase) noexcept {
  return phase == PhaseKind::single_support ? "single_support" : "double_support";
}

namespace {

constexpr int kLegJoints = RobotModel::kLegJointCount;
/// Corners of a rectangular sole.
constexpr int kSoleCorners = 4;
/// sigma* counts as at L_max within this share of it (a sum of rate x dt may stop a rounding
/// short).
constexpr double kPathEndTolerance = 1e-9;
/// The nominal target time measures the patient's ratio r = v_t / s' only where the nominal path
/// speed s' is at least this share of its mean: near take-off and touch-down s' -> 0 and the
/// quotient is the noise of the measured leg over nothing.
constexpr double kRatioMeasurableSpeedShare = 0.5;
/// Readings this many ticks older than the controller's clock are late (a latency, not a
/// dropped packet, which lags by one tick).
constexpr double kLateReadingTicks = 2.0;
/// Samples of a single support at which its drives' quasi-static need is computed [s]: the
/// support leg's posture changes over about 0.1 s, so 20 ms (about 45 samples a step) finds
/// its largest torques within a few N m, at a few milliseconds of set-up per walk.
constexpr double kSupportNeedStride = 0.02;
/// What the patient's pace is when there is no pre-recorded one.
constexpr double kNoPatientClock = std::numeric_limits<double>::quiet_NaN();

/// Checks the numbers of the configuration and the reference. Throws std::invalid_argument.
void validateConfiguration(const WalkControllerConfig& config, const WalkReference& reference) {
  if (reference.phases.empty() || reference.joints.cols() < 2) {
    throw std::invalid_argument("walk controller: the reference has no phases or samples");
  }
  if (!(config.period > 0.0)) throw std::invalid_argument("walk controller: period must be > 0");
  if (!(config.pace_min > 0.0) || !(config.pace_max > config.pace_min)) {
    throw std::invalid_argument("walk controller: need 0 < pace_min < pace_max");
  }
  validate(config.admittance_x, reference.omega);
  validate(config.admittance_y, reference.omega);
  if (!(config.com_velocity_filter_time >= 0.0)) {
    throw std::invalid_argument("walk controller: com_velocity_filter_time must be >= 0");
  }
  if (!(config.imu_orientation_filter_time >= 0.0)) {
    throw std::invalid_argument("walk controller: imu_orientation_filter_time must be >= 0");
  }
  if (!(config.imu_tilt_correction_time >= 0.0) || !(config.imu_tilt_correction_margin >= 0.0) ||
      !(config.imu_tilt_correction_max_rate >= 0.0)) {
    throw std::invalid_argument(
        "walk controller: imu_tilt_correction_time, _margin and _max_rate must be >= 0");
  }
  if (!(config.com_height_level_time >= 0.0)) {
    throw std::invalid_argument("walk controller: com_height_level_time must be >= 0");
  }
  const PlannedTransferConfig& transfer = config.planned_transfer;
  if (!(transfer.corridor_half_width > 0.0 && transfer.corridor_half_width <= 1.0) ||
      !(transfer.pace_min > 0.0) || !(transfer.pace_max > transfer.pace_min)) {
    throw std::invalid_argument(
        "walk controller: need 0 < planned_transfer.corridor_half_width <= 1 and 0 < "
        "planned_transfer.pace_min < planned_transfer.pace_max");
  }
  if (!(config.feedforward_min_load_share >= 0.0 && config.feedforward_min_load_share <= 0.5)) {
    throw std::invalid_argument("walk controller: need 0 <= feedforward_min_load_share <= 0.5");
  }
}

/// Checks that both robot models describe the same robot (sizes and frames). Throws
/// std::invalid_argument.
void validateRobots(const RobotModel& estimation_robot, const RobotModel& target_robot,
                    const EstimatorModel& estimator) {
  bool same = target_robot.configurationSize() == estimation_robot.configurationSize() &&
              target_robot.velocitySize() == estimation_robot.velocitySize() &&
              target_robot.frameId("pelvis") == estimator.pelvis_frame;
  for (std::size_t side = 0; side < kSideNames.size(); ++side) {
    same = same && target_robot.frameId(sideName(side, "sole")) == estimator.sole_frame[side];
  }
  if (!same) {
    throw std::invalid_argument(
        "walk controller: the estimation and target robot models must describe the same robot");
  }
}

/// The constant part of the controller; updates `estimation_robot` at q (frame ids, sensor
/// height). Throws std::invalid_argument. Configuration time.
WalkControllerModel makeControllerModel(const WalkControllerConfig& config,
                                        RobotModel& estimation_robot,
                                        const RobotModel& target_robot,
                                        const WalkReference& reference,
                                        const Eigen::VectorXd& initial_q) {
  WalkControllerModel model{config, reference, makeEstimatorModel(estimation_robot, initial_q),
                            estimation_robot.velocitySize()};
  validateConfiguration(config, reference);
  validateRobots(estimation_robot, target_robot, model.estimator);
  model.estimator.com_velocity_filter_time = config.com_velocity_filter_time;
  model.estimator.imu_orientation_filter_time = config.imu_orientation_filter_time;
  model.estimator.imu_tilt_correction_time = config.imu_tilt_correction_time;
  model.estimator.imu_tilt_correction_margin = config.imu_tilt_correction_margin;
  model.estimator.imu_tilt_correction_max_rate = config.imu_tilt_correction_max_rate;
  model.estimator.sole = reference.sole_polygon;
  for (int j = 0; j < RobotModel::kJointCount; ++j)
    model.drive_torque_limit[j] = target_robot.jointTorqueLimit(j);
  if (config.safety.drive_capacity_margin > 0.0) {
    model.support_torque_need = supportTorqueNeeds(estimation_robot, reference, initial_q,
                                                   model.estimator.sole_frame, kSupportNeedStride);
    // From step k on: a walk does not start (or go on) toward a step its drives cannot carry.
    for (int k = static_cast<int>(model.support_torque_need.size()) - 2; k >= 0; --k) {
      model.support_torque_need[k] =
          model.support_torque_need[k].cwiseMax(model.support_torque_need[k + 1]);
    }
    estimation_robot.update(initial_q, Eigen::VectorXd::Zero(model.velocity_size));
  }
  return model;
}

/// The data of the controller at rest in `initial_q`, every buffer sized; updates
/// `target_robot` at (initial_q, 0). `estimation_robot` was updated at initial_q by
/// makeControllerModel(). Configuration time.
WalkControllerData makeControllerData(const WalkControllerModel& model,
                                      const RobotModel& estimation_robot, RobotModel& target_robot,
                                      const Eigen::VectorXd& initial_q) {
  const int nv = model.velocity_size;
  const std::array<int, 2>& soles = model.estimator.sole_frame;
  WalkControllerData data(nv);
  data.estimator = makeEstimatorData(estimation_robot, Side::left,
                                     estimation_robot.framePlacement(soles[0]).position);
  // Until the first tick, the estimate is the initial configuration at rest.
  data.estimator.state.q = initial_q;
  for (int side = 0; side < 2; ++side) {
    data.estimator.state.sole[side] = estimation_robot.framePlacement(soles[side]);
  }
  target_robot.update(initial_q, Eigen::VectorXd::Zero(nv));
  data.q_target = initial_q;
  data.single_support_durations.reserve(model.reference.steps.size());
  data.end_of_step_com_errors.reserve(model.reference.steps.size());
  const Eigen::Vector3d com = target_robot.centerOfMass();
  data.reference.lip.com = com.head<2>();
  data.reference.lip.cop = com.head<2>();
  data.reference.lip.dcm = com.head<2>();
  for (int side = 0; side < 2; ++side) {
    data.held_soles[side] = target_robot.framePlacement(soles[side]);
  }
  return data;
}

/// The convex hull of two axis-aligned soles (world) [m].
SupportHull hullOfTwoSoles(const planning::SupportPolygon& a,
                           const planning::SupportPolygon& b) noexcept {
  const std::array<Eigen::Vector2d, 2 * kSoleCorners> corners = {{{a.x_min, a.y_min},
                                                                  {a.x_max, a.y_min},
                                                                  {a.x_max, a.y_max},
                                                                  {a.x_min, a.y_max},
                                                                  {b.x_min, b.y_min},
                                                                  {b.x_max, b.y_min},
                                                                  {b.x_max, b.y_max},
                                                                  {b.x_min, b.y_max}}};
  return convexHull(corners.data(), static_cast<int>(corners.size()));
}

}  // namespace

WalkController::WalkController(const WalkControllerConfig& config, RobotModel& estimation_robot,
                               RobotModel& target_robot, const WalkReference& reference,
                               const Eigen::VectorXd& initial_q)
    : model_(makeControllerModel(config, estimation_robot, target_robot, reference, initial_q)),
      data_(makeControllerData(model_, estimation_robot, target_robot, initial_q)),
      estimation_robot_(estimation_robot),
      target_robot_(target_robot),
      single_support_reference_(makeSingleSupportReference(config, reference)),
      double_support_reference_(makeDoubleSupportReference(config, reference)),
      stop_reference_(makeStopReference(config, reference)) {
  startPhase(0, 0.0);
}

const Vector12& WalkController::tick(const SensorReadings& raw_sensors,
                                     double pace_ratio) noexcept {
  const SensorReadings& readings = withCoasting(raw_sensors);
  const SensorReadings& sensors = withoutStuckEncoders(compensateLatency(readings));
  const double now = sensors.time;
  data_.log.time = now;
  const SafetyConfig& safety = model_.config.safety;
  data_.estimator.distrusted_joints = distrustedJoints();
  if (!readingsPlausible(safety, readings, now, data_.safety) ||
      !control::estimate(model_.estimator, estimation_robot_, sensors, data_.estimator)) {
    // Bridged by the last safe torques; once the burst outlasts the hold time, the walk stops
    // as soon as readings come back (and a fall is warned of meanwhile).
    reactToHazards(now);
    data_.readings_held = true;
    data_.log.status = TickStatus::held_invalid_sensors;
    return data_.joint_torques;
  }
  adoptEstimatedJoints();
  if (data_.readings_held) resumeAfterHeldReadings();
  if (data_.tick_reported) checkTickTime(safety, data_.tick_seconds, data_.safety);
  data_.tick_reported = false;
  checkEncoders(safety, raw_sensors, data_.v_target.tail<12>(), now, data_.safety);
  updatePhase(now);
  observeSwingLeg(sensors);
  waitForLanding();
  anchorOnTheLoadedSole();
  if (inSingleSupport()) {
    referenceSingleSupport(sensors, pace_ratio, now);
  } else {
    referenceDoubleSupport(now);
  }
  commandCop();
  controlFootForces();
  integrateTargets(now);
  computeTorques(sensors);
  monitorTick(sensors, now);
  writeLog();
  return data_.joint_torques;
}

const SensorReadings& WalkController::compensateLatency(const SensorReadings& sensors) noexcept {
  const double period = model_.config.period;
  if (data_.ticks_run == 0) data_.clock_start = sensors.time;
  const double own_time = data_.clock_start + static_cast<double>(data_.ticks_run) * period;
  ++data_.ticks_run;
  const double largest = std::floor(model_.config.max_latency_compensation / period);
  const double lag = std::clamp(std::round((own_time - sensors.time) / period), 0.0, largest);
  data_.readings_late = lag >= kLateReadingTicks;
  if (!data_.readings_late) return sensors;  // fresh, or a dropped packet: as they are
  // Only the clock moves: predicting the joints forward by their (as late) rates adds to the
  // derivative action that makes the PD chatter (13 of the 40 walks of the latency campaign
  // completed so, 17 with the attitude also turned by the gyro).
  data_.compensated_sensors = sensors;
  data_.compensated_sensors.time = sensors.time + lag * period;
  return data_.compensated_sensors;
}

const SensorReadings& WalkController::withoutStuckEncoders(const SensorReadings& sensors) noexcept {
  const unsigned stuck = distrustedJoints();
  if (stuck == 0) return sensors;
  if (&sensors != &data_.compensated_sensors) data_.compensated_sensors = sensors;
  for (int j = 0; j < RobotModel::kJointCount; ++j) {
    if ((stuck & (1U << j)) == 0) continue;
    data_.compensated_sensors.joint_position[j] =
        data_.q_target[RobotModel::kBaseCoordinateCount + j];
    data_.compensated_sensors.joint_velocity[j] =
        data_.v_target[RobotModel::kBaseVelocityCount + j];
  }
  return data_.compensated_sensors;
}

namespace {

/// Whether a group missing since `lost_since` [s] (now its first tick when < 0, set here) is
/// still coasted at `now`: it had plausible readings, and for at most `coast_time` [s] (> 0).
bool stillCoasted(bool had_readings, double coast_time, double now, double& lost_since) noexcept {
  if (lost_since < 0.0) lost_since = now;
  return had_readings && coast_time > 0.0 && now - lost_since <= coast_time;
}

}  // namespace

void WalkController::rememberPlausibleGroups(const SensorReadings& sensors, bool imu,
                                             bool soles) noexcept {
  WalkControllerData::CoastedReadings& c = data_.coasted;
  if (imu) {
    c.last.imu_orientation = sensors.imu_orientation;
    c.last.imu_angular_velocity = sensors.imu_angular_velocity;
    c.last.imu_linear_acceleration = sensors.imu_linear_acceleration;
    c.has_imu = true;
    c.imu_lost_since = -1.0;
  }
  if (soles) {
    c.last.sole = sensors.sole;
    c.has_soles = true;
    c.soles_lost_since = -1.0;
  }
}

const SensorReadings& WalkController::withCoasting(const SensorReadings& sensors) noexcept {
  const SafetyConfig& safety = model_.config.safety;
  WalkControllerData::CoastedReadings& c = data_.coasted;
  const ReadingCheck imu_check = checkImu(safety, sensors);
  const ReadingCheck soles_check = checkSoles(safety, sensors);
  const bool imu_good = imu_check == ReadingCheck::plausible;
  const bool soles_good = soles_check == ReadingCheck::plausible;
  rememberPlausibleGroups(sensors, imu_good, soles_good);
  const double now = sensors.time;
  const bool imu =
      !imu_good && stillCoasted(c.has_imu, safety.imu_coast_time, now, c.imu_lost_since);
  const bool soles =
      !soles_good && stillCoasted(c.has_soles, safety.force_coast_time, now, c.soles_lost_since);
  if (!imu && !soles) return sensors;
  // The other readings are checked as they came (readingsPlausible() in tick()).
  SensorReadings& held = data_.coasted_sensors;
  held = sensors;
  if (imu) {
    held.imu_orientation = c.last.imu_orientation;
    held.imu_angular_velocity = c.last.imu_angular_velocity;
    held.imu_linear_acceleration = c.last.imu_linear_acceleration;
    raise(hazardOf(imu_check), data_.safety);
  }
  if (soles) {
    held.sole = c.last.sole;
    raise(hazardOf(soles_check), data_.safety);
  }
  return held;
}

unsigned WalkController::distrustedJoints() const noexcept {
  return model_.config.safety.solve_stuck_joints ? data_.safety.stuck_encoders : 0U;
}

void WalkController::adoptEstimatedJoints() noexcept {
  const unsigned stuck = distrustedJoints();
  for (int j = 0; j < RobotModel::kJointCount; ++j) {
    if ((stuck & (1U << j)) == 0) continue;
    data_.compensated_sensors.joint_position[j] =
        data_.estimator.state.q[RobotModel::kBaseCoordinateCount + j];
  }
}

void WalkController::resumeAfterHeldReadings() noexcept {
  data_.readings_held = false;
  const EstimatedState& s = data_.estimator.state;
  constexpr int kJoints = RobotModel::kJointCount;
  constexpr int kAttitude = 3;  // the base's quaternion (w, x, y, z) follows its position
  data_.q_target.segment<4>(kAttitude) = s.q.segment<4>(kAttitude);
  data_.q_target.tail<kJoints>() = s.q.tail<kJoints>() + data_.held_position_error;
  data_.v_target.head<RobotModel::kBaseVelocityCount>() =
      s.v.head<RobotModel::kBaseVelocityCount>();
  data_.v_target.tail<kJoints>() = s.v.tail<kJoints>() + data_.held_velocity_error;
  anchorOn(data_.estimator.anchor_side);
  // The held ticks' torques and accelerations were never integrated: the momentum balance and
  // the velocity fusion restart from here.
  data_.torque_observer.fusing = false;
  if (data_.torque_observer.leg >= 0) {
    startTorqueObserver(data_.torque_observer.leg, data_.torque_observer);
  }
}

void WalkController::adoptLandedLeg(Side landed) noexcept {
  const EstimatedState& s = data_.estimator.state;
  if (!s.valid) return;
  const int leg = kLegJoints * static_cast<int>(landed);
  data_.q_target.segment<kLegJoints>(RobotModel::kBaseCoordinateCount + leg) =
      s.q.segment<kLegJoints>(RobotModel::kBaseCoordinateCount + leg);
  data_.v_target.segment<kLegJoints>(RobotModel::kBaseVelocityCount + leg) =
      s.v.segment<kLegJoints>(RobotModel::kBaseVelocityCount + leg);
}

void WalkController::requestStop() noexcept {
  raise(Hazard::stop_requested, data_.safety);
}

void WalkController::reportTickTime(double seconds) noexcept {
  data_.tick_seconds = seconds;
  data_.tick_reported = true;
}

void WalkController::beginStop(Hazard reason, double now) noexcept {
  if (stopping() || data_.finished || !model_.config.safety.safe_stop) return;
  data_.stop_reason = reason;
  data_.stop_time = now;
}

void WalkController::monitorTick(const SensorReadings& sensors, double now) noexcept {
  const SafetyConfig& safety = model_.config.safety;
  const EstimatedState& s = data_.estimator.state;
  const int anchor = static_cast<int>(data_.estimator.anchor_side);
  checkImuOdometry(safety, s.sole[anchor].rotation, s.loaded[anchor], now, data_.safety);
  // The sole through the IMU's own attitude: R_imu R_estimate^T R_sole (the estimate's attitude
  // carries the tilt offset, which levels a slope within a few tenths of a second).
  const bool standing_at_start = data_.phase_index == 0 && !inSingleSupport() && !stopping();
  if (standing_at_start) {
    const Eigen::Matrix3d raw_sole = sensors.imu_orientation.normalized().toRotationMatrix() *
                                     data_.estimator.orientation.toRotationMatrix().transpose() *
                                     s.sole[anchor].rotation;
    checkGroundTilt(safety, raw_sole, s.loaded[anchor], standing_at_start, now, data_.safety);
  }
  checkPlanner(safety, data_.reference.plan.status, inSingleSupport(), now, data_.safety);
  if (!data_.finished) checkDcm(safety, data_.dcm, dcmReach(), data_.safety);
  const unsigned both_legs = 0b11U;
  const unsigned loaded_legs =
      inSingleSupport() ? 1U << static_cast<int>(currentPhase().support) : both_legs;
  checkSupportTracking(safety, data_.q_target.tail<12>(), s.q.tail<12>(), loaded_legs, now,
                       data_.safety);
  checkLanding(now);
  checkActuators(safety, sensors.joint_torque, now, data_.safety);
  const int step = currentPhase().step;
  if (!data_.finished && step >= 0 && step < static_cast<int>(model_.support_torque_need.size())) {
    checkDriveCapacity(safety, sensors.joint_torque_limit, model_.drive_torque_limit,
                       model_.support_torque_need[step], data_.safety);
  }
  recordTorqueCommand(data_.joint_torques, model_.drive_torque_limit, data_.safety);
  checkLateReadings(safety, data_.readings_late, now, data_.safety);
  // The offset's change since the first take-off (phase 1), when it set the reference.
  const Eigen::Quaterniond& offset = data_.estimator.imu_offset;
  const double change =
      data_.phase_index > 0
          ? Eigen::AngleAxisd(offset * data_.take_off_imu_offset.inverse()).angle()
          : 0.0;
  checkImuOffset(safety, Eigen::AngleAxisd(offset).angle(), change, data_.safety);
  checkSoleRise(safety, s.sole[0].position.z() - s.sole[1].position.z(),
                data_.held_soles[0].position.z() - data_.held_soles[1].position.z(),
                !inSingleSupport(), now, data_.safety);
  reactToHazards(now);
}

void WalkController::reactToHazards(double now) noexcept {
  const HazardSet found = closeTick(now, data_.safety);
  data_.log.hazards = found;
  data_.log.fall_warning = (found & kFallWarningHazards) != 0;
  if ((found & kStoppingHazards) != 0) beginStop(firstHazard(found & kStoppingHazards), now);
}

SupportHull WalkController::dcmReach() const noexcept {
  const planning::SupportPolygon& sole = model_.reference.sole_polygon;
  if (!inSingleSupport()) return data_.cop_hull;  // both soles
  const ReferencePhase& phase = currentPhase();
  const ReferenceStep& step = model_.reference.steps[phase.step];
  // The swing sole's nominal landing, moved with the support sole's own landing error.
  const std::size_t next = static_cast<std::size_t>(phase.step) + 1;
  const Eigen::Vector3d landing =
      next < model_.reference.steps.size()
          ? model_.reference.steps[next].support_sole
          : model_.reference.final_soles[static_cast<int>(opposite(step.support))];
  Eigen::Vector3d moved = landing + (data_.support_origin - step.support_sole);
  moved.head<2>() += data_.landing_offset;  // step adaptation's
  return hullOfTwoSoles(data_.support_polygon, placedSole(sole, moved, {}));
}

void WalkController::checkLanding(double now) noexcept {
  if (!data_.landing_pending) return;
  if (data_.finished) {
    data_.landing_pending = false;
    return;
  }
  // The sole swung in the last single support (the one before this phase, or before the
  // double support that has just ended: a take-off without its landing is missed too).
  const int single = data_.phase_index - (inSingleSupport() ? 2 : 1);
  const Side landed = opposite(model_.reference.phases[std::max(single, 0)].support);
  if (data_.estimator.state.normal_force[static_cast<int>(landed)] >
      model_.config.touch_down_force) {
    data_.landing_pending = false;
  } else if (now > data_.landing_deadline || inSingleSupport()) {
    data_.landing_pending = false;
    raise(Hazard::missed_touch_down, data_.safety);
  }
}

bool WalkController::inSingleSupport() const noexcept {
  return !data_.finished && currentPhase().kind == PhaseKind::single_support;
}

double WalkController::nominalTime(double now) const noexcept {
  if (data_.finished) return model_.reference.duration();
  const ReferencePhase& phase = currentPhase();
  if (phase.kind == PhaseKind::single_support) {
    return model_.reference.steps[phase.step].take_off + data_.reference.step_time;
  }
  const double elapsed = now - data_.phase_start;
  const double duration = data_.reference.phase_duration;
  const double scale = duration > 0.0 ? (phase.end - phase.start) / duration : 1.0;
  // Before phase_start (the rest of the last plan played first), the transfer's start.
  return std::clamp(phase.start + elapsed * scale, phase.start, phase.end);
}

void WalkController::updatePhase(double now) noexcept {
  if (data_.finished) return;
  if (stopping() && !data_.stop_transfer && !inSingleSupport()) startStopTransfer(now);
  const ReferencePhase& phase = currentPhase();
  const double elapsed = now - data_.phase_start;
  const bool done = phase.kind == PhaseKind::single_support
                        ? singleSupportDone(model_.reference.steps[phase.step], now, elapsed)
                        : doubleSupportDone(elapsed);
  if (!done) return;
  if (data_.stop_transfer ||
      data_.phase_index + 1 >= static_cast<int>(model_.reference.phases.size())) {
    data_.finished = true;
    return;
  }
  startPhase(data_.phase_index + 1, now);
}

void WalkController::waitForLanding() noexcept {
  if (!data_.awaiting_landing || inSingleSupport()) return;
  const WalkControllerConfig& config = model_.config;
  // The sole that landed is the previous single support's swing sole (awaiting_landing is only
  // set in a double support that follows one).
  const Side landing = opposite(model_.reference.phases[data_.phase_index - 1].support);
  const double force = data_.estimator.state.normal_force[static_cast<int>(landing)];
  if (force > config.touch_down_force || data_.landing_waited >= config.landing_wait) {
    data_.awaiting_landing = false;
    return;
  }
  data_.phase_start += config.period;
  data_.landing_waited += config.period;
}

bool WalkController::doubleSupportDone(double elapsed) const noexcept {
  const double duration = data_.reference.phase_duration;
  if (elapsed < duration) return false;
  if (data_.stop_transfer) return true;
  const TakeOffConfig& take_off = model_.config.take_off;
  const bool before_step = data_.phase_index + 1 < static_cast<int>(model_.reference.phases.size());
  if (!before_step || elapsed >= duration + take_off.max_wait) return true;
  return takeOffDcmError(measuredDcm() - data_.reference.lip.dcm, take_off.forward_allowance) <=
         take_off.dcm_tolerance;
}

double takeOffDcmError(const Eigen::Vector2d& error, double forward_allowance) noexcept {
  const double forward = error.x() > 0.0 ? std::max(error.x() - forward_allowance, 0.0) : error.x();
  return std::hypot(forward, error.y());
}

Eigen::Vector2d WalkController::measuredDcm() const noexcept {
  const EstimatedState& s = data_.estimator.state;
  return s.com.head<2>() + s.com_velocity.head<2>() / model_.reference.omega;
}

bool WalkController::singleSupportDone(const ReferenceStep& step, double now,
                                       double elapsed) noexcept {
  const WalkControllerConfig& config = model_.config;
  const int swing = static_cast<int>(opposite(step.support));
  const bool path_done =
      data_.reference.path >= step.swing_path.length() * (1.0 - kPathEndTolerance);
  const bool touched = data_.estimator.state.normal_force[swing] > config.touch_down_force;
  const double nominal = step.touch_down - step.take_off;
  if (path_done && data_.path_end_time < 0.0) data_.path_end_time = now;
  const bool early_touch = touched && !path_done && !stopping();
  const bool raised = early_touch && raisedLanding(step, swing);
  const bool landed = early_touch && landedWithThePatient(step, swing);
  // During a safe stop a touch-down ends the step wherever the path is: both feet down is the
  // stop's aim (a sagging body puts the swing sole on the ground early). So does one on higher
  // ground than planned, which stops the walk, and a loaded landing the patient has made.
  const bool done = ((path_done || stopping() || raised || landed) && touched) ||
                    (path_done && now - data_.path_end_time > config.touch_down_wait) ||
                    elapsed > config.max_step_extension * nominal;
  if (done) {
    if (landed) ++data_.patient_landings;
    recordStep(step, elapsed);
    data_.landing_pending = !touched;
    data_.landing_deadline = now + config.safety.touch_down_deadline;
  }
  return done;
}

bool WalkController::raisedLanding(const ReferenceStep& step, int swing) noexcept {
  const UnexpectedGroundConfig& config = model_.config.unexpected_ground;
  if (!config.enabled) return false;
  // Heights seen through an attitude that tilts the loaded support sole past the IMU / odometry
  // limit are not the ground's: that disagreement stops the walk itself within
  // imu_disagreement_time, and a stop on higher ground would press a sole onto nothing.
  if (data_.safety.disagreement_since >= 0.0) return false;
  const double share = data_.reference.path / step.swing_path.length();
  const double lowest =
      lowestCornerHeight(data_.estimator.state.sole[swing], model_.reference.sole_polygon);
  if (!raisedTouchDown(config, share, true, lowest, data_.support_origin.z())) return false;
  data_.raised_landing = true;
  data_.raised_sole = swing;
  raise(Hazard::unexpected_ground, data_.safety);
  return true;
}

bool WalkController::landedWithThePatient(const ReferenceStep& step, int swing) const noexcept {
  const double length = step.swing_path.length();
  const auto& force = data_.estimator.state.normal_force;
  return patientLanded(model_.config.patient_landing, data_.patient_path / length,
                       data_.reference.path / length, force[swing], force[1 - swing]);
}

void WalkController::recordStep(const ReferenceStep& step, double elapsed) noexcept {
  const double nominal = step.touch_down - step.take_off;
  data_.single_support_durations.push_back(elapsed);
  const Eigen::Vector2d goal(step.goal.x.position + data_.support_origin.x(),
                             step.goal.y.position + data_.support_origin.y());
  data_.end_of_step_com_errors.push_back((data_.estimator.state.com.head<2>() - goal).norm());
  data_.previous_step_pace = elapsed > 0.0 ? nominal / elapsed : 1.0;
  ++data_.steps_completed;
}

void WalkController::startPhase(int index, double now) noexcept {
  data_.phase_index = index;
  data_.phase_start = now;
  data_.reference.plan = PlanReport{};  // a phase's plan is its own: "none" until it plans
  const ReferencePhase& phase = model_.reference.phases[index];
  data_.reference.phase_duration = phase.end - phase.start;
  // Re-anchor the odometry and the target model on the support foot at take-off (a foot that
  // just landed may still bounce or slide; in double support the previous anchor stays).
  const bool take_off = phase.kind == PhaseKind::single_support;
  const bool after_step =
      index > 0 && model_.reference.phases[index - 1].kind == PhaseKind::single_support;
  if (!take_off && after_step && model_.config.landed_leg_from_encoders) {
    adoptLandedLeg(opposite(model_.reference.phases[index - 1].support));
  }
  anchorOn(take_off || index == 0 ? phase.support : data_.estimator.anchor_side);
  if (take_off && model_.config.torque_observer.enabled) {
    startTorqueObserver(static_cast<int>(opposite(phase.support)), data_.torque_observer);
  } else {
    stopTorqueObserver(data_.torque_observer);
  }
  if (!take_off) {
    data_.awaiting_landing = after_step;
    data_.landing_waited = 0.0;
    data_.playing_plan_rest = false;
    if (stopping()) {
      startStopTransfer(now);
    } else {
      holdFeetHulls();
      if (after_step) playPlanRest(now);
      double_support_reference_->startPhase(referenceInput(now, 0.0, kNoPatientClock),
                                            data_.reference);
    }
    return;
  }
  const ReferenceStep& step = model_.reference.steps[phase.step];
  if (phase.step == 0) data_.take_off_imu_offset = data_.estimator.imu_offset;
  data_.patient_path = 0.0;
  data_.path_end_time = -1.0;
  data_.raised_landing = false;
  data_.swing_height_gap = 0.0;
  data_.landing_press = {};
  data_.swing_height_dz = 0.0;
  data_.patient_clock = 0.0;
  data_.patient_ratio = 1.0;  // nominal until the path moves fast enough to measure it
  data_.support_origin = data_.estimator.anchor;
  data_.reference.path = 0.0;
  data_.reference.path_rate = 0.0;
  data_.reference.step_time = 0.0;
  data_.reference.phase_duration = step.touch_down - step.take_off;
  single_support_reference_->startPhase(referenceInput(now, 0.0, kNoPatientClock), data_.reference);
  // The new path's start, until the tick.
  step.swing_path.evaluate(data_.reference.path, data_.swing_set_point);
  // After an adapted step the swing sole starts that far from its nominal relative placement.
  data_.start_offset = -data_.landing_offset;
  data_.landing_offset.setZero();
}

void WalkController::playPlanRest(double now) noexcept {
  const WalkControllerConfig& config = model_.config;
  if (!config.finish_plan_after_landing ||
      config.double_support != DoubleSupportReference::nominal) {
    return;
  }
  const double left = single_support_reference_->planTimeLeft();
  if (left <= 0.0) return;
  data_.playing_plan_rest = true;
  data_.phase_start = now + left;  // the transfer's clock starts where the plan ends
}

void WalkController::startStopTransfer(double now) noexcept {
  data_.stop_transfer = true;
  data_.phase_start = now;
  data_.awaiting_landing = false;  // the stop's clock runs from now, landed or not
  data_.playing_plan_rest = false;
  holdFeetHulls();
  data_.reference.plan = PlanReport{};  // also when a stop starts within a phase
  stop_reference_->startPhase(referenceInput(now, 0.0, kNoPatientClock), data_.reference);
}

void WalkController::anchorOn(Side anchor) noexcept {
  EstimatorData& estimator = data_.estimator;
  if (anchor != estimator.anchor_side) reanchor(estimator, anchor);
  // Only placements are needed here (the stack of tasks runs the full update every tick).
  target_robot_.updateKinematics(data_.q_target);
  const int anchor_frame = model_.estimator.sole_frame[static_cast<int>(anchor)];
  const Eigen::Vector3d shift =
      estimator.anchor - target_robot_.framePlacement(anchor_frame).position;
  data_.q_target.head<3>() += shift;
  target_robot_.updateKinematics(data_.q_target);
  for (int side = 0; side < 2; ++side) {
    // Feet on the ground are held where they are (flat, at the estimated position).
    FramePlacement placement = target_robot_.framePlacement(model_.estimator.sole_frame[side]);
    if (estimator.state.valid) {
      placement.position = estimator.state.sole[side].position;
      placement.position.z() = estimator.anchor.z();
      if (data_.raised_landing && side != static_cast<int>(anchor)) {
        // Landed on higher ground: held where it stands, pressed onto it.
        placement.position.z() =
            lowestCornerHeight(estimator.state.sole[side], model_.reference.sole_polygon) -
            model_.config.unexpected_ground.press_depth;
      }
    }
    const double yaw = std::atan2(placement.rotation(1, 0), placement.rotation(0, 0));
    placement.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    data_.held_soles[side] = placement;
  }
}

void WalkController::anchorOnTheLoadedSole() noexcept {
  EstimatorData& estimator = data_.estimator;
  if (!stopping() || inSingleSupport() || !estimator.state.valid) return;
  const Side other = opposite(estimator.anchor_side);
  const std::array<bool, 2>& loaded = estimator.state.loaded;
  if (!loaded[static_cast<int>(estimator.anchor_side)] && loaded[static_cast<int>(other)]) {
    reanchor(estimator, other);
  }
}

WalkController::PatientPace WalkController::patientPace(const ReferenceStep& step,
                                                        const SensorReadings& sensors,
                                                        double pace_ratio) noexcept {
  const WalkControllerConfig& config = model_.config;
  const bool follows_clock = single_support_reference_->followsPatientClock();
  PatientPace pace;
  pace.clock = kNoPatientClock;
  double requested = 0.0;  // v_t before saturation [rad/s]
  if (std::isfinite(pace_ratio)) {
    // The pre-recorded pace: the patient moves at `ratio` times the nominal path speed,
    // v_t = ratio s'(tau), at the nominal time tau of the leg's progress. For TR that is the
    // patient's own clock (no override: sigma* = s(clock)). OP may grant less or more than
    // asked, so its tau is s^-1(sigma*): a patient whose clock has run past the step's end
    // still asks to finish it at their pace, rather than for the swing's final rest speed.
    const double ratio = std::max(pace_ratio, 0.0);
    // Not clamped at the step's end: while the touch-down is awaited, TR keeps replaying the
    // nominal gait (which goes on into double support) instead of freezing its reference.
    data_.patient_clock += ratio * config.period;
    pace.clock = data_.patient_clock;
    const double tau = follows_clock ? std::min(data_.patient_clock, step.swing_path.duration())
                                     : data_.swing_set_point.time;  // s^-1(sigma*)
    requested = ratio * step.swing_path.speed(tau);
  } else {
    // Eq. (2) on the measured swing leg, at P(sigma*), T(sigma*) of the current sigma*
    // (evaluated at the end of the previous tick, or at the phase start).
    const guide::PathPoint& point = data_.swing_set_point;
    const int leg = kLegJoints * static_cast<int>(opposite(step.support));
    requested = guide::targetVelocity(config.guide, point.position, point.tangent,
                                      sensors.joint_position.segment<kLegJoints>(leg),
                                      sensors.joint_velocity.segment<kLegJoints>(leg));
  }
  const double nominal_speed = step.swing_path.length() / (step.touch_down - step.take_off);
  pace.target_velocity =
      std::clamp(requested, config.pace_min * nominal_speed, config.pace_max * nominal_speed);
  // TR replays the patient's clock itself; OP needs a strictly positive, saturated v_t.
  pace.asked_velocity =
      follows_clock && std::isfinite(pace.clock) ? requested : pace.target_velocity;
  return pace;
}

double WalkController::targetDuration(const guide::ArcLengthPath& path,
                                      double asked_velocity) noexcept {
  if (asked_velocity <= 0.0) return 0.0;
  if (model_.config.target_time == TargetTime::path_speed) {
    // T_t = (L_max - sigma*) / v_t.
    return std::max(path.length() - data_.reference.path, 0.0) / asked_velocity;
  }
  // T_t = (T - tau*) / r, r = v_t / s'(tau*), tau* = s^-1(sigma*) (of the previous tick). Near
  // the path's rest points s' -> 0 and the ratio cannot be measured: the last one is held.
  const double tau = data_.swing_set_point.time;
  const double nominal_speed = path.speed(tau);
  const double mean_speed = path.length() / path.duration();
  if (nominal_speed >= kRatioMeasurableSpeedShare * mean_speed) {
    data_.patient_ratio =
        std::clamp(asked_velocity / nominal_speed, model_.config.pace_min, model_.config.pace_max);
  }
  return std::max(path.duration() - tau, 0.0) / data_.patient_ratio;
}

void WalkController::referenceSingleSupport(const SensorReadings& sensors, double pace_ratio,
                                            double now) noexcept {
  const ReferenceStep& step = model_.reference.steps[currentPhase().step];
  const guide::ArcLengthPath& path = step.swing_path;
  const PatientPace pace = patientPace(step, sensors, pace_ratio);
  data_.target_velocity = pace.target_velocity;
  data_.patient_path =
      std::isfinite(pace.clock)
          ? path.arcLength(std::min(pace.clock, path.duration()))
          : std::min(data_.patient_path + pace.target_velocity * model_.config.period,
                     path.length());
  data_.reference.plan.target_time = targetDuration(path, pace.asked_velocity);
  single_support_reference_->update(referenceInput(now, pace.asked_velocity, pace.clock),
                                    data_.reference);
  // P(sigma*), T(sigma*) once per tick, for the swing task and the guide's torque.
  path.evaluate(data_.reference.path, data_.swing_set_point);
  data_.support_polygon = placedSole(step.polygon, data_.support_origin, {});
}

void WalkController::referenceDoubleSupport(double now) noexcept {
  data_.target_velocity = 0.0;
  if (data_.playing_plan_rest && now >= data_.phase_start) data_.playing_plan_rest = false;
  const bool stop = data_.stop_transfer && !data_.finished;
  if (data_.playing_plan_rest && !stop) {
    single_support_reference_->followPlanRest(referenceInput(now, 0.0, kNoPatientClock),
                                              data_.reference);
  } else {
    ReferenceStrategy& strategy = stop ? *stop_reference_ : *double_support_reference_;
    strategy.update(referenceInput(now, 0.0, kNoPatientClock), data_.reference);
  }
  data_.reference.plan.solve_us = 0.0;
  if (now - data_.phase_start > data_.reference.phase_duration && !data_.finished &&
      !data_.stop_transfer) {
    // Waiting for the take-off: hold the DCM reference where the transfer ended (u* = xi*,
    // c*' = omega (xi* - c*)), a LIP state that stays put, instead of a frozen moving one.
    LipReference& lip = data_.reference.lip;
    lip.cop = lip.dcm;
    lip.com_velocity = model_.reference.omega * (lip.dcm - lip.com);
  }
  const planning::SupportPolygon& sole = model_.reference.sole_polygon;
  data_.support_polygon = boundingBox(placedSole(sole, data_.held_soles[0].position, {}),
                                      placedSole(sole, data_.held_soles[1].position, {}));
}

ReferenceInput WalkController::referenceInput(double now, double target_velocity,
                                              double patient_time) const noexcept {
  return {.phase = currentPhase(),
          .finished = data_.finished,
          .elapsed = now - data_.phase_start,
          .nominal_time = nominalTime(now),
          .estimate = data_.estimator.state,
          .soles = data_.held_soles,
          .feet_hull = data_.feet_hull,
          .support_origin = data_.support_origin,
          .target_velocity = target_velocity,
          .pace_ratio = data_.patient_ratio,
          .patient_time = patient_time,
          .previous_step_pace = data_.previous_step_pace,
          .rest_sole = restSole()};
}

int WalkController::restSole() const noexcept {
  const bool on_flat_sole = data_.stop_transfer && data_.raised_sole >= 0 &&
                            model_.config.unexpected_ground.rest_on_flat_sole;
  return on_flat_sole ? 1 - data_.raised_sole : -1;
}

void WalkController::holdFeetHulls() noexcept {
  data_.feet_hull = feetHull(model_.config.polygon_margin);
  data_.cop_hull = feetHull(SoleMargin{});
}

SupportHull WalkController::feetHull(SoleMargin margin) const noexcept {
  const planning::SupportPolygon& sole = model_.reference.sole_polygon;
  // Resting on one sole: its rectangle twice, the hull of that sole alone.
  const int rest = restSole();
  const int first = rest >= 0 ? rest : 0;
  const int second = rest >= 0 ? rest : 1;
  return hullOfTwoSoles(placedSole(sole, data_.held_soles[first].position, margin),
                        placedSole(sole, data_.held_soles[second].position, margin));
}

void WalkController::commandCop() noexcept {
  const WalkControllerConfig& config = model_.config;
  const double omega = model_.reference.omega;
  const double dt = config.period;
  const LipReference& lip = data_.reference.lip;
  data_.dcm = measuredDcm();
  const Eigen::Vector2d cop(commandedCop(config.admittance_x, omega, lip.cop.x(), lip.dcm.x(),
                                         data_.dcm.x(), dt, data_.admittance_x),
                            commandedCop(config.admittance_y, omega, lip.cop.y(), lip.dcm.y(),
                                         data_.dcm.y(), dt, data_.admittance_y));
  data_.cop_command = inSingleSupport() ? clampToPolygon(cop, data_.support_polygon)
                                        : projectOntoHull(data_.cop_hull, cop);
}

void WalkController::observeSwingLeg(const SensorReadings& sensors) noexcept {
  const TorqueObserverConfig& config = model_.config.torque_observer;
  if (!config.enabled) return;
  TorqueObserverData& observer = data_.torque_observer;
  const EstimatedState& s = data_.estimator.state;
  const double dt = model_.config.period;
  // Every tick, so that the fused base velocity has settled at the take-off.
  const Eigen::Matrix3d attitude = data_.estimator.orientation.toRotationMatrix();
  const Eigen::Vector3d odometry = s.v.head<3>();
  const Eigen::Vector3d angular = s.v.segment<3>(3);
  observer.velocity = s.v;
  observer.velocity.head<3>() = fuseBaseVelocity(
      config,
      {odometry, attitude, angular, sensors.imu_linear_acceleration, model_.estimator.imu_position},
      dt, observer);
  if (observer.leg < 0) return;
  estimation_robot_.update(s.q, observer.velocity);
  updateTorqueObserver(config, estimation_robot_, observer.velocity, sensors.joint_torque, dt,
                       observer);
}

void WalkController::writeLog() noexcept {
  const ReferencePhase& phase = currentPhase();
  const bool single = inSingleSupport();
  const EstimatedState& s = data_.estimator.state;
  const ReferenceState& reference = data_.reference;
  TickLog& log = data_.log;
  log.phase = data_.finished ? PhaseKind::double_support : phase.kind;
  log.support = phase.support;
  log.step = single ? phase.step : -1;
  log.sigma = data_.patient_path;
  log.observed_torque = data_.torque_observer.estimate;
  log.sigma_ref = reference.path;
  log.target_velocity = data_.target_velocity;
  log.granted_velocity = single ? reference.path_rate : 0.0;
  log.target_time = reference.plan.target_time;
  log.planned_time = reference.plan.planned_time;
  log.band_min = reference.plan.band_min;
  log.band_max = reference.plan.band_max;
  log.band_count = reference.plan.band_count;
  log.band_gap_min = reference.plan.band_gap_min;
  log.band_gap_max = reference.plan.band_gap_max;
  log.landing_offset = data_.landing_offset;
  log.com = s.com.head<2>();
  log.com_velocity = s.com_velocity.head<2>();
  log.dcm = data_.dcm;
  log.dcm_ref = reference.lip.dcm;
  log.com_ref = reference.lip.com;
  log.com_target = data_.com_target;
  log.joint_error = data_.joint_error;
  log.sole_force = s.normal_force;
  log.cop = s.cop;
  log.cop_cmd = data_.cop_command;
  log.cop_ref = reference.lip.cop;
  log.polygon = data_.support_polygon;
  log.planner_status = reference.plan.status;
  log.planned = reference.plan.planned;
  log.solve_us = reference.plan.solve_us;
  log.status = data_.finished ? (stopping() ? TickStatus::stopped : TickStatus::finished)
                              : (stopping() ? TickStatus::stopping : TickStatus::ok);
}

}  // namespace exorehab::control
