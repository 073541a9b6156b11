// exorehab bench push: the push margin, the largest pelvis push a nominal 10-step walk survives,
// per strategy and direction (README, "Push margin"). Each of the (strategy, direction) cells
// is bisected in a worker process; --sweep also walks every S N up to --max, since a walk that
// survives a force does not always survive every smaller one.
#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "exorehab/campaign/worker_pool.hpp"
#include "exorehab/io/run_setup.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::apps {

void setupBenchPush(CLI::App& push);

namespace {

struct Direction {
  const char* name;
  double x, y;  ///< unit direction in the world (x forward, y left)
};
constexpr std::array<Direction, 4> kDirections = {
    {{"forward", 1.0, 0.0}, {"backward", -1.0, 0.0}, {"left", 0.0, 1.0}, {"right", 0.0, -1.0}}};
constexpr std::array<const char*, 2> kStrategies = {"op", "tr"};
constexpr int kMarginSteps = 10;  ///< the walk's steps (the push hits one of them)
constexpr const char* kFallsUnpushed = "falls unpushed";

struct BenchPushOptions {
  std::string config;       ///< controller YAML; empty: configs/controller.yaml
  int step = 3;             ///< single support pushed, from 0
  double phase = 0.5;       ///< of the nominal single support after take-off [-]
  double duration = 0.1;    ///< [s]
  double max = 800.0;       ///< [N]
  double resolution = 5.0;  ///< bisection stops below this bracket [N]
  double sweep = 0.0;       ///< also walk every `sweep` N up to max; 0: bisection only [N]
  int jobs = 2;
  bool json = false;
};

/// Whether the 10-step walk of `strategy` pushed by `force` [N] along `direction` completes
/// (the walk of `exorehab walk --strategy S --steps 10 --step-push ...`, default files).
bool completes(const BenchPushOptions& options, const char* strategy, const Direction& direction,
               double force) {
  io::WalkSetupOptions walk;
  walk.steps = kMarginSteps;
  walk.config = options.config;
  sim::WalkSetup setup = io::buildWalkSetup(walk, strategy);
  setup.keep_log = false;
  sim::StepPush push;
  push.step = options.step;
  push.phase = options.phase;
  push.duration = options.duration;
  push.force = force * Eigen::Vector3d(direction.x, direction.y, 0.0);
  setup.step_pushes = {push};
  return sim::runWalk(setup).completed;
}

/// The cell's bisected margin: the largest force [N] that completed, as text ("falls
/// unpushed" when even 0 N does not, ">= MAX" when MAX does).
std::string bisectMargin(const BenchPushOptions& options, const char* strategy,
                         const Direction& direction) {
  if (!completes(options, strategy, direction, 0.0)) return kFallsUnpushed;
  if (completes(options, strategy, direction, options.max)) {
    return ">= " + std::to_string(static_cast<long>(std::lround(options.max)));
  }
  double low = 0.0, high = options.max;
  while (high - low > options.resolution) {
    const double middle = 0.5 * (low + high);
    (completes(options, strategy, direction, middle) ? low : high) = middle;
  }
  return std::to_string(static_cast<long>(std::lround(low)));
}

/// The swept forces that did not complete, as "a-b, c" runs of forces `step` apart [N].
std::string forceRanges(const std::vector<double>& forces, double step) {
  std::string text;
  for (std::size_t i = 0; i < forces.size();) {
    std::size_t j = i;
    while (j + 1 < forces.size() && std::abs(forces[j + 1] - forces[j] - step) < 1e-9) ++j;
    if (!text.empty()) text += ", ";
    text += std::to_string(std::lround(forces[i]));
    if (j > i) text += "-" + std::to_string(std::lround(forces[j]));
    i = j + 1;
  }
  return text;
}

std::vector<double> sweptForces(const BenchPushOptions& options) {
  std::vector<double> forces;
  if (options.sweep <= 0.0) return forces;
  for (int k = 1; k * options.sweep <= options.max + 1e-9; ++k) forces.push_back(k * options.sweep);
  return forces;
}

/// One cell's result: the bisected margin, then (with --sweep) a 0/1 per swept force.
struct CellResult {
  std::string margin;
  std::vector<bool> swept;
};

/// Task t = cell (strategy, direction) when t < 8; 8 + i: the i-th swept walk of the cells.
std::string runTask(const BenchPushOptions& options, const std::vector<double>& forces, int task) {
  const int cells = static_cast<int>(kStrategies.size() * kDirections.size());
  if (task < cells) {
    return bisectMargin(options, kStrategies[task / 4], kDirections[task % 4]);
  }
  const int walk = task - cells;
  const int cell = walk / static_cast<int>(forces.size());
  const double force = forces[walk % forces.size()];
  return completes(options, kStrategies[cell / 4], kDirections[cell % 4], force) ? "1" : "0";
}

void printText(const BenchPushOptions& options, const std::vector<double>& forces,
               const std::vector<CellResult>& cells) {
  std::printf("largest %.0f ms pelvis push survived at phase %g of step %d [N]\n",
              options.duration * 1e3, options.phase, options.step);
  std::printf("strategy | forward | backward | left | right\n");
  for (std::size_t s = 0; s < kStrategies.size(); ++s) {
    std::printf("%s", kStrategies[s]);
    for (std::size_t d = 0; d < kDirections.size(); ++d) {
      std::printf(" | %s", cells[4 * s + d].margin.c_str());
    }
    std::printf("\n");
  }
  if (forces.empty()) return;
  std::printf(
      "swept every %g N to %g N: every force completed up to [N] (completed / swept; the "
      "forces that did not)\n",
      options.sweep, options.max);
  std::printf("strategy | forward | backward | left | right\n");
  for (std::size_t s = 0; s < kStrategies.size(); ++s) {
    std::printf("%s", kStrategies[s]);
    for (std::size_t d = 0; d < kDirections.size(); ++d) {
      const std::vector<bool>& ok = cells[4 * s + d].swept;
      std::vector<double> failed;
      double holds = 0.0;
      for (std::size_t i = 0; i < forces.size(); ++i) {
        if (!ok[i]) failed.push_back(forces[i]);
        if (failed.empty()) holds = forces[i];
      }
      std::printf(" | %.0f (%zu/%zu", holds, forces.size() - failed.size(), forces.size());
      if (!failed.empty()) std::printf("; %s", forceRanges(failed, options.sweep).c_str());
      std::printf(")");
    }
    std::printf("\n");
  }
}

nlohmann::json toJson(const BenchPushOptions& options, const std::vector<double>& forces,
                      const std::vector<CellResult>& cells) {
  nlohmann::json margins = nlohmann::json::object();
  for (std::size_t s = 0; s < kStrategies.size(); ++s) {
    for (std::size_t d = 0; d < kDirections.size(); ++d) {
      const CellResult& cell = cells[4 * s + d];
      // The margin as a number, with the two cases that have none.
      const bool falls = cell.margin == kFallsUnpushed;
      const bool at_max = cell.margin.rfind(">= ", 0) == 0;
      nlohmann::json entry = {
          {"bisected_N", nullptr}, {"completes_at_max", at_max}, {"falls_unpushed", falls}};
      if (!falls) entry["bisected_N"] = at_max ? options.max : std::stod(cell.margin);
      if (!forces.empty()) {
        nlohmann::json swept = nlohmann::json::object();
        for (std::size_t i = 0; i < forces.size(); ++i) {
          swept[std::to_string(std::lround(forces[i]))] = static_cast<bool>(cell.swept[i]);
        }
        entry["swept_completed"] = swept;
      }
      margins[kStrategies[s]][kDirections[d].name] = entry;
    }
  }
  return {{"step", options.step},
          {"phase", options.phase},
          {"duration_s", options.duration},
          {"max_N", options.max},
          {"resolution_N", options.resolution},
          {"sweep_N", options.sweep},
          {"margins_N", margins}};
}

int runBenchPush(const BenchPushOptions& options) {
  // A bad file or key is reported here, once, before any worker starts.
  io::WalkSetupOptions walk;
  walk.config = options.config;
  (void)io::buildWalkSetup(walk, kStrategies[0]);
  const std::vector<double> forces = sweptForces(options);
  const int cells = static_cast<int>(kStrategies.size() * kDirections.size());
  std::vector<int> tasks(static_cast<std::size_t>(cells) * (1 + forces.size()));
  for (std::size_t t = 0; t < tasks.size(); ++t) tasks[t] = static_cast<int>(t);
  std::vector<CellResult> results(static_cast<std::size_t>(cells));
  for (CellResult& r : results) r.swept.assign(forces.size(), false);
  std::vector<std::string> errors;
  const campaign::PoolRun run = campaign::runInWorkers(
      tasks, options.jobs, [&](int task) { return runTask(options, forces, task); },
      [&](int task, const std::string& line) {
        if (line.rfind("error: ", 0) == 0) errors.push_back(line);
        if (task < cells) {
          results[static_cast<std::size_t>(task)].margin = line;
        } else {
          const int swept = task - cells;
          results[static_cast<std::size_t>(swept / static_cast<int>(forces.size()))]
              .swept[static_cast<std::size_t>(swept % static_cast<int>(forces.size()))] =
              line == "1";
        }
      },
      [](double) {});
  if (run.interrupted || !run.failures.empty() || !errors.empty()) {
    for (const std::string& e : errors) std::fprintf(stderr, "bench push: %s\n", e.c_str());
    for (const std::string& f : run.failures) std::fprintf(stderr, "bench push: %s\n", f.c_str());
    if (run.interrupted) std::fprintf(stderr, "bench push: interrupted\n");
    return 1;
  }
  if (options.json) {
    std::printf("%s\n", toJson(options, forces, results).dump(1).c_str());
  } else {
    printText(options, forces, results);
  }
  return 0;
}

}  // namespace

void setupBenchPush(CLI::App& push) {
  static BenchPushOptions options;
  push.add_option("--config", options.config, "controller YAML (default: configs/controller.yaml)");
  push.add_option("--step", options.step, "single support pushed, from 0")
      ->check(CLI::Range(0, kMarginSteps - 1))
      ->capture_default_str();
  push.add_option("--phase", options.phase, "fraction of the nominal single support [-]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  push.add_option("--duration", options.duration, "push duration [s]")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  push.add_option("--max", options.max, "largest force bisected or swept [N]")
      ->check(CLI::Range(1.0, 1e4))
      ->capture_default_str();
  push.add_option("--resolution", options.resolution, "bisection's final bracket [N]")
      ->check(CLI::Range(0.1, 1e4))
      ->capture_default_str();
  push.add_option("--sweep", options.sweep,
                  "also walk every SWEEP N up to --max (0: bisection only) [N]")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  push.add_option("--jobs", options.jobs, "worker processes")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  push.add_flag("--json", options.json,
                "Print one JSON object: step, phase, duration_s, max_N, resolution_N, sweep_N, "
                "margins_N.{op,tr}.{forward,backward,left,right}.{bisected_N, completes_at_max, "
                "falls_unpushed, swept_completed}");
  push.callback([] {
    if (runBenchPush(options) != 0) std::exit(1);
  });
}

}  // namespace exorehab::apps
