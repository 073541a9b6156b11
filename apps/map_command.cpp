// `exorehab map`: experiment E2, the stability map (SYSTEM.md section 7). For each strategy and
// each (magnitude, duration) of the square-wave pace, a 10-step walk without help, then with the
// practitioner's light help if it failed. Writes RUN_DIR/map.csv (one row per cell, under a
// temporary name, renamed) and prints the grid. python/plot_map.py draws it.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_registry.hpp"
#include "exorehab/io/atomic_file.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/sim/stability_map.hpp"
#include "walk_setup_options.hpp"

namespace exorehab::apps {
namespace {

struct MapOptions {
  std::string strategy = "both";
  std::string magnitudes = "0.4,0.6,0.8,1.0,1.3,1.6";
  std::string durations_ms = "300,600,900";
  WalkSetupOptions setup;
  std::string output;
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

  const std::size_t total = map.strategies.size() * map.magnitudes.size() * map.durations.size();
  std::size_t done = 0;
  const std::vector<sim::StabilityCell> cells =
      sim::runStabilityMap(map, [&](const sim::StabilityCell& c) {
        ++done;
        std::fprintf(stderr, "\r%zu/%zu cells", done, total);
        (void)c;
      });
  std::fprintf(stderr, "\n");

  std::filesystem::create_directories(options.output);
  const std::string path = (std::filesystem::path(options.output) / "map.csv").string();
  io::writeFileAtomically(path, [&](std::ostream& out) {
    out << "strategy,magnitude,duration_ms,outcome,steps_completed,steps_completed_alone,"
           "max_help_force_N,mean_single_support_s,max_reference_cop_outside_m\n";
    for (const sim::StabilityCell& c : cells) {
      char line[256];
      std::snprintf(line, sizeof line, "%s,%.6g,%.6g,%s,%d,%d,%.6g,%.6g,%.6g\n",
                    control::toString(c.strategy), c.magnitude, c.duration * 1e3,
                    sim::toString(c.outcome), c.steps_completed, c.steps_completed_alone,
                    c.max_help_force, c.mean_single_support, c.max_reference_cop_outside);
      out << line;
    }
  });

  std::size_t k = 0;
  for (const control::Strategy strategy : map.strategies) {
    std::printf("%s: S stable, H stable only with help (cap %.0f N), F fall, . infeasible\n",
                control::toString(strategy), map.help_force_cap);
    std::printf("%10s", "ratio\\ms");
    for (const double d : durations_ms) std::printf(" %6.0f", d);
    std::printf("\n");
    for (const double magnitude : map.magnitudes) {
      std::printf("%10.2f", magnitude);
      for (std::size_t j = 0; j < map.durations.size(); ++j) {
        std::printf(" %6c", symbol(cells[k++].outcome));
      }
      std::printf("\n");
    }
  }
  std::printf("wrote %s (%zu cells)\n", path.c_str(), cells.size());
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
  sub.add_option("-o,--output", options->output, "directory for map.csv (created if needed)")
      ->required();
  sub.callback([options] { runMapCommand(*options); });
}

const RegisterCommand registered{
    {"map", "E2 stability map: square-wave paces x strategies, with and without help", setupMap}};

}  // namespace
}  // namespace exorehab::apps
