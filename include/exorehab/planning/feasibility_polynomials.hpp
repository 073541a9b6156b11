// The residuals of the reachability test as polynomials in E = e^{-omega T} (implementation
// detail of feasible_times and minimum_energy, exposed for tests and benchmarks).
#pragma once

#include "exorehab/planning/axis_problem.hpp"

namespace exorehab::planning {

/// Rounding allowance of the margin (dimensionless: a fraction of the polygon's width) when
/// TT is built: a state that sits exactly on the boundary of the reachable set (the tail of a
/// bang-bang plan) must not be declared infeasible by one ulp.
inline constexpr double kFeasibilitySlack = 1e-12;

/// Cap on bisection steps refining one boundary of TT (5 s / 2^33 < 1e-9 s).
inline constexpr int kMaxBisectionSteps = 40;

/// Normalised moments of one axis as affine functions of E = e^{-omega T}:
///   a(E) = a0 + a1 E = (xi_0 - u_min - E (xi_f - u_min)) / (u_max - u_min),
///   b(E) = b0 + b1 E = (zeta_f - u_min - E (zeta_0 - u_min)) / (u_max - u_min).
/// a and b are the RequiredMoments of the control s = (u - u_min)/(u_max - u_min) in [0, 1].
struct FeasibilityPolynomials {
  static constexpr int kMaxCandidates = 8;  ///< 4 linear + 2 quadratic residuals
  double a0 = 0.0, a1 = 0.0, b0 = 0.0, b1 = 0.0;

  /// min(a, b, 1-E-a, 1-E-b, b(1-a) - E a, a(1-b) - E b): >= 0 iff reachable. See
  /// reachabilityMargin().
  double margin(double E) const noexcept;

  /// Roots in (e_low, e_high) of all six residuals (at most 8), unsorted; returns the count.
  int boundaryCandidates(double e_low, double e_high, double* out) const noexcept;
};

/// The polynomials of one axis problem. Cost: a few flops.
FeasibilityPolynomials feasibilityPolynomials(const AxisProblem& problem) noexcept;

}  // namespace exorehab::planning
