// The boundary-value problem of one horizontal axis: reach x_f from x_0 with a bounded CoP.
#pragma once

#include "exorehab/lip/pendulum.hpp"

namespace exorehab::planning {

/// Data of Problem 1 (docs/design.md, "Online planning") restricted to one axis: drive eq. (3) from
/// `start` to `goal` with u(t) in [u_min, u_max]. Coordinates in the support-sole frame.
struct AxisProblem {
  double omega = 0.0;    ///< LIP natural frequency [rad/s]
  lip::AxisState start;  ///< x_0 = (c, c') [m, m/s]
  lip::AxisState goal;   ///< x_f = (c, c') [m, m/s]
  double u_min = 0.0;    ///< lower CoP bound [m]
  double u_max = 0.0;    ///< upper CoP bound [m]
};

/// Moments of the control that the boundary conditions fix, for a duration T [s]:
///   first  = omega int_0^T e^{-omega t} u dt       = xi_0 - e^{-omega T} xi_f,
///   second = omega int_0^T e^{-omega (T-t)} u dt   = zeta_f - e^{-omega T} zeta_0.
/// Both are bounded by [u_min, u_max] (1 - e^{-omega T}), whatever T: the scaling that keeps
/// the feasibility test well conditioned over long horizons.
struct RequiredMoments {
  double first = 0.0;   ///< [m]
  double second = 0.0;  ///< [m]
};

/// The moments above for duration T [s]. Cost: one exponential.
RequiredMoments requiredMoments(const AxisProblem& problem, double duration) noexcept;

}  // namespace exorehab::planning
