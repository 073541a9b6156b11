// `exorehab map`: experiment E2, the stability map (docs/design.md, "Purpose"). For each strategy
// and each (magnitude, duration) of the square-wave pace, a 10-step walk without help, then with
// the practitioner's light help if it failed. Writes RUN_DIR/map.csv (one row per cell, under a
// temporary name, renamed) and prints the grid. python/plot_map.py draws it.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "cli_common.hpp"
#include "command_registry.hpp"
#include "exorehab/campaign/map_runner.hpp"
#include "exorehab/campaign/worker_pool.hpp"
#include "exorehab/common/atomic_file.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/sim/stability_map.hpp"
#include "walk_setup_options.hpp"

namespace exorehab::apps {
namespace {

/// Off a terminal, a progress line every this many cells (and at the last).
constexpr int kPlainProgressCells = 10;

struct MapOptions {
  std::string strategy = "both";
  std::string magnitudes = "0.4,0.6,0.8,1.0,1.3,1.6";
  std::string durations_ms = "300,600,900";
  WalkSetupOptions setup;
  std::string output;
  int jobs = 0;  // 0: every core
  std::string shard = "0/1";
  std::vector<std::string> merge_inputs;
  std::string merge_output;
};

char symbol(sim::CellOutcome outcome) {
  switch (outcome) {
    case sim::CellOutcome::stable:
      return 'S';
    case sim::CellOutcome::stable_with_help:
      return 'H';
    case sim::CellOutcome::fall:
      return 'F';
    case sim::CellOutcome::infeasible:
      return '.';
  }
  return '?';
}

void writeMapCsv(const std::string& path, const campaign::MapRunResult& map) {
  common::writeFileAtomically(path, [&](std::ostream& out) {
    out << "strategy,magnitude,duration_ms,outcome,steps_completed,steps_completed_alone,"
           "max_help_force_N,mean_single_support_s,max_reference_cop_outside_m\n";
    for (std::size_t i = 0; i < map.cells.size(); ++i) {
      if (!map.done[i]) continue;
      const sim::StabilityCell& c = map.cells[i];
      char line[256];
      std::snprintf(line, sizeof line, "%s,%.6g,%.6g,%s,%d,%d,%.6g,%.6g,%.6g\n",
                    control::toString(c.strategy), c.magnitude, c.duration * 1e3,
                    sim::toString(c.outcome), c.steps_completed, c.steps_completed_alone,
                    c.max_help_force, c.mean_single_support, c.max_reference_cop_outside);
      out << line;
    }
  });
}

// The grid per strategy; a cell of another shard (or not yet run) is '?'.
void printGrid(const campaign::MapRunResult& map, double help_force_cap) {
  std::size_t k = 0;
  while (k < map.cells.size()) {
    const control::Strategy strategy = map.cells[k].strategy;
    std::printf("%s: S stable, H stable only with help (cap %.0f N), F fall, . infeasible%s\n",
                control::toString(strategy), help_force_cap,
                std::count(map.done.begin(), map.done.end(), false) > 0 ? ", ? not run here" : "");
    std::vector<double> durations;
    for (std::size_t j = k;
         j < map.cells.size() && map.cells[j].magnitude == map.cells[k].magnitude &&
         map.cells[j].strategy == strategy;
         ++j) {
      durations.push_back(map.cells[j].duration);
    }
    std::printf("%10s", "ratio\\ms");
    for (const double d : durations) std::printf(" %6.0f", d * 1e3);
    std::printf("\n");
    while (k < map.cells.size() && map.cells[k].strategy == strategy) {
      std::printf("%10.2f", map.cells[k].magnitude);
      for (std::size_t j = 0; j < durations.size(); ++j, ++k) {
        std::printf(" %6c", map.done[k] ? symbol(map.cells[k].outcome) : '?');
      }
      std::printf("\n");
    }
  }
}

void runMapCommand(const MapOptions& options) {
  sim::StabilityMapSetup map;
  if (options.strategy == "both") {
    map.strategies = {control::Strategy::time_rescaling, control::Strategy::online_planning};
  } else {
    try {
      map.strategies = {io::parseStrategy(options.strategy)};
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--strategy: ") + e.what() + " (or 'both')");
    }
  }
  map.magnitudes = sim::parsePositiveList(options.magnitudes, "--magnitudes");
  std::vector<double> durations_ms = sim::parsePositiveList(options.durations_ms, "--durations");
  for (const double d : durations_ms) map.durations.push_back(d * 1e-3);
  map.walk = buildWalkSetup(options.setup, "op");  // strategy set per cell
  if (options.setup.help_force) {
    if (!(*options.setup.help_force > 0.0)) {
      throw std::invalid_argument("--help-force: the map's help cap must be > 0 [N]");
    }
    map.help_force_cap = *options.setup.help_force;
  } else {
    map.help_force_cap = map.walk.simulator.practitioner.force_cap;
  }
  checkOutputDirectory(options.output);
  campaign::MapRunOptions run;
  run.output = options.output;
  if (options.jobs < 0) throw std::invalid_argument("--jobs: expected N >= 1 (0: every core)");
  run.jobs = options.jobs == 0 ? campaign::availableCores() : options.jobs;
  std::tie(run.shard, run.shards) = parseShard(options.shard);
  // On a terminal, one line rewritten in place; otherwise (a log file, CI) plain lines, one per
  // tenth of the grid, not a carriage return per cell.
  const bool terminal = ::isatty(2) != 0;
  int printed = -1;
  run.progress = [terminal, &printed](int done, int total) {
    if (terminal) {
      std::fprintf(stderr, "\r%d/%d cells", done, total);
    } else if (done != printed && (done == total || done % kPlainProgressCells == 0)) {
      std::fprintf(stderr, "map: %d/%d cells\n", done, total);
    }
    printed = done;
  };
  const campaign::MapRunResult result = campaign::runMap(map, run);
  if (terminal) std::fprintf(stderr, "\n");
  for (const std::string& failure : result.failures) {
    std::fprintf(stderr, "map: %s\n", failure.c_str());
  }
  if (result.interrupted) {
    std::fprintf(stderr,
                 "map: interrupted; finished cells are kept in %s/cells: run the same "
                 "command again to resume\n",
                 options.output.c_str());
    std::exit(130);
  }
  const std::string path = (std::filesystem::path(options.output) / "map.csv").string();
  writeMapCsv(path, result);
  printGrid(result, map.help_force_cap);
  if (result.cells_skipped > 0) {
    std::printf("resumed: %d of %d cells were already done\n", result.cells_skipped,
                result.cells_in_shard);
  }
  std::printf("wrote %s (%ld cells)\n", path.c_str(),
              static_cast<long>(std::count(result.done.begin(), result.done.end(), true)));
  if (!result.failures.empty()) std::exit(1);
}

void runMapMerge(const std::vector<std::string>& inputs, const std::string& output) {
  checkOutputDirectory(output);
  const campaign::MapRunResult result = campaign::mergeMaps(inputs, output);
  const std::string path = (std::filesystem::path(output) / "map.csv").string();
  writeMapCsv(path, result);
  const std::string identity = [&] {
    std::ifstream in(std::filesystem::path(output) / "map.yaml");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }();
  printGrid(result, campaign::mapGridFromIdentity(identity).help_force_cap);
  std::printf("wrote %s\n", path.c_str());
}

void setupMap(CLI::App& sub) {
  auto options = std::make_shared<MapOptions>();
  sub.add_option("--strategy", options->strategy, "op, tr or both")->capture_default_str();
  sub.add_option("--magnitudes", options->magnitudes,
                 "square-wave ratios to the nominal path speed, comma-separated")
      ->capture_default_str();
  sub.add_option("--durations", options->durations_ms,
                 "square-wave durations from each take-off [ms], comma-separated")
      ->capture_default_str();
  addWalkSetupOptions(sub, options->setup);
  sub.get_option("--help-force")
      ->description(
          "saturation of the practitioner's help in the second walk of a cell that failed "
          "alone [N] (default: the simulator YAML's practitioner.force_cap, 20); the help "
          "follows the YAML's practitioner.mode (tipping by default: only while the robot "
          "starts to tip)");
  sub.add_option("-o,--output", options->output,
                 "directory for map.csv and the cells (created; an existing one of the same map "
                 "is resumed)");
  sub.add_option("--jobs", options->jobs, "worker processes (default 0: every core)")
      ->capture_default_str();
  sub.add_option("--shard", options->shard,
                 "run only the cells i with i % N == I, as I/N (0 <= I < N)")
      ->capture_default_str();
  CLI::App* merge = sub.add_subcommand("merge", "join map directories (shards) into one");
  merge->add_option("inputs", options->merge_inputs, "map directories of one grid")->required();
  merge->add_option("-o,--output", options->merge_output, "merged directory")->required();
  merge->callback([options] { runMapMerge(options->merge_inputs, options->merge_output); });
  sub.require_subcommand(0, 1);
  sub.callback([options, merge] {
    if (merge->parsed()) return;
    if (options->output.empty()) throw std::invalid_argument("map: -o DIR is required");
    runMapCommand(*options);
  });
}

const RegisterCommand registered{
    {"map", "E2 stability map: square-wave paces x strategies, with and without help", setupMap}};

}  // namespace
}  // namespace exorehab::apps
