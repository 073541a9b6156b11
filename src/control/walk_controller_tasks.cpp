// The walk controller's whole-body part (docs/design.md, "Stack of tasks"): the levels of the
// stack, the kinematic integration of their solution into targets, the inverse-dynamics
// feedforward of the targets with its contact-wrench split, and the joint torques (support-leg
// PD, eq. (5); swing-leg virtual guide, eq. (1)).
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>

#include "exorehab/control/walk_controller.hpp"

namespace exorehab::control {
namespace {

/// Levels of the stack of tasks, highest priority first.
constexpr int kLevelContacts = 0;
constexpr int kLevelCom = 1;
constexpr int kLevelPelvis = 2;
constexpr int kLevelPosture = 3;
constexpr int kBaseCoordinates = RobotModel::kBaseCoordinateCount;
constexpr int kBaseVelocities = RobotModel::kBaseVelocityCount;
constexpr int kLegJoints = RobotModel::kLegJointCount;
constexpr int kJoints = RobotModel::kJointCount;
/// Rows of a frame's Jacobian and of a contact wrench: linear (3), angular (3).
constexpr int kFrameRows = RobotModel::kFrameRowCount;
/// Rows of the levels: L0 contacts (a support foot and the swing leg, or two feet), L1 CoM
/// (3), L2 pelvis roll and pitch (2), L3 posture (every joint).
constexpr int kContactRows = 2 * kFrameRows, kComRows = 3, kPelvisRows = 2, kPostureRows = kJoints;
/// The weight split between feet whose sole centres coincide: even.
constexpr double kEvenShare = 0.5;

/// Rotation error log(R_ref R^T) as a world-frame vector [rad] (axis-angle).
Eigen::Vector3d rotationError(const Eigen::Matrix3d& reference, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd error(reference * current.transpose());
  return error.angle() * error.axis();
}

}  // namespace

WalkControllerData::WalkControllerData(int velocity_size)
    : stack(velocity_size, {kContactRows, kComRows, kPelvisRows, kPostureRows}),
      v_target(Eigen::VectorXd::Zero(velocity_size)),
      target_acceleration(Eigen::VectorXd::Zero(velocity_size)),
      frame_jacobian(Eigen::MatrixXd::Zero(kFrameRows, velocity_size)),
      com_jacobian(Eigen::MatrixXd::Zero(3, velocity_size)),
      contact_jacobian(ContactJacobian::Zero(2 * kFrameRows, velocity_size)),
      torque_observer(velocity_size),
      inverse_dynamics(Eigen::VectorXd::Zero(velocity_size)),
      feedforward_acceleration(Eigen::VectorXd::Zero(velocity_size)) {}

ContactWrenches splitContactWrench(const ContactJacobian& contact_jacobian, int contact_count,
                                   const Eigen::Matrix<double, 6, 1>& base_effort,
                                   double left_share) noexcept {
  ContactWrenches wrench = ContactWrenches::Zero();
  if (contact_count == 1) {
    const Eigen::Matrix<double, 6, 6> a = contact_jacobian.topLeftCorner<6, 6>().transpose();
    wrench.head<6>() = a.partialPivLu().solve(base_effort);
    return wrench;
  }
  Eigen::Matrix<double, 6, 12> a;
  a.leftCols<6>() = contact_jacobian.block<6, 6>(0, 0).transpose();
  a.rightCols<6>() = contact_jacobian.block<6, 6>(6, 0).transpose();
  Eigen::Matrix<double, 12, 1> weight;
  weight.head<6>().setConstant(left_share);
  weight.tail<6>().setConstant(1.0 - left_share);
  const Eigen::Matrix<double, 6, 6> gram = a * weight.asDiagonal() * a.transpose();
  wrench = weight.asDiagonal() * a.transpose() * gram.ldlt().solve(base_effort);
  return wrench;
}

void WalkController::integrateTargets(double now) noexcept {
  const double dt = model_.config.period;
  target_robot_.update(data_.q_target, data_.v_target);
  if (model_.config.step_adaptation.enabled && inSingleSupport()) adaptStep();
  if (model_.config.swing_height.enabled) {
    inSingleSupport() ? correctSwingHeight() : pressLandingSole();
  }
  const ReferencePhase& phase = currentPhase();
  fillContactLevel(inSingleSupport(), phase.support);
  fillComLevel();
  fillPelvisLevel();
  fillPostureLevel(now);
  if (data_.stack.solve() != StackStatus::solved) return;  // the targets keep their course
  data_.target_acceleration = data_.stack.solution();
  if (model_.config.feedforward) computeFeedforward();
  data_.v_target += data_.target_acceleration * dt;
  target_robot_.integrate(data_.q_target, data_.v_target, dt, data_.q_target);
}

void WalkController::adaptStep() noexcept {
  const StepAdaptationConfig& config = model_.config.step_adaptation;
  const ReferencePhase& phase = currentPhase();
  const Side swing = opposite(phase.support);
  const Eigen::Vector2d wanted = landingOffset(config, data_.dcm - data_.reference.lip.dcm, swing);
  data_.landing_offset =
      rateLimitedOffset(data_.landing_offset, wanted, config.max_rate, model_.config.period);
  const double length = model_.reference.steps[phase.step].swing_path.length();
  const double weight = adaptationWeight(length > 0.0 ? data_.reference.path / length : 1.0);
  const Eigen::Vector2d offset =
      (1.0 - weight) * data_.start_offset + weight * data_.landing_offset;
  if (offset.isZero(0.0)) return;  // the nominal path, bit for bit, and no Jacobian to compute
  target_robot_.frameJacobian(model_.estimator.sole_frame[static_cast<int>(swing)],
                              data_.frame_jacobian);
  const int leg = kLegJoints * static_cast<int>(swing);
  const Matrix6 jacobian = data_.frame_jacobian.block<6, 6>(0, kBaseVelocities + leg);
  data_.swing_set_point.position += legOffset(jacobian, offset);
}

bool WalkController::swingHeightTrusted() const noexcept {
  const EstimatedState& estimate = data_.estimator.state;
  // Heights seen through an attitude the safety monitor distrusts are not measured (as the
  // foot force control's sole tilts).
  if (!estimate.valid || !footTiltsOn()) return false;
  const int support = static_cast<int>(data_.estimator.anchor_side);
  return supportTiltTrusted(model_.config.swing_height, estimate.sole[support].rotation(2, 2));
}

double WalkController::updateSwingHeight(int sole, double path_share) noexcept {
  const SwingHeightConfig& config = model_.config.swing_height;
  const double dt = model_.config.period;
  if (swingHeightTrusted()) {
    const double target =
        target_robot_.framePlacement(model_.estimator.sole_frame[sole]).position.z();
    const double gap = target - data_.estimator.state.sole[sole].position.z();
    data_.swing_height_gap = filteredSwingHeightGap(config, dt, data_.swing_height_gap, gap);
  }
  const double wanted = swingHeightCorrection(config, path_share, data_.swing_height_gap);
  data_.swing_height_dz = rateLimitedSwingHeight(config, dt, data_.swing_height_dz, wanted);
  return data_.swing_height_dz;
}

void WalkController::correctSwingHeight() noexcept {
  const ReferencePhase& phase = currentPhase();
  const int swing = static_cast<int>(opposite(phase.support));
  const double length = model_.reference.steps[phase.step].swing_path.length();
  const double dz = updateSwingHeight(swing, length > 0.0 ? data_.reference.path / length : 1.0);
  if (dz == 0.0) return;  // the path as it is, and no Jacobian to compute
  target_robot_.frameJacobian(model_.estimator.sole_frame[swing], data_.frame_jacobian);
  const Matrix6 jacobian =
      data_.frame_jacobian.block<6, 6>(0, kBaseVelocities + kLegJoints * swing);
  data_.swing_set_point.position += legOffset(jacobian, Eigen::Vector3d(0.0, 0.0, dz));
}

void WalkController::pressLandingSole() noexcept {
  const int index = data_.phase_index;
  if (data_.finished || index == 0 ||
      model_.reference.phases[index - 1].kind != PhaseKind::single_support) {
    return;
  }
  const int landed = static_cast<int>(opposite(model_.reference.phases[index - 1].support));
  const EstimatedState& estimate = data_.estimator.state;
  if (estimate.normal_force[landed] > model_.config.touch_down_force) return;  // the press kept
  // The single support's correction goes on, whole: the sole is at the path's end.
  data_.landing_press[landed] = updateSwingHeight(landed, 1.0);
}

void WalkController::fillContactLevel(bool single, Side support) noexcept {
  // L0: feet on the ground held in place; in single support, the swing leg on P(sigma*).
  const TaskGains& g = model_.config.tasks;
  const int nv = model_.velocity_size;
  TaskLevel& contacts = data_.stack.level(kLevelContacts);
  contacts.matrix.setZero();
  contacts.target.setZero();
  int row = 0;
  data_.contact_count = 0;
  for (int side = 0; side < 2; ++side) {
    if (single && side != static_cast<int>(support)) continue;
    const int frame = model_.estimator.sole_frame[side];
    target_robot_.frameJacobian(frame, data_.frame_jacobian);
    data_.contact_jacobian.middleRows<kFrameRows>(kFrameRows * data_.contact_count++) =
        data_.frame_jacobian;
    const FramePlacement current = target_robot_.framePlacement(frame);
    FramePlacement hold =
        footForceControlOn()
            ? adjustedSole(data_.held_soles[side], static_cast<Side>(side), data_.foot_force)
            : data_.held_soles[side];
    hold.position.z() += data_.landing_press[side];
    Eigen::Matrix<double, kFrameRows, 1> error;
    error.head<3>() = hold.position - current.position;
    error.tail<3>() = rotationError(hold.rotation, current.rotation);
    Eigen::Matrix<double, kFrameRows, 1> velocity;
    velocity.noalias() = data_.frame_jacobian * data_.v_target;
    contacts.matrix.block(row, 0, kFrameRows, nv) = data_.frame_jacobian;
    contacts.target.segment<kFrameRows>(row) = g.foot_stiffness * error - g.foot_damping * velocity;
    row += kFrameRows;
  }
  if (!single) return;
  const guide::PathPoint& point = data_.swing_set_point;
  const int leg = kLegJoints * static_cast<int>(opposite(support));
  for (int i = 0; i < kLegJoints; ++i) {
    contacts.matrix(row + i, kBaseVelocities + leg + i) = 1.0;
    const double q = data_.q_target[kBaseCoordinates + leg + i];
    const double v = data_.v_target[kBaseVelocities + leg + i];
    contacts.target[row + i] = g.swing_stiffness * (point.position[i] - q) +
                               g.swing_damping * (point.tangent[i] * data_.reference.path_rate - v);
  }
}

void WalkController::controlFootForces() noexcept {
  const FootForceControlConfig& config = model_.config.foot_force;
  if (!footForceControlOn()) return;
  const bool single = inSingleSupport();
  const FootForceInput input{.double_support = !single,
                             .soles = data_.held_soles,
                             .sole = model_.reference.sole_polygon,
                             .estimate = data_.estimator.state,
                             .left_share = single ? kEvenShare : leftLoadShare(),
                             .cop_command = data_.cop_command,
                             .margin = model_.config.polygon_margin,
                             .tilt_soles = footTiltsOn()};
  updateFootForceControl(config, model_.config.period, input, data_.foot_force);
}

void WalkController::fillComLevel() noexcept {
  // L1: CoM acceleration realising the LIP with the commanded CoP, c'' = omega^2 (c - u_d),
  // around the reference, plus the constant height.
  const TaskGains& g = model_.config.tasks;
  const double omega = model_.reference.omega;
  const LipReference& reference = data_.reference.lip;
  TaskLevel& com = data_.stack.level(kLevelCom);
  target_robot_.centerOfMassJacobian(data_.com_jacobian);
  const Eigen::Vector3d c = target_robot_.centerOfMass();
  Eigen::Vector3d cd;
  cd.noalias() = data_.com_jacobian * data_.v_target;
  com.matrix = data_.com_jacobian;
  data_.com_target = c;
  const Eigen::Vector2d lip = omega * omega * (reference.com - data_.cop_command);
  com.target.head<2>() = lip + g.com_stiffness * (reference.com - c.head<2>()) +
                         g.com_damping * (reference.com_velocity - cd.head<2>());
  // The height above the support sole's estimate (the anchor), or above the start's ground.
  com.target[2] = g.com_stiffness * (comGroundLevel() + model_.reference.com_height - c.z()) -
                  g.com_damping * cd.z();
}

double WalkController::comGroundLevel() noexcept {
  const WalkControllerConfig& config = model_.config;
  if (!config.com_height_from_support) return 0.0;
  const double anchor = data_.estimator.anchor.z();
  const double blend = config.period / (config.com_height_level_time + config.period);
  data_.com_ground_level += blend * (anchor - data_.com_ground_level);
  return data_.com_ground_level;
}

void WalkController::fillPelvisLevel() noexcept {
  // L2: pelvis roll and pitch level (world x, y angular accelerations).
  const TaskGains& g = model_.config.tasks;
  TaskLevel& pelvis = data_.stack.level(kLevelPelvis);
  target_robot_.frameJacobian(model_.estimator.pelvis_frame, data_.frame_jacobian);
  const FramePlacement pelvis_placement =
      target_robot_.framePlacement(model_.estimator.pelvis_frame);
  const Eigen::Vector3d up = pelvis_placement.rotation.col(2);
  const Eigen::Vector3d tilt = up.cross(Eigen::Vector3d::UnitZ());  // rotate up onto z
  Eigen::Vector3d angular;
  angular.noalias() = data_.frame_jacobian.bottomRows<3>() * data_.v_target;
  pelvis.matrix = data_.frame_jacobian.block(3, 0, 2, model_.velocity_size);
  pelvis.target = g.pelvis_stiffness * tilt.head<2>() - g.pelvis_damping * angular.head<2>();
}

void WalkController::fillPostureLevel(double now) noexcept {
  // L3: posture toward the nominal gait at the current nominal time.
  const TaskGains& g = model_.config.tasks;
  TaskLevel& posture = data_.stack.level(kLevelPosture);
  posture.matrix.setZero();
  data_.posture_target = model_.reference.interpolate(model_.reference.joints, nominalTime(now));
  for (int i = 0; i < kJoints; ++i) {
    posture.matrix(i, kBaseVelocities + i) = 1.0;
    posture.target[i] =
        g.posture_stiffness * (data_.posture_target[i] - data_.q_target[kBaseCoordinates + i]) -
        g.posture_damping * data_.v_target[kBaseVelocities + i];
  }
}

double WalkController::leftLoadShare() const noexcept {
  // Where the commanded CoP lies between the sole centres (not the sole frames, which sit under
  // the ankles: with the feet a step apart, the frames would put a CoP at the rear sole's
  // centre about a quarter of the way across).
  const planning::SupportPolygon& sole = model_.reference.sole_polygon;
  const Eigen::Vector2d left = soleCentre(sole, data_.held_soles[0]);
  const Eigen::Vector2d right = soleCentre(sole, data_.held_soles[1]);
  const Eigen::Vector2d across = left - right;
  const double least = model_.config.feedforward_min_load_share;
  return std::clamp(across.squaredNorm() > 0.0
                        ? (data_.cop_command - right).dot(across) / across.squaredNorm()
                        : kEvenShare,
                    least, 1.0 - least);
}

void WalkController::addObservedSwingAcceleration() noexcept {
  const TorqueObserverData& observer = data_.torque_observer;
  const int column = kBaseVelocities + kLegJoints * observer.leg;
  const Matrix6 swing_mass = observer.mass.block<kLegJoints, kLegJoints>(column, column);
  data_.feedforward_acceleration.segment<kLegJoints>(column) +=
      swing_mass.ldlt().solve(observer.estimate);
}

void WalkController::computeFeedforward() noexcept {
  // tau = (M a + h)_joints - J_c,joints^T f, the contact wrenches f balancing the base rows.
  // With the observed torque fed forward, a carries the swing leg's share of it and the swing
  // leg's torque gives tau_hat back: the patient moves the leg, the support carries the base.
  const bool observed = model_.config.torque_observer.feedforward && inSingleSupport() &&
                        data_.torque_observer.leg >= 0;
  data_.feedforward_acceleration = data_.target_acceleration;
  if (observed) addObservedSwingAcceleration();
  target_robot_.inverseDynamics(data_.feedforward_acceleration, data_.inverse_dynamics);
  const Eigen::Matrix<double, kBaseVelocities, 1> base =
      data_.inverse_dynamics.head<kBaseVelocities>();
  const int contacts = data_.contact_count;
  const ContactWrenches wrench = splitContactWrench(data_.contact_jacobian, contacts, base,
                                                    contacts == 1 ? 1.0 : leftLoadShare());
  const int joints = static_cast<int>(data_.inverse_dynamics.size()) - kBaseVelocities;
  data_.feedforward_torques = data_.inverse_dynamics.tail(joints);
  data_.feedforward_torques.noalias() -=
      data_.contact_jacobian.topRows(kFrameRows * contacts).rightCols(joints).transpose() *
      wrench.head(kFrameRows * contacts);
  if (observed) {
    data_.feedforward_torques.segment<kLegJoints>(kLegJoints * data_.torque_observer.leg) -=
        data_.torque_observer.estimate;
  }
  if (!data_.feedforward_torques.allFinite()) data_.feedforward_torques.setZero();
}

void WalkController::computeTorques(const SensorReadings& sensors) noexcept {
  const WalkControllerConfig& config = model_.config;
  const Vector12 position_error = data_.q_target.tail<kJoints>() - sensors.joint_position;
  const Vector12 velocity_error = data_.v_target.tail<kJoints>() - sensors.joint_velocity;
  data_.joint_error = position_error.cwiseAbs().maxCoeff();
  data_.held_position_error = position_error;
  data_.held_velocity_error = velocity_error;
  // A derivative term acting on late readings makes the stiff joint PD chatter.
  const double damping_scale = data_.readings_late ? config.late_readings_damping : 1.0;
  data_.joint_torques = config.support_stiffness.cwiseProduct(position_error) +
                        damping_scale * config.support_damping.cwiseProduct(velocity_error);
  if (config.feedforward) data_.joint_torques += data_.feedforward_torques;
  if (!inSingleSupport()) return;
  const guide::PathPoint& point = data_.swing_set_point;
  const int leg = kLegJoints * static_cast<int>(opposite(currentPhase().support));
  data_.joint_torques.segment<kLegJoints>(leg) = guide::virtualGuideTorque(
      config.guide, point.position, point.tangent, data_.reference.path_rate,
      sensors.joint_position.segment<kLegJoints>(leg),
      sensors.joint_velocity.segment<kLegJoints>(leg));
  if (config.feedforward) {
    data_.joint_torques.segment<kLegJoints>(leg) +=
        data_.feedforward_torques.segment<kLegJoints>(leg);
  }
}

}  // namespace exorehab::control
