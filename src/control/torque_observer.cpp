// Generalized-momentum observer of the swing leg's external joint torques.
#include "exorehab/control/torque_observer.hpp"

#include <stdexcept>

namespace exorehab::control {
namespace {

constexpr int kLegJoints = RobotModel::kLegJointCount;

/// First column (velocity index) of leg `leg`'s joints in v.
int legColumn(int leg) noexcept {
  return RobotModel::kBaseVelocityCount + kLegJoints * leg;
}

}  // namespace

TorqueObserverData::TorqueObserverData(int velocity_size) {
  if (velocity_size < RobotModel::kBaseVelocityCount + 2 * kLegJoints ||
      velocity_size > kMaxObserverVelocities) {
    throw std::invalid_argument("torque observer: " + std::to_string(velocity_size) +
                                " velocities, expected " +
                                std::to_string(RobotModel::kBaseVelocityCount + 2 * kLegJoints) +
                                " to " + std::to_string(kMaxObserverVelocities));
  }
  mass = Eigen::MatrixXd::Zero(velocity_size, velocity_size);
  effects = Eigen::VectorXd::Zero(velocity_size);
  previous_rows = ObserverRows::Zero(kLegJoints, velocity_size);
  velocity = Eigen::VectorXd::Zero(velocity_size);
}

Eigen::Vector3d fuseBaseVelocity(const TorqueObserverConfig& config, const BaseVelocityInput& input,
                                 double dt, TorqueObserverData& data) noexcept {
  const Eigen::Vector3d lever = input.attitude * input.imu_position;
  const Eigen::Vector3d rotation = (input.attitude * input.angular_velocity).cross(lever);
  const Eigen::Vector3d odometry = input.odometry_velocity + rotation;  // the IMU origin's
  if (!(config.velocity_fusion_time > 0.0) || !data.fusing || !(dt > 0.0)) {
    data.imu_velocity = odometry;
    data.fusing = odometry.allFinite();
    return input.odometry_velocity;
  }
  const Eigen::Vector3d gravity(0.0, 0.0, -kStandardGravity);
  data.imu_velocity += (input.attitude * input.specific_force + gravity) * dt;
  const double blend = dt / (config.velocity_fusion_time + dt);
  data.imu_velocity += blend * (odometry - data.imu_velocity);
  if (!data.imu_velocity.allFinite()) {
    data.fusing = false;
    return input.odometry_velocity;
  }
  return data.imu_velocity - rotation;
}

void startTorqueObserver(int leg, TorqueObserverData& data) noexcept {
  data.leg = leg;
  data.started = false;
  data.integral.setZero();
  data.estimate.setZero();
}

void stopTorqueObserver(TorqueObserverData& data) noexcept {
  data.leg = -1;
  data.started = false;
  data.estimate.setZero();
}

bool updateTorqueObserver(const TorqueObserverConfig& config, const RobotModel& robot,
                          const Eigen::Ref<const Eigen::VectorXd>& velocity,
                          const Eigen::Matrix<double, 12, 1>& joint_torque, double dt,
                          TorqueObserverData& data) noexcept {
  if (data.leg < 0 || !(dt > 0.0)) return true;
  if (!velocity.allFinite() || !joint_torque.allFinite()) return false;
  const int column = legColumn(data.leg);
  const int nv = static_cast<int>(velocity.size());
  robot.massMatrix(data.mass);
  robot.nonlinearEffects(data.effects);
  const ObserverRows rows = data.mass.middleRows(column, kLegJoints);
  const ObserverVector momentum = rows * velocity;
  if (!data.started) {
    data.initial_momentum = momentum;
    data.previous_rows = rows;
    data.started = true;
    return true;
  }
  // beta = h - dM/dt v, dM/dt from the rows' change since the last update.
  const ObserverVector beta = data.effects.segment(column, kLegJoints) -
                              ((rows - data.previous_rows.leftCols(nv)) / dt) * velocity;
  const ObserverVector tau = joint_torque.segment<kLegJoints>(kLegJoints * data.leg);
  data.integral += (tau - beta + data.estimate) * dt;
  data.estimate = config.gain * (momentum - data.initial_momentum - data.integral);
  data.previous_rows = rows;
  return true;
}

}  // namespace exorehab::control
