// Problem 1 end to end: the online planner against the time-discretised reference of
// reference.hpp (status, T_opt, TT, cost), the plan it stores (ends, bounds, LIP, independent
// integration), the velocity band, its statuses and messages, and its invalid inputs.
#include "exorehab/planning/online_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "exorehab/planning/feasible_times.hpp"
#include "reference.hpp"

namespace {

using exorehab::planning::PlannerData;
using exorehab::planning::PlannerModel;
using exorehab::planning::PlanRequest;
using exorehab::planning::PlanResult;
using exorehab::planning::PlanStatus;
namespace planning = exorehab::planning;
namespace ref = exorehab::reference;
using ref::describe;
using ref::num;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = ref::kResidualRoundoff;

std::string messageOf(const PlanResult& r) {
  const std::size_t n = strnlen(r.message.data(), r.message.size());
  return std::string(r.message.data(), n);
}

std::string statusLine(const PlanResult& r) {
  return std::string("status=") + planning::toString(r.status) + " time=" + num(r.time) +
         " cost=" + num(r.cost) + " TT=" + ref::describe(ref::spansOf(r.feasible)) + " message=\"" +
         messageOf(r) + "\"";
}

// How often checkSolve could compare against a resolved reference (non-vacuity of the test).
struct Coverage {
  int granted_certified = 0;  ///< target certified feasible: granted expected
  int target_excluded = 0;    ///< target excluded: overridden or infeasible expected
  int nearest_resolved = 0;   ///< overridden, T_opt compared within 1e-6 s
  int qp_compared = 0;        ///< cost compared with the QP bracket (per axis)
  int fine_plans = 0;         ///< plans checked by independent integration
};
Coverage g_coverage;

struct Options {
  int grid = 150;     ///< scanned durations of the reference
  bool fine = false;  ///< independent integration, finite differences, QP cost
};

// Everything the reference can say about one solve; "" when consistent.
std::string checkSolve(const PlannerModel& model, const PlanRequest& request,
                       const PlannerData& data, Options options) {
  const PlanResult& res = data.result;
  const ref::PlanarReach residual{ref::axisX(model, request), ref::axisY(model, request)};
  const ref::FeasibleTimesReference scan =
      ref::scanFeasibleTimes(residual, model.horizon, options.grid);
  const double target = request.target_time;
  const ref::Residual at_target = residual(target);
  const std::string msg = messageOf(res);
  if (strnlen(res.message.data(), res.message.size()) == res.message.size()) {
    return "message not NUL-terminated";
  }

  // Status.
  if (res.status == PlanStatus::invalid) return "valid request answered invalid";
  if (res.newton_iterations < 0 || res.newton_iterations > 2 * planning::kMaxNewtonIterations) {
    return "newton_iterations = " + std::to_string(res.newton_iterations) + " beyond the cap";
  }
  // Durations below kMinimumDuration are outside the searched range (feasible_times.hpp).
  const double shortest = planning::kMinimumDuration;
  const bool certified_target =
      target <= model.horizon && target >= shortest && at_target.inner > kTol;
  if (certified_target) ++g_coverage.granted_certified;
  if (at_target.outer < -kTol) ++g_coverage.target_excluded;
  if (certified_target && (res.status != PlanStatus::granted ||
                           std::abs(res.time - target) > planning::kBoundarySnap)) {
    return "the reference reaches x_f at the target time (inner residual " + num(at_target.inner) +
           "), expected granted with T_opt = T_t";
  }
  if (at_target.outer < -kTol && res.status == PlanStatus::granted) {
    return "granted, but the reference excludes the target time (outer residual " +
           num(at_target.outer) + ")";
  }
  const std::string tt =
      ref::compareFeasibleTimes(res.feasible, residual, model.horizon, scan, shortest);
  if (!tt.empty()) return "TT: " + tt;
  if (res.status == PlanStatus::infeasible) {
    if (!scan.inner.empty()) {
      return "infeasible, but the reference certifies durations " + ref::describe(scan.inner);
    }
    if (!res.feasible.empty()) return "infeasible with a non-empty TT";
    if (res.time != 0.0) return "infeasible with a non-zero time";
    if (msg.empty()) return "infeasible without a message";
    return "";
  }
  // Granted or overridden from here.
  const std::vector<ref::Span> got = ref::spansOf(res.feasible);
  if (got.empty()) return "a plan without feasible durations";
  if (ref::distanceTo(got, res.time) > 0.0) return "T_opt outside the reported TT";
  if (res.status == PlanStatus::granted) {
    // T_opt = T_t, or a boundary of TT within kBoundarySnap of it (online_planner.hpp).
    if (res.time != target) {
      bool on_boundary = false;
      for (const ref::Span& s : got) on_boundary |= res.time == s.lower || res.time == s.upper;
      if (!(on_boundary && std::abs(res.time - target) <= planning::kBoundarySnap)) {
        return "granted with T_opt != T_t, and not a snap onto a boundary of TT";
      }
    }
    if (!msg.empty()) return "granted with a message";
  } else {
    if (std::abs(res.time - ref::nearestPoint(got, target)) > 1e-12) {
      return "T_opt is not the point of the reported TT nearest to the target (" +
             num(ref::nearestPoint(got, target)) + ")";
    }
    if (msg.empty()) return "overridden without a message";
    double best = -kInf;
    for (double t : {res.time - 2e-9, res.time, res.time + 2e-9}) {
      best = std::max(best, residual(t).outer);
    }
    if (best < -kTol)
      return "T_opt is excluded by the reference (outer residual " + num(best) + ")";
    // No certified duration strictly closer to the target.
    const double d = std::abs(res.time - target);
    std::vector<double> certified;
    for (const ref::Span& s : scan.inner) {
      certified.push_back(s.lower);
      certified.push_back(s.upper);
    }
    for (std::size_t j = 0; j < scan.grid.size(); ++j) {
      if (scan.values[j].inner > kTol) certified.push_back(scan.grid[j]);
    }
    for (double t : certified) {
      if (std::abs(t - target) < d - 2e-9) {
        return "T_opt=" + num(res.time) + " but the reference reaches x_f at T=" + num(t) +
               ", closer to the target";
      }
    }
    // Where the reference resolves the nearest point (inner and outer agree, no near tie),
    // T_opt within 1e-6 s of it. Tiny intervals of the solver that the reference cannot
    // exclude (the scan does not see them) count as possible.
    std::vector<ref::Span> possible = scan.outer;
    for (const ref::Span& s : got) {
      if (s.upper - s.lower <= 4 * ref::kBoundaryProbe) possible.push_back(s);
    }
    const double near_in = ref::nearestPoint(scan.inner, target);
    const double near_out = ref::nearestPoint(possible, target);
    if (std::isfinite(near_in) && std::abs(near_in - near_out) < 1e-7) {
      double below = -kInf, above = kInf;
      for (const ref::Span& s : possible) {
        if (s.lower <= target) below = std::max(below, std::min(s.upper, target));
        if (s.upper >= target) above = std::min(above, std::max(s.lower, target));
      }
      const bool tie = std::abs((target - below) - (above - target)) < 2e-6;
      if (!tie) {
        ++g_coverage.nearest_resolved;
        if (std::abs(res.time - near_in) > 1e-6) {
          return "T_opt=" + num(res.time) + " but the reference's nearest feasible duration is " +
                 num(near_in);
        }
      }
    }
  }
  // The stored plan.
  if (!data.has_plan) return "a plan was granted but has_plan is false";
  if (!(res.terminal_error <= ref::kPlanEndTolerance)) {
    return "terminal error " + num(res.terminal_error);
  }
  if (std::abs(res.cost - (data.plan_x.cost + data.plan_y.cost)) >
      1e-12 * (1.0 + std::abs(res.cost))) {
    return "cost is not the sum of the axes' costs";
  }
  if (data.plan_x.duration != res.time || data.plan_y.duration != res.time) {
    return "axis plans of another duration than T_opt";
  }
  ref::PlanCheckOptions plan_options;
  plan_options.independent_propagation = options.fine;
  plan_options.finite_differences = options.fine;
  const std::string ex = ref::checkAxisPlan(
      residual.x, res.time, [&](double t) { return planning::samplePlan(data, t).x; },
      data.plan_x.cost, plan_options);
  if (!ex.empty()) return "x plan: " + ex;
  const std::string ey = ref::checkAxisPlan(
      residual.y, res.time, [&](double t) { return planning::samplePlan(data, t).y; },
      data.plan_y.cost, plan_options);
  if (!ey.empty()) return "y plan: " + ey;
  g_coverage.fine_plans += options.fine;
  if (options.fine) {
    for (const auto* p : {&residual.x, &residual.y}) {
      const double cost = p == &residual.x ? data.plan_x.cost : data.plan_y.cost;
      if (!(ref::reachability(*p, res.time).inner > 1e-3)) continue;  // QP near TT's boundary
      const ref::EnergyReference qp = ref::minimumEnergyQp(*p, res.time, 4000);
      if (!qp.converged) continue;
      ++g_coverage.qp_compared;
      const std::string e = ref::costBracketError(cost, qp, ref::kPlanEndTolerance);
      if (!e.empty()) return std::string(p == &residual.x ? "x " : "y ") + e;
    }
  }
  // Velocity band.
  const double rp = request.remaining_path;
  if (rp <= 0.0) {
    if (res.band.count != 0) return "band not empty with remaining_path <= 0";
  } else {
    if (res.band.count != res.feasible.count) return "band and TT have different counts";
    for (int i = 0; i < res.feasible.count; ++i) {
      const auto& s = res.feasible.interval[static_cast<std::size_t>(i)];
      const auto& v = res.band.range[static_cast<std::size_t>(res.feasible.count - 1 - i)];
      if (std::abs(v.lower - rp / s.upper) > 1e-12 * (rp / s.upper)) {
        return "band lower end " + num(v.lower) + " is not " + num(rp / s.upper);
      }
      if (s.lower > 1e-6) {
        if (std::abs(v.upper - rp / s.lower) > 1e-12 * (rp / s.lower)) {
          return "band upper end " + num(v.upper) + " is not " + num(rp / s.lower);
        }
      } else if (!(v.upper >= rp / 1e-6)) {
        return "band upper end " + num(v.upper) + " for a TT starting at " + num(s.lower);
      }
    }
  }
  return "";
}

// ---------------------------------------------------------------------------------------------

TEST(OnlinePlanner, MatchesReferenceOnRandomRequests) {
  ref::Rng rng(51);
  PlannerData data;  // kept across unrelated requests: every solve is warm from a stranger
  int count[4] = {0, 0, 0, 0};
  int failures = 0;
  g_coverage = {};
  for (int i = 0; i < 10'000; ++i) {
    PlannerModel model;
    const PlanRequest request = ref::randomRequest(rng, model);
    if (i % 10 == 5) model.horizon = rng.uniform(0.5, 5.0);  // shorter horizons too
    const PlanStatus status = planning::solve(model, request, data);
    ASSERT_EQ(status, data.result.status);
    ++count[static_cast<int>(status)];
    Options options;
    options.fine = i % 10 == 0;
    options.grid = options.fine ? 400 : 100;
    const std::string error = checkSolve(model, request, data, options);
    if (!error.empty()) {
      // One bad case must not hide the others: failures are counted, the first five printed.
      if (++failures <= 5) {
        ADD_FAILURE() << error << "\n  " << describe(model, request) << "\n  "
                      << statusLine(data.result);
      }
    }
  }
  EXPECT_EQ(failures, 0) << "requests failing (first 5 printed)";
  EXPECT_GT(count[static_cast<int>(PlanStatus::granted)], 300);
  EXPECT_GT(count[static_cast<int>(PlanStatus::overridden)], 300);
  EXPECT_GT(count[static_cast<int>(PlanStatus::infeasible)], 300);
  EXPECT_EQ(count[static_cast<int>(PlanStatus::invalid)], 0);
  EXPECT_GT(g_coverage.granted_certified, 300);
  EXPECT_GT(g_coverage.target_excluded, 1000);
  EXPECT_GT(g_coverage.nearest_resolved, 300);
  EXPECT_GT(g_coverage.qp_compared, 300);
  EXPECT_GT(g_coverage.fine_plans, 200);
  std::printf(
      "coverage: granted certified %d, target excluded %d, T_opt resolved %d, QP costs %d, "
      "fine plans %d; statuses granted %d overridden %d infeasible %d\n",
      g_coverage.granted_certified, g_coverage.target_excluded, g_coverage.nearest_resolved,
      g_coverage.qp_compared, g_coverage.fine_plans, count[0], count[1], count[2]);
}

// Finite but extreme inputs (huge or tiny scales): the solver stays well-behaved: one of the
// four statuses, finite outputs, a message unless granted, a finite plan.
TEST(OnlinePlanner, ExtremeFiniteInputsStayWellBehaved) {
  ref::Rng rng(53);
  PlannerData data;
  int failures = 0;
  for (int i = 0; i < 20'000 && failures < 10; ++i) {
    PlannerModel model;
    model.omega = std::pow(10.0, rng.uniform(-3.0, 3.0));
    model.horizon = std::pow(10.0, rng.uniform(-3.0, 2.0));
    PlanRequest r;
    const double scale = std::pow(10.0, rng.uniform(-6.0, 4.0));
    auto any = [&] { return scale * rng.uniform(-1.0, 1.0); };
    r.start = {{any(), any()}, {any(), any()}};
    r.goal = rng.chance(0.3) ? r.start : exorehab::lip::PlanarState{{any(), any()}, {any(), any()}};
    const double x0 = any(), y0 = any();
    r.polygon = {x0, x0 + std::abs(any()) + 1e-300, y0, y0 + std::abs(any()) + 1e-300};
    r.target_time = std::pow(10.0, rng.uniform(-9.0, 3.0));
    r.remaining_path = rng.uniform(-1.0, 2.0);
    const PlanStatus s = planning::solve(model, r, data);
    const PlanResult& res = data.result;
    const std::string where = describe(model, r) + "\n  " + statusLine(res);
    ASSERT_TRUE(s == PlanStatus::granted || s == PlanStatus::overridden ||
                s == PlanStatus::infeasible || s == PlanStatus::invalid)
        << where;
    ASSERT_EQ(s, res.status) << where;
    if (!(std::isfinite(res.time) && std::isfinite(res.cost) &&
          std::isfinite(res.terminal_error))) {
      ++failures;
      ADD_FAILURE() << "non-finite output: " << where;
      continue;
    }
    ASSERT_EQ(messageOf(res).empty(), s == PlanStatus::granted) << where;
    if (s == PlanStatus::granted || s == PlanStatus::overridden) {
      ASSERT_GT(res.time, 0.0) << where;
      ASSERT_LE(res.time, model.horizon) << where;
      for (int k = 0; k <= 4; ++k) {
        const planning::PlanSample p = planning::samplePlan(data, res.time * k / 4);
        ASSERT_TRUE(std::isfinite(p.x.com) && std::isfinite(p.x.velocity) &&
                    std::isfinite(p.x.cop) && std::isfinite(p.y.com) &&
                    std::isfinite(p.y.velocity) && std::isfinite(p.y.cop))
            << where;
      }
    }
  }
}

// A controller's tick stream: the state follows the plan for 1 ms (plus a small disturbance),
// the target drifts. Each warm solve equals a cold solve of the same request.
TEST(OnlinePlanner, WarmTicksMatchColdSolves) {
  ref::Rng rng(52);
  int ticks = 0;
  for (int seq = 0; seq < 30; ++seq) {
    PlannerModel model;
    PlanRequest request = ref::randomRequest(rng, model);
    planning::OnlinePlanner warm(model);
    if (warm.solve(request).status == PlanStatus::infeasible) continue;
    for (int k = 0; k < 150; ++k) {
      const PlanResult& w = warm.solve(request);
      PlannerData fresh;
      planning::solve(model, request, fresh);
      const PlanResult& c = fresh.result;
      ++ticks;
      const std::string where = describe(model, request) + " tick " + std::to_string(k) +
                                "\n  warm " + statusLine(w) + "\n  cold " + statusLine(c);
      ASSERT_EQ(w.status, c.status) << where;
      if (w.status != PlanStatus::granted && w.status != PlanStatus::overridden) break;
      ASSERT_NEAR(w.time, c.time, 1e-9) << where;
      ASSERT_NEAR(w.cost, c.cost, 1e-9 * (1e-3 + c.cost)) << where;
      for (int j = 0; j <= 10; ++j) {
        const double t = w.time * j / 10;
        const planning::PlanSample a = warm.sample(t), b = planning::samplePlan(fresh, t);
        ASSERT_NEAR(a.x.cop, b.x.cop, 1e-7) << "t=" << num(t) << " " << where;
        ASSERT_NEAR(a.y.cop, b.y.cop, 1e-7) << "t=" << num(t) << " " << where;
      }
      if (k % 25 == 0) {
        ASSERT_EQ(checkSolve(model, request, warm.data(), {100, k % 50 == 0}), "") << where;
      }
      // Next tick.
      const double dt = 1e-3;
      const planning::PlanSample next = warm.sample(std::min(dt, w.time));
      request.start.x = {next.x.com + rng.uniform(-1e-4, 1e-4),
                         next.x.velocity + rng.uniform(-1e-3, 1e-3)};
      request.start.y = {next.y.com + rng.uniform(-1e-4, 1e-4),
                         next.y.velocity + rng.uniform(-1e-3, 1e-3)};
      request.target_time = std::max(0.01, request.target_time - dt + rng.uniform(-2e-3, 2e-3));
    }
  }
  EXPECT_GT(ticks, 1000);
}

// ---------------------------------------------------------------------------------------------
// Hand-built corner cases.

PlanRequest standingStill() {
  PlanRequest r;
  r.start = {{0.05, 0.0}, {-0.02, 0.0}};
  r.goal = r.start;
  r.polygon = {-0.057, 0.293, -0.061, 0.061};
  r.target_time = 0.8;
  r.remaining_path = 1.0;
  return r;
}

// Two-interval x axis (feasible_times_test.cpp: TwoIntervals) with a y axis standing still.
PlanRequest twoIntervals(PlannerModel& model) {
  model.omega = 4.1462848377606667;
  model.horizon = 5.0;
  PlanRequest r;
  r.start = {{0.16362002860338554, -0.90127993499587533}, {0.0, 0.0}};
  r.goal = {{0.073206828099163485, -0.46524598155977531}, {0.0, 0.0}};
  r.polygon = {-0.097467540739032063, 0.18564923323794044, -0.06, 0.06};
  r.target_time = 1.0;
  r.remaining_path = 1.0;
  return r;
}

TEST(OnlinePlanner, StandingStillIsGrantedAtAnyTarget) {
  const PlannerModel model;
  for (double target : {0.8, 3.0, 1e-3, 1e-6}) {
    PlanRequest r = standingStill();
    r.target_time = target;
    PlannerData data;
    EXPECT_EQ(planning::solve(model, r, data), PlanStatus::granted) << "target " << target;
    EXPECT_EQ(data.result.time, target);
    EXPECT_EQ(messageOf(data.result), "");
    EXPECT_EQ(checkSolve(model, r, data, {200, target > 1e-3}), "")
        << "target " << target << " " << statusLine(data.result);
  }
}

// Below kMinimumDuration nothing is searched: the shortest feasible duration is granted instead.
TEST(OnlinePlanner, TargetBelowTheShortestDurationIsOverridden) {
  const PlannerModel model;
  PlanRequest r = standingStill();
  r.target_time = 0.1 * planning::kMinimumDuration;
  PlannerData data;
  EXPECT_EQ(planning::solve(model, r, data), PlanStatus::overridden) << statusLine(data.result);
  EXPECT_NEAR(data.result.time, planning::kMinimumDuration, 1e-12) << statusLine(data.result);
  EXPECT_EQ(checkSolve(model, r, data, {200, false}), "") << statusLine(data.result);
}

TEST(OnlinePlanner, TargetBeyondTheHorizonIsOverridden) {
  const PlannerModel model;  // horizon 5 s
  PlanRequest r = standingStill();
  r.target_time = 7.0;
  PlannerData data;
  EXPECT_EQ(planning::solve(model, r, data), PlanStatus::overridden) << statusLine(data.result);
  EXPECT_NEAR(data.result.time, model.horizon, 1e-9);
  EXPECT_EQ(checkSolve(model, r, data, {200, true}), "") << statusLine(data.result);
}

// A target time near 0 for a state that needs time: overridden to the start of TT.
TEST(OnlinePlanner, TargetTimeNearZeroIsOverridden) {
  PlannerModel model;
  PlanRequest r = twoIntervals(model);
  for (double target : {1e-9, 1e-4, 0.05}) {
    r.target_time = target;
    PlannerData data;
    EXPECT_EQ(planning::solve(model, r, data), PlanStatus::overridden) << statusLine(data.result);
    EXPECT_NEAR(data.result.time, 0.1318513590735, 1e-6) << statusLine(data.result);
    EXPECT_EQ(checkSolve(model, r, data, {400, true}), "") << statusLine(data.result);
  }
}

TEST(OnlinePlanner, TwoIntervalsGrantInsideAndOverrideToTheNearerSide) {
  PlannerModel model;
  PlanRequest r = twoIntervals(model);
  struct Expect {
    double target;
    PlanStatus status;
    double time;
  };
  const Expect cases[] = {
      {0.137, PlanStatus::granted, 0.137},
      {3.0, PlanStatus::granted, 3.0},
      {1.0, PlanStatus::overridden, 0.1439829027610},  // 0.856 s below, 1.089 s above
      {1.5, PlanStatus::overridden, 2.0887921569838},  // 1.356 s below, 0.589 s above
      {0.5, PlanStatus::overridden, 0.1439829027610},
  };
  for (const Expect& e : cases) {
    r.target_time = e.target;
    PlannerData data;
    EXPECT_EQ(planning::solve(model, r, data), e.status)
        << "target " << e.target << " " << statusLine(data.result);
    EXPECT_NEAR(data.result.time, e.time, 1e-6) << "target " << e.target;
    ASSERT_EQ(data.result.feasible.count, 2) << statusLine(data.result);
    EXPECT_EQ(checkSolve(model, r, data, {400, true}), "")
        << "target " << e.target << " " << statusLine(data.result);
  }
}

// A target within kBoundarySnap of an end of TT is planned on that end and still granted;
// a little further inside it is planned as asked.
TEST(OnlinePlanner, TargetsNextToABoundaryOfFeasibleTimes) {
  PlannerModel model;
  PlanRequest r = twoIntervals(model);
  PlannerData data;
  ASSERT_EQ(planning::solve(model, r, data), PlanStatus::overridden);
  const planning::TimeIntervals tt = data.result.feasible;
  ASSERT_EQ(tt.count, 2);
  for (double end : {tt.interval[0].lower, tt.interval[0].upper, tt.interval[1].lower}) {
    const double inward = end == tt.interval[0].upper ? -1.0 : 1.0;
    for (double offset :
         {0.0, 0.5 * planning::kBoundarySnap, 3 * planning::kBoundarySnap, 1e-5, 1e-3}) {
      r.target_time = end + inward * offset;
      PlannerData d;
      EXPECT_EQ(planning::solve(model, r, d), PlanStatus::granted)
          << "target " << num(r.target_time) << " " << statusLine(d.result);
      if (offset <= planning::kBoundarySnap) {
        EXPECT_EQ(d.result.time, end) << "target " << num(r.target_time);
      } else {
        EXPECT_EQ(d.result.time, r.target_time);
      }
      EXPECT_EQ(checkSolve(model, r, d, {400, true}), "")
          << "target " << num(r.target_time) << " " << statusLine(d.result);
      // And just outside: overridden onto the end.
      r.target_time = end - inward * (offset + 1e-6);
      EXPECT_EQ(planning::solve(model, r, d), PlanStatus::overridden)
          << "target " << num(r.target_time) << " " << statusLine(d.result);
      EXPECT_EQ(d.result.time, end) << "target " << num(r.target_time);
    }
  }
}

// The DCM beyond the front of the sole (xi = c + c'/w = 0.39 > 0.293): TT is empty, the
// caller is told so, and the previous plan stays as it was.
TEST(OnlinePlanner, InfeasibleKeepsThePreviousPlan) {
  const PlannerModel model;
  PlannerData data;
  const PlanRequest good = standingStill();
  ASSERT_EQ(planning::solve(model, good, data), PlanStatus::granted);
  std::vector<planning::PlanSample> before;
  for (int k = 0; k <= 20; ++k) before.push_back(planning::samplePlan(data, 0.8 * k / 20));
  const planning::AxisPlan plan_x = data.plan_x;

  PlanRequest bad = good;
  bad.start.x = {0.05, 1.15};  // xi = 0.05 + 1.15/3.4 = 0.388
  EXPECT_EQ(planning::solve(model, bad, data), PlanStatus::infeasible) << statusLine(data.result);
  EXPECT_TRUE(data.result.feasible.empty());
  EXPECT_NE(messageOf(data.result), "");
  EXPECT_TRUE(data.has_plan);
  EXPECT_EQ(checkSolve(model, bad, data, {300, false}), "");
  for (int k = 0; k <= 20; ++k) {
    const planning::PlanSample now = planning::samplePlan(data, 0.8 * k / 20);
    EXPECT_EQ(std::memcmp(&now, &before[static_cast<std::size_t>(k)], sizeof now), 0)
        << "samplePlan changed at t=" << 0.8 * k / 20;
  }
  EXPECT_EQ(data.plan_x.duration, plan_x.duration);
  EXPECT_EQ(data.plan_x.cost, plan_x.cost);

  // Goal out of reach on the horizon: same.
  PlanRequest far = good;
  far.goal.y = {0.5, 0.0};
  EXPECT_EQ(planning::solve(model, far, data), PlanStatus::infeasible) << statusLine(data.result);
  EXPECT_NE(messageOf(data.result), "");
  EXPECT_EQ(checkSolve(model, far, data, {300, false}), "");
  for (int k = 0; k <= 20; ++k) {
    const planning::PlanSample now = planning::samplePlan(data, 0.8 * k / 20);
    EXPECT_EQ(std::memcmp(&now, &before[static_cast<std::size_t>(k)], sizeof now), 0);
  }
}

// fuzz_planner's finding: a lateral sole 2.4e-11 m wide that the pendulum crosses once. TT was
// one interval whose lower end failed the minimum-energy solve's own test, and the solve
// reported an overridden plan whose lateral axis was empty (CoP 0, 0.48 mm off the sole). Now
// the plan exists and keeps its CoP on the sole at every instant; on random soles of the same
// kind, every plan the planner reports does.
TEST(OnlinePlanner, PlansOnAPointLikeSoleKeepTheCopOnIt) {
  const PlannerModel model{2.0000001058104089, 5.0000000000145519};
  PlanRequest r;
  r.start = {{-0.1, 0.2000000001218723}, {0.03, -0.05}};
  r.goal = {{0.099999999999683814, 0.2}, {0.03, 0.05}};
  r.polygon = {-0.057, 0.293, 0.00047679225576489946, 0.00047679227941176469};
  r.target_time = 1e-3;
  r.remaining_path = 0.5;
  const auto copOnSole = [](const PlannerData& d, const PlanRequest& q) -> std::string {
    for (int k = 0; k <= 40; ++k) {
      const double t = d.result.time * k / 40.0;
      const planning::PlanSample s = planning::samplePlan(d, t);
      if (s.y.cop < q.polygon.y_min - 1e-12 || s.y.cop > q.polygon.y_max + 1e-12 ||
          s.x.cop < q.polygon.x_min - 1e-12 || s.x.cop > q.polygon.x_max + 1e-12) {
        return "CoP (" + num(s.x.cop) + ", " + num(s.y.cop) + ") off the sole at t=" + num(t);
      }
    }
    return "";
  };
  PlannerData data;
  ASSERT_EQ(planning::solve(model, r, data), PlanStatus::overridden) << statusLine(data.result);
  EXPECT_GT(data.plan_y.piece_count, 0);
  EXPECT_EQ(copOnSole(data, r), "") << statusLine(data.result);

  ref::Rng rng(53);
  int plans = 0;
  for (int i = 0; i < 2000; ++i) {
    const PlannerModel m{rng.uniform(2.0, 4.5), 5.0};
    const double width = std::pow(10.0, rng.uniform(-11.0, -3.0));
    const double point = rng.uniform(-0.05, 0.05);
    const double T = rng.uniform(0.2, 2.5);
    const double v = rng.uniform(0.01, 0.3);
    const double c0 = point + v / (m.omega * std::sinh(0.5 * m.omega * T));
    PlanRequest q = r;
    q.start.x = {0.0, 0.0};  // standing still in x: TT_x is every duration
    q.goal.x = {0.0, 0.0};
    q.start.y = {c0, -v};
    q.goal.y = {c0, v};
    q.polygon.y_min = point - 0.5 * width;
    q.polygon.y_max = point + 0.5 * width;
    q.target_time = rng.uniform(0.05, 3.0);
    PlannerData d;
    const PlanStatus status = planning::solve(m, q, d);
    if (status != PlanStatus::granted && status != PlanStatus::overridden) {
      EXPECT_EQ(status, PlanStatus::infeasible) << statusLine(d.result);
      EXPECT_EQ(messageOf(d.result).find("unreachable on axis"), std::string::npos)
          << "TT and the minimum-energy solve disagree: " << statusLine(d.result);
      continue;
    }
    ++plans;
    EXPECT_EQ(copOnSole(d, q), "") << statusLine(d.result);
  }
  EXPECT_GT(plans, 200);  // the others: TT_y is empty or a lone instant, which TT drops
}

// ---------------------------------------------------------------------------------------------
// Invalid inputs.

std::vector<double*> everyField(PlanRequest& r) {
  return {&r.start.x.position, &r.start.x.velocity, &r.start.y.position, &r.start.y.velocity,
          &r.goal.x.position,  &r.goal.x.velocity,  &r.goal.y.position,  &r.goal.y.velocity,
          &r.polygon.x_min,    &r.polygon.x_max,    &r.polygon.y_min,    &r.polygon.y_max,
          &r.target_time,      &r.remaining_path};
}

void expectInvalid(const PlannerModel& model, const PlanRequest& r, const std::string& what) {
  PlannerData data;
  const PlanStatus status = planning::solve(model, r, data);
  EXPECT_EQ(status, PlanStatus::invalid) << what << " " << statusLine(data.result);
  EXPECT_EQ(data.result.status, PlanStatus::invalid) << what;
  EXPECT_NE(messageOf(data.result), "") << what;
  EXPECT_EQ(data.result.time, 0.0) << what;
}

TEST(OnlinePlanner, NonFiniteInputsAreInvalid) {
  const PlannerModel model;
  const char* names[] = {"start.x.position", "start.x.velocity", "start.y.position",
                         "start.y.velocity", "goal.x.position",  "goal.x.velocity",
                         "goal.y.position",  "goal.y.velocity",  "polygon.x_min",
                         "polygon.x_max",    "polygon.y_min",    "polygon.y_max",
                         "target_time",      "remaining_path"};
  for (std::size_t f = 0; f < 14; ++f) {
    for (double bad : {kNaN, kInf, -kInf}) {
      PlanRequest r = standingStill();
      *everyField(r)[f] = bad;
      expectInvalid(model, r, std::string(names[f]) + " = " + num(bad));
    }
  }
  for (double bad : {kNaN, kInf, -kInf}) {
    PlannerModel m;
    m.omega = bad;
    expectInvalid(m, standingStill(), "omega = " + num(bad));
    PlannerModel h;
    h.horizon = bad;
    expectInvalid(h, standingStill(), "horizon = " + num(bad));
  }
}

TEST(OnlinePlanner, DomainErrorsAreInvalid) {
  for (double omega : {0.0, -3.4, -0.0}) {
    PlannerModel m;
    m.omega = omega;
    expectInvalid(m, standingStill(), "omega = " + num(omega));
  }
  const PlannerModel model;
  for (double target : {0.0, -0.0, -0.5}) {
    PlanRequest r = standingStill();
    r.target_time = target;
    expectInvalid(model, r, "target_time = " + num(target));
  }
  {
    PlanRequest r = standingStill();
    std::swap(r.polygon.x_min, r.polygon.x_max);
    expectInvalid(model, r, "inverted polygon in x");
  }
  {
    PlanRequest r = standingStill();
    std::swap(r.polygon.y_min, r.polygon.y_max);
    expectInvalid(model, r, "inverted polygon in y");
  }
  {
    PlanRequest r = standingStill();
    r.polygon.x_max = r.polygon.x_min;
    expectInvalid(model, r, "empty polygon in x (zero length)");
  }
  {
    PlanRequest r = standingStill();
    r.polygon.y_min = r.polygon.y_max;
    expectInvalid(model, r, "empty polygon in y (zero width)");
  }
  // A non-positive horizon searches nothing: not a plan in any case.
  for (double horizon : {0.0, -1.0}) {
    PlannerModel m;
    m.horizon = horizon;
    PlannerData data;
    const PlanStatus s = planning::solve(m, standingStill(), data);
    EXPECT_TRUE(s == PlanStatus::invalid || s == PlanStatus::infeasible)
        << "horizon " << horizon << " " << statusLine(data.result);
    EXPECT_NE(messageOf(data.result), "");
  }
}

// After an invalid request, a valid one is solved normally.
TEST(OnlinePlanner, RecoversAfterInvalidInput) {
  planning::OnlinePlanner planner;
  PlanRequest r = standingStill();
  EXPECT_EQ(planner.solve(r).status, PlanStatus::granted);
  r.goal.x.velocity = kNaN;
  EXPECT_EQ(planner.solve(r).status, PlanStatus::invalid);
  r = standingStill();
  const PlanResult& res = planner.solve(r);
  EXPECT_EQ(res.status, PlanStatus::granted);
  EXPECT_EQ(checkSolve(planner.model(), r, planner.data(), {200, true}), "") << statusLine(res);
}

TEST(OnlinePlanner, StatusNames) {
  EXPECT_STREQ(planning::toString(PlanStatus::granted), "granted");
  EXPECT_STREQ(planning::toString(PlanStatus::overridden), "overridden");
  EXPECT_STREQ(planning::toString(PlanStatus::infeasible), "infeasible");
  EXPECT_STREQ(planning::toString(PlanStatus::invalid), "invalid");
}

TEST(OnlinePlanner, ObjectWrapsSolveAndSample) {
  PlannerModel model;
  const PlanRequest r = twoIntervals(model);
  planning::OnlinePlanner planner(model);
  const PlanResult& res = planner.solve(r);
  EXPECT_EQ(&res, &planner.result());
  EXPECT_EQ(res.status, PlanStatus::overridden);
  PlannerData data;
  planning::solve(model, r, data);
  for (int k = 0; k <= 10; ++k) {
    const double t = res.time * k / 10;
    EXPECT_NEAR(planner.sample(t).x.com, planning::samplePlan(data, t).x.com, 1e-12);
  }
  EXPECT_TRUE(planner.data().has_plan);
  planner.reset();
  EXPECT_FALSE(planner.data().has_plan);
  EXPECT_EQ(planner.model().omega, model.omega);
}

}  // namespace
