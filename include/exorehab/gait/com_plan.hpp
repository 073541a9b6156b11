// The nominal CoM trajectory (docs/design.md, "Gait"): an exact solution of the LIP, eq. (3), under
// a continuous, piecewise-linear CoP, starting and ending at rest.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "exorehab/gait/footstep_plan.hpp"
#include "exorehab/gait/gait_parameters.hpp"

namespace exorehab::gait {

/// The plan at one instant, world frame, horizontal axes (x, y).
struct ComSample {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();      ///< c [m]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();      ///< c' [m/s]
  Eigen::Vector2d acceleration = Eigen::Vector2d::Zero();  ///< c'' = omega^2 (c - u) [m/s^2]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();           ///< u [m]
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();           ///< xi = c + c'/omega [m]
};

/// CoM plan of the whole walk at constant height c_z.
///
/// The CoP u(t) is linear between knots: at rest under the standing CoM at both ends; in single
/// support it rolls from heel_x to toe_x on the support sole (the last step brakes: its CoP
/// stays at heel_x); in double support it moves linearly from sole to sole. The CoM then follows
/// eq. (3) exactly, per axis, through its divergent and convergent components (xi' = omega (xi -
/// u), zeta' = -omega (zeta - u)): on a piece of duration d with u(tau) = u_a + r tau,
///   zeta(tau) = u(tau) - r/w + e^{-w tau} (zeta_a - u_a + r/w)          (forward, stable)
///   xi(tau)   = u(tau) + r/w + e^{-w (d - tau)} (xi_b - u_b - r/w)       (backward, stable)
/// and c = (xi + zeta) / 2, c' = w (xi - zeta) / 2. Starting and ending at rest (xi = zeta = c at
/// both ends) imposes two linear conditions per axis on the CoP; they are met by the
/// minimum-norm change of the CoP knots inside the initial and final transfers (the
/// anticipatory shift of gait initiation, and the braking of gait termination).
class ComPlan {
 public:
  /// Builds the plan for validated `parameters`, the footsteps and the CoM height c_z [m].
  /// Throws std::invalid_argument on a non-positive height. Cost: O(#phases).
  static ComPlan build(const GaitParameters& parameters, const FootstepPlan& footsteps,
                       double com_height);

  /// The plan at time t [s] (clamped to [0, duration]). O(log #knots), four exponentials.
  ComSample sample(double time) const noexcept;

  double height() const noexcept { return height_; }              ///< c_z [m]
  double omega() const noexcept { return omega_; }                ///< sqrt(g / c_z) [rad/s]
  double duration() const noexcept { return knot_time_.back(); }  ///< [s]

  /// Knots of the CoP polyline: times [s] and CoP [m].
  const std::vector<double>& knotTimes() const noexcept { return knot_time_; }
  const std::vector<Eigen::Vector2d>& knotCops() const noexcept { return knot_cop_; }

 private:
  void propagate();

  double height_ = 0.0;
  double omega_ = 0.0;
  std::vector<double> knot_time_;
  std::vector<Eigen::Vector2d> knot_cop_;
  std::vector<Eigen::Vector2d> knot_xi_;    ///< DCM at the knots
  std::vector<Eigen::Vector2d> knot_zeta_;  ///< convergent component at the knots
  Eigen::Vector2d start_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d end_ = Eigen::Vector2d::Zero();
};

}  // namespace exorehab::gait
