// The momentum observer of the swing leg's external joint torques on the stub robot, whose leg
// joints are decoupled unit masses: against the first-order response r' = K (tau_ext - r) it
// is built to have, integrated in the test.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "exorehab/control/torque_observer.hpp"
#include "stub_robot.hpp"

namespace {

using exorehab::control::TorqueObserverConfig;
using exorehab::control::TorqueObserverData;
using exorehab::testing::StubRobot;
using Vector12 = Eigen::Matrix<double, 12, 1>;

constexpr double kPeriod = 0.001;  // [s]

/// The stub's right leg (joints 6-11) driven by a joint PD toward rest and by `external`
/// from tick `injection_tick` on; the observer reads the PD's torque only. Returns the estimate
/// of each tick of `ticks`.
struct LegRun {
  std::vector<Eigen::Matrix<double, 6, 1>> estimate;
  std::vector<double> time;
};

LegRun runRightLeg(const TorqueObserverConfig& config, const Eigen::Matrix<double, 6, 1>& external,
                   int injection_tick, int ticks) {
  StubRobot robot;
  TorqueObserverData data(18);
  exorehab::control::startTorqueObserver(1, data);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(19), v = Eigen::VectorXd::Zero(18);
  q[3] = 1.0;
  LegRun run;
  Vector12 drive = Vector12::Zero();
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * kPeriod;
    robot.update(q, v);
    EXPECT_TRUE(exorehab::control::updateTorqueObserver(config, robot, v, drive, kPeriod, data));
    run.estimate.push_back(data.estimate);
    run.time.push_back(t);
    // The plant: a unit-inertia joint per row, semi-implicit Euler over one period.
    drive.tail<6>() = -400.0 * q.tail<6>() - 40.0 * v.tail<6>();
    const Eigen::Matrix<double, 6, 1> applied =
        drive.tail<6>() + (k >= injection_tick ? external : Eigen::Matrix<double, 6, 1>::Zero());
    v.tail<6>() += applied / StubRobot::kJointInertia * kPeriod;
    q.tail<6>() += v.tail<6>() * kPeriod;
  }
  return run;
}

TEST(TorqueObserver, FollowsATorqueStepAsAFirstOrderLag) {
  TorqueObserverConfig config;
  config.gain = 50.0;
  Eigen::Matrix<double, 6, 1> external;
  external << 20.0, -5.0, 3.0, -15.0, 8.0, 1.0;  // [N m]
  const int injection = 50;
  const LegRun run = runRightLeg(config, external, injection, 300);
  for (std::size_t k = 0; k < run.time.size(); ++k) {
    // r' = K (tau_ext - r) by Euler over the periods since the torque first acted:
    // r_n = tau_ext (1 - (1 - K dt)^n), n ticks after it (the step from tick 50 to 51).
    const int n = static_cast<int>(k) - injection;
    const double expected = n < 1 ? 0.0 : 1.0 - std::pow(1.0 - config.gain * kPeriod, n);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(run.estimate[k][i], expected * external[i], 1e-9)
          << "t = " << run.time[k] << ", joint " << i;
    }
    // ... which is the continuous lag 1 - exp(-K t) within 2 % of the step.
    const double continuous = n < 1 ? 0.0 : 1.0 - std::exp(-config.gain * n * kPeriod);
    EXPECT_NEAR(expected, continuous, 0.02);
  }
  EXPECT_LT((run.estimate.back() - external).norm(), 1e-3 * external.norm());
}

TEST(TorqueObserver, IdleAndStoppedObserversEstimateNothing) {
  StubRobot robot;
  TorqueObserverData data(18);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(19), v = Eigen::VectorXd::Ones(18);
  q[3] = 1.0;
  robot.update(q, v);
  const Vector12 torque = Vector12::Constant(7.0);
  EXPECT_TRUE(updateTorqueObserver({}, robot, v, torque, kPeriod, data));  // idle
  EXPECT_TRUE(data.estimate.isZero(0.0));
  exorehab::control::startTorqueObserver(0, data);
  for (int k = 0; k < 3; ++k) updateTorqueObserver({}, robot, v, torque, kPeriod, data);
  EXPECT_FALSE(data.estimate.isZero(0.0));  // a constant drive torque with no motion: external
  exorehab::control::stopTorqueObserver(data);
  EXPECT_TRUE(data.estimate.isZero(0.0));
  EXPECT_EQ(data.leg, -1);
}

TEST(TorqueObserver, KeepsItsEstimateOnANonFiniteReading) {
  StubRobot robot;
  TorqueObserverData data(18);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(19), v = Eigen::VectorXd::Zero(18);
  q[3] = 1.0;
  robot.update(q, v);
  exorehab::control::startTorqueObserver(0, data);
  Vector12 torque = Vector12::Constant(-2.0);
  for (int k = 0; k < 5; ++k) updateTorqueObserver({}, robot, v, torque, kPeriod, data);
  const auto before = data.estimate;
  torque[3] = std::nan("");
  EXPECT_FALSE(updateTorqueObserver({}, robot, v, torque, kPeriod, data));
  EXPECT_EQ(data.estimate, before);
}

// The fused pelvis velocity of a pelvis swaying sideways and speeding up, from an odometry with
// white noise and an exact accelerometer: the noise is filtered, the motion is not lagged.
TEST(BaseVelocityFusion, FiltersTheOdometrysNoiseWithoutLag) {
  TorqueObserverConfig config;
  config.velocity_fusion_time = 0.02;
  TorqueObserverData data(18);
  const Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d still = Eigen::Vector3d::Zero(), imu(0.1, 0.0, 0.2);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.015);  // [m/s]
  constexpr double kTwoPi = 6.283185307179586;
  double fused_square = 0.0, odometry_square = 0.0, fused_sum = 0.0;
  int samples = 0;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * kPeriod;
    const Eigen::Vector3d velocity(0.3 * std::sin(kTwoPi * t), 0.1 * t, 0.0);
    const Eigen::Vector3d acceleration(0.3 * kTwoPi * std::cos(kTwoPi * t), 0.1, 0.0);
    const Eigen::Vector3d force = acceleration + Eigen::Vector3d(0.0, 0.0, 9.81);  // f = a - g
    const Eigen::Vector3d odometry = velocity + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d fused = exorehab::control::fuseBaseVelocity(
        config, {odometry, attitude, still, force, imu}, kPeriod, data);
    if (t < 0.2) continue;  // the filter's start from the first noisy reading
    fused_square += (fused - velocity).squaredNorm();
    odometry_square += (odometry - velocity).squaredNorm();
    fused_sum += (fused - velocity).x();
    ++samples;
  }
  // White noise through a first-order low-pass of T = 20 ms at 1 kHz: its standard deviation
  // shrinks by sqrt(dt / (2 T)) = 0.16; the test asks for 0.3.
  EXPECT_LT(std::sqrt(fused_square / odometry_square), 0.3);
  EXPECT_LT(std::abs(fused_sum / samples), 0.003);  // no lag or bias on the motion
}

// A pelvis turning in place about the vertical: the IMU, off its origin, reads the centripetal
// acceleration, and the lever's velocity w x r is taken off: the fused velocity stays zero.
TEST(BaseVelocityFusion, ThePelvisTurningInPlaceDoesNotMove) {
  TorqueObserverConfig config;
  config.velocity_fusion_time = 0.05;
  TorqueObserverData data(18);
  const Eigen::Vector3d imu(0.1, 0.0, 0.2), rate(0.0, 0.0, 1.5);  // pelvis frame [m], [rad/s]
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  double largest = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    const Eigen::Matrix3d attitude =
        Eigen::AngleAxisd(rate.z() * k * kPeriod, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d omega = attitude * rate, lever = attitude * imu;
    const Eigen::Vector3d acceleration = omega.cross(omega.cross(lever));
    const Eigen::Vector3d force =
        attitude.transpose() * (acceleration + Eigen::Vector3d(0.0, 0.0, 9.81));
    const Eigen::Vector3d fused = exorehab::control::fuseBaseVelocity(
        config, {zero, attitude, rate, force, imu}, kPeriod, data);
    largest = std::max(largest, fused.norm());
  }
  EXPECT_LT(largest, 1e-3);
}

TEST(BaseVelocityFusion, OffItIsTheOdometry) {
  TorqueObserverConfig config;
  config.velocity_fusion_time = 0.0;
  TorqueObserverData data(18);
  const Eigen::Vector3d odometry(0.2, -0.1, 0.05), zero = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d force(3.0, 0.0, 9.81), imu(0.1, 0.0, 0.2);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(exorehab::control::fuseBaseVelocity(config, {odometry, attitude, zero, force, imu},
                                                  kPeriod, data),
              odometry);
  }
}

TEST(TorqueObserver, RejectsAModelOfTheWrongSize) {
  EXPECT_THROW(TorqueObserverData(12), std::invalid_argument);
  EXPECT_THROW(TorqueObserverData(40), std::invalid_argument);
}

}  // namespace
