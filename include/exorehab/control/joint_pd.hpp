// High-gain joint PD of the support leg (eq. (5); docs/design.md, "Stack of tasks").
#pragma once

#include <Eigen/Core>

namespace exorehab::control {

/// Eq. (5): tau = Kp (q* - q) + Kd (q*' - q') [N m], diagonal gains Kp [N m/rad],
/// Kd [N m s/rad], targets q* [rad], q*' [rad/s], measured q, q'. Writes `torque`
/// (same size as the inputs). Cost: 2n multiply-adds.
template <typename Derived>
void jointPdTorque(const Eigen::MatrixBase<Derived>& stiffness,
                   const Eigen::MatrixBase<Derived>& damping,
                   const Eigen::MatrixBase<Derived>& target_position,
                   const Eigen::MatrixBase<Derived>& target_velocity,
                   const Eigen::MatrixBase<Derived>& position,
                   const Eigen::MatrixBase<Derived>& velocity,
                   Eigen::MatrixBase<Derived>& torque) noexcept {
  torque = stiffness.cwiseProduct(target_position - position) +
           damping.cwiseProduct(target_velocity - velocity);
}

}  // namespace exorehab::control
