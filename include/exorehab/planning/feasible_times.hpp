// Feasible durations of one axis (the set TT of docs/design.md, "Online planning"), without a time
// grid.
#pragma once

#include "exorehab/planning/axis_problem.hpp"
#include "exorehab/planning/time_intervals.hpp"

namespace exorehab::planning {

/// Signed reachability margin of x_f from x_0 in exactly T [s] (dimensionless, >= 0 iff
/// reachable). With E = e^{-omega T}, the normalised moments a, b of the control (the
/// RequiredMoments shifted by u_min and divided by u_max - u_min) must lie in the lens
/// bounded by the two one-switch bang-bang families, the boundary of the reachable set:
///   early switch (u_max then u_min):  b >= E a / (1 - a),
///   late switch  (u_min then u_max):  a >= E b / (1 - b),
/// plus 0 <= a, b <= 1 - E. The margin is the smallest of these six residuals, written
/// without divisions so that it is continuous in T and usable for bisection.
/// Cost: one exponential and a dozen flops (about 20 ns).
double reachabilityMargin(const AxisProblem& problem, double duration) noexcept;

/// Whether x_f is reachable from x_0 in exactly `duration` [s]: reachabilityMargin >= 0.
bool isReachable(const AxisProblem& problem, double duration) noexcept;

/// Shortest duration considered [s]: below it the residuals of the test all vanish like
/// (1 - e^{-omega T})^2 and rounding decides; no 1 kHz controller can use such a duration.
inline constexpr double kMinimumDuration = 1e-6;

/// Tolerance to which the boundaries of TT are located [s].
inline constexpr double kBoundaryTolerance = 1e-9;

/// The feasible-time set TT of one axis on [kMinimumDuration, horizon] [s], as intervals.
/// Every residual of reachabilityMargin is a polynomial of degree <= 2 in E = e^{-omega T},
/// so the boundaries are found in closed form (stable quadratic roots, at most 8 of them),
/// and each piece between them tested once; the roots themselves are tested too, so a run may
/// be a single instant [T, T] when it is a corner of the reachable set (u held at one bound for
/// all the remaining time, as on the tail of a bang-bang plan); other isolated instants
/// (tangencies from outside) are dropped. A boundary that the closed form does not bracket (margin
/// below -kFeasibilitySlack at the root) is refined by bisection to kBoundaryTolerance. Returns
/// false when the capacity of `out` is exceeded. No allocation. Cost: at most 8 square roots and
/// logarithms, one margin test per piece, 2 per boundary.
bool feasibleTimeSet(const AxisProblem& problem, double horizon, TimeIntervals& out) noexcept;

}  // namespace exorehab::planning
