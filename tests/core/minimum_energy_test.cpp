// The minimum-energy control of one axis against a discretised QP (upper bound of the optimum)
// and the continuous dual at its multipliers (lower bound), an analytic unconstrained case,
// independent integration of the sampled control, and its boundary behaviour.
#include "exorehab/planning/minimum_energy.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "exorehab/lip/pendulum.hpp"
#include "exorehab/planning/feasible_times.hpp"
#include "reference.hpp"

namespace {

using exorehab::planning::AxisPlan;
using exorehab::planning::AxisProblem;
using exorehab::planning::EnergyStatus;
namespace planning = exorehab::planning;
namespace ref = exorehab::reference;
using ref::describe;
using ref::num;

const char* name(EnergyStatus s) {
  switch (s) {
    case EnergyStatus::converged:
      return "converged";
    case EnergyStatus::bang_bang:
      return "bang_bang";
    case EnergyStatus::not_converged:
      return "not_converged";
    case EnergyStatus::infeasible:
      return "infeasible";
  }
  return "?";
}

// A problem and a duration the reference certifies with some depth (normalised residual).
struct Case {
  AxisProblem problem;
  double duration = 0.0;
};

Case feasibleCase(ref::Rng& rng, double depth) {
  for (;;) {
    const double w = rng.uniform(2.5, 4.5);
    const ref::Sole sole = ref::randomSole(rng);
    const double T = rng.uniform(0.05, 3.0);
    const AxisProblem p = ref::randomAxisProblem(rng, w, sole, T);
    if (ref::reachability(p, T).inner > depth) return {p, T};
  }
}

std::string where(const AxisProblem& p, double T) {
  return describe(p) + " T=" + num(T);
}

auto sampler(const AxisPlan& plan) {
  return [&plan](double t) { return planning::evaluatePlan(plan, t); };
}

// Random feasible durations: converged, reaches x_f, inside the sole, consistent cost; on a
// subset, independent integration and finite differences.
TEST(MinimumEnergy, PlansAreFeasibleAndConsistent) {
  ref::Rng rng(41);
  for (int i = 0; i < 2'000; ++i) {
    const Case c = feasibleCase(rng, 1e-6);
    AxisPlan plan;
    const EnergyStatus status =
        planning::minimumEnergyControl(c.problem, c.duration, nullptr, plan);
    ASSERT_EQ(status, EnergyStatus::converged)
        << name(status) << " " << where(c.problem, c.duration);
    ASSERT_EQ(plan.duration, c.duration) << where(c.problem, c.duration);
    ASSERT_LE(plan.terminal_error, ref::kPlanEndTolerance) << where(c.problem, c.duration);
    ref::PlanCheckOptions options;
    options.independent_propagation = i % 10 == 0;
    options.finite_differences = i % 10 == 0;
    ASSERT_EQ(ref::checkAxisPlan(c.problem, c.duration, sampler(plan), plan.cost, options), "")
        << where(c.problem, c.duration);
    if (!plan.bang_bang) {
      for (int k = 0; k <= 20; ++k) {
        const double t = c.duration * k / 20;
        ASSERT_NEAR(planning::evaluatePlan(plan, t).cop,
                    exorehab::lip::evaluateCop(plan.cop, c.problem.omega, t), 1e-12)
            << "u*(t) is not the stored saturated exponential, t=" << num(t) << " "
            << where(c.problem, c.duration);
      }
    }
    // Samples outside [0, T] are clamped.
    ASSERT_EQ(planning::evaluatePlan(plan, -1.0).com, planning::evaluatePlan(plan, 0.0).com);
    ASSERT_EQ(planning::evaluatePlan(plan, c.duration + 1.0).com,
              planning::evaluatePlan(plan, c.duration).com);
  }
}

// The cost lies between the continuous dual at the QP's multipliers (a lower bound of the
// optimum) and the QP's optimum over piecewise-constant controls (an upper bound), and the
// control follows the QP's cell values.
TEST(MinimumEnergy, CostMatchesDiscretisedQp) {
  ref::Rng rng(42);
  int compared = 0;
  double worst_gap = 0.0;
  for (int i = 0; i < 300; ++i) {
    const Case c = feasibleCase(rng, 1e-3);
    AxisPlan plan;
    const EnergyStatus status =
        planning::minimumEnergyControl(c.problem, c.duration, nullptr, plan);
    ASSERT_EQ(status, EnergyStatus::converged)
        << name(status) << " " << where(c.problem, c.duration);
    const int cells = 4000;
    const ref::EnergyReference qp = ref::minimumEnergyQp(c.problem, c.duration, cells);
    if (!qp.converged) continue;
    ++compared;
    worst_gap = std::max(worst_gap, qp.cost - qp.lower_bound);
    ASSERT_LE(qp.lower_bound, qp.cost + 1e-12)
        << "reference bounds crossed " << where(c.problem, c.duration);
    EXPECT_EQ(ref::costBracketError(plan.cost, qp, ref::kPlanEndTolerance), "")
        << where(c.problem, c.duration);
    // Cell values against the plan at cell centres, away from kinks: O((w h)^2) apart, relative
    // to the size of the two exponential terms (which may cancel), M = max |l1 g1| + |l2 g2|.
    const double h = c.duration / cells;
    const double w = c.problem.omega;
    const double big = 0.5 * w * (std::abs(qp.lambda1) + std::abs(qp.lambda2));
    const std::vector<double> breaks =
        ref::controlBreaks([&](double t) { return planning::evaluatePlan(plan, t).cop; },
                           c.duration, c.problem.u_min, c.problem.u_max, 2000);
    double worst = 0.0;
    for (int k = 0; k < cells; ++k) {
      const double mid = h * (k + 0.5);
      bool kink = false;
      for (double b : breaks) kink |= std::abs(b - mid) < 2 * h;
      if (kink) continue;
      worst = std::max(worst, std::abs(planning::evaluatePlan(plan, mid).cop -
                                       qp.control[static_cast<std::size_t>(k)]));
    }
    EXPECT_LE(worst, (w * h) * (w * h) * big + 1e-9)
        << "u* differs from the QP's cells by " << num(worst) << " "
        << where(c.problem, c.duration);
  }
  EXPECT_GT(compared, 250);
  RecordProperty("worst_reference_bracket", std::to_string(worst_gap));
}

// A sole so wide that u never saturates: u = l1 e^{-wt} + l2 e^{wt} with (l1, l2) from the two
// moment equations, solved here by hand:
//   m1 = l1 (1 - E^2)/2 + l2 w T,   m2 = l1 w T E + l2 (e^{wT} - E)/2,
//   cost = l1^2 (1 - E^2)/(2w) + 2 l1 l2 T + l2^2 (e^{2wT} - 1)/(2w).
TEST(MinimumEnergy, UnconstrainedCaseMatchesAnalyticSolution) {
  ref::Rng rng(43);
  int solved = 0;
  for (int i = 0; i < 2'000; ++i) {
    const double w = rng.uniform(2.5, 4.5), T = rng.uniform(0.05, 3.0);
    const AxisProblem p{w,
                        {rng.uniform(-0.2, 0.2), rng.uniform(-0.5, 0.5)},
                        {rng.uniform(-0.2, 0.2), rng.uniform(-0.5, 0.5)},
                        -50.0,
                        50.0};
    const ref::Moments m = ref::boundaryMoments(p, T);
    const double E = std::exp(-w * T);
    const double a11 = 0.5 * (1 - E * E), a12 = w * T, a21 = w * T * E,
                 a22 = 0.5 * (std::exp(w * T) - E);
    const double det = a11 * a22 - a12 * a21;
    const double l1 = (a22 * m.first - a12 * m.second) / det;
    const double l2 = (a11 * m.second - a21 * m.first) / det;
    // Skip the rare draws where the free solution leaves the +-50 m "sole".
    if (std::abs(l1) + std::abs(l2) * std::exp(w * T) > 40.0) continue;
    const double cost = l1 * l1 * (1 - E * E) / (2 * w) + 2 * l1 * l2 * T +
                        l2 * l2 * std::expm1(2 * w * T) / (2 * w);
    AxisPlan plan;
    const EnergyStatus status = planning::minimumEnergyControl(p, T, nullptr, plan);
    ++solved;
    ASSERT_EQ(status, EnergyStatus::converged) << name(status) << " " << where(p, T);
    ASSERT_NEAR(plan.cost, cost, 1e-10 * (1e-3 + cost)) << where(p, T);
    for (int k = 0; k <= 10; ++k) {
      const double t = T * k / 10;
      const double want = l1 * std::exp(-w * t) + l2 * std::exp(w * t);
      ASSERT_NEAR(planning::evaluatePlan(plan, t).cop, want, 1e-9)
          << "t=" << num(t) << " " << where(p, T);
    }
  }
  EXPECT_GT(solved, 1500);
}

// Warm-started from a neighbouring plan, the solve lands on the cold answer.
TEST(MinimumEnergy, WarmStartGivesTheColdAnswer) {
  ref::Rng rng(44);
  for (int i = 0; i < 2'000; ++i) {
    const Case c = feasibleCase(rng, 1e-3);
    AxisPlan first;
    ASSERT_EQ(planning::minimumEnergyControl(c.problem, c.duration, nullptr, first),
              EnergyStatus::converged)
        << where(c.problem, c.duration);
    const double T2 = c.duration * (1.0 + rng.uniform(-1e-3, 1e-3));
    if (!(ref::reachability(c.problem, T2).inner > 1e-6)) continue;
    AxisPlan warm, cold;
    const EnergyStatus sw = planning::minimumEnergyControl(c.problem, T2, &first, warm);
    const EnergyStatus sc = planning::minimumEnergyControl(c.problem, T2, nullptr, cold);
    ASSERT_EQ(sw, EnergyStatus::converged) << name(sw) << " warm " << where(c.problem, T2);
    ASSERT_EQ(sc, EnergyStatus::converged) << name(sc) << " cold " << where(c.problem, T2);
    // Both meet the moments to kTerminalTolerance (1e-10 m), not exactly: costs agree to that.
    ASSERT_NEAR(warm.cost, cold.cost, 1e-11 + 1e-9 * cold.cost) << where(c.problem, T2);
    for (int k = 0; k <= 20; ++k) {
      const double t = T2 * k / 20;
      ASSERT_NEAR(planning::evaluatePlan(warm, t).cop, planning::evaluatePlan(cold, t).cop, 1e-8)
          << "t=" << num(t) << " " << where(c.problem, T2);
    }
    // A warm start from an unrelated plan is harmless too.
    const Case other = feasibleCase(rng, 1e-3);
    AxisPlan other_plan, from_other;
    ASSERT_EQ(planning::minimumEnergyControl(other.problem, other.duration, nullptr, other_plan),
              EnergyStatus::converged)
        << where(other.problem, other.duration);
    ASSERT_EQ(planning::minimumEnergyControl(c.problem, T2, &other_plan, from_other),
              EnergyStatus::converged)
        << "warm from " << where(other.problem, other.duration) << " for " << where(c.problem, T2);
    ASSERT_NEAR(from_other.cost, cold.cost, 1e-11 + 1e-9 * cold.cost) << where(c.problem, T2);
  }
}

// The controller's target time can jump by seconds between two ticks (a patient who stops
// pushing): a warm start from the same problem at a far duration converges to the cold answer.
// (Found by fuzz_planner: from the plan at 3.49 s, Newton at 2.65 s took steps that halved the
// terminal error while the dual fell, and ended 1.6 km from x_f with a negative cost.)
TEST(MinimumEnergy, WarmStartFromAFarDurationGivesTheColdAnswer) {
  ref::Rng rng(45);
  int compared = 0;
  for (int i = 0; i < 200'000; ++i) {
    // The fuzz target's realistic ranges: wide states, soles off the origin.
    const double w = rng.uniform(2.5, 4.5);
    const double u_min = rng.uniform(-0.3, 0.1);
    const AxisProblem p{w,
                        {rng.uniform(-0.4, 0.5), rng.uniform(-1.5, 1.5)},
                        {rng.uniform(-0.4, 0.5), rng.uniform(-1.5, 1.5)},
                        u_min,
                        u_min + rng.uniform(0.02, 0.45)};
    planning::TimeIntervals tt;
    planning::feasibleTimeSet(p, 6.0, tt);
    if (tt.empty()) continue;
    const double target = rng.uniform(2.0, 3.5);
    const double T1 = tt.nearest(target);
    const double T2 = tt.nearest(target - rng.uniform(0.5, 1.5));
    AxisPlan first, warm, cold;
    if (planning::minimumEnergyControl(p, T1, nullptr, first) != EnergyStatus::converged) continue;
    const EnergyStatus sc = planning::minimumEnergyControl(p, T2, nullptr, cold);
    if (sc != EnergyStatus::converged) continue;  // T2 on the boundary: bang-bang, no warm start
    const EnergyStatus sw = planning::minimumEnergyControl(p, T2, &first, warm);
    ASSERT_EQ(sw, EnergyStatus::converged)
        << name(sw) << " warm from T=" << num(T1) << " " << where(p, T2);
    ASSERT_LE(warm.terminal_error, 1e-6) << where(p, T2);
    ASSERT_NEAR(warm.cost, cold.cost, 1e-11 + 1e-9 * cold.cost) << where(p, T2);
    ++compared;
  }
  EXPECT_GT(compared, 5'000);
}

// Durations the reference excludes are reported infeasible; durations it certifies are not.
TEST(MinimumEnergy, InfeasibleDurationsAreRecognised) {
  ref::Rng rng(45);
  int infeasible = 0;
  for (int i = 0; i < 3'000; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    const double T = rng.uniform(0.05, 3.0);
    const ref::Residual r = ref::reachability(p, T);
    AxisPlan plan;
    const EnergyStatus status = planning::minimumEnergyControl(p, T, nullptr, plan);
    if (r.outer < -1e-9) {
      ++infeasible;
      ASSERT_EQ(status, EnergyStatus::infeasible)
          << name(status) << " " << where(p, T) << " outer residual " << num(r.outer);
    } else if (r.inner > 1e-6) {
      ASSERT_EQ(status, EnergyStatus::converged) << name(status) << " " << where(p, T);
    }
  }
  EXPECT_GT(infeasible, 500);
}

// At the ends of TT the only admissible control is one-switch bang-bang; the plan must still
// reach x_f within the tolerance.
TEST(MinimumEnergy, BoundaryOfFeasibleTimesGivesBangBang) {
  ref::Rng rng(46);
  int boundaries = 0;
  for (int i = 0; i < 3'000 && boundaries < 300; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    planning::TimeIntervals tt;
    ASSERT_TRUE(planning::feasibleTimeSet(p, 5.0, tt));
    for (int k = 0; k < tt.count; ++k) {
      for (double T : {tt.interval[static_cast<std::size_t>(k)].lower,
                       tt.interval[static_cast<std::size_t>(k)].upper}) {
        if (T <= 1e-6 || T >= 5.0) continue;
        ++boundaries;
        AxisPlan plan;
        const EnergyStatus status = planning::minimumEnergyControl(p, T, nullptr, plan);
        ASSERT_TRUE(status == EnergyStatus::bang_bang || status == EnergyStatus::converged)
            << name(status) << " " << where(p, T);
        ASSERT_LE(plan.terminal_error, ref::kPlanEndTolerance) << where(p, T);
        ref::PlanCheckOptions options;
        options.independent_propagation = boundaries % 5 == 0;
        ASSERT_EQ(ref::checkAxisPlan(p, T, sampler(plan), plan.cost, options), "")
            << name(status) << " " << where(p, T);
        if (status == EnergyStatus::bang_bang) {
          ASSERT_TRUE(plan.bang_bang);
          // Two levels, one switch.
          for (int j = 0; j <= 40; ++j) {
            const double t = T * j / 40;
            const double u = planning::evaluatePlan(plan, t).cop;
            ASSERT_TRUE(u == p.u_min || u == p.u_max)
                << "bang-bang plan has u*(" << num(t) << ") = " << num(u) << " " << where(p, T);
          }
        }
      }
    }
  }
  EXPECT_GT(boundaries, 100);
}

// Just inside the ends of TT, where Newton's problem degenerates towards bang-bang: still a
// plan that reaches x_f, and the optimum where the QP can resolve it.
TEST(MinimumEnergy, JustInsideTheBoundaryOfFeasibleTimes) {
  ref::Rng rng(47);
  int tried = 0, compared = 0;
  for (int i = 0; i < 3'000 && tried < 1'500; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    planning::TimeIntervals tt;
    ASSERT_TRUE(planning::feasibleTimeSet(p, 5.0, tt));
    for (int k = 0; k < tt.count; ++k) {
      const auto& span = tt.interval[static_cast<std::size_t>(k)];
      if (span.upper - span.lower < 0.05) continue;
      for (double inward : {2e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2}) {
        for (double T : {span.lower + inward, span.upper - inward}) {
          if (T >= 5.0 - 1e-2 || T < 1e-3) continue;
          ++tried;
          AxisPlan plan;
          const EnergyStatus status = planning::minimumEnergyControl(p, T, nullptr, plan);
          ASSERT_TRUE(status == EnergyStatus::converged || status == EnergyStatus::bang_bang)
              << name(status) << " " << where(p, T) << " (" << num(inward) << " s inside TT)";
          ASSERT_LE(plan.terminal_error, ref::kPlanEndTolerance) << where(p, T);
          ref::PlanCheckOptions options;
          options.independent_propagation = tried % 10 == 0;
          ASSERT_EQ(ref::checkAxisPlan(p, T, sampler(plan), plan.cost, options), "")
              << name(status) << " " << where(p, T) << " (" << num(inward) << " s inside TT)";
          if (tried % 5 == 0 && ref::reachability(p, T).inner > 1e-4) {
            const ref::EnergyReference qp = ref::minimumEnergyQp(p, T, 4000);
            if (!qp.converged) continue;
            ++compared;
            EXPECT_EQ(ref::costBracketError(plan.cost, qp, ref::kPlanEndTolerance), "")
                << where(p, T) << " (" << num(inward) << " s inside TT)";
          }
        }
      }
    }
  }
  EXPECT_GT(tried, 1'000);
  EXPECT_GT(compared, 50);
}

// x0 = x_f at rest above the sole: u = c is admissible at every T; the optimum does no worse.
TEST(MinimumEnergy, StandingStill) {
  const AxisProblem p{3.4, {0.05, 0.0}, {0.05, 0.0}, -0.06, 0.29};
  for (double T : {1e-4, 0.01, 0.5, 2.0, 4.5}) {
    AxisPlan plan;
    const EnergyStatus status = planning::minimumEnergyControl(p, T, nullptr, plan);
    ASSERT_EQ(status, EnergyStatus::converged) << name(status) << " T=" << T;
    EXPECT_LE(plan.cost, 0.05 * 0.05 * T * (1 + 1e-9) + 1e-12)
        << "T=" << T << " cost " << num(plan.cost) << " vs " << num(0.05 * 0.05 * T);
    EXPECT_EQ(ref::checkAxisPlan(p, T, sampler(plan), plan.cost, {true, T > 1e-3}), "")
        << "T=" << T;
    if (T >= 0.01) {
      const ref::EnergyReference qp = ref::minimumEnergyQp(p, T, 4000);
      ASSERT_TRUE(qp.converged);
      EXPECT_EQ(ref::costBracketError(plan.cost, qp, ref::kPlanEndTolerance), "") << "T=" << T;
    }
  }
}

}  // namespace
