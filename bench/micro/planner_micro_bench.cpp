// Micro-benchmarks of the planner's building blocks on a fixed realistic problem: the first
// single-support phase of the nominal LIP walk (gait/lip_walk.hpp, default parameters:
// c_z 0.85 m, 0.20 m steps, 0.9 s single support), in the support-sole frame.
// Run: build/bench/exorehab_micro_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "exorehab/planning/feasible_times.hpp"
#include "exorehab/planning/minimum_energy.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::planning {
namespace {

// Touch-down and end-of-step states of the walk's first (left) support, printed to 17 digits
// by makeLipWalk(); kept literal so that this target links the core only.
constexpr double kOmega = 3.3972307061175928;
constexpr lip::PlanarState kStart{{0.039765971010901388, 0.19375258223543676},
                                  {-0.07421714736718639, 0.22949404677129631}};
constexpr lip::PlanarState kGoal{{0.20023402898909864, 0.19375258223543682},
                                 {-0.074217147367186376, -0.22949404677129626}};
constexpr SupportPolygon kSole{-0.057, 0.293, -0.061, 0.061};
constexpr double kNominal = 0.9;  // [s]
constexpr double kTick = 1e-3;    // [s]

AxisProblem axisProblem(bool x_axis) {
  AxisProblem p;
  p.omega = kOmega;
  p.start = x_axis ? kStart.x : kStart.y;
  p.goal = x_axis ? kGoal.x : kGoal.y;
  p.u_min = x_axis ? kSole.x_min : kSole.y_min;
  p.u_max = x_axis ? kSole.x_max : kSole.y_max;
  return p;
}

PlanRequest request(double target_time) {
  PlanRequest r;
  r.start = kStart;
  r.goal = kGoal;
  r.polygon = kSole;
  r.target_time = target_time;
  r.remaining_path = 1.0;  // feasible band included
  return r;
}

void BM_ReachabilityMargin(benchmark::State& state) {
  const AxisProblem problem = axisProblem(state.range(0) == 0);
  std::array<double, 64> durations{};
  for (std::size_t i = 0; i < durations.size(); ++i)
    durations[i] = 0.2 + 0.03 * static_cast<double>(i);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(reachabilityMargin(problem, durations[i]));
    i = (i + 1) % durations.size();
  }
}
BENCHMARK(BM_ReachabilityMargin)->ArgName("y_axis")->Arg(0)->Arg(1);

void BM_FeasibleTimeSet(benchmark::State& state) {
  const AxisProblem problem = axisProblem(state.range(0) == 0);
  TimeIntervals out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(feasibleTimeSet(problem, 5.0, out));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FeasibleTimeSet)->ArgName("y_axis")->Arg(0)->Arg(1);

void BM_MinimumEnergyControlCold(benchmark::State& state) {
  const AxisProblem problem = axisProblem(state.range(0) == 0);
  AxisPlan plan;
  for (auto _ : state) {
    benchmark::DoNotOptimize(minimumEnergyControl(problem, kNominal, nullptr, plan));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MinimumEnergyControlCold)->ArgName("y_axis")->Arg(0)->Arg(1);

/// Warm start as on the real-time path: the previous tick's plan, from the state one tick
/// earlier on it, warms the solve of the next tick (duration one tick shorter).
void BM_MinimumEnergyControlWarm(benchmark::State& state) {
  const bool x_axis = state.range(0) == 0;
  const AxisProblem previous_problem = axisProblem(x_axis);
  AxisPlan previous;
  minimumEnergyControl(previous_problem, kNominal, nullptr, previous);
  const AxisSample next = evaluatePlan(previous, kTick);
  AxisProblem problem = previous_problem;
  problem.start = {next.com, next.velocity};
  AxisPlan plan;
  for (auto _ : state) {
    benchmark::DoNotOptimize(minimumEnergyControl(problem, kNominal - kTick, &previous, plan));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MinimumEnergyControlWarm)->ArgName("y_axis")->Arg(0)->Arg(1);

/// solve() repeated on one fixed request, its own previous answer stored (warm).
void BM_SolveWarmFixed(benchmark::State& state) {
  OnlinePlanner planner(PlannerModel{kOmega, 5.0});
  const PlanRequest r = request(0.01 * static_cast<double>(state.range(0)));
  planner.solve(r);
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner.solve(r).time);
    benchmark::ClobberMemory();
  }
}
// Target times [cs]: 0.9 s granted (nominal), 0.45 s overridden (too fast), 3 s granted (slow).
BENCHMARK(BM_SolveWarmFixed)->ArgName("target_cs")->Arg(90)->Arg(45)->Arg(300);

/// solve() from a forgotten plan, every time.
void BM_SolveCold(benchmark::State& state) {
  OnlinePlanner planner(PlannerModel{kOmega, 5.0});
  const PlanRequest r = request(0.01 * static_cast<double>(state.range(0)));
  for (auto _ : state) {
    planner.reset();
    benchmark::DoNotOptimize(planner.solve(r).time);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_SolveCold)->ArgName("target_cs")->Arg(90)->Arg(45)->Arg(300);

/// solve() over 300 consecutive 1 kHz ticks of the phase at pace 1.3, as the controller issues
/// them (state advanced along each answer), replayed in a loop.
void BM_SolveTickSequence(benchmark::State& state) {
  constexpr int kTicks = 300;
  constexpr double kPace = 1.3;
  std::vector<PlanRequest> ticks;
  ticks.reserve(kTicks);
  {
    OnlinePlanner planner(PlannerModel{kOmega, 5.0});
    PlanRequest r = request(kNominal / kPace);
    double remaining = 1.0;
    for (int i = 0; i < kTicks; ++i) {
      r.target_time = remaining * kNominal / kPace;
      r.remaining_path = remaining;
      ticks.push_back(r);
      const PlanResult& result = planner.solve(r);
      if (result.status != PlanStatus::granted && result.status != PlanStatus::overridden) {
        state.SkipWithError("the tick sequence lost its plan");
        return;
      }
      const PlanSample s = planner.sample(kTick);
      r.start.x = {s.x.com, s.x.velocity};
      r.start.y = {s.y.com, s.y.velocity};
      remaining *= 1.0 - kTick / result.time;
    }
  }
  OnlinePlanner planner(PlannerModel{kOmega, 5.0});
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner.solve(ticks[i]).time);
    benchmark::ClobberMemory();
    i = (i + 1) % ticks.size();
  }
}
BENCHMARK(BM_SolveTickSequence);

}  // namespace
}  // namespace exorehab::planning
