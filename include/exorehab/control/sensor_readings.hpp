// What the controller is allowed to see of the robot: the readings of its sensors.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>

#include "exorehab/control/joint_names.hpp"

namespace exorehab::control {

/// Index of a leg in per-leg arrays.
enum class Side : int { left = 0, right = 1 };

/// The other leg.
constexpr Side opposite(Side side) noexcept {
  return side == Side::left ? Side::right : Side::left;
}

/// Lower-case name ("left", "right"), from the model's name table.
constexpr const char* toString(Side side) noexcept {
  return kSideNames[side == Side::left ? 0 : 1].data();  // literals: NUL-terminated
}

/// 6-axis force/torque sensor between a foot and its sole, in the sensor's frame (x forward,
/// z up, aligned with the sole): the wrench the sole exerts on the foot, i.e. what the ground
/// pushes through it. Standing still, force.z() is the share of the weight on that foot.
struct SoleWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< about the sensor origin [N m]
};

/// One tick of sensor readings, in the model's joint order (left leg first).
struct SensorReadings {
  double time = 0.0;                                                                   ///< [s]
  Eigen::Matrix<double, 12, 1> joint_position = Eigen::Matrix<double, 12, 1>::Zero();  ///< [rad]
  Eigen::Matrix<double, 12, 1> joint_velocity = Eigen::Matrix<double, 12, 1>::Zero();  ///< [rad/s]
  /// Orientation of the IMU (rigid on the pelvis, axes aligned with it) in the world.
  Eigen::Quaterniond imu_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d imu_angular_velocity = Eigen::Vector3d::Zero();     ///< IMU frame [rad/s]
  Eigen::Vector3d imu_linear_acceleration = Eigen::Vector3d::Zero();  ///< specific force [m/s^2]
  std::array<SoleWrench, 2> sole{};                                   ///< indexed by Side
  /// The torque each joint's drive reports delivering over the last period (its motor current
  /// times the torque constant), in the joints' order [N m]. Short of the command when the
  /// drive saturates below its rated limit or loses power.
  Eigen::Matrix<double, 12, 1> joint_torque = Eigen::Matrix<double, 12, 1>::Zero();
  /// The torque limit each drive reports applying now (a status value, exact) [N m]: its
  /// rating, or less while it derates (heat) or was set lower. +infinity: not reported. A drive
  /// that loses its torque without knowing it is caught by its torque reading instead.
  Eigen::Matrix<double, 12, 1> joint_torque_limit =
      Eigen::Matrix<double, 12, 1>::Constant(std::numeric_limits<double>::infinity());
};

}  // namespace exorehab::control
