#include "exorehab/planning/feasible_times.hpp"

#include <algorithm>
#include <cmath>

#include "exorehab/detail/small_sort.hpp"
#include "exorehab/planning/feasibility_polynomials.hpp"

namespace exorehab::planning {

FeasibilityPolynomials feasibilityPolynomials(const AxisProblem& problem) noexcept {
  const double w = problem.omega;
  const double inv_width = 1.0 / (problem.u_max - problem.u_min);
  const double xi0 = lip::divergentComponent(problem.start, w);
  const double xif = lip::divergentComponent(problem.goal, w);
  const double zeta0 = lip::convergentComponent(problem.start, w);
  const double zetaf = lip::convergentComponent(problem.goal, w);
  FeasibilityPolynomials p;
  p.a0 = (xi0 - problem.u_min) * inv_width;
  p.a1 = (problem.u_min - xif) * inv_width;
  p.b0 = (zetaf - problem.u_min) * inv_width;
  p.b1 = (problem.u_min - zeta0) * inv_width;
  return p;
}

double FeasibilityPolynomials::margin(double E) const noexcept {
  const double a = a0 + a1 * E;
  const double b = b0 + b1 * E;
  const double room = 1.0 - E;
  const double early = b * (1.0 - a) - E * a;  // b >= E a / (1 - a): above the early-switch curve
  const double late = a * (1.0 - b) - E * b;   // a >= E b / (1 - b): right of the late-switch curve
  return std::min({a, b, room - a, room - b, early, late});
}

double reachabilityMargin(const AxisProblem& problem, double duration) noexcept {
  return feasibilityPolynomials(problem).margin(std::exp(-problem.omega * duration));
}

bool isReachable(const AxisProblem& problem, double duration) noexcept {
  return reachabilityMargin(problem, duration) >= 0.0;
}

namespace {

/// Roots E in (e_low, e_high) of c2 E^2 + c1 E + c0 (cancellation-free formula).
int rootsIn(double c2, double c1, double c0, double e_low, double e_high, double* out) noexcept {
  int n = 0;
  auto keep = [&](double e) {
    if (e > e_low && e < e_high) out[n++] = e;
  };
  const double scale = std::abs(c0) + std::abs(c1) + std::abs(c2);
  if (scale == 0.0) return 0;
  if (std::abs(c2) <= 1e-14 * scale) {
    if (c1 != 0.0) keep(-c0 / c1);
    return n;
  }
  const double disc = c1 * c1 - 4.0 * c2 * c0;
  if (disc < 0.0) return 0;
  const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
  if (q != 0.0) {
    keep(q / c2);
    keep(c0 / q);
  } else {
    keep(0.0);
  }
  return n;
}

/// Bisection on the margin between t_feasible (margin >= 0) and t_infeasible, to tolerance.
double bisectBoundary(const FeasibilityPolynomials& p, double omega, double t_feasible,
                      double t_infeasible) noexcept {
  for (int i = 0; i < kMaxBisectionSteps && std::abs(t_infeasible - t_feasible) > kBoundaryTolerance;
       ++i) {
    const double mid = 0.5 * (t_feasible + t_infeasible);
    if (p.margin(std::exp(-omega * mid)) >= 0.0) {
      t_feasible = mid;
    } else {
      t_infeasible = mid;
    }
  }
  return t_feasible;
}

}  // namespace

int FeasibilityPolynomials::boundaryCandidates(double e_low, double e_high,
                                               double* out) const noexcept {
  int n = 0;
  // Linear residuals: a, b, (1 - E) - a, (1 - E) - b.
  n += rootsIn(0.0, a1, a0, e_low, e_high, out + n);
  n += rootsIn(0.0, b1, b0, e_low, e_high, out + n);
  n += rootsIn(0.0, -1.0 - a1, 1.0 - a0, e_low, e_high, out + n);
  n += rootsIn(0.0, -1.0 - b1, 1.0 - b0, e_low, e_high, out + n);
  // early = b (1 - a) - E a,  late = a (1 - b) - E b: quadratics in E.
  n += rootsIn(-a1 * (b1 + 1.0), b1 * (1.0 - a0) - b0 * a1 - a0, b0 * (1.0 - a0), e_low, e_high,
               out + n);
  n += rootsIn(-b1 * (a1 + 1.0), a1 * (1.0 - b0) - a0 * b1 - b0, a0 * (1.0 - b0), e_low, e_high,
               out + n);
  return n;
}

bool feasibleTimeSet(const AxisProblem& problem, double horizon, TimeIntervals& out) noexcept {
  out.count = 0;
  const double w = problem.omega;
  const FeasibilityPolynomials p = feasibilityPolynomials(problem);
  // Candidate boundaries as times, sorted, with the ends of the horizon.
  double e_roots[FeasibilityPolynomials::kMaxCandidates];
  const int n = p.boundaryCandidates(std::exp(-w * horizon), 1.0, e_roots);
  double knot[FeasibilityPolynomials::kMaxCandidates + 2];
  int k = 0;
  knot[k++] = 0.0;
  for (int i = 0; i < n; ++i) knot[k++] = -std::log(e_roots[i]) / w;
  detail::insertionSort(knot + 1, k - 1);
  knot[k++] = horizon;

  // Each piece between consecutive knots is entirely feasible or entirely not: test its middle.
  bool ok = true;
  bool open = false;     // inside a feasible run
  double run_begin = 0.0;
  double previous_mid = 0.0;
  bool previous_feasible = false;
  for (int i = 0; i + 1 < k; ++i) {
    const double t0 = knot[i];
    const double t1 = knot[i + 1];
    if (!(t1 > t0)) continue;
    const double mid = 0.5 * (t0 + t1);
    const bool feasible = p.margin(std::exp(-w * mid)) >= 0.0;
    if (feasible && !open) {
      // Rising boundary at t0; confirm the sign change around it, else bisect.
      run_begin = t0;
      if (i > 0 && !previous_feasible) {
        const double inside = t0 + kBoundaryTolerance;
        const double outside = t0 - kBoundaryTolerance;
        const bool clean = p.margin(std::exp(-w * std::min(inside, mid))) >= 0.0 &&
                           p.margin(std::exp(-w * std::max(outside, previous_mid))) < 0.0;
        if (!clean) run_begin = bisectBoundary(p, w, mid, previous_mid);
      }
      open = true;
    } else if (!feasible && open) {
      double run_end = t0;
      const double inside = t0 - kBoundaryTolerance;
      const double outside = t0 + kBoundaryTolerance;
      const bool clean = p.margin(std::exp(-w * std::max(inside, previous_mid))) >= 0.0 &&
                         p.margin(std::exp(-w * std::min(outside, mid))) < 0.0;
      if (!clean) run_end = bisectBoundary(p, w, previous_mid, mid);
      if (run_end - run_begin > kBoundaryTolerance) ok = out.append(run_begin, run_end) && ok;
      open = false;
    }
    previous_mid = mid;
    previous_feasible = feasible;
  }
  if (open && horizon - run_begin > kBoundaryTolerance) ok = out.append(run_begin, horizon) && ok;
  return ok;
}

}  // namespace exorehab::planning
