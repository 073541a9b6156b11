// Feasibility at a fixed duration and the feasible-time set TT of one axis, against the exact
// time-discretised LP of reference.hpp (zonotope of piecewise-constant controls, with an outer
// bound from supporting lines), on random problems of realistic scale and hand-built cases.
#include "exorehab/planning/feasible_times.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "exorehab/planning/axis_problem.hpp"
#include "exorehab/planning/feasibility_polynomials.hpp"
#include "reference.hpp"

namespace {

using exorehab::lip::AxisState;
using exorehab::planning::AxisProblem;
using exorehab::planning::TimeIntervals;
namespace planning = exorehab::planning;
namespace ref = exorehab::reference;
using ref::describe;
using ref::num;

constexpr double kHorizon = 5.0;

// ---------------------------------------------------------------------------------------------
// The reference itself, first: its moments against RK4, its fast zonotope test against the
// plain one, and its two bounds against controls whose moments lie on the true boundary.

TEST(Reference, BoundaryMomentsMatchRk4PropagationOfAControl) {
  ref::Rng rng(31);
  for (int i = 0; i < 200; ++i) {
    const double w = rng.uniform(2.5, 4.5);
    const double T = rng.uniform(0.05, 3.0);
    const double c0 = rng.uniform(-0.1, 0.1), c1 = rng.uniform(-0.1, 0.1);
    const double f = rng.uniform(0.5, 8.0);
    auto u = [&](double t) { return c0 + c1 * std::sin(f * t); };
    const AxisState start{rng.uniform(-0.2, 0.2), rng.uniform(-0.5, 0.5)};
    const AxisState goal = ref::rk4(start, u, w, 0.0, T, 20'000);
    const AxisProblem p{w, start, goal, -1.0, 1.0};
    const ref::Moments m = ref::boundaryMoments(p, T);
    const double first =
        ref::simpson([&](double t) { return w * std::exp(-w * t) * u(t); }, 0.0, T, 4000);
    const double second =
        ref::simpson([&](double t) { return w * std::exp(-w * (T - t)) * u(t); }, 0.0, T, 4000);
    // The first moment carries e^{-wT} times the RK4 error of xi_f, which grows like e^{wT}.
    EXPECT_NEAR(m.first, first, 1e-10) << describe(p) << " T=" << num(T);
    EXPECT_NEAR(m.second, second, 1e-10) << describe(p) << " T=" << num(T);
  }
}

TEST(Reference, FastZonotopeTestMatchesPlainZonotope) {
  ref::Rng rng(32);
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    const double T = rng.uniform(0.05, 3.0);
    const double plain = ref::zonotopeResidualBruteForce(p, T, 1000);
    const ref::Residual fast = ref::reachability(p, T, 1000);
    if (std::abs(plain) < 1e-10) continue;
    ++compared;
    EXPECT_EQ(plain > 0.0, fast.inner > 0.0)
        << describe(p) << " T=" << num(T) << " plain=" << num(plain) << " fast=" << num(fast.inner);
  }
  EXPECT_GT(compared, 250);
}

// The plain zonotope is the convex hull of the moments of all 2^N cell-wise bang-bang controls.
TEST(Reference, ZonotopeIsTheHullOfAllBoxVertices) {
  const int cells = 10;
  const double w = 3.4, T = 1.1;
  const double h = T / cells;
  for (int mask = 0; mask < (1 << cells); ++mask) {
    double x = 0.0, y = 0.0;
    for (int i = 0; i < cells; ++i) {
      if (!(mask >> i & 1)) continue;
      x += std::exp(-w * h * i) - std::exp(-w * h * (i + 1));
      y += std::exp(-w * (T - h * (i + 1))) - std::exp(-w * (T - h * i));
    }
    // Encode (x, y) as the problem whose normalised moments they are: u in [0, 1], start at
    // xi0 = x, zeta0 = 0, goal xi_f = 0, zeta_f = y.
    const AxisProblem p{w, exorehab::lip::stateFromComponents(x, 0.0, w),
                        exorehab::lip::stateFromComponents(0.0, y, w), 0.0, 1.0};
    EXPECT_GE(ref::zonotopeResidualBruteForce(p, T, cells), -1e-13) << "mask " << mask;
  }
}

// Moments of a one-switch bang-bang control with an arbitrary switch lie on the true boundary:
// the inner residual does not certify them, the outer does not exclude them, and a point
// slightly inside (mixed with the centre of the set) is certified.
TEST(Reference, InnerAndOuterBoundsBracketTheTrueBoundary) {
  ref::Rng rng(33);
  for (int i = 0; i < 2000; ++i) {
    const double w = rng.uniform(2.5, 4.5), T = rng.uniform(0.05, 5.0);
    const double tau = rng.uniform(0.0, T);
    const bool early = rng.chance(0.5);
    // s = 1 on [0, tau] (early) or on [tau, T] (late); moments by direct integration.
    const double a0 = early ? 0.0 : tau, a1 = early ? tau : T;
    const double x = std::exp(-w * a0) - std::exp(-w * a1);
    const double y = std::exp(-w * (T - a1)) - std::exp(-w * (T - a0));
    const double span = -std::expm1(-w * T);
    const ref::ZonotopeReach z(w, T, ref::kFineCells);
    const ref::Residual on = z.residual(x, y);
    EXPECT_LE(on.inner, 1e-12) << "w=" << num(w) << " T=" << num(T) << " tau=" << num(tau);
    EXPECT_GE(on.outer, -1e-12) << "w=" << num(w) << " T=" << num(T) << " tau=" << num(tau);
    const double mix = 1e-6;
    const ref::Residual in =
        z.residual((1 - mix) * x + mix * 0.5 * span, (1 - mix) * y + mix * 0.5 * span);
    const double depth = std::min(std::min(x, span - x), std::min(y, span - y));
    if (depth > 1e-3 && span > 1e-2) {
      EXPECT_GT(in.inner, 0.0) << "w=" << num(w) << " T=" << num(T) << " tau=" << num(tau);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The solver's moments and margin.

TEST(RequiredMoments, MatchTheBoundaryConditions) {
  ref::Rng rng(34);
  for (int i = 0; i < 10'000; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    const double T = rng.uniform(0.0, kHorizon);
    const planning::RequiredMoments got = planning::requiredMoments(p, T);
    const ref::Moments want = ref::boundaryMoments(p, T);
    ASSERT_NEAR(got.first, want.first, 1e-14 * (1.0 + std::abs(want.first)))
        << describe(p) << " T=" << num(T);
    ASSERT_NEAR(got.second, want.second, 1e-14 * (1.0 + std::abs(want.second)))
        << describe(p) << " T=" << num(T);
  }
}

// The closed-form reachability test agrees with the exact time-discretised LP.
TEST(FeasibleTimes, MarginAgreesWithDiscretisedReference) {
  ref::Rng rng(7);
  int decided = 0, undecided = 0, reachable = 0;
  for (int i = 0; i < 10'000; ++i) {
    const double w = rng.uniform(2.5, 4.5);
    const ref::Sole sole = ref::randomSole(rng);
    const double built = rng.uniform(0.05, 3.0);
    const AxisProblem p = ref::randomAxisProblem(rng, w, sole, built);
    // The constructed duration is often exactly on the boundary of TT (bang-bang or constant
    // constructions): the reference may rightly not decide there; random durations it must.
    const double durations[] = {built, rng.uniform(0.05, 3.0), rng.uniform(0.0, kHorizon)};
    for (const double T : durations) {
      const double margin = planning::reachabilityMargin(p, T);
      const bool got = planning::isReachable(p, T);
      ASSERT_TRUE(std::isfinite(margin)) << describe(p) << " T=" << num(T);
      ASSERT_EQ(got, margin >= 0.0) << describe(p) << " T=" << num(T) << " margin=" << num(margin);
      const ref::Residual r = ref::reachability(p, T);
      const ref::Verdict v = ref::verdict(r);
      if (v == ref::Verdict::undecided) {
        undecided += T != built;
        continue;
      }
      ++decided;
      reachable += v == ref::Verdict::reachable;
      ASSERT_EQ(got, v == ref::Verdict::reachable)
          << describe(p) << " T=" << num(T) << " margin=" << num(margin)
          << " reference inner=" << num(r.inner) << " outer=" << num(r.outer);
    }
  }
  EXPECT_LT(undecided, decided / 1000) << "the reference decides almost everywhere";
  EXPECT_GT(reachable, decided / 10) << "the sample has reachable cases";
}

// The margin is continuous in T (usable for bisection): no jump between close durations.
TEST(FeasibleTimes, MarginIsContinuousInDuration) {
  ref::Rng rng(35);
  for (int i = 0; i < 10'000; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    const double T = rng.uniform(1e-3, kHorizon);
    const double a = planning::reachabilityMargin(p, T);
    const double b = planning::reachabilityMargin(p, T + 1e-9);
    ASSERT_LE(std::abs(a - b), 1e-6 * (1.0 + std::abs(a)))
        << describe(p) << " T=" << num(T) << " margins " << num(a) << " " << num(b);
  }
}

// ---------------------------------------------------------------------------------------------
// The feasible-time set.

std::string checkSet(const AxisProblem& p, double horizon, int grid) {
  TimeIntervals got;
  if (!planning::feasibleTimeSet(p, horizon, got)) return "feasibleTimeSet returned false";
  if (got.count > 2) return "more than two intervals: " + ref::describe(ref::spansOf(got));
  const ref::AxisReach residual{p};
  const ref::FeasibleTimesReference scan = ref::scanFeasibleTimes(residual, horizon, grid);
  return ref::compareFeasibleTimes(got, residual, horizon, scan, planning::kMinimumDuration);
}

// Failures are counted, the first five printed: one bad case must not hide the others.
struct Failures {
  int count = 0;
  void add(const std::string& error, const AxisProblem& p, double horizon) {
    if (!error.empty() && ++count <= 5) {
      ADD_FAILURE() << error << "\n  " << describe(p) << " horizon=" << num(horizon);
    }
  }
  void expectNone() const { EXPECT_EQ(count, 0) << "problems failing (first 5 printed)"; }
};

TEST(FeasibleTimes, SetMatchesScannedReference) {
  ref::Rng rng(36);
  int nonempty = 0, two = 0;
  Failures failures;
  for (int i = 0; i < 10'000; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    failures.add(checkSet(p, kHorizon, 150), p, kHorizon);
    TimeIntervals got;
    planning::feasibleTimeSet(p, kHorizon, got);
    nonempty += got.count > 0;
    two += got.count == 2;
  }
  failures.expectNone();
  EXPECT_GT(nonempty, 1000);
  EXPECT_GT(two, 5);
}

// A shorter horizon cuts the same set.
TEST(FeasibleTimes, HorizonTruncatesTheSet) {
  ref::Rng rng(37);
  Failures failures;
  for (int i = 0; i < 2'000; ++i) {
    const AxisProblem p = ref::randomAxisProblem(rng);
    const double horizon = rng.uniform(0.2, kHorizon);
    failures.add(checkSet(p, horizon, 100), p, horizon);
  }
  failures.expectNone();
}

// x0 = x_f at rest above the sole: stay put with u = c, for any duration: TT is the whole
// horizon from kMinimumDuration on.
TEST(FeasibleTimes, StandingStillIsFeasibleForEveryDuration) {
  const AxisProblem p{3.4, {0.05, 0.0}, {0.05, 0.0}, -0.06, 0.29};
  TimeIntervals got;
  ASSERT_TRUE(planning::feasibleTimeSet(p, kHorizon, got));
  ASSERT_EQ(got.count, 1) << ref::describe(ref::spansOf(got));
  EXPECT_LE(got.interval[0].lower, planning::kMinimumDuration);
  EXPECT_EQ(got.interval[0].upper, kHorizon);
  for (double T : {1e-6, 1e-3, 0.05, 1.0, 5.0}) EXPECT_TRUE(planning::isReachable(p, T)) << T;
  EXPECT_EQ(checkSet(p, kHorizon, 200), "");
}

// x0 = x_f while moving: the state must come back, which takes time.
TEST(FeasibleTimes, SameStateWithVelocityNeedsTime) {
  const AxisProblem p{3.4, {0.05, 0.3}, {0.05, 0.3}, -0.06, 0.29};
  EXPECT_FALSE(planning::isReachable(p, 1e-3));
  EXPECT_EQ(checkSet(p, kHorizon, 200), "");
}

// The DCM beyond the front of the sole: xi' = w (xi - u) > 0 whatever u, it never returns.
TEST(FeasibleTimes, DcmOutsideThePolygonGivesAnEmptySet) {
  const AxisProblem p{3.4, {0.1, 1.0}, {0.05, 0.2}, -0.06, 0.29};  // xi0 = 0.394 > 0.29
  TimeIntervals got;
  ASSERT_TRUE(planning::feasibleTimeSet(p, kHorizon, got));
  EXPECT_TRUE(got.empty()) << ref::describe(ref::spansOf(got));
  EXPECT_EQ(checkSet(p, kHorizon, 300), "");
  // At rest outside the sole: same.
  const AxisProblem q{3.4, {0.35, 0.0}, {0.35, 0.0}, -0.06, 0.29};
  ASSERT_TRUE(planning::feasibleTimeSet(q, kHorizon, got));
  EXPECT_TRUE(got.empty()) << ref::describe(ref::spansOf(got));
}

// Found by scanning random problems with the reference: reachable in about 0.13-0.14 s (a
// fast swing) and after 2.09 s, not in between. The reference brackets each boundary (inner
// and outer bisection) to about 1e-11 s: [0.13185135907351653, 0.13185135907357715],
// [0.14398290276094489, 0.14398290276106612], [2.0887921569805865, 2.088792156986953].
TEST(FeasibleTimes, TwoIntervals) {
  const AxisProblem p{4.1462848377606667,
                      {0.16362002860338554, -0.90127993499587533},
                      {0.073206828099163485, -0.46524598155977531},
                      -0.097467540739032063,
                      0.18564923323794044};
  TimeIntervals got;
  ASSERT_TRUE(planning::feasibleTimeSet(p, kHorizon, got));
  ASSERT_EQ(got.count, 2) << ref::describe(ref::spansOf(got));
  EXPECT_NEAR(got.interval[0].lower, 0.1318513590735, 1e-8);
  EXPECT_NEAR(got.interval[0].upper, 0.1439829027610, 1e-8);
  EXPECT_NEAR(got.interval[1].lower, 2.0887921569838, 1e-8);
  EXPECT_EQ(got.interval[1].upper, kHorizon);
  EXPECT_EQ(checkSet(p, kHorizon, 400), "");
  EXPECT_FALSE(planning::isReachable(p, 1.0));
  EXPECT_TRUE(planning::isReachable(p, 0.137));
  EXPECT_TRUE(planning::isReachable(p, 3.0));
}

// A goal reached by u = u_max held for exactly T* = 0.2834 s: at T* the required moments sit
// on the corner of the reachable set, and on both sides of T* outside it (the margin is
// V-shaped, slopes about -1.4 and -2.2 per second). TT is [0.5364, 5] plus that single
// instant, which feasible_times.hpp keeps (the tail of a bang-bang plan sits on such corners).
TEST(FeasibleTimes, SingleInstantIsKept) {
  const AxisProblem p{4.4267606413806124,
                      {0.057525919499139599, -0.052979778496564989},
                      {0.01241546194703946, -0.30606233457138277},
                      -0.044036749206073693,
                      0.086366569436676227};
  const double instant = 0.28340805523427137;
  const ref::AxisReach residual{p};
  ASSERT_TRUE(ref::isolatedPoint(residual, instant));
  TimeIntervals got;
  ASSERT_TRUE(planning::feasibleTimeSet(p, kHorizon, got));
  ASSERT_EQ(got.count, 2) << ref::describe(ref::spansOf(got));
  EXPECT_NEAR(got.interval[0].lower, instant, 1e-9);
  EXPECT_NEAR(got.interval[0].upper, instant, 1e-9);
  EXPECT_NEAR(got.interval[1].lower, 0.5364112293057, 1e-8);
  EXPECT_EQ(got.interval[1].upper, kHorizon);
  EXPECT_EQ(checkSet(p, kHorizon, 400), "");
}

// Goal far outside what the sole can produce: nothing on the horizon.
TEST(FeasibleTimes, UnreachableGoalGivesAnEmptySet) {
  const AxisProblem p{3.4, {0.0, 0.0}, {0.8, 0.0}, -0.06, 0.29};
  TimeIntervals got;
  ASSERT_TRUE(planning::feasibleTimeSet(p, kHorizon, got));
  EXPECT_TRUE(got.empty()) << ref::describe(ref::spansOf(got));
  EXPECT_EQ(checkSet(p, kHorizon, 300), "");
}

// A sole narrowed to a point (fuzz_planner found it): a pendulum that passes over the point p
// with speed -v at 0 and +v at T from the same position, c0 = p + v / (w sinh(w T / 2)),
// reaches its goal at about T alone, and the margin, divided by the sole's width, moves by far
// more than kFeasibilitySlack within one rounding of T. Every end of TT must still pass the
// margin test at the very time reported (the minimum-energy solve recomputes e^{-w T} from it).
TEST(FeasibleTimes, EndsOfTheSetAreReachableAtTheirOwnTimeOnNarrowSoles) {
  ref::Rng rng(47);
  int ends = 0;
  for (int i = 0; i < 3000; ++i) {
    const double w = rng.uniform(2.0, 4.5);
    const double width = std::pow(10.0, rng.uniform(-11.0, -3.0));
    const double point = rng.uniform(-0.05, 0.05);
    const double T = rng.uniform(0.2, 2.5);
    const double v = rng.uniform(0.01, 0.3);
    const double c0 = point + v / (w * std::sinh(0.5 * w * T));
    const AxisProblem p{w, {c0, -v}, {c0, v}, point - 0.5 * width, point + 0.5 * width};
    TimeIntervals got;
    ASSERT_TRUE(planning::feasibleTimeSet(p, kHorizon, got));
    for (int k = 0; k < got.count; ++k) {
      for (double end : {got.interval[k].lower, got.interval[k].upper}) {
        ++ends;
        EXPECT_GE(planning::reachabilityMargin(p, end), -planning::kFeasibilitySlack)
            << describe(p) << " end " << num(end) << " of " << describe(ref::spansOf(got));
      }
    }
  }
  EXPECT_GT(ends, 500);
}

}  // namespace
