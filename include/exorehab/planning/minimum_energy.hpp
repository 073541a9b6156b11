// The minimum-energy CoP of one axis for a fixed duration (inner problem of Problem 1).
#pragma once

#include <array>

#include "exorehab/lip/cop_pieces.hpp"
#include "exorehab/lip/pendulum.hpp"
#include "exorehab/planning/axis_problem.hpp"

namespace exorehab::planning {

/// Status of one minimum-energy solve.
enum class EnergyStatus {
  converged,      ///< terminal state reached to kTerminalTolerance, or to the rounding floor
                  ///< 64 eps |moments| e^{omega T} where that is larger (long horizons)
  bang_bang,      ///< duration on the boundary of TT: the unique control is one-switch bang-bang
  not_converged,  ///< iteration cap or rounding floor reached short of x_f; the last iterate
                  ///< is kept
  infeasible,     ///< the duration is not in TT
};

/// Accuracy asked of the open-loop terminal state of a plan [m].
inline constexpr double kTerminalTolerance = 1e-10;

/// Cap on the Newton iterations of one run from a start (a solve runs at most two: from the warm
/// start, then from the unconstrained solution).
inline constexpr int kMaxNewtonIterations = 60;

/// One piece of an axis plan on which the CoP is either saturated (constant) or free
/// (u = a e^{-omega t} + b e^{omega t}); the state at its start is stored so that the plan
/// evaluates in O(1).
struct PlanPiece {
  double t_begin = 0.0;                          ///< [s]
  double t_end = 0.0;                            ///< [s]
  lip::CopRegime regime = lip::CopRegime::free;  ///< at u_min, at u_max, or free
  double xi_end = 0.0;                           ///< DCM at t_end, propagated backward from x_f [m]
  double zeta_begin = 0.0;  ///< convergent component at t_begin, propagated forward from x_0 [m]
};

/// The minimum-energy CoP of one axis and the trajectory it produces, ready to evaluate.
struct AxisPlan {
  static constexpr int kMaxPieces = 5;
  double omega = 0.0;                    ///< [rad/s]
  double duration = 0.0;                 ///< T [s]
  lip::SaturatedExponentialCop cop;      ///< u(t) = clip(a e^{-omega t} + b e^{omega t}) [m]
  lip::AnchoredExponentialCop anchored;  ///< the same profile, anchored at 0 and T
  bool bang_bang = false;                ///< u is one-switch bang-bang (boundary of TT)
  double switch_time = 0.0;              ///< switch of the bang-bang control [s]
  double first_level = 0.0;              ///< CoP before the switch [m]
  double second_level = 0.0;             ///< CoP after the switch [m]
  std::array<PlanPiece, kMaxPieces> piece{};
  int piece_count = 0;
  lip::AxisState start;  ///< x_0
  lip::AxisState goal;   ///< x_f
  double cost = 0.0;     ///< int_0^T u^2 dt [m^2 s]
  /// Open-loop terminal error of the plan [m]: the largest of |xi(T) - xi_f| and
  /// |zeta(T) - zeta_f| when u* is played forward from x_0 (bounds |c(T) - c_f| and
  /// |c'(T) - c'_f| / omega). Grows as e^{omega T} times the rounding of the moments.
  double terminal_error = 0.0;
  int iterations = 0;  ///< Newton iterations spent
};

/// Sample of a plan at one instant.
struct AxisSample {
  double com = 0.0;       ///< c*(t) [m]
  double velocity = 0.0;  ///< c*'(t) [m/s]
  double cop = 0.0;       ///< u*(t) [m]
  double dcm = 0.0;       ///< xi*(t) [m]
};

/// argmin_{u in Omega(x0, xf, T)} int_0^T u^2 dt for one axis (docs/design.md, "Online
/// planning").
/// Pontryagin: u(t) = clip(l1 e^{-omega t} + l2 e^{omega t}, u_min, u_max); (l1, l2) solve the
/// two moment equations, found by Newton's method on the concave dual with backtracking, from
/// the unconstrained solution or from `warm` (the previous tick's plan) when given; when Newton
/// does not converge from `warm` (a plan of a far duration), it starts again from the
/// unconstrained solution.
/// Integrals and Jacobians are closed form on the pieces where u is free or saturated.
/// On the boundary of TT the control is the unique one-switch bang-bang one.
/// No allocation; at most 2 kMaxNewtonIterations iterations. Writes `plan`.
/// Cost: about 20 exponentials per iteration, typically 2-5 iterations warm.
EnergyStatus minimumEnergyControl(const AxisProblem& problem, double duration, const AxisPlan* warm,
                                  AxisPlan& plan) noexcept;

/// c*(t), c*'(t), u*(t), xi*(t) of a plan at t [s] (clamped to [0, T]). O(1): locates the piece
/// among at most five and evaluates its closed form; xi is propagated backward from x_f and
/// zeta forward from x_0, the numerically stable directions of each component.
AxisSample evaluatePlan(const AxisPlan& plan, double t) noexcept;

}  // namespace exorehab::planning
