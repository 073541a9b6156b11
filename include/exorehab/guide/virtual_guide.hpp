// The swing leg's virtual guide (docs/design.md, "Virtual guide", eqs. (1)-(2)): a PD that
// contracts the leg onto its nominal path while leaving the progress along it to the patient.
#pragma once

#include <Eigen/Core>

namespace exorehab::guide {

/// Swing-leg joint vector, per-leg joint order (hip flexion, hip abduction, hip rotation,
/// knee, ankle flexion, ankle inversion).
using Vector6 = Eigen::Matrix<double, 6, 1>;

/// Diagonal gains of the guide, one per swing-leg joint.
struct VirtualGuideGains {
  Vector6 stiffness = Vector6::Constant(3000.0);  ///< Kp_sw [N m / rad]
  Vector6 damping = Vector6::Constant(100.0);     ///< Kd_sw [N m s / rad], all > 0
};

/// Eq. (1): tau_sw = Kp_sw (P(sigma) - q_sw) + Kd_sw (T(sigma) sigma' - q_sw') [N m].
/// `set_point` P(sigma) [rad], `tangent` T(sigma) (unit), `progress_rate` sigma' [rad/s],
/// `position` q_sw [rad], `velocity` q_sw' [rad/s]. Cost: 12 multiply-adds.
Vector6 virtualGuideTorque(const VirtualGuideGains& gains, const Vector6& set_point,
                           const Vector6& tangent, double progress_rate, const Vector6& position,
                           const Vector6& velocity) noexcept;

/// Eq. (2): the path velocity at which the guide's torque has no component along the path,
///   v_t = T^T [Kp_sw (q_sw - P(sigma)) + Kd_sw q_sw'] / (T^T Kd_sw T)   [rad/s],
/// i.e. the pace the patient is imposing on the leg. T^T Kd_sw T > 0 whenever the damping is
/// positive and the tangent non-zero; a zero tangent returns 0. Cost: 18 multiply-adds.
double targetVelocity(const VirtualGuideGains& gains, const Vector6& set_point,
                      const Vector6& tangent, const Vector6& position,
                      const Vector6& velocity) noexcept;

}  // namespace exorehab::guide
