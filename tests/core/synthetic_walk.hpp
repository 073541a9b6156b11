// A nominal walk written in closed form for the controller's core tests (no gait generator):
// the CoM c(t) = (0.25 t, 0.04 sin(pi (t - 0.25) / 0.8)) at c_z = 0.9 m, its CoP
// u = c - c'' / omega^2 (so that the reference is a LIP trajectory exactly), steps of 0.2 m
// alternating from the left foot, 0.4 s of initial double support, then per step 0.5 s of single
// support and 0.3 s of double support. The CoP of every single support lies inside its sole
// shrunk by 1 cm, so the nominal durations are feasible for the planner.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "exorehab/control/walk_reference.hpp"
#include "stub_robot.hpp"

namespace exorehab::testing {

struct SyntheticWalk {
  static constexpr double kPeriod = 0.001;         ///< [s]
  static constexpr double kComHeight = 0.9;        ///< [m]
  static constexpr double kInitialTransfer = 0.4;  ///< [s]
  static constexpr double kSingleSupport = 0.5;    ///< [s]
  static constexpr double kDoubleSupport = 0.3;    ///< [s]
  static constexpr double kStepLength = 0.2;       ///< [m]
  static constexpr double kForwardSpeed = 0.25;    ///< c_x' [m/s]
  static constexpr double kSway = 0.04;            ///< amplitude of c_y [m]
  static constexpr double kSwayHalfPeriod = 0.8;   ///< [s]
  static constexpr double kSwayShift = 0.25;       ///< [s]
  static constexpr double kSwingKnee = 0.3;        ///< knee bump of the swing leg [rad]

  static double omega() { return std::sqrt(StubRobot::kGravity / kComHeight); }
  static Eigen::Vector2d com(double t) {
    return {kForwardSpeed * t, kSway * std::sin(M_PI * (t - kSwayShift) / kSwayHalfPeriod)};
  }
  static Eigen::Vector2d comVelocity(double t) {
    const double a = M_PI / kSwayHalfPeriod;
    return {kForwardSpeed, kSway * a * std::cos(a * (t - kSwayShift))};
  }
  static Eigen::Vector2d comAcceleration(double t) {
    const double a = M_PI / kSwayHalfPeriod;
    return {0.0, -kSway * a * a * std::sin(a * (t - kSwayShift))};
  }
  static double takeOff(int step) {
    return kInitialTransfer + step * (kSingleSupport + kDoubleSupport);
  }
  static control::Side support(int step) {
    return step % 2 == 0 ? control::Side::left : control::Side::right;
  }
  static planning::SupportPolygon solePolygon() { return {-0.1, 0.3, -0.06, 0.06}; }
  static double smoothstep(double s) {
    s = std::clamp(s, 0.0, 1.0);
    return s * s * (3.0 - 2.0 * s);
  }
};

/// Where each foot is at time t in a walk of `steps` steps (the support foot still, the swing
/// foot moving forward by two step lengths on a smoothstep) [m].
inline std::array<Eigen::Vector3d, 2> syntheticFeet(int steps, double t) {
  using W = SyntheticWalk;
  std::array<Eigen::Vector3d, 2> feet{Eigen::Vector3d(0, StubRobot::kHipWidth, 0),
                                      Eigen::Vector3d(0, -StubRobot::kHipWidth, 0)};
  for (int k = 0; k < steps; ++k) {
    const int swing = static_cast<int>(control::opposite(W::support(k)));
    // The first swing (right foot) is one step length, then every swing two.
    const double length = k == 0 ? W::kStepLength : 2.0 * W::kStepLength;
    feet[swing].x() += length * W::smoothstep((t - W::takeOff(k)) / W::kSingleSupport);
  }
  return feet;
}

/// The 12 nominal joints of the stub at time t: each sole's slide relative to the pelvis over
/// the nominal CoM, and the swing knee's bump.
inline Eigen::Matrix<double, 12, 1> syntheticJoints(int steps, double t) {
  using W = SyntheticWalk;
  const std::array<Eigen::Vector3d, 2> feet = syntheticFeet(steps, t);
  const Eigen::Vector2d c = W::com(t);
  const Eigen::Matrix<double, 19, 1> q =
      StubRobot::configuration({c.x(), c.y(), W::kComHeight}, feet);
  Eigen::Matrix<double, 12, 1> joints = q.tail<12>();
  for (int k = 0; k < steps; ++k) {
    const double s = (t - W::takeOff(k)) / W::kSingleSupport;
    if (s <= 0.0 || s >= 1.0) continue;
    const int swing = static_cast<int>(control::opposite(W::support(k)));
    joints[6 * swing + 3] = W::kSwingKnee * std::pow(std::sin(M_PI * s), 2);
  }
  return joints;
}

/// The nominal walk of `steps` steps.
inline control::WalkReference makeSyntheticWalk(int steps = 2) {
  using W = SyntheticWalk;
  control::WalkReference r;
  r.period = W::kPeriod;
  r.com_height = W::kComHeight;
  r.omega = W::omega();
  const double end = W::takeOff(steps);  // the last double support ends there
  const int n = static_cast<int>(std::lround(end / W::kPeriod)) + 1;
  r.joints.resize(12, n);
  r.joint_velocities.setZero(12, n);
  r.com.resize(2, n);
  r.com_velocity.resize(2, n);
  r.cop.resize(2, n);
  r.pelvis.resize(3, n);
  const double w2 = r.omega * r.omega;
  for (int k = 0; k < n; ++k) {
    const double t = k * W::kPeriod;
    r.com.col(k) = W::com(t);
    r.com_velocity.col(k) = W::comVelocity(t);
    r.cop.col(k) = W::com(t) - W::comAcceleration(t) / w2;
    r.pelvis.col(k) = Eigen::Vector3d(W::com(t).x(), W::com(t).y(), W::kComHeight);
    r.joints.col(k) = syntheticJoints(steps, t);
  }
  r.phases.push_back({control::PhaseKind::double_support, 0.0, W::takeOff(0), 0, W::support(0)});
  for (int k = 0; k < steps; ++k) {
    const double take_off = W::takeOff(k);
    const double touch_down = take_off + W::kSingleSupport;
    r.phases.push_back(
        {control::PhaseKind::single_support, take_off, touch_down, k, W::support(k)});
    const control::Side next = control::opposite(W::support(k));
    r.phases.push_back({control::PhaseKind::double_support, touch_down,
                        touch_down + W::kDoubleSupport, k + 1, next});
    control::ReferenceStep step;
    step.support = W::support(k);
    step.take_off = take_off;
    step.touch_down = touch_down;
    step.support_sole = syntheticFeet(steps, take_off)[static_cast<int>(step.support)];
    const int samples = static_cast<int>(std::lround(W::kSingleSupport / W::kPeriod)) + 1;
    Eigen::Matrix<double, 6, Eigen::Dynamic> path(6, samples);
    const int swing = static_cast<int>(control::opposite(step.support));
    for (int i = 0; i < samples; ++i) {
      path.col(i) = syntheticJoints(steps, take_off + i * W::kPeriod).segment<6>(6 * swing);
    }
    step.swing_path = guide::ArcLengthPath::fromSamples(W::kPeriod, path);
    const Eigen::Vector2d sole = step.support_sole.head<2>();
    const Eigen::Vector2d c0 = W::com(take_off) - sole, v0 = W::comVelocity(take_off);
    const Eigen::Vector2d cf = W::com(touch_down) - sole, vf = W::comVelocity(touch_down);
    step.start = {{c0.x(), v0.x()}, {c0.y(), v0.y()}};
    step.goal = {{cf.x(), vf.x()}, {cf.y(), vf.y()}};
    step.polygon = W::solePolygon();
    r.steps.push_back(step);
  }
  r.final_soles = syntheticFeet(steps, end);
  r.sole_polygon = W::solePolygon();
  return r;
}

/// The stub's configuration at the start of the synthetic walk: pelvis over the nominal CoM.
inline Eigen::VectorXd syntheticStart() {
  using W = SyntheticWalk;
  const Eigen::Vector2d c = W::com(0.0);
  return StubRobot::configuration({c.x(), c.y(), W::kComHeight}, syntheticFeet(0, 0.0));
}

}  // namespace exorehab::testing
