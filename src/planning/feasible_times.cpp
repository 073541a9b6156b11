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

/// Distance of the normalised moments to a corner of the lens that still counts as on it.
constexpr double kCornerTolerance = 1e-9;

/// Bisection on the margin between t_feasible (margin >= -slack) and t_infeasible, to
/// kBoundaryTolerance; returns the feasible end.
double bisectBoundary(const FeasibilityPolynomials& p, double omega, double t_feasible,
                      double t_infeasible) noexcept {
  for (int i = 0;
       i < kMaxBisectionSteps && std::abs(t_infeasible - t_feasible) > kBoundaryTolerance; ++i) {
    const double mid = 0.5 * (t_feasible + t_infeasible);
    if (p.margin(std::exp(-omega * mid)) >= -kFeasibilitySlack) {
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

/// Appends a run to the set, unless it is a single instant that is not a corner of the lens:
/// a tangency of the moment curve to the reachable set from outside is numerically fragile
/// and of no use, while a corner (u held at one bound for the whole remaining time, the tail of
/// a bang-bang plan) is the only way left to reach x_f and must be kept.
bool appendRun(const FeasibilityPolynomials& p, double omega, double lower, double upper,
               TimeIntervals& out) noexcept {
  if (upper - lower <= kBoundaryTolerance) {
    const double E = std::exp(-omega * 0.5 * (lower + upper));
    const double a = p.a0 + p.a1 * E;
    const double b = p.b0 + p.b1 * E;
    const bool at_lower_corner = std::max(std::abs(a), std::abs(b)) <= kCornerTolerance;
    const bool at_upper_corner =
        std::max(std::abs(1.0 - E - a), std::abs(1.0 - E - b)) <= kCornerTolerance;
    if (!at_lower_corner && !at_upper_corner) return true;
  }
  return out.append(lower, upper);
}

bool feasibleTimeSet(const AxisProblem& problem, double horizon, TimeIntervals& out) noexcept {
  out.count = 0;
  const double w = problem.omega;
  const FeasibilityPolynomials p = feasibilityPolynomials(problem);
  // Work in E = e^{-omega T}, where every residual is a polynomial. The roots split (0, horizon]
  // into pieces of constant feasibility: each piece is tested at its middle in E (no
  // exponential), and each root itself too, so that a run can be a single instant (the state
  // sits on a corner of the reachable set, as on the tail of a bang-bang plan). Only the
  // boundaries that are kept are turned into times (one logarithm each).
  if (!(horizon > kMinimumDuration)) return true;
  const double e_horizon = std::exp(-w * horizon);
  const double e_shortest = std::exp(-w * kMinimumDuration);
  constexpr int kMaxKnots = FeasibilityPolynomials::kMaxCandidates + 2;
  double knot[kMaxKnots];  // E, increasing: knot[0] = E(horizon), knot[k-1] = E(T_min)
  int k = 0;
  knot[k++] = e_horizon;
  k += p.boundaryCandidates(e_horizon, e_shortest, knot + 1);
  detail::insertionSort(knot + 1, k - 1);
  knot[k++] = e_shortest;
  const auto time_of = [w](double e) { return -std::log(e) / w; };
  const auto feasible_at = [&p](double e) { return p.margin(e) >= -kFeasibilitySlack; };

  // Sweep from short to long durations (E from E(T_min) down to E(horizon)) over the alternating
  // sequence knot, piece, knot, ...; a run of feasible elements is one interval.
  bool ok = true;
  bool open = false;
  double run_lower = 0.0;      // [s]
  double last_feasible = 0.0;  // E of the last feasible element, for bisection
  double last_time = 0.0;      // T at which the open run currently ends [s]
  for (int i = k - 1; i >= 1; --i) {
    const double e_short = knot[i];
    const double e_long = knot[i - 1];
    if (!(e_short > e_long)) continue;
    // The knot at e_short (T_min itself belongs to the first piece).
    if (i < k - 1) {
      // Tested at the E of the time it would be reported as: with a narrow polygon the margin
      // moves by more than the slack within one rounding of T, and the minimum-energy solve
      // recomputes E from T.
      const double t_knot = time_of(e_short);
      const bool knot_feasible = feasible_at(std::exp(-w * t_knot));
      if (knot_feasible && !open) {
        open = true;
        run_lower = t_knot;
      } else if (!knot_feasible && open) {
        // The run ended inside the previous piece, short of this root: locate it.
        ok = appendRun(p, w, run_lower,
                       bisectBoundary(p, w, time_of(last_feasible), time_of(e_short)), out) &&
             ok;
        open = false;
      }
      if (knot_feasible) {
        last_feasible = e_short;
        last_time = t_knot;
      }
    }
    // The piece (e_long, e_short).
    const double mid = 0.5 * (e_short + e_long);
    const bool piece_feasible = feasible_at(mid);
    if (piece_feasible && !open) {
      open = true;
      run_lower =
          i == k - 1 ? kMinimumDuration : bisectBoundary(p, w, time_of(mid), time_of(e_short));
    } else if (!piece_feasible && open) {
      ok = appendRun(p, w, run_lower, last_time, out) && ok;
      open = false;
    }
    if (piece_feasible) {
      last_feasible = mid;
      last_time = time_of(e_long);
    }
  }
  if (open) {
    // The run reaches the horizon knot (E = knot[0]) if that is feasible.
    const double end =
        feasible_at(knot[0]) ? horizon : bisectBoundary(p, w, time_of(last_feasible), horizon);
    ok = appendRun(p, w, run_lower, std::min(end, horizon), out) && ok;
  }
  return ok;
}

}  // namespace exorehab::planning
