// A RobotModel with closed-form kinematics for the controller's core tests (no MuJoCo): a rigid
// pelvis carrying the whole mass at its origin, and two soles the first two joints of each leg
// slide forward and sideways in the pelvis frame (the other joints move nothing). Its kinematics,
// Jacobians, inverse dynamics and integration agree with each other, so that the stack of tasks
// and the feedforward work on it as on the real model; and a plant that follows the targets
// (sensorsFollowingTargets) closes the loop without a simulator.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string_view>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/sensor_readings.hpp"

namespace exorehab::testing {

class StubRobot final : public control::RobotModel {
 public:
  static constexpr int kPelvis = 0, kLeftSole = 1, kRightSole = 2, kLeftFt = 3, kRightFt = 4;
  static constexpr double kMass = 70.0;          ///< [kg]
  static constexpr double kInertia = 8.0;        ///< of the pelvis about its axes [kg m^2]
  static constexpr double kJointInertia = 0.05;  ///< of every joint [kg m^2 or kg]
  static constexpr double kGravity = 9.81;       ///< [m/s^2]
  static constexpr double kLegLength = 0.9;      ///< pelvis above the soles [m]
  static constexpr double kHipWidth = 0.1;       ///< sole from the pelvis, sideways [m]
  static constexpr double kSensorHeight = 0.02;  ///< F/T sensor above the sole [m]

  int configurationSize() const noexcept override { return 19; }
  int velocitySize() const noexcept override { return 18; }

  int frameId(std::string_view name) const override {
    constexpr std::array<std::string_view, 5> names{"pelvis", "left_sole", "right_sole", "left_ft",
                                                    "right_ft"};
    for (int i = 0; i < 5; ++i) {
      if (names[i] == name) return i;
    }
    return -1;
  }

  void update(const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& v) noexcept override {
    q_ = q;
    v_ = v;
    rotation_ = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
  }
  void updateKinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept override {
    q_ = q;
    v_.setZero();
    rotation_ = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
  }

  control::FramePlacement framePlacement(int frame) const noexcept override {
    return {q_.head<3>() + rotation_ * offset(frame), rotation_};
  }

  void frameJacobian(int frame, Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept override {
    jacobian.setZero();
    jacobian.topLeftCorner<3, 3>().setIdentity();
    jacobian.block<3, 3>(0, 3) = -skew(rotation_ * offset(frame)) * rotation_;
    jacobian.block<3, 3>(3, 3) = rotation_;
    if (frame != kPelvis) {
      const int leg = 6 + 6 * side(frame);
      jacobian.block<3, 1>(0, leg) = rotation_.col(0);
      jacobian.block<3, 1>(0, leg + 1) = rotation_.col(1);
    }
  }

  Eigen::Vector3d centerOfMass() const noexcept override { return q_.head<3>(); }
  void centerOfMassJacobian(Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept override {
    jacobian.setZero();
    jacobian.leftCols<3>().setIdentity();
  }

  void massMatrix(Eigen::Ref<Eigen::MatrixXd> mass) const noexcept override {
    mass.setZero();
    mass.diagonal().head<3>().setConstant(kMass);
    mass.diagonal().segment<3>(3).setConstant(kInertia);
    mass.diagonal().tail<12>().setConstant(kJointInertia);
  }
  void nonlinearEffects(Eigen::Ref<Eigen::VectorXd> effects) const noexcept override {
    effects.setZero();
    effects[2] = kMass * kGravity;
  }
  void inverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                       Eigen::Ref<Eigen::VectorXd> effort) const noexcept override {
    effort.head<3>() = kMass * acceleration.head<3>();
    effort[2] += kMass * kGravity;
    effort.segment<3>(3) = kInertia * acceleration.segment<3>(3);
    effort.tail<12>() = kJointInertia * acceleration.tail<12>();
  }
  double totalMass() const noexcept override { return kMass; }

  void integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                 Eigen::Ref<Eigen::VectorXd> q_out) const noexcept override {
    const Eigen::Quaterniond attitude(q[3], q[4], q[5], q[6]);
    const Eigen::Vector3d turn = v.segment<3>(3) * dt;  // body rates
    const double angle = turn.norm();
    const Eigen::Quaterniond increment =
        angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, turn / angle))
                    : Eigen::Quaterniond::Identity();
    const Eigen::Quaterniond next = (attitude * increment).normalized();
    const Eigen::Vector3d position = q.head<3>() + v.head<3>() * dt;
    const Eigen::Matrix<double, 12, 1> joints = q.tail<12>() + v.tail<12>() * dt;
    q_out.head<3>() = position;
    q_out[3] = next.w();
    q_out[4] = next.x();
    q_out[5] = next.y();
    q_out[6] = next.z();
    q_out.tail<12>() = joints;
  }

  /// The configuration with the pelvis at `pelvis` (level) and the soles at `soles` (world).
  static Eigen::Matrix<double, 19, 1> configuration(const Eigen::Vector3d& pelvis,
                                                    const std::array<Eigen::Vector3d, 2>& soles) {
    Eigen::Matrix<double, 19, 1> q = Eigen::Matrix<double, 19, 1>::Zero();
    q.head<3>() = pelvis;
    q[3] = 1.0;
    for (int s = 0; s < 2; ++s) {
      const Eigen::Vector3d slide = soles[s] - pelvis - restOffset(s);
      q[7 + 6 * s] = slide.x();
      q[7 + 6 * s + 1] = slide.y();
    }
    return q;
  }

 private:
  /// The pelvis at kLegLength over the origin, level, every joint at zero.
  static Eigen::Matrix<double, 19, 1> standing() {
    Eigen::Matrix<double, 19, 1> q = Eigen::Matrix<double, 19, 1>::Zero();
    q[2] = kLegLength;
    q[3] = 1.0;
    return q;
  }
  static int side(int frame) { return frame == kLeftSole || frame == kLeftFt ? 0 : 1; }
  static Eigen::Vector3d restOffset(int s) {
    return {0.0, s == 0 ? kHipWidth : -kHipWidth, -kLegLength};
  }
  Eigen::Vector3d offset(int frame) const {
    if (frame == kPelvis) return Eigen::Vector3d::Zero();
    const int s = side(frame);
    Eigen::Vector3d r = restOffset(s);
    r.x() += q_[7 + 6 * s];
    r.y() += q_[7 + 6 * s + 1];
    if (frame == kLeftFt || frame == kRightFt) r.z() += kSensorHeight;
    return r;
  }
  static Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
    Eigen::Matrix3d m;
    m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
    return m;
  }

  Eigen::Matrix<double, 19, 1> q_ = standing();
  Eigen::Matrix<double, 18, 1> v_ = Eigen::Matrix<double, 18, 1>::Zero();
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
};

/// The readings of a plant that tracks the targets q*, v* exactly: encoders and IMU from them;
/// the soles' vertical forces `normal_force` [N] (torques zero: each CoP under its sensor); the
/// drives delivered the last command `delivered_torque` [N m] in full.
inline control::SensorReadings sensorsFollowingTargets(
    const Eigen::VectorXd& q_target, const Eigen::VectorXd& v_target, double time,
    const std::array<double, 2>& normal_force,
    const Eigen::Matrix<double, 12, 1>& delivered_torque) {
  control::SensorReadings sensors;
  sensors.joint_torque = delivered_torque;
  sensors.time = time;
  sensors.joint_position = q_target.tail<12>();
  sensors.joint_velocity = v_target.tail<12>();
  sensors.imu_orientation =
      Eigen::Quaterniond(q_target[3], q_target[4], q_target[5], q_target[6]).normalized();
  sensors.imu_angular_velocity = v_target.segment<3>(3);
  sensors.imu_linear_acceleration = Eigen::Vector3d(0.0, 0.0, StubRobot::kGravity);
  for (int s = 0; s < 2; ++s) sensors.sole[s].force.z() = normal_force[s];
  return sensors;
}

}  // namespace exorehab::testing
