// What the walking controller needs of the nominal gait, as plain data (the gait module builds
// it offline; the controller never sees the gait generator, the model file or the simulator).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <vector>

#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/guide/arc_length_path.hpp"
#include "exorehab/lip/pendulum.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// Kind of a phase.
enum class PhaseKind { double_support, single_support };

/// One phase of the nominal timeline [s from the start of the walk].
struct ReferencePhase {
  PhaseKind kind = PhaseKind::double_support;
  double start = 0.0;
  double end = 0.0;
  int step = 0;  ///< the single support's step, or the step that follows a double support
  Side support = Side::left;  ///< SS: the support foot; DS: the foot taking the weight
};

/// One single-support phase, as the planner and the guide see it.
struct ReferenceStep {
  Side support = Side::left;
  double take_off = 0.0;                                   ///< nominal [s]
  double touch_down = 0.0;                                 ///< nominal [s]
  Eigen::Vector3d support_sole = Eigen::Vector3d::Zero();  ///< planned sole frame, world [m]
  guide::ArcLengthPath swing_path;   ///< P(sigma), T(sigma), s, s^-1 of the swing leg
  lip::PlanarState start;            ///< x_0 at take-off, support-sole frame
  lip::PlanarState goal;             ///< x_f at touch-down, support-sole frame
  planning::SupportPolygon polygon;  ///< the support sole in its frame [m]
};

/// The nominal gait sampled at a fixed period, plus its phases and steps.
struct WalkReference {
  double period = 0.001;                                       ///< sample period [s]
  double com_height = 0.9;                                     ///< c_z [m]
  double omega = 3.3;                                          ///< sqrt(g / c_z) [rad/s]
  Eigen::Matrix<double, 12, Eigen::Dynamic> joints;            ///< T(t) [rad]
  Eigen::Matrix<double, 12, Eigen::Dynamic> joint_velocities;  ///< T'(t) [rad/s]
  Eigen::Matrix<double, 2, Eigen::Dynamic> com;                ///< planned CoM xy [m]
  Eigen::Matrix<double, 2, Eigen::Dynamic> com_velocity;       ///< [m/s]
  Eigen::Matrix<double, 2, Eigen::Dynamic> cop;                ///< planned CoP [m]
  Eigen::Matrix<double, 3, Eigen::Dynamic> pelvis;             ///< pelvis position [m]
  std::vector<ReferencePhase> phases;
  std::vector<ReferenceStep> steps;
  std::array<Eigen::Vector3d, 2> final_soles{};  ///< where the feet end [m]
  planning::SupportPolygon sole_polygon;         ///< one sole in its own frame [m]

  double duration() const noexcept { return period * static_cast<double>(joints.cols() - 1); }
  /// Index of the sample at or before t (clamped) and the interpolation weight. O(1).
  int sampleIndex(double t, double& weight) const noexcept;

  /// Where t [s] falls between two samples: X(t) = (1 - weight) X_index + weight X_next.
  struct SamplePoint {
    int index = 0;        ///< the sample at or before t (clamped to the span)
    int next = 0;         ///< the one after it (the last sample at the end)
    double weight = 0.0;  ///< [0, 1)
  };
  /// The sample point of t [s] (clamped to [0, duration()]). O(1).
  SamplePoint samplePoint(double t) const noexcept {
    SamplePoint point;
    point.index = sampleIndex(t, point.weight);
    point.next = std::min(point.index + 1, static_cast<int>(joints.cols()) - 1);
    return point;
  }
  /// A sampled signal of this reference (com, com_velocity, cop, joints, ...) linearly
  /// interpolated at `point`: (1 - w) X_k + w X_{k+1}. O(Rows).
  template <int Rows>
  Eigen::Matrix<double, Rows, 1> interpolate(
      const Eigen::Matrix<double, Rows, Eigen::Dynamic>& samples,
      const SamplePoint& point) const noexcept {
    return (1 - point.weight) * samples.col(point.index) + point.weight * samples.col(point.next);
  }
  /// The same at time t [s]. O(Rows).
  template <int Rows>
  Eigen::Matrix<double, Rows, 1> interpolate(
      const Eigen::Matrix<double, Rows, Eigen::Dynamic>& samples, double t) const noexcept {
    return interpolate(samples, samplePoint(t));
  }
};

}  // namespace exorehab::control
