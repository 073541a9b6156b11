#include "exorehab/sim/stability_map.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace exorehab::sim {
namespace {

void checkPositive(double value, const std::string& what) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument("stability map: " + what + " must be > 0, got " +
                                std::to_string(value));
  }
}

double mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

}  // namespace

const char* toString(CellOutcome outcome) noexcept {
  switch (outcome) {
    case CellOutcome::stable:
      return "stable";
    case CellOutcome::stable_with_help:
      return "stable_with_help";
    case CellOutcome::fall:
      return "fall";
    case CellOutcome::infeasible:
      return "infeasible";
  }
  return "infeasible";
}

bool squareExceedsPath(double magnitude, double duration, double single_support) noexcept {
  return magnitude * duration > single_support;
}

StabilityCell runStabilityCell(const WalkSetup& walk, control::Strategy strategy, double magnitude,
                               double duration, double help_force_cap,
                               const PreparedWalk* prepared) {
  checkPositive(magnitude, "magnitude");
  checkPositive(duration, "duration");
  checkPositive(help_force_cap, "help force cap");
  StabilityCell cell;
  cell.strategy = strategy;
  cell.magnitude = magnitude;
  cell.duration = duration;
  if (squareExceedsPath(magnitude, duration, walk.gait.timing.single_support)) {
    cell.outcome = CellOutcome::infeasible;
    return cell;
  }
  WalkSetup setup = walk;
  setup.controller.strategy = strategy;
  setup.pace.kind = PaceProfile::Kind::square;
  setup.pace.magnitude = magnitude;
  setup.pace.duration = duration;
  setup.keep_log = false;
  setup.simulator.practitioner.enabled = false;
  std::shared_ptr<const PreparedWalk> own;
  if (!prepared) {
    own = prepareWalk(setup);
    prepared = own.get();
  }
  const WalkResult alone = runWalk(*prepared, setup);
  cell.steps_completed_alone = alone.steps_completed;
  const WalkResult* deciding = &alone;
  WalkResult helped;
  if (alone.completed) {
    cell.outcome = CellOutcome::stable;
  } else {
    setup.simulator.practitioner.enabled = true;
    setup.simulator.practitioner.force_cap = help_force_cap;
    helped = runWalk(*prepared, setup);
    deciding = &helped;
    cell.outcome = helped.completed ? CellOutcome::stable_with_help : CellOutcome::fall;
    cell.max_help_force = helped.max_help_force;
  }
  cell.steps_completed = deciding->steps_completed;
  cell.mean_single_support = mean(deciding->single_support_durations);
  cell.max_reference_cop_outside = deciding->max_reference_cop_outside;
  return cell;
}

std::vector<StabilityCell> runStabilityMap(
    const StabilityMapSetup& setup, const std::function<void(const StabilityCell&)>& progress) {
  if (setup.strategies.empty() || setup.magnitudes.empty() || setup.durations.empty()) {
    throw std::invalid_argument("stability map: needs at least one strategy, magnitude, duration");
  }
  for (const double m : setup.magnitudes) checkPositive(m, "magnitude");
  for (const double d : setup.durations) checkPositive(d, "duration");
  checkPositive(setup.help_force_cap, "help force cap");
  std::vector<StabilityCell> cells;
  cells.reserve(setup.strategies.size() * setup.magnitudes.size() * setup.durations.size());
  const std::shared_ptr<const PreparedWalk> prepared = prepareWalk(setup.walk);
  for (const control::Strategy strategy : setup.strategies) {
    for (const double magnitude : setup.magnitudes) {
      for (const double duration : setup.durations) {
        cells.push_back(runStabilityCell(setup.walk, strategy, magnitude, duration,
                                         setup.help_force_cap, prepared.get()));
        if (progress) progress(cells.back());
      }
    }
  }
  return cells;
}

}  // namespace exorehab::sim
