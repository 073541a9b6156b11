#include "exorehab/campaign/map_runner.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/campaign/worker_pool.hpp"
#include "exorehab/common/atomic_file.hpp"
#include "exorehab/common/yaml_tree.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/simulator_config.hpp"
#include "exorehab/model/mjcf.hpp"

namespace exorehab::campaign {
namespace fs = std::filesystem;
namespace {

using Json = nlohmann::ordered_json;
constexpr double kMillisecondsPerSecond = 1e3;

// FNV-1a, 64 bits, as hexadecimal: a portable fingerprint of a text.
std::string fingerprint(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string list(const std::vector<double>& values, double scale) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += common::formatNumber(values[i] * scale);
  }
  return out + "]";
}

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string cellPath(const std::string& dir, std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "cell-%06zu.json", index);
  return (fs::path(dir) / "cells" / name).string();
}

// The cells in the map's order.
std::vector<sim::StabilityCell> gridCells(const sim::StabilityMapSetup& setup) {
  std::vector<sim::StabilityCell> cells;
  for (const control::Strategy strategy : setup.strategies) {
    for (const double magnitude : setup.magnitudes) {
      for (const double duration : setup.durations) {
        sim::StabilityCell cell;
        cell.strategy = strategy;
        cell.magnitude = magnitude;
        cell.duration = duration;
        cells.push_back(cell);
      }
    }
  }
  return cells;
}

Json cellJson(const sim::StabilityCell& c) {
  return {{"strategy", control::toString(c.strategy)},
          {"magnitude", c.magnitude},
          {"duration_s", c.duration},
          {"outcome", sim::toString(c.outcome)},
          {"steps_completed", c.steps_completed},
          {"steps_completed_alone", c.steps_completed_alone},
          {"max_help_force_N", c.max_help_force},
          {"mean_single_support_s", c.mean_single_support},
          {"max_reference_cop_outside_m", c.max_reference_cop_outside}};
}

sim::CellOutcome outcomeFromName(const std::string& name) {
  for (const sim::CellOutcome o : {sim::CellOutcome::stable, sim::CellOutcome::stable_with_help,
                                   sim::CellOutcome::fall, sim::CellOutcome::infeasible}) {
    if (name == sim::toString(o)) return o;
  }
  throw std::invalid_argument("map cell: unknown outcome '" + name + "'");
}

// Reads the cell file into `cell` (whose grid position is already set); false if unreadable.
bool readCell(const std::string& path, sim::StabilityCell& cell) {
  std::ifstream in(path);
  if (!in) return false;
  try {
    const Json j = Json::parse(in);
    cell.outcome = outcomeFromName(j.at("outcome").get<std::string>());
    cell.steps_completed = j.at("steps_completed").get<int>();
    cell.steps_completed_alone = j.at("steps_completed_alone").get<int>();
    cell.max_help_force = j.at("max_help_force_N").get<double>();
    cell.mean_single_support = j.at("mean_single_support_s").get<double>();
    cell.max_reference_cop_outside = j.at("max_reference_cop_outside_m").get<double>();
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

MapRunResult readCells(const std::string& dir, const sim::StabilityMapSetup& setup) {
  MapRunResult result;
  result.cells = gridCells(setup);
  result.done.assign(result.cells.size(), false);
  for (std::size_t i = 0; i < result.cells.size(); ++i) {
    result.done[i] = readCell(cellPath(dir, i), result.cells[i]);
  }
  return result;
}

void claimDirectory(const std::string& dir, const std::string& identity) {
  fs::create_directories(fs::path(dir) / "cells");
  const fs::path path = fs::path(dir) / "map.yaml";
  if (fs::exists(path)) {
    if (readText(path) != identity) {
      throw std::invalid_argument("-o " + dir +
                                  ": holds another map (its map.yaml differs: grid, help cap or "
                                  "walk configuration); choose another directory");
    }
    return;
  }
  common::writeFileAtomically(path.string(), [&identity](std::ostream& out) { out << identity; });
}

}  // namespace

std::string mapIdentityText(const sim::StabilityMapSetup& setup) {
  std::string strategies = "[";
  for (std::size_t i = 0; i < setup.strategies.size(); ++i) {
    if (i > 0) strategies += ", ";
    strategies += control::toString(setup.strategies[i]);
  }
  const sim::WalkSetup& w = setup.walk;
  const std::string walk =
      io::controllerConfigToYaml(w.controller) + io::simulatorConfigToYaml(w.simulator) +
      model::generateMjcf(w.controller_model) + model::generateMjcf(w.plant_model) +
      std::to_string(w.gait.footsteps.steps);
  return "# stability map (exorehab map): its grid and the fingerprint of its walks\n"
         "strategies: " +
         strategies + "]\n" + "magnitudes: " + list(setup.magnitudes, 1.0) + "\n" +
         "durations_ms: " + list(setup.durations, kMillisecondsPerSecond) + "\n" +
         "help_force_cap_N: " + common::formatNumber(setup.help_force_cap) + "\n" +
         "walk_fingerprint: \"" + fingerprint(walk) + "\"\n";
}

sim::StabilityMapSetup mapGridFromIdentity(const std::string& text) {
  const YAML::Node root = common::parseYaml(text, "map.yaml");
  sim::StabilityMapSetup setup;
  try {
    for (const YAML::Node& s : root["strategies"]) {
      setup.strategies.push_back(s.as<std::string>() == "tr" ? control::Strategy::time_rescaling
                                                             : control::Strategy::online_planning);
    }
    for (const YAML::Node& m : root["magnitudes"]) setup.magnitudes.push_back(m.as<double>());
    for (const YAML::Node& d : root["durations_ms"]) {
      setup.durations.push_back(d.as<double>() / kMillisecondsPerSecond);
    }
    setup.help_force_cap = root["help_force_cap_N"].as<double>();
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(std::string("map.yaml: ") + e.what());
  }
  return setup;
}

MapRunResult runMap(const sim::StabilityMapSetup& setup, const MapRunOptions& options) {
  if (setup.strategies.empty() || setup.magnitudes.empty() || setup.durations.empty()) {
    throw std::invalid_argument("stability map: needs at least one strategy, magnitude, duration");
  }
  const std::string identity = mapIdentityText(setup);
  claimDirectory(options.output, identity);
  const std::vector<sim::StabilityCell> grid = gridCells(setup);
  const std::vector<int> shard =
      shardCases(static_cast<int>(grid.size()), options.shard, options.shards);
  MapRunResult before = readCells(options.output, setup);
  std::vector<int> pending;
  for (const int i : shard) {
    if (!before.done[static_cast<std::size_t>(i)]) pending.push_back(i);
  }
  std::shared_ptr<const sim::PreparedWalk> prepared;  // one per worker, built at its first cell
  int finished = 0;
  const auto work = [&](int index) {
    const sim::StabilityCell& at = grid[static_cast<std::size_t>(index)];
    if (!prepared) prepared = sim::prepareWalk(setup.walk);
    const sim::StabilityCell cell = sim::runStabilityCell(
        setup.walk, at.strategy, at.magnitude, at.duration, setup.help_force_cap, prepared.get());
    const std::string text = cellJson(cell).dump() + "\n";
    common::writeFileAtomically(cellPath(options.output, static_cast<std::size_t>(index)),
                                [&text](std::ostream& out) { out << text; });
    return std::string(sim::toString(cell.outcome));
  };
  const PoolRun run = runInWorkers(
      pending, options.jobs, work, [&](int, const std::string&) { ++finished; },
      [&](double) {
        if (options.progress) options.progress(finished, static_cast<int>(pending.size()));
      });
  MapRunResult result = readCells(options.output, setup);
  result.cells_in_shard = static_cast<int>(shard.size());
  result.cells_skipped = static_cast<int>(shard.size() - pending.size());
  result.interrupted = run.interrupted;
  result.failures = run.failures;
  for (const int i : pending) {
    if (!run.interrupted && !result.done[static_cast<std::size_t>(i)]) {
      result.failures.push_back("cell " + std::to_string(i) + " has no record");
    }
  }
  return result;
}

MapRunResult mergeMaps(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.empty()) throw std::invalid_argument("map merge: no input directory");
  const std::string identity = readText(fs::path(inputs.front()) / "map.yaml");
  if (identity.empty()) {
    throw std::invalid_argument("map merge: " + inputs.front() + " holds no map.yaml");
  }
  const sim::StabilityMapSetup grid = mapGridFromIdentity(identity);
  claimDirectory(output, identity);
  for (const std::string& dir : inputs) {
    if (readText(fs::path(dir) / "map.yaml") != identity) {
      throw std::invalid_argument("map merge: " + dir + "/map.yaml differs from " + inputs.front() +
                                  "/map.yaml (not the same map)");
    }
    const MapRunResult part = readCells(dir, grid);
    for (std::size_t i = 0; i < part.cells.size(); ++i) {
      if (!part.done[i]) continue;
      const std::string text = readText(cellPath(dir, i));
      common::writeFileAtomically(cellPath(output, i), [&text](std::ostream& out) { out << text; });
    }
  }
  MapRunResult result = readCells(output, grid);
  result.cells_in_shard = static_cast<int>(result.cells.size());
  return result;
}

}  // namespace exorehab::campaign
