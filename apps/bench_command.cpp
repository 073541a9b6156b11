// `exorehab bench`: the experiment tables that are timings (docs/design.md, "Purpose").
//   bench plan — E3, the online planner's computation time per tick on the query stream of a
//                real walk, side by side with a generic optimiser (Ipopt) on the same queries.
//   bench tick — the whole controller tick (estimation, planner, guide, admittance, stack of
//                tasks, PD) over a simulated 10-step walk at the nominal pace
//                (docs/design.md, "One tick").
//   bench sim  — simulation speed of that walk: simulated time / wall time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command_registry.hpp"
#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/gait/lip_walk.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/io/walk_log.hpp"
#include "exorehab/planning/online_planner.hpp"
#include "exorehab/sim/walk_runner.hpp"
#ifdef EXOREHAB_HAVE_IPOPT
#include "baseline/ipopt_transcription.hpp"
#endif

namespace exorehab::apps {
namespace {

using Clock = std::chrono::steady_clock;

/// Goals of the planner's solve time per tick (reported, never enforced).
constexpr double kGoalMeanUs = 2.0;
constexpr double kGoalMaxUs = 20.0;
constexpr double kGoalSpeedup = 1e4;

/// T_max of both solvers: the query stream's default [s].
const double kHorizon = gait::QueryStreamOptions{}.horizon;

struct BenchPlanOptions {
  std::vector<double> paces{0.3, 0.5, 0.7, 1.0, 1.3, 1.6, 2.0};
  int steps = 10;
  int ipopt_every = 50;  // 0: no Ipopt
  int cells = 50;
  double weight = 1e5;
  int repeats = 3;
  bool json = false;
};

/// Summary of a sample of solve times [us].
struct TimingStats {
  double min_us = 0.0;
  double mean_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  std::size_t solves = 0;
};

TimingStats summarise(std::vector<double> us) {
  TimingStats s;
  s.solves = us.size();
  if (us.empty()) return s;
  double sum = 0.0;
  for (double v : us) sum += v;
  s.mean_us = sum / static_cast<double>(us.size());
  const auto [lo, hi] = std::minmax_element(us.begin(), us.end());
  s.min_us = *lo;
  s.max_us = *hi;
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(us.size()))) - 1;
  std::nth_element(us.begin(), us.begin() + static_cast<std::ptrdiff_t>(rank), us.end());
  s.p99_us = us[rank];
  return s;
}

nlohmann::json toJson(const TimingStats& s) {
  return {{"min_us", s.min_us},
          {"mean_us", s.mean_us},
          {"p99_us", s.p99_us},
          {"max_us", s.max_us},
          {"solves", s.solves}};
}

double microseconds(Clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

/// One pace of the benchmark: its query stream and the OP timings on it.
struct PaceRun {
  double pace = 1.0;
  gait::QueryStream stream;
  std::vector<double> op_us;  // every timed solve, all repeats
  int granted = 0;
  int overridden = 0;
  int kept = 0;
  int mismatches = 0;  // replay answers differing from the generation's (should be 0)
};

/// Replays a stream on a fresh planner, in order (warm starts as in the walk); times each
/// solve with steady_clock when `times` is given.
int replay(const gait::LipWalk& walk, const gait::QueryStream& stream, std::vector<double>* times) {
  planning::OnlinePlanner planner(planning::PlannerModel{walk.omega, kHorizon});
  int mismatches = 0;
  for (std::size_t i = 0; i < stream.requests.size(); ++i) {
    const Clock::time_point begin = Clock::now();
    const planning::PlanResult& result = planner.solve(stream.requests[i]);
    const Clock::time_point end = Clock::now();
    if (times != nullptr) times->push_back(microseconds(end - begin));
    if (result.status != stream.answers[i].status || result.time != stream.answers[i].time) {
      ++mismatches;
    }
  }
  return mismatches;
}

/// Smallest and mean cost of reading the clock twice back to back [us]: the floor under every
/// OP timing.
TimingStats clockOverhead() {
  std::vector<double> us;
  us.reserve(100000);
  for (int i = 0; i < 100000; ++i) {
    const Clock::time_point a = Clock::now();
    const Clock::time_point b = Clock::now();
    us.push_back(microseconds(b - a));
  }
  return summarise(std::move(us));
}

struct IpoptComparison {
  TimingStats stats;
  int failures = 0;
  int acceptable = 0;                     // converged only to Ipopt's "acceptable" level
  int compared = 0;                       // converged and OP had a plan
  double max_disagreement = 0.0;          // |T_ipopt - T_op| [s]
  double max_disagreement_granted = 0.0;  // among queries OP granted [s]
  double max_disagreement_overridden = 0.0;
  double worst_pace = 0.0;
  double worst_op_time = 0.0;
  double worst_ipopt_time = 0.0;
  double max_terminal_error = 0.0;  // [m]
  long iterations = 0;              // Ipopt iterations, all solves
  bool ran = false;
};

IpoptComparison compareWithIpopt(const gait::LipWalk& walk, const std::vector<PaceRun>& runs,
                                 const BenchPlanOptions& options) {
  IpoptComparison c;
#ifdef EXOREHAB_HAVE_IPOPT
  if (options.ipopt_every <= 0) return c;
  c.ran = true;
  baseline::TranscriptionOptions to;
  to.cells = options.cells;
  to.time_weight = options.weight;
  to.horizon = kHorizon;
  baseline::IpoptTranscription ipopt(walk.omega, to);
  (void)ipopt.solve(runs.front().stream.requests.front());  // warm-up: first-call set-up
  std::vector<double> us;
  std::size_t global = 0;
  for (const PaceRun& run : runs) {
    const auto& requests = run.stream.requests;
    for (std::size_t i = 0; i < requests.size(); ++i, ++global) {
      if (global % static_cast<std::size_t>(options.ipopt_every) != 0) continue;
      const Clock::time_point begin = Clock::now();
      const baseline::TranscriptionResult r = ipopt.solve(requests[i]);
      us.push_back(microseconds(Clock::now() - begin));
      c.iterations += r.iterations;
      if (!r.converged) {
        ++c.failures;
        continue;
      }
      if (r.ipopt_status != 0) ++c.acceptable;
      c.max_terminal_error = std::max(c.max_terminal_error, r.terminal_error);
      const gait::QueryAnswer& op = run.stream.answers[i];
      if (op.status != planning::PlanStatus::granted &&
          op.status != planning::PlanStatus::overridden) {
        continue;
      }
      ++c.compared;
      const double d = std::abs(r.time - op.time);
      double& by_status = op.status == planning::PlanStatus::granted
                              ? c.max_disagreement_granted
                              : c.max_disagreement_overridden;
      by_status = std::max(by_status, d);
      if (d > c.max_disagreement) {
        c.max_disagreement = d;
        c.worst_pace = run.pace;
        c.worst_op_time = op.time;
        c.worst_ipopt_time = r.time;
      }
    }
  }
  c.stats = summarise(std::move(us));
#else
  (void)walk;
  (void)runs;
  (void)options;
#endif
  return c;
}

/// Per query, the fastest of its timed repeats [us]: the solve's own cost, without the
/// preemptions and interrupts that a shared machine adds to single samples.
std::vector<double> bestOfRepeats(const std::vector<PaceRun>& runs, int repeats) {
  std::vector<double> best;
  for (const PaceRun& run : runs) {
    const std::size_t n = run.stream.requests.size();
    for (std::size_t i = 0; i < n; ++i) {
      double b = std::numeric_limits<double>::infinity();
      for (int r = 0; r < repeats; ++r)
        b = std::min(b, run.op_us[static_cast<std::size_t>(r) * n + i]);
      best.push_back(b);
    }
  }
  return best;
}

const char* verdict(bool met) {
  return met ? "met" : "NOT met";
}

void printText(const std::vector<PaceRun>& runs, const TimingStats& op,
               const IpoptComparison& ipopt, const TimingStats& overhead,
               const BenchPlanOptions& options, double speedup) {
  std::printf("E3: online planner (OP) per 1 kHz tick, %d-step LIP walk, single-support phases\n",
              options.steps);
  std::printf("    OP timed %d times over the stream after a warm-up, feasible band included\n\n",
              options.repeats);
  std::printf("%6s %8s %8s %10s %5s | %9s %9s %9s %9s\n", "pace", "queries", "granted",
              "overridden", "kept", "min us", "mean us", "p99 us", "max us");
  for (const PaceRun& run : runs) {
    const TimingStats s = summarise(run.op_us);
    std::printf("%5.2fx %8zu %8d %10d %5d | %9.3f %9.3f %9.3f %9.3f\n", run.pace,
                run.stream.requests.size(), run.granted, run.overridden, run.kept, s.min_us,
                s.mean_us, s.p99_us, s.max_us);
  }
  std::printf("\n%-22s %8s | %11s %11s %11s %11s\n", "solver", "solves", "min us", "mean us",
              "p99 us", "max us");
  std::printf("%-22s %8zu | %11.3f %11.3f %11.3f %11.3f\n", "OP (closed form)", op.solves,
              op.min_us, op.mean_us, op.p99_us, op.max_us);
  if (options.repeats > 1) {
    const TimingStats best = summarise(bestOfRepeats(runs, options.repeats));
    std::printf("%-22s %8zu | %11.3f %11.3f %11.3f %11.3f\n", "OP, best of repeats", best.solves,
                best.min_us, best.mean_us, best.p99_us, best.max_us);
  }
  if (ipopt.ran) {
    char name[64];
    std::snprintf(name, sizeof name, "Ipopt (N=%d, every %d)", options.cells, options.ipopt_every);
    std::printf("%-22s %8zu | %11.1f %11.1f %11.1f %11.1f\n", name, ipopt.stats.solves,
                ipopt.stats.min_us, ipopt.stats.mean_us, ipopt.stats.p99_us, ipopt.stats.max_us);
    std::printf(
        "\nIpopt: %.1f iterations per solve on average (cold start, exact Hessian, MUMPS)\n",
        ipopt.stats.solves > 0
            ? static_cast<double>(ipopt.iterations) / static_cast<double>(ipopt.stats.solves)
            : 0.0);
    const TimingStats best = summarise(bestOfRepeats(runs, options.repeats));
    std::printf("speedup (mean Ipopt / mean OP): %.0fx; against OP's best of repeats: %.0fx\n",
                speedup, best.mean_us > 0.0 ? ipopt.stats.mean_us / best.mean_us : 0.0);
    std::printf("Ipopt failures to converge: %d of %zu (%d more only to the acceptable level)\n",
                ipopt.failures, ipopt.stats.solves, ipopt.acceptable);
    std::printf(
        "largest |T_opt Ipopt - T_opt OP| over %d converged queries: %.3g s "
        "(granted %.3g s, overridden %.3g s)\n",
        ipopt.compared, ipopt.max_disagreement, ipopt.max_disagreement_granted,
        ipopt.max_disagreement_overridden);
    if (ipopt.compared > 0) {
      std::printf(
          "  worst at pace %.2fx: OP %.6f s, Ipopt %.6f s; Ipopt terminal error <= %.2g m\n",
          ipopt.worst_pace, ipopt.worst_op_time, ipopt.worst_ipopt_time, ipopt.max_terminal_error);
    }
  }
  std::printf("\nclock: two back-to-back steady_clock reads cost %.3f us (min), %.3f us (mean)\n",
              overhead.min_us, overhead.mean_us);
  int mismatches = 0;
  for (const PaceRun& run : runs) mismatches += run.mismatches;
  if (mismatches > 0) {
    std::printf("WARNING: %d replayed answers differ from the stream's generation\n", mismatches);
  }
  const TimingStats best = summarise(bestOfRepeats(runs, options.repeats));
  std::printf("goals: OP mean <= %.0f us %s, OP max <= %.0f us %s (best of repeats: %s, %s)",
              kGoalMeanUs, verdict(op.mean_us <= kGoalMeanUs), kGoalMaxUs,
              verdict(op.max_us <= kGoalMaxUs), verdict(best.mean_us <= kGoalMeanUs),
              verdict(best.max_us <= kGoalMaxUs));
  if (ipopt.ran) {
    std::printf(", speedup >= %.0fx %s", kGoalSpeedup, verdict(speedup >= kGoalSpeedup));
  }
  std::printf("\n");
}

int runBenchPlan(const BenchPlanOptions& options) {
  gait::LipWalkParameters parameters;
  parameters.steps = options.steps;
  const gait::LipWalk walk = gait::makeLipWalk(parameters);

  std::vector<PaceRun> runs;
  std::size_t total = 0;
  for (double pace : options.paces) {
    PaceRun run;
    run.pace = pace;
    const std::vector<double> one{pace};
    run.stream = gait::makeQueryStream(walk, one);
    for (const gait::QueryStreamStep& s : run.stream.steps) {
      run.granted += s.granted;
      run.overridden += s.overridden;
      run.kept += s.kept;
    }
    total += run.stream.requests.size();
    runs.push_back(std::move(run));
  }

  // Warm-up: one untimed pass over every stream (caches, branch predictors, CPU clock).
  for (const PaceRun& run : runs) (void)replay(walk, run.stream, nullptr);
  for (PaceRun& run : runs) {
    run.op_us.reserve(run.stream.requests.size() * static_cast<std::size_t>(options.repeats));
  }
  for (int r = 0; r < options.repeats; ++r) {
    for (PaceRun& run : runs) run.mismatches += replay(walk, run.stream, &run.op_us);
  }
  std::vector<double> all;
  all.reserve(total * static_cast<std::size_t>(options.repeats));
  for (const PaceRun& run : runs) all.insert(all.end(), run.op_us.begin(), run.op_us.end());
  const TimingStats op = summarise(std::move(all));
  const TimingStats overhead = clockOverhead();

  const IpoptComparison ipopt = compareWithIpopt(walk, runs, options);
  const double speedup = ipopt.ran && op.mean_us > 0.0 ? ipopt.stats.mean_us / op.mean_us : 0.0;

  if (options.json) {
    nlohmann::json out;
    out["op"] = toJson(op);
    out["ipopt"] = ipopt.ran ? toJson(ipopt.stats) : nlohmann::json(nullptr);
    out["speedup"] = speedup;
    out["max_time_disagreement_s"] = ipopt.max_disagreement;
    out["ipopt_failures"] = ipopt.failures;
    std::cout << out.dump() << '\n';
  } else {
    printText(runs, op, ipopt, overhead, options, speedup);
  }
  return 0;
}

void setupBenchPlan(CLI::App& plan, BenchPlanOptions& options) {
  plan.add_option("--paces", options.paces,
                  "Pace factors of the walks, comma-separated (1 = nominal 0.9 s single support)")
      ->delimiter(',')
      ->check(CLI::Number)
      ->check(CLI::Range(0.05, 20.0))
      ->capture_default_str();
  plan.add_option("--steps", options.steps, "Steps of each walk")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  plan.add_option("--repeats", options.repeats, "Timed passes of OP over each stream")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  plan.add_option("--ipopt-every", options.ipopt_every,
                  "Solve every N-th query with Ipopt too (0: skip Ipopt)")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  plan.add_option("--cells", options.cells, "CoP cells per axis of the Ipopt transcription")
      ->check(CLI::Range(2, 5000))
      ->capture_default_str();
  plan.add_option("--weight", options.weight,
                  "Weight W of W (T - T_t)^2 in the Ipopt objective [m^2/s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  plan.add_flag("--json", options.json,
                "Print one JSON object: op, ipopt, speedup, max_time_disagreement_s, "
                "ipopt_failures");
  plan.callback([&options] { runBenchPlan(options); });
}

// ---------------------------------------------------------------------------
// bench tick / bench sim: one simulated walk with the project's default configuration files.

/// Goals of the controller tick and of the simulation speed (reported, never enforced).
constexpr double kGoalTickMeanUs = 50.0;
constexpr double kGoalTickMaxUs = 200.0;
constexpr double kGoalRealtimeFactor = 20.0;

struct BenchWalkOptions {
  int steps = 10;
  int repeats = 3;
  std::string strategy = "op";
  bool json = false;
};

/// The walk of `exorehab walk --strategy S --steps N` with every other setting at its default
/// (configs/model.yaml, configs/gait.yaml, configs/controller.yaml, nominal pace, no help).
sim::WalkSetup benchWalkSetup(const BenchWalkOptions& options, bool keep_log) {
  sim::WalkSetup setup;
  if (std::filesystem::exists(io::defaultModelConfigPath())) {
    io::applyModelYamlFile(io::defaultModelConfigPath(), setup.controller_model);
  }
  model::validate(setup.controller_model);
  setup.plant_model = setup.controller_model;
  if (std::filesystem::exists(gait::defaultGaitConfigPath())) {
    setup.gait = gait::loadGaitParameters(gait::defaultGaitConfigPath());
  }
  gait::setGaitParameter(setup.gait, "footsteps.steps", options.steps);
  gait::validate(setup.gait);
  if (std::filesystem::exists(io::defaultControllerConfigPath())) {
    setup.controller = io::loadControllerConfig(io::defaultControllerConfigPath());
  }
  setup.controller.strategy = io::parseStrategy(options.strategy);
  setup.pace = sim::parsePace("nominal");
  setup.keep_log = keep_log;
  return setup;
}

nlohmann::json walkJson(const sim::WalkResult& r, const BenchWalkOptions& options) {
  return {{"strategy", options.strategy},
          {"steps_planned", r.steps_planned},
          {"steps_completed", r.steps_completed},
          {"outcome", io::walkOutcome(r)}};
}

void printWalkLine(const sim::WalkResult& r, const BenchWalkOptions& options) {
  std::printf("walk: %s, nominal pace, %d steps planned: %s, %d completed",
              options.strategy.c_str(), r.steps_planned, io::walkOutcome(r), r.steps_completed);
  if (r.fall != sim::FallReason::none) {
    std::printf(" (fell: %s at %.3f s; the figures cover the ticks before the fall)",
                sim::toString(r.fall), r.fall_time);
  }
  std::printf("\n");
}

/// Per tick, the fastest of the repeats [us]: the tick's own cost without the preemptions and
/// interrupts a shared machine adds to single samples. Valid because the walk is deterministic
/// (no sensor noise): every repeat runs the same ticks, which `same` reports.
std::vector<double> bestTickOfRepeats(const std::vector<sim::WalkResult>& runs, bool& same) {
  same = true;
  const std::vector<sim::TickRow>& first = runs.front().rows;
  std::vector<double> best(first.size());
  for (std::size_t i = 0; i < first.size(); ++i) best[i] = first[i].tick_us;
  for (const sim::WalkResult& run : runs) {
    if (run.rows.size() != first.size()) {
      same = false;
      continue;
    }
    for (std::size_t i = 0; i < first.size(); ++i) {
      if (run.rows[i].log.sigma_ref != first[i].log.sigma_ref ||
          run.rows[i].log.com != first[i].log.com) {
        same = false;
      }
      best[i] = std::min(best[i], run.rows[i].tick_us);
    }
  }
  return best;
}

int runBenchTick(const BenchWalkOptions& options) {
  const sim::WalkSetup setup = benchWalkSetup(options, /*keep_log=*/true);
  std::vector<sim::WalkResult> runs;
  std::vector<double> all_us, solve_us;
  std::size_t over_budget = 0;  // ticks at or above the max goal, every repeat
  for (int k = 0; k < options.repeats; ++k) {
    runs.push_back(sim::runWalk(setup));
    for (const sim::TickRow& row : runs.back().rows) {
      all_us.push_back(row.tick_us);
      if (row.tick_us >= kGoalTickMaxUs) ++over_budget;
      if (row.log.phase == control::PhaseKind::single_support) {
        solve_us.push_back(row.log.solve_us);
      }
    }
  }
  const sim::WalkResult& r = runs.front();
  const std::size_t ticks = r.rows.size();
  const TimingStats all = summarise(std::move(all_us));
  const TimingStats solve = summarise(std::move(solve_us));
  bool deterministic = true;
  const TimingStats best = summarise(bestTickOfRepeats(runs, deterministic));
  const bool mean_met = all.mean_us < kGoalTickMeanUs;
  const bool max_met = all.max_us < kGoalTickMaxUs;
  const bool best_max_met = best.max_us < kGoalTickMaxUs;
  if (options.json) {
    nlohmann::json out;
    out["walk"] = walkJson(r, options);
    out["repeats"] = options.repeats;
    out["ticks"] = ticks;
    out["tick_us"] = toJson(all);
    out["tick_best_of_repeats_us"] = toJson(best);
    out["ticks_over_max_goal"] = over_budget;
    out["deterministic"] = deterministic;
    out["single_support_solve_us"] = toJson(solve);
    out["goals"] = {{"mean_us", kGoalTickMeanUs},
                    {"max_us", kGoalTickMaxUs},
                    {"mean_met", mean_met},
                    {"max_met", max_met},
                    {"max_met_best_of_repeats", best_max_met}};
    std::cout << out.dump() << '\n';
    return 0;
  }
  std::printf(
      "whole controller tick (estimation, reference, guide, admittance, stack of tasks,\n"
      "PD) at 1 kHz in a simulated walk, steady_clock around WalkController::tick,\n"
      "%d repeats of the walk\n",
      options.repeats);
  printWalkLine(r, options);
  std::printf("\n%-28s %8s | %9s %9s %9s %9s\n", "", "samples", "min us", "mean us", "p99 us",
              "max us");
  std::printf("%-28s %8zu | %9.2f %9.2f %9.2f %9.2f\n", "controller tick", all.solves, all.min_us,
              all.mean_us, all.p99_us, all.max_us);
  if (options.repeats > 1) {
    std::printf("%-28s %8zu | %9.2f %9.2f %9.2f %9.2f\n", "  per tick, best of repeats",
                best.solves, best.min_us, best.mean_us, best.p99_us, best.max_us);
  }
  std::printf("%-28s %8zu | %9.2f %9.2f %9.2f %9.2f\n", "  of it, planner (SS ticks)", solve.solves,
              solve.min_us, solve.mean_us, solve.p99_us, solve.max_us);
  if (!deterministic) {
    std::printf(
        "WARNING: the repeats did not run the same ticks; best of repeats is not "
        "meaningful\n");
  }
  std::printf(
      "ticks at or over %.0f us: %zu of %zu (%.4f %%)\n", kGoalTickMaxUs, over_budget, all.solves,
      all.solves > 0 ? 100.0 * static_cast<double>(over_budget) / static_cast<double>(all.solves)
                     : 0.0);
  std::printf("\ngoals: tick mean < %.0f us %s, tick max < %.0f us %s", kGoalTickMeanUs,
              verdict(mean_met), kGoalTickMaxUs, verdict(max_met));
  if (options.repeats > 1) std::printf(" (best of repeats: %s)", verdict(best_max_met));
  std::printf("\n");
  return 0;
}

int runBenchSim(const BenchWalkOptions& options) {
  const sim::WalkSetup setup = benchWalkSetup(options, /*keep_log=*/false);
  std::vector<double> factors;
  sim::WalkResult r;
  double best_wall = std::numeric_limits<double>::infinity();
  for (int k = 0; k < options.repeats; ++k) {
    sim::WalkResult run = sim::runWalk(setup);
    factors.push_back(run.wall_time > 0.0 ? run.simulated_time / run.wall_time : 0.0);
    if (run.wall_time < best_wall) {
      best_wall = run.wall_time;
      r = std::move(run);
    }
  }
  const double factor = *std::max_element(factors.begin(), factors.end());
  double mean_factor = 0.0;
  for (double f : factors) mean_factor += f / static_cast<double>(factors.size());
  const bool met = factor >= kGoalRealtimeFactor;
  // Ticks ~ simulated time / control period; their summed cost against the wall time.
  const double ticks = r.simulated_time / setup.simulator.control_period;
  const double controller_share =
      r.wall_time > 0.0 ? r.tick_mean_us * 1e-6 * ticks / r.wall_time : 0.0;
  if (options.json) {
    nlohmann::json out;
    out["walk"] = walkJson(r, options);
    out["repeats"] = options.repeats;
    out["simulated_time_s"] = r.simulated_time;
    out["wall_time_s"] = r.wall_time;
    out["realtime_factor"] = factor;
    out["realtime_factor_mean"] = mean_factor;
    out["controller_share"] = controller_share;
    out["tick_mean_us"] = r.tick_mean_us;
    out["goals"] = {{"realtime_factor", kGoalRealtimeFactor}, {"met", met}};
    std::cout << out.dump() << '\n';
    return 0;
  }
  std::printf(
      "simulation speed: MuJoCo plant (physics step %g s) + controller + runner, one "
      "thread, best of %d walks\n",
      setup.plant_model.simulation.timestep, options.repeats);
  printWalkLine(r, options);
  std::printf(
      "simulated %.3f s in %.3f s of wall time: %.1fx real time (mean of the walks %.1fx)\n",
      r.simulated_time, r.wall_time, factor, mean_factor);
  std::printf("  of which the controller tick: %.0f%% (mean %.2f us per %g ms tick)\n",
              100.0 * controller_share, r.tick_mean_us, 1e3 * setup.simulator.control_period);
  std::printf("goal: >= %.0fx real time %s\n", kGoalRealtimeFactor, verdict(met));
  return 0;
}

void setupBenchWalk(CLI::App& sub, BenchWalkOptions& options, bool tick) {
  sub.add_option("--steps", options.steps, "Steps of the walk")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub.add_option("--strategy", options.strategy, "Reference strategy: op or tr")
      ->check(CLI::IsMember({"op", "tr"}))
      ->capture_default_str();
  sub.add_option("--repeats", options.repeats, "Walks run (the same deterministic walk)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  if (tick) {
    sub.add_flag("--json", options.json,
                 "Print one JSON object: walk, repeats, ticks, tick_us, tick_best_of_repeats_us, "
                 "deterministic, single_support_solve_us, goals");
    sub.callback([&options] { runBenchTick(options); });
  } else {
    sub.add_flag("--json", options.json,
                 "Print one JSON object: walk, repeats, simulated_time_s, wall_time_s, "
                 "realtime_factor (best walk), realtime_factor_mean, controller_share, "
                 "tick_mean_us, goals");
    sub.callback([&options] { runBenchSim(options); });
  }
}

}  // namespace
void setupBenchPush(CLI::App& push);
namespace {

void setupBench(CLI::App& bench) {
  bench.require_subcommand(1);
  static BenchPlanOptions plan_options;
  CLI::App* plan = bench.add_subcommand(
      "plan", "E3: planner time per tick on a real walk's query stream, against Ipopt");
  setupBenchPlan(*plan, plan_options);
  static BenchWalkOptions tick_options;
  CLI::App* tick = bench.add_subcommand(
      "tick", "Whole controller tick time over a simulated 10-step walk (goal: mean < 50 us)");
  setupBenchWalk(*tick, tick_options, /*tick=*/true);
  static BenchWalkOptions sim_options;
  CLI::App* sim = bench.add_subcommand(
      "sim", "Simulation speed of a 10-step walk: simulated / wall time (goal: >= 20x)");
  setupBenchWalk(*sim, sim_options, /*tick=*/false);
  CLI::App* push = bench.add_subcommand(
      "push",
      "The push margin: the largest 100 ms pelvis push a nominal 10-step walk survives, per "
      "strategy and direction (bisected; --sweep walks every S N too)");
  setupBenchPush(*push);
}

const RegisterCommand registered{
    {"bench", "Timing and margin experiments: bench plan (E3), bench tick, bench sim, bench push",
     setupBench}};

}  // namespace
}  // namespace exorehab::apps
