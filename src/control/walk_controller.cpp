#include "exorehab/control/walk_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace exorehab::control {

const char* toString(Strategy strategy) noexcept {
  return strategy == Strategy::time_rescaling ? "tr" : "op";
}

const char* toString(PhaseKind phase) noexcept {
  return phase == PhaseKind::single_support ? "single_support" : "double_support";
}

namespace {

/// Levels of the stack of tasks, highest priority first.
constexpr int kLevelContacts = 0;
constexpr int kLevelCom = 1;
constexpr int kLevelPelvis = 2;
constexpr int kLevelPosture = 3;
/// Layout of q and v (robot_model.hpp): the floating base first, then the joints, left leg first.
constexpr int kBaseCoordinates = 7;               ///< q: pelvis position (3), quaternion (4)
constexpr int kBaseVelocities = 6;                ///< v: pelvis linear (3), angular (3) velocity
constexpr int kLegJoints = 6;                     ///< joints of one leg
constexpr int kJoints = RobotModel::kJointCount;  ///< both legs
/// Rows of a frame's Jacobian and of a contact wrench: linear (3), angular (3).
constexpr int kFrameRows = 6;
/// Rows of the levels: L0 contacts (a support foot and the swing leg, or two feet), L1 CoM
/// (3), L2 pelvis roll and pitch (2), L3 posture (every joint).
constexpr int kContactRows = 2 * kFrameRows, kComRows = 3, kPelvisRows = 2, kPostureRows = kJoints;
/// Corners of a rectangular sole.
constexpr int kSoleCorners = 4;
/// sigma* counts as at L_max within this share of it (a sum of rate x dt may stop a rounding
/// short).
constexpr double kPathEndTolerance = 1e-9;
/// The weight split between feet whose sole centres coincide: even.
constexpr double kEvenShare = 0.5;

/// Rotation error log(R_ref R^T) as a world-frame vector [rad] (axis-angle).
Eigen::Vector3d rotationError(const Eigen::Matrix3d& reference, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd error(reference * current.transpose());
  return error.angle() * error.axis();
}

/// Checks the configuration and the reference, and that both robot models describe the same
/// robot (sizes and frames). Throws std::invalid_argument. Configuration time.
void validateController(const WalkControllerConfig& config, const WalkReference& reference,
                        const RobotModel& estimation_robot, const RobotModel& target_robot,
                        const EstimatorModel& estimator) {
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
  if (target_robot.configurationSize() != estimation_robot.configurationSize() ||
      target_robot.velocitySize() != estimation_robot.velocitySize() ||
      target_robot.frameId("left_sole") != estimator.sole_frame[0] ||
      target_robot.frameId("right_sole") != estimator.sole_frame[1] ||
      target_robot.frameId("pelvis") != estimator.pelvis_frame) {
    throw std::invalid_argument(
        "walk controller: the estimation and target robot models must describe the same robot");
  }
}

/// The constant part of the controller; updates `estimation_robot` at q (frame ids, sensor
/// height). Throws std::invalid_argument (see validateController). Configuration time.
WalkControllerModel makeControllerModel(const WalkControllerConfig& config,
                                        RobotModel& estimation_robot,
                                        const RobotModel& target_robot,
                                        const WalkReference& reference,
                                        const Eigen::VectorXd& initial_q) {
  WalkControllerModel model{config, reference, makeEstimatorModel(estimation_robot, initial_q),
                            estimation_robot.velocitySize()};
  validateController(config, reference, estimation_robot, target_robot, model.estimator);
  model.estimator.com_velocity_filter_time = config.com_velocity_filter_time;
  model.estimator.imu_orientation_filter_time = config.imu_orientation_filter_time;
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
  data.ss_durations.reserve(model.reference.steps.size());
  data.end_errors.reserve(model.reference.steps.size());
  const Eigen::Vector3d com = target_robot.centerOfMass();
  data.reference.lip.com = com.head<2>();
  data.reference.lip.cop = com.head<2>();
  data.reference.lip.dcm = com.head<2>();
  for (int side = 0; side < 2; ++side) {
    data.foot_reference[side] = target_robot.framePlacement(soles[side]);
  }
  return data;
}

}  // namespace

WalkControllerData::WalkControllerData(int velocity_size)
    : stack(velocity_size, {kContactRows, kComRows, kPelvisRows, kPostureRows}),
      v_target(Eigen::VectorXd::Zero(velocity_size)),
      acceleration(Eigen::VectorXd::Zero(velocity_size)),
      jacobian(Eigen::MatrixXd::Zero(kFrameRows, velocity_size)),
      com_jacobian(Eigen::MatrixXd::Zero(3, velocity_size)),
      generalized(Eigen::VectorXd::Zero(velocity_size)),
      contact_jacobian(Eigen::Matrix<double, 2 * kFrameRows, Eigen::Dynamic>::Zero(
          2 * kFrameRows, velocity_size)) {}

WalkController::WalkController(const WalkControllerConfig& config, RobotModel& estimation_robot,
                               RobotModel& target_robot, const WalkReference& reference,
                               const Eigen::VectorXd& initial_q)
    : model_(makeControllerModel(config, estimation_robot, target_robot, reference, initial_q)),
      data_(makeControllerData(model_, estimation_robot, target_robot, initial_q)),
      estimation_robot_(estimation_robot),
      target_robot_(target_robot),
      single_support_reference_(makeSingleSupportReference(config, reference)),
      double_support_reference_(makeDoubleSupportReference(config, reference)) {
  startPhase(0, 0.0);
}

double WalkController::nominalTime(double now) const noexcept {
  if (data_.finished) return model_.reference.duration();
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  if (phase.kind == PhaseKind::single_support) {
    return model_.reference.steps[phase.step].take_off + data_.reference.step_time;
  }
  const double elapsed = now - data_.phase_start;
  const double duration = data_.reference.phase_duration;
  const double scale = duration > 0.0 ? (phase.end - phase.start) / duration : 1.0;
  return std::min(phase.start + elapsed * scale, phase.end);
}

void WalkController::startPhase(int index, double now) noexcept {
  data_.phase_index = index;
  data_.phase_start = now;
  const ReferencePhase& phase = model_.reference.phases[index];
  data_.reference.phase_duration = phase.end - phase.start;
  // Re-anchor the odometry and the target model on the support foot at take-off (a foot that
  // just landed may still bounce or slide; in double support the previous anchor stays).
  const Side anchor = phase.kind == PhaseKind::single_support || index == 0
                          ? phase.support
                          : data_.estimator.anchor_side;
  if (anchor != data_.estimator.anchor_side) reanchor(data_.estimator, anchor);
  // Only placements are needed here (fillTasks() runs the full update every tick).
  target_robot_.updateKinematics(data_.q_target);
  const int anchor_frame = model_.estimator.sole_frame[static_cast<int>(anchor)];
  const Eigen::Vector3d shift =
      data_.estimator.anchor - target_robot_.framePlacement(anchor_frame).position;
  data_.q_target.head<3>() += shift;
  target_robot_.updateKinematics(data_.q_target);
  for (int side = 0; side < 2; ++side) {
    // Feet on the ground are held where they are (flat, at the estimated position).
    FramePlacement placement = target_robot_.framePlacement(model_.estimator.sole_frame[side]);
    if (data_.estimator.state.valid) {
      placement.position = data_.estimator.state.sole[side].position;
      placement.position.z() = data_.estimator.anchor.z();
    }
    const double yaw = std::atan2(placement.rotation(1, 0), placement.rotation(0, 0));
    placement.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    data_.foot_reference[side] = placement;
  }
  const double no_pace = std::numeric_limits<double>::quiet_NaN();
  if (phase.kind == PhaseKind::single_support) {
    const ReferenceStep& step = model_.reference.steps[phase.step];
    data_.sigma = 0.0;
    data_.path_done_at = -1.0;
    data_.patient_clock = 0.0;
    data_.support_origin = data_.estimator.anchor;
    data_.reference.path = 0.0;
    data_.reference.path_rate = 0.0;
    data_.reference.step_time = 0.0;
    data_.reference.phase_duration = step.touch_down - step.take_off;
    single_support_reference_->startPhase(referenceInput(now, 0.0, no_pace), data_.reference);
    // The new path's start, until the tick.
    step.swing_path.evaluate(data_.reference.path, data_.swing_point);
  } else {
    data_.feet_hull = feetHull();
    double_support_reference_->startPhase(referenceInput(now, 0.0, no_pace), data_.reference);
  }
}

void WalkController::updatePhase(double now) noexcept {
  if (data_.finished) return;
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const double elapsed = now - data_.phase_start;
  bool done = false;
  if (phase.kind == PhaseKind::single_support) {
    const ReferenceStep& step = model_.reference.steps[phase.step];
    const double length = step.swing_path.length();
    const int swing = static_cast<int>(opposite(step.support));
    const bool path_done = data_.reference.path >= length * (1.0 - kPathEndTolerance);
    const bool touched = data_.estimator.state.normal_force[swing] > model_.config.touch_down_force;
    const double nominal = step.touch_down - step.take_off;
    if (path_done && data_.path_done_at < 0.0) data_.path_done_at = now;
    done = (path_done && touched) ||
           (path_done && now - data_.path_done_at > model_.config.touch_down_wait) ||
           elapsed > model_.config.max_step_extension * nominal;
    if (done) {
      data_.ss_durations.push_back(elapsed);
      const Eigen::Vector2d goal(step.goal.x.position + data_.support_origin.x(),
                                 step.goal.y.position + data_.support_origin.y());
      data_.end_errors.push_back((data_.estimator.state.com.head<2>() - goal).norm());
      data_.previous_step_pace = elapsed > 0.0 ? nominal / elapsed : 1.0;
      ++data_.steps_completed;
    }
  } else {
    done = elapsed >= data_.reference.phase_duration;
  }
  if (!done) return;
  if (data_.phase_index + 1 >= static_cast<int>(model_.reference.phases.size())) {
    data_.finished = true;
    return;
  }
  startPhase(data_.phase_index + 1, now);
}

ReferenceInput WalkController::referenceInput(double now, double target_velocity,
                                              double patient_time) const noexcept {
  return {.phase = model_.reference.phases[data_.phase_index],
          .finished = data_.finished,
          .elapsed = now - data_.phase_start,
          .nominal_time = nominalTime(now),
          .estimate = data_.estimator.state,
          .feet = data_.foot_reference,
          .feet_hull = data_.feet_hull,
          .support_origin = data_.support_origin,
          .target_velocity = target_velocity,
          .patient_time = patient_time,
          .previous_step_pace = data_.previous_step_pace};
}

SupportHull WalkController::feetHull() const noexcept {
  const planning::SupportPolygon& sole = model_.reference.sole_polygon;
  std::array<Eigen::Vector2d, 2 * kSoleCorners> corners;
  for (int side = 0; side < 2; ++side) {
    const planning::SupportPolygon u =
        placedSole(sole, data_.foot_reference[side].position, model_.config.polygon_margin);
    Eigen::Vector2d* sole_corners = corners.data() + kSoleCorners * side;
    sole_corners[0] = {u.x_min, u.y_min};
    sole_corners[1] = {u.x_max, u.y_min};
    sole_corners[2] = {u.x_max, u.y_max};
    sole_corners[3] = {u.x_min, u.y_max};
  }
  return convexHull(corners.data(), static_cast<int>(corners.size()));
}

void WalkController::fillTasks(double now) noexcept {
  const TaskGains& g = model_.config.tasks;
  const int nv = target_robot_.velocitySize();
  const double omega = model_.reference.omega;
  target_robot_.update(data_.q_target, data_.v_target);
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const bool single = !data_.finished && phase.kind == PhaseKind::single_support;
  const Side support = phase.support;

  // L0: feet on the ground held in place; in single support, the swing leg on P(sigma*).
  TaskLevel& contacts = data_.stack.level(kLevelContacts);
  contacts.matrix.setZero();
  contacts.target.setZero();
  int row = 0;
  data_.contact_count = 0;
  for (int side = 0; side < 2; ++side) {
    if (single && side != static_cast<int>(support)) continue;
    const int frame = model_.estimator.sole_frame[side];
    target_robot_.frameJacobian(frame, data_.jacobian);
    data_.contact_jacobian.middleRows<kFrameRows>(kFrameRows * data_.contact_count++) =
        data_.jacobian;
    const FramePlacement current = target_robot_.framePlacement(frame);
    Eigen::Matrix<double, kFrameRows, 1> error;
    error.head<3>() = data_.foot_reference[side].position - current.position;
    error.tail<3>() = rotationError(data_.foot_reference[side].rotation, current.rotation);
    Eigen::Matrix<double, kFrameRows, 1> velocity;
    velocity.noalias() = data_.jacobian * data_.v_target;
    contacts.matrix.block(row, 0, kFrameRows, nv) = data_.jacobian;
    contacts.target.segment<kFrameRows>(row) = g.foot_stiffness * error - g.foot_damping * velocity;
    row += kFrameRows;
  }
  if (single) {
    const guide::PathPoint& point = data_.swing_point;
    const int leg = kLegJoints * static_cast<int>(opposite(support));
    for (int i = 0; i < kLegJoints; ++i) {
      contacts.matrix(row + i, kBaseVelocities + leg + i) = 1.0;
      const double q = data_.q_target[kBaseCoordinates + leg + i];
      const double v = data_.v_target[kBaseVelocities + leg + i];
      contacts.target[row + i] =
          g.swing_stiffness * (point.position[i] - q) +
          g.swing_damping * (point.tangent[i] * data_.reference.path_rate - v);
    }
  }

  // L1: CoM acceleration realising the LIP with the commanded CoP, c'' = omega^2 (c - u_d),
  // around the reference, plus the constant height.
  TaskLevel& com = data_.stack.level(kLevelCom);
  target_robot_.centerOfMassJacobian(data_.com_jacobian);
  const Eigen::Vector3d c = target_robot_.centerOfMass();
  Eigen::Vector3d cd;
  cd.noalias() = data_.com_jacobian * data_.v_target;
  com.matrix = data_.com_jacobian;
  data_.com_target = c;
  const Eigen::Vector2d lip = omega * omega * (data_.reference.lip.com - data_.cop_command);
  com.target.head<2>() = lip + g.com_stiffness * (data_.reference.lip.com - c.head<2>()) +
                         g.com_damping * (data_.reference.lip.com_velocity - cd.head<2>());
  com.target[2] = g.com_stiffness * (model_.reference.com_height - c.z()) - g.com_damping * cd.z();

  // L2: pelvis roll and pitch level (world x, y angular accelerations).
  TaskLevel& pelvis = data_.stack.level(kLevelPelvis);
  target_robot_.frameJacobian(model_.estimator.pelvis_frame, data_.jacobian);
  const FramePlacement pelvis_placement =
      target_robot_.framePlacement(model_.estimator.pelvis_frame);
  const Eigen::Vector3d up = pelvis_placement.rotation.col(2);
  const Eigen::Vector3d tilt = up.cross(Eigen::Vector3d::UnitZ());  // rotate up onto z
  Eigen::Vector3d angular;
  angular.noalias() = data_.jacobian.bottomRows<3>() * data_.v_target;
  pelvis.matrix = data_.jacobian.block(3, 0, 2, nv);
  pelvis.target = g.pelvis_stiffness * tilt.head<2>() - g.pelvis_damping * angular.head<2>();

  // L3: posture toward the nominal gait at the current nominal time.
  TaskLevel& posture = data_.stack.level(kLevelPosture);
  posture.matrix.setZero();
  data_.posture = model_.reference.interpolate(model_.reference.joints, nominalTime(now));
  for (int i = 0; i < kJoints; ++i) {
    posture.matrix(i, kBaseVelocities + i) = 1.0;
    posture.target[i] =
        g.posture_stiffness * (data_.posture[i] - data_.q_target[kBaseCoordinates + i]) -
        g.posture_damping * data_.v_target[kBaseVelocities + i];
  }
}

void WalkController::computeFeedforward() noexcept {
  // tau = (M a + h)_joints - J_c,joints^T f, the contact wrenches f balancing the base rows:
  // J_c,base^T f = (M a + h)_base (one foot: exact; two: weighted least norm by load share).
  target_robot_.inverseDynamics(data_.acceleration, data_.generalized);
  const Eigen::Matrix<double, kBaseVelocities, 1> base = data_.generalized.head<kBaseVelocities>();
  Eigen::Matrix<double, 2 * kFrameRows, 1> wrench =
      Eigen::Matrix<double, 2 * kFrameRows, 1>::Zero();
  if (data_.contact_count == 1) {
    const Eigen::Matrix<double, 6, 6> a = data_.contact_jacobian.topLeftCorner<6, 6>().transpose();
    wrench.head<6>() = a.partialPivLu().solve(base);
  } else {
    // Share of the weight on the left foot from where the commanded CoP lies between the sole
    // centres (not the sole frames, which sit under the ankles: with the feet a step apart, the
    // frames would put a CoP at the rear sole's centre about a quarter of the way across).
    const planning::SupportPolygon& sole = model_.reference.sole_polygon;
    const Eigen::Vector3d centre(0.5 * (sole.x_min + sole.x_max), 0.5 * (sole.y_min + sole.y_max),
                                 0.0);
    const Eigen::Vector2d left =
        (data_.foot_reference[0].position + data_.foot_reference[0].rotation * centre).head<2>();
    const Eigen::Vector2d right =
        (data_.foot_reference[1].position + data_.foot_reference[1].rotation * centre).head<2>();
    const Eigen::Vector2d across = left - right;
    const double share = std::clamp(
        across.squaredNorm() > 0.0 ? (data_.cop_command - right).dot(across) / across.squaredNorm()
                                   : kEvenShare,
        model_.config.feedforward_min_load_share, 1.0 - model_.config.feedforward_min_load_share);
    Eigen::Matrix<double, 6, 12> a;
    a.leftCols<6>() = data_.contact_jacobian.block<6, 6>(0, 0).transpose();
    a.rightCols<6>() = data_.contact_jacobian.block<6, 6>(6, 0).transpose();
    Eigen::Matrix<double, 12, 1> weight;
    weight.head<6>().setConstant(share);
    weight.tail<6>().setConstant(1.0 - share);
    const Eigen::Matrix<double, 6, 6> gram = a * weight.asDiagonal() * a.transpose();
    wrench = weight.asDiagonal() * a.transpose() * gram.ldlt().solve(base);
  }
  const int joints = static_cast<int>(data_.generalized.size()) - kBaseVelocities;
  data_.feedforward = data_.generalized.tail(joints);
  data_.feedforward.noalias() -= data_.contact_jacobian.topRows(kFrameRows * data_.contact_count)
                                     .rightCols(joints)
                                     .transpose() *
                                 wrench.head(kFrameRows * data_.contact_count);
  if (!data_.feedforward.allFinite()) data_.feedforward.setZero();
}

void WalkController::computeTorques(const SensorReadings& sensors) noexcept {
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const bool single = !data_.finished && phase.kind == PhaseKind::single_support;
  const Vector12 position_error = data_.q_target.tail<kJoints>() - sensors.joint_position;
  const Vector12 velocity_error = data_.v_target.tail<kJoints>() - sensors.joint_velocity;
  data_.joint_error = position_error.cwiseAbs().maxCoeff();
  data_.torque = model_.config.support_stiffness.cwiseProduct(position_error) +
                 model_.config.support_damping.cwiseProduct(velocity_error);
  if (model_.config.feedforward) data_.torque += data_.feedforward;
  if (single) {
    const guide::PathPoint& point = data_.swing_point;
    const int offset = kLegJoints * static_cast<int>(opposite(phase.support));
    data_.torque.segment<kLegJoints>(offset) = guide::virtualGuideTorque(
        model_.config.guide, point.position, point.tangent, data_.reference.path_rate,
        sensors.joint_position.segment<kLegJoints>(offset),
        sensors.joint_velocity.segment<kLegJoints>(offset));
    if (model_.config.feedforward)
      data_.torque.segment<kLegJoints>(offset) += data_.feedforward.segment<kLegJoints>(offset);
  }
}

const Vector12& WalkController::tick(const SensorReadings& sensors, double pace_ratio) noexcept {
  const double now = sensors.time;
  const double dt = model_.config.period;
  data_.log.time = now;
  if (!control::estimate(model_.estimator, estimation_robot_, sensors, data_.estimator)) {
    data_.log.status = TickStatus::held_invalid_sensors;
    return data_.torque;  // last safe torques
  }
  const EstimatedState& s = data_.estimator.state;
  updatePhase(now);
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const bool single = !data_.finished && phase.kind == PhaseKind::single_support;
  const double omega = model_.reference.omega;

  double v_t = 0.0;
  double patient_time = std::numeric_limits<double>::quiet_NaN();
  if (single) {
    const ReferenceStep& step = model_.reference.steps[phase.step];
    const double nominal_speed = step.swing_path.length() / (step.touch_down - step.take_off);
    if (std::isfinite(pace_ratio)) {
      // The pre-recorded pace: the patient moves at `ratio` times the nominal path speed,
      // v_t = ratio s'(tau), at the nominal time tau of the leg's progress. For TR that is the
      // patient's own clock (no override: sigma* = s(clock)). OP may grant less or more than
      // asked, so its tau is s^-1(sigma*): a patient whose clock has run past the step's end
      // still asks to finish it at their pace, rather than for the swing's final rest speed.
      const double ratio = std::max(pace_ratio, 0.0);
      // Not clamped at the step's end: while the touch-down is awaited, TR keeps replaying the
      // nominal gait (which goes on into double support) instead of freezing its reference.
      data_.patient_clock += ratio * dt;
      patient_time = data_.patient_clock;
      const double tau = single_support_reference_->followsPatientClock()
                             ? std::min(data_.patient_clock, step.swing_path.duration())
                             : data_.swing_point.time;  // s^-1(sigma*)
      v_t = ratio * step.swing_path.speed(tau);
    } else {
      // data_.swing_point is P(sigma*), T(sigma*) at the current sigma* (evaluated at the end of
      // the previous tick, or at the phase start).
      const guide::PathPoint& point = data_.swing_point;
      const int offset = kLegJoints * static_cast<int>(opposite(step.support));
      v_t = guide::targetVelocity(model_.config.guide, point.position, point.tangent,
                                  sensors.joint_position.segment<kLegJoints>(offset),
                                  sensors.joint_velocity.segment<kLegJoints>(offset));
    }
    const double raw = v_t;
    v_t = std::clamp(v_t, model_.config.pace_min * nominal_speed,
                     model_.config.pace_max * nominal_speed);
    data_.sigma =
        std::isfinite(patient_time)
            ? step.swing_path.arcLength(std::min(patient_time, step.swing_path.duration()))
            : std::min(data_.sigma + v_t * dt, step.swing_path.length());
    // TR replays the patient's clock itself; OP needs a strictly positive, saturated v_t.
    const double asked =
        single_support_reference_->followsPatientClock() && std::isfinite(patient_time) ? raw : v_t;
    const double remaining = std::max(step.swing_path.length() - data_.reference.path, 0.0);
    data_.reference.plan.target_time = asked > 0.0 ? remaining / asked : 0.0;
    single_support_reference_->update(referenceInput(now, asked, patient_time), data_.reference);
    // P(sigma*), T(sigma*) once per tick, for the swing task and the guide's torque.
    step.swing_path.evaluate(data_.reference.path, data_.swing_point);
    data_.support_polygon = placedSole(step.polygon, data_.support_origin, 0.0);
  } else {
    double_support_reference_->update(referenceInput(now, 0.0, patient_time), data_.reference);
    data_.reference.plan.solve_us = 0.0;
    data_.support_polygon = boundingBox(
        placedSole(model_.reference.sole_polygon, data_.foot_reference[0].position, 0.0),
        placedSole(model_.reference.sole_polygon, data_.foot_reference[1].position, 0.0));
  }

  // Eq. (4): DCM admittance per axis, then the commanded CoP kept inside the support.
  data_.target_velocity = v_t;
  const Eigen::Vector2d dcm = s.com.head<2>() + s.com_velocity.head<2>() / omega;
  data_.dcm = dcm;
  Eigen::Vector2d cop_cmd(
      commandedCop(model_.config.admittance_x, omega, data_.reference.lip.cop.x(),
                   data_.reference.lip.dcm.x(), dcm.x(), dt, data_.admittance_x),
      commandedCop(model_.config.admittance_y, omega, data_.reference.lip.cop.y(),
                   data_.reference.lip.dcm.y(), dcm.y(), dt, data_.admittance_y));
  if (single) {
    cop_cmd = clampToPolygon(cop_cmd, data_.support_polygon);
  } else {
    cop_cmd = projectOntoHull(data_.feet_hull, cop_cmd);
  }
  data_.cop_command = cop_cmd;

  // Stack of tasks -> joint accelerations, integrated into position and velocity targets.
  fillTasks(now);
  if (data_.stack.solve() == StackStatus::solved) {
    data_.acceleration = data_.stack.solution();
    if (model_.config.feedforward) computeFeedforward();
    data_.v_target += data_.acceleration * dt;
    target_robot_.integrate(data_.q_target, data_.v_target, dt, data_.q_target);
  }
  computeTorques(sensors);

  writeLog();
  return data_.torque;
}

void WalkController::writeLog() noexcept {
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const bool single = !data_.finished && phase.kind == PhaseKind::single_support;
  const EstimatedState& s = data_.estimator.state;
  const ReferenceState& reference = data_.reference;
  TickLog& log = data_.log;
  log.phase = data_.finished ? PhaseKind::double_support : phase.kind;
  log.support = phase.support;
  log.step = single ? phase.step : -1;
  log.sigma = data_.sigma;
  log.sigma_ref = reference.path;
  log.target_velocity = data_.target_velocity;
  log.granted_velocity = single ? reference.path_rate : 0.0;
  log.target_time = reference.plan.target_time;
  log.planned_time = reference.plan.planned_time;
  log.band_min = reference.plan.band_min;
  log.band_max = reference.plan.band_max;
  log.com = s.com.head<2>();
  log.com_velocity = s.com_velocity.head<2>();
  log.dcm = data_.dcm;
  log.dcm_ref = reference.lip.dcm;
  log.com_ref = reference.lip.com;
  log.com_target = data_.com_target;
  log.joint_error = data_.joint_error;
  log.cop = s.cop;
  log.cop_cmd = data_.cop_command;
  log.cop_ref = reference.lip.cop;
  log.polygon = data_.support_polygon;
  log.planner_status = reference.plan.status;
  log.solve_us = reference.plan.solve_us;
  log.status = data_.finished ? TickStatus::finished : TickStatus::ok;
}

}  // namespace exorehab::control
