#include "exorehab/planning/minimum_energy.hpp"

#include <algorithm>
#include <cmath>

#include "exorehab/planning/feasibility_polynomials.hpp"

namespace exorehab::planning {
namespace {

/// Margin below which a duration counts as outside TT (rounding of a boundary found to 1e-9 s).
constexpr double kMarginSlack = 1e-9;
/// Margin of the switching curves below which the control is taken as bang-bang.
constexpr double kBangBangMargin = 1e-11;
/// Armijo constant and cap of the backtracking line search.
constexpr double kArmijo = 1e-4;
constexpr int kMaxBacktracks = 45;
/// Newton stops after this many iterations without a 10 % decrease of the terminal error.
constexpr int kMaxStalls = 4;
/// ... once the terminal error is below this [m] (far from the solution, progress may be slow).
constexpr double kStallRegion = 1e-6;
/// Multiple of the machine epsilon that bounds the rounding of the closed-form moments.
constexpr double kRoundingFactor = 64.0;
constexpr double kEpsilon = 2.220446049250313e-16;

/// Everything Newton needs at one multiplier nu = (start, end coefficients).
struct DualEvaluation {
  lip::CopPieces pieces;
  double moment1 = 0.0;                    ///< omega int e^{-omega t} u dt [m]
  double moment2 = 0.0;                    ///< omega int e^{-omega (T - t)} u dt [m]
  double j11 = 0.0, j12 = 0.0, j22 = 0.0;  ///< d moments / d nu (free pieces only)
  double dual = 0.0;                       ///< D(nu) = omega int (u^2/2 - u p) dt + nu . m, concave
  double dual_magnitude = 0.0;             ///< sum of |terms| of D: what its rounding scales with
  double cost = 0.0;                       ///< int u^2 dt [m^2 s]
};

/// Closed-form integrals of the moments, their Jacobian, the dual and the cost over the pieces
/// of u = clip(p), p = nu1 e^{-omega t} + nu2 e^{-omega (T - t)}.
void evaluateDual(const lip::AnchoredExponentialCop& cop, double w, const RequiredMoments& m,
                  DualEvaluation& ev) noexcept {
  lip::splitIntoPieces(cop, w, ev.pieces);
  const double T = cop.duration;
  const double E = std::exp(-w * T);
  const double n1 = cop.start_coefficient;
  const double n2 = cop.end_coefficient;
  double m1 = 0.0, m2 = 0.0, j11 = 0.0, j12 = 0.0, j22 = 0.0, half_gap = 0.0, cost = 0.0;
  double magnitude = 0.0;
  for (int k = 0; k < ev.pieces.count; ++k) {
    const double t0 = ev.pieces.knot[k];
    const double t1 = ev.pieces.knot[k + 1];
    const double L = t1 - t0;
    const double y0 = std::exp(-w * t0);        // e^{-w t0}
    const double r1 = std::exp(-w * (T - t1));  // e^{-w (T - t1)}
    const double d = -std::expm1(-w * L);       // 1 - e^{-w L}, accurate for short pieces
    const double d2 = d * (2.0 - d);            // 1 - e^{-2 w L}
    if (ev.pieces.regime[k] == lip::CopRegime::free) {
      const double w11 = 0.5 * y0 * y0 * d2;  // omega int e1^2
      const double w22 = 0.5 * r1 * r1 * d2;  // omega int e2^2
      const double w12 = w * E * L;           // omega int e1 e2
      m1 += n1 * w11 + n2 * w12;
      m2 += n1 * w12 + n2 * w22;
      j11 += w11;
      j12 += w12;
      j22 += w22;
      const double quad = n1 * n1 * w11 + 2.0 * n1 * n2 * w12 + n2 * n2 * w22;  // omega int p^2
      cost += std::max(quad, 0.0) / w;  // omega int p^2 >= 0 but for rounding
      half_gap -= 0.5 * quad;
      magnitude +=
          std::abs(n1 * n1 * w11) + std::abs(2.0 * n1 * n2 * w12) + std::abs(n2 * n2 * w22);
    } else {
      const double c = ev.pieces.regime[k] == lip::CopRegime::at_min ? cop.u_min : cop.u_max;
      const double w1 = y0 * d;  // omega int e1
      const double w2 = r1 * d;  // omega int e2
      m1 += c * w1;
      m2 += c * w2;
      cost += c * c * L;
      half_gap += 0.5 * c * c * w * L - c * (n1 * w1 + n2 * w2);
      magnitude += 0.5 * c * c * w * L + std::abs(c * n1 * w1) + std::abs(c * n2 * w2);
    }
  }
  ev.moment1 = m1;
  ev.moment2 = m2;
  ev.j11 = j11;
  ev.j12 = j12;
  ev.j22 = j22;
  ev.cost = cost;
  ev.dual = half_gap + n1 * m.first + n2 * m.second;
  ev.dual_magnitude = magnitude + std::abs(n1 * m.first) + std::abs(n2 * m.second);
}

/// Terminal error [m] implied by a moment residual: xi_f error = r1 / E, zeta_f error = r2.
double residualError(const RequiredMoments& m, const DualEvaluation& ev, double E) noexcept {
  return std::max(std::abs(m.first - ev.moment1) / E, std::abs(m.second - ev.moment2));
}

/// Fills the plan's pieces, states at knots, cost and open-loop terminal error.
void finalisePlan(const AxisProblem& problem, AxisPlan& plan) noexcept {
  const double w = problem.omega;
  const double T = plan.duration;
  double zeta = lip::convergentComponent(problem.start, w);
  double xi_forward = lip::divergentComponent(problem.start, w);
  for (int k = 0; k < plan.piece_count; ++k) {
    PlanPiece& piece = plan.piece[k];
    piece.zeta_begin = zeta;
    zeta = lip::propagateConvergentForward(plan.anchored, piece.regime, w, piece.t_begin, zeta,
                                           piece.t_end);
    xi_forward = lip::propagateDivergentForward(plan.anchored, piece.regime, w, piece.t_begin,
                                                xi_forward, piece.t_end);
  }
  double xi = lip::divergentComponent(problem.goal, w);
  for (int k = plan.piece_count - 1; k >= 0; --k) {
    PlanPiece& piece = plan.piece[k];
    piece.xi_end = xi;
    xi = lip::propagateDivergentBackward(plan.anchored, piece.regime, w, piece.t_begin, piece.t_end,
                                         xi);
  }
  plan.terminal_error = std::max(std::abs(xi_forward - lip::divergentComponent(problem.goal, w)),
                                 std::abs(zeta - lip::convergentComponent(problem.goal, w)));
  plan.cop = {plan.anchored.start_coefficient, plan.anchored.end_coefficient * std::exp(-w * T),
              problem.u_min, problem.u_max};
}

void copyPieces(const lip::CopPieces& pieces, AxisPlan& plan) noexcept {
  plan.piece_count = pieces.count;
  for (int k = 0; k < pieces.count; ++k) {
    plan.piece[k].t_begin = pieces.knot[k];
    plan.piece[k].t_end = pieces.knot[k + 1];
    plan.piece[k].regime = pieces.regime[k];
  }
}

/// The unique control on the boundary of TT: u_max then u_min (early switch, on the curve
/// b = E a / (1 - a)) or u_min then u_max (late switch, on a = E b / (1 - b)).
void bangBangPlan(const AxisProblem& problem, const FeasibilityPolynomials& p, double E, bool early,
                  AxisPlan& plan) noexcept {
  const double w = problem.omega;
  const double T = plan.duration;
  const double a = std::clamp(p.a0 + p.a1 * E, 0.0, 1.0 - E);
  double switch_time;
  if (early) {  // s = 1 on [0, t2]: a = 1 - e^{-w t2}
    switch_time = -std::log1p(-a) / w;
    plan.first_level = problem.u_max;
    plan.second_level = problem.u_min;
  } else {  // s = 1 on [t1, T]: a = e^{-w t1} - E
    switch_time = -std::log(a + E) / w;
    plan.first_level = problem.u_min;
    plan.second_level = problem.u_max;
  }
  switch_time = std::clamp(switch_time, 0.0, T);
  plan.bang_bang = true;
  plan.switch_time = switch_time;
  plan.anchored = {0.0, 0.0, problem.u_min, problem.u_max, T};
  const auto regime_of = [&](double level) {
    return level == problem.u_max ? lip::CopRegime::at_max : lip::CopRegime::at_min;
  };
  int n = 0;
  if (switch_time > 0.0) plan.piece[n++] = {0.0, switch_time, regime_of(plan.first_level)};
  if (switch_time < T) plan.piece[n++] = {switch_time, T, regime_of(plan.second_level)};
  plan.piece_count = n;
  plan.cost = plan.first_level * plan.first_level * switch_time +
              plan.second_level * plan.second_level * (T - switch_time);
}

/// What double precision can resolve of the moment equations: the moments are sums of O(scale)
/// terms, and the DCM error is the first moment's residual amplified by e^{omega T}.
struct NewtonTolerances {
  double first = 0.0;   ///< on |m1 - moment1| / E [m]
  double second = 0.0;  ///< on |m2 - moment2| [m]
};

NewtonTolerances newtonTolerances(const AxisProblem& problem, const RequiredMoments& m,
                                  double E) noexcept {
  const double scale = std::max(
      {std::abs(problem.u_min), std::abs(problem.u_max), std::abs(m.first), std::abs(m.second)});
  const double floor = kRoundingFactor * kEpsilon * scale;
  return {std::max(kTerminalTolerance, floor / E), std::max(kTerminalTolerance, floor)};
}

/// What rounding may change of D between two evaluations [m^2]: kRoundingFactor eps times the
/// larger sum of the absolute values of their terms (near the boundary of TT the multipliers
/// grow and D becomes a small difference of large terms).
double dualRounding(const DualEvaluation& a, const DualEvaluation& b) noexcept {
  return kRoundingFactor * kEpsilon * std::max(a.dual_magnitude, b.dual_magnitude);
}

/// The unconstrained minimum-energy multipliers: the Gram system of the two basis functions
/// e^{-omega t}, e^{-omega (T - t)} on [0, T] solved for the required moments.
lip::AnchoredExponentialCop unconstrainedStart(const lip::AnchoredExponentialCop& zero, double w,
                                               const RequiredMoments& m) noexcept {
  const double T = zero.duration;
  const double d2 = -std::expm1(-2.0 * w * T);
  const double g11 = 0.5 * d2;
  const double g12 = w * T * std::exp(-w * T);
  const double det = g11 * g11 - g12 * g12;
  lip::AnchoredExponentialCop cop = zero;
  cop.start_coefficient = (g11 * m.first - g12 * m.second) / det;
  cop.end_coefficient = (g11 * m.second - g12 * m.first) / det;
  return cop;
}

struct NewtonOutcome {
  EnergyStatus status = EnergyStatus::not_converged;
  int iterations = 0;
};

/// Newton's method on the concave dual from (cop, current), with backtracking: a step is taken
/// when it raises the dual (Armijo) or, at the rounding floor where the dual no longer resolves
/// progress, when it halves the terminal error without lowering the dual beyond its rounding.
/// At most kMaxNewtonIterations iterations; leaves the last iterate in (cop, current).
NewtonOutcome ascendDual(const RequiredMoments& m, double w, double E,
                         const NewtonTolerances& tolerances, lip::AnchoredExponentialCop& cop,
                         DualEvaluation& current) noexcept {
  const auto reached = [&](const DualEvaluation& ev) {
    return std::abs(m.first - ev.moment1) / E <= tolerances.first &&
           std::abs(m.second - ev.moment2) <= tolerances.second;
  };
  NewtonOutcome outcome;
  double error = residualError(m, current, E);
  int stalls = 0;
  for (; outcome.iterations < kMaxNewtonIterations; ++outcome.iterations) {
    if (reached(current)) break;
    const double r1 = m.first - current.moment1;
    const double r2 = m.second - current.moment2;
    // Newton step on the concave dual: (J + mu I) step = r, lightly damped where J is singular.
    const double mu = 1e-13 * (current.j11 + current.j22) + 1e-300;
    const double h11 = current.j11 + mu;
    const double h22 = current.j22 + mu;
    const double det = h11 * h22 - current.j12 * current.j12;
    double step1, step2;
    if (det > 0.0 && std::isfinite(det)) {
      step1 = (h22 * r1 - current.j12 * r2) / det;
      step2 = (h11 * r2 - current.j12 * r1) / det;
    } else {  // no free piece: ascend along the gradient
      step1 = r1;
      step2 = r2;
    }
    const double slope = r1 * step1 + r2 * step2;
    double alpha = 1.0;
    bool accepted = false;
    DualEvaluation trial;
    lip::AnchoredExponentialCop trial_cop = cop;
    for (int back = 0; back < kMaxBacktracks; ++back, alpha *= 0.5) {
      trial_cop.start_coefficient = cop.start_coefficient + alpha * step1;
      trial_cop.end_coefficient = cop.end_coefficient + alpha * step2;
      evaluateDual(trial_cop, w, m, trial);
      const bool ascends = trial.dual >= current.dual + kArmijo * alpha * slope;
      const bool closer_at_floor = residualError(m, trial, E) <= 0.5 * error &&
                                   trial.dual >= current.dual - dualRounding(trial, current);
      if (ascends || closer_at_floor) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;  // rounding floor reached
    cop = trial_cop;
    current = trial;
    const double previous_error = error;
    error = residualError(m, current, E);
    stalls = error > 0.9 * previous_error ? stalls + 1 : 0;
    if (stalls >= kMaxStalls && error < kStallRegion) break;
  }
  if (reached(current)) outcome.status = EnergyStatus::converged;
  return outcome;
}

}  // namespace

EnergyStatus minimumEnergyControl(const AxisProblem& problem, double duration, const AxisPlan* warm,
                                  AxisPlan& plan) noexcept {
  const double w = problem.omega;
  const double T = duration;
  const double E = std::exp(-w * T);
  const FeasibilityPolynomials poly = feasibilityPolynomials(problem);
  const double a = poly.a0 + poly.a1 * E;
  const double b = poly.b0 + poly.b1 * E;
  const double early = b * (1.0 - a) - E * a;
  const double late = a * (1.0 - b) - E * b;
  const double margin = poly.margin(E);

  // Read the warm start before `plan` (which may alias it) is written.
  double warm_start = 0.0, warm_end = 0.0;
  const bool has_warm = warm != nullptr && warm->duration > 0.0 && !warm->bang_bang &&
                        std::isfinite(warm->anchored.start_coefficient) &&
                        std::isfinite(warm->anchored.end_coefficient);
  if (has_warm) {
    // The previous plan ended at the same instant if the duration shrank by the elapsed time:
    // keep its end coefficient, and move the start one to the new origin, e^{-omega shift}.
    warm_start = warm->anchored.start_coefficient * std::exp(-w * (warm->duration - T));
    warm_end = warm->anchored.end_coefficient;
  }

  plan.omega = w;
  plan.duration = T;
  plan.start = problem.start;
  plan.goal = problem.goal;
  plan.bang_bang = false;
  plan.iterations = 0;
  if (margin < -kMarginSlack) {
    plan.piece_count = 0;
    return EnergyStatus::infeasible;
  }
  if (std::min(early, late) <= kBangBangMargin || margin <= kBangBangMargin) {
    bangBangPlan(problem, poly, E, early <= late, plan);
    finalisePlan(problem, plan);
    return EnergyStatus::bang_bang;
  }

  const RequiredMoments m = requiredMoments(problem, T);
  const lip::AnchoredExponentialCop zero_cop{0.0, 0.0, problem.u_min, problem.u_max, T};
  const NewtonTolerances tolerances = newtonTolerances(problem, m, E);

  // Start from the previous tick's multipliers when they are given (on a walk they usually
  // solve the new problem already: the tail of an optimal plan is optimal), and otherwise, or
  // when the unconstrained solution is better for the dual, from that one. A warm start from a
  // plan of a very different duration can lie where the dual is flat and Newton wanders: when
  // it does not converge from there, it starts again from the unconstrained solution.
  lip::AnchoredExponentialCop cop = zero_cop;
  DualEvaluation current;
  bool from_warm = false;
  if (has_warm) {
    cop.start_coefficient = warm_start;
    cop.end_coefficient = warm_end;
    evaluateDual(cop, w, m, current);
    from_warm = true;
  }
  if (!(has_warm && residualError(m, current, E) <= kTerminalTolerance)) {
    lip::AnchoredExponentialCop gram_cop = unconstrainedStart(zero_cop, w, m);
    DualEvaluation gram_eval;
    evaluateDual(gram_cop, w, m, gram_eval);
    if (!has_warm || gram_eval.dual > current.dual) {
      cop = gram_cop;
      current = gram_eval;
      from_warm = false;
    }
  }
  NewtonOutcome outcome = ascendDual(m, w, E, tolerances, cop, current);
  if (outcome.status != EnergyStatus::converged && from_warm) {
    const int warm_iterations = outcome.iterations;
    cop = unconstrainedStart(zero_cop, w, m);
    evaluateDual(cop, w, m, current);
    outcome = ascendDual(m, w, E, tolerances, cop, current);
    outcome.iterations += warm_iterations;
  }
  plan.iterations = outcome.iterations;
  plan.anchored = cop;
  copyPieces(current.pieces, plan);
  plan.cost = current.cost;
  finalisePlan(problem, plan);
  return outcome.status;
}

AxisSample evaluatePlan(const AxisPlan& plan, double t) noexcept {
  AxisSample sample;
  if (plan.piece_count <= 0) {
    sample.com = plan.start.position;
    sample.velocity = plan.start.velocity;
    return sample;
  }
  const double w = plan.omega;
  t = std::clamp(t, 0.0, plan.duration);
  int k = 0;
  while (k + 1 < plan.piece_count && t > plan.piece[k].t_end) ++k;
  const PlanPiece& piece = plan.piece[k];
  const double zeta = lip::propagateConvergentForward(plan.anchored, piece.regime, w, piece.t_begin,
                                                      piece.zeta_begin, t);
  const double xi =
      lip::propagateDivergentBackward(plan.anchored, piece.regime, w, t, piece.t_end, piece.xi_end);
  const lip::AxisState state = lip::stateFromComponents(xi, zeta, w);
  sample.com = state.position;
  sample.velocity = state.velocity;
  sample.dcm = xi;
  switch (piece.regime) {
    case lip::CopRegime::at_min:
      sample.cop = plan.anchored.u_min;
      break;
    case lip::CopRegime::at_max:
      sample.cop = plan.anchored.u_max;
      break;
    case lip::CopRegime::free:
      sample.cop = std::clamp(lip::unsaturatedCop(plan.anchored, w, t), plan.anchored.u_min,
                              plan.anchored.u_max);
      break;
  }
  return sample;
}

}  // namespace exorehab::planning
