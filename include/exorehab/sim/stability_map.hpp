// Experiment E2 (docs/design.md, "Purpose"): the stability map. The patient is replaced by a
// pre-recorded pace, a square wave in every step (ratio `magnitude` to the nominal speed over
// the first `duration` of each single support), on a grid of magnitudes x durations, for each
// strategy; every cell is a 10-step straight walk, classified as stable, stable only with the
// practitioner's light help, a fall, or infeasible (the patient would finish the swing path
// before the square ends: sigma* would exceed L_max; no walk is run).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::sim {

enum class CellOutcome { stable, stable_with_help, fall, infeasible };

/// "stable", "stable_with_help", "fall", "infeasible".
const char* toString(CellOutcome outcome) noexcept;

/// One cell of the map.
struct StabilityCell {
  control::Strategy strategy = control::Strategy::online_planning;
  double magnitude = 1.0;  ///< ratio to the nominal path speed [-]
  double duration = 0.0;   ///< of the square, from each take-off [s]
  CellOutcome outcome = CellOutcome::infeasible;
  int steps_completed = 0;                 ///< of the deciding walk (with help when it was needed)
  int steps_completed_alone = 0;           ///< of the walk without help
  double max_help_force = 0.0;             ///< [N], 0 unless the help was needed
  double mean_single_support = 0;          ///< of the deciding walk [s]
  double max_reference_cop_outside = 0.0;  ///< [m], deciding walk
};

/// The grid and the walk every cell starts from.
struct StabilityMapSetup {
  WalkSetup walk;  ///< patient, gait, controller, simulator (its practitioner is overridden)
  std::vector<control::Strategy> strategies;
  std::vector<double> magnitudes;  ///< [-], > 0
  std::vector<double> durations;   ///< [s], > 0
  double help_force_cap = 20.0;    ///< practitioner's saturation when help is tried [N], > 0
};

/// Whether the patient of a square wave reaches the end of the swing path before the square
/// ends: magnitude x duration > single_support (the nominal single-support duration [s]).
bool squareExceedsPath(double magnitude, double duration, double single_support) noexcept;

/// One cell: infeasible without a walk when squareExceedsPath(); otherwise a walk without
/// help, and when it fails, the same walk with the practitioner's help. Throws
/// std::invalid_argument on a non-positive magnitude, duration or cap. `prepared`, when given,
/// is the walk's prepared patient (prepareWalk(walk)), shared by the cells of a map.
StabilityCell runStabilityCell(const WalkSetup& walk, control::Strategy strategy, double magnitude,
                               double duration, double help_force_cap,
                               const PreparedWalk* prepared = nullptr);

/// Every cell, strategies outermost, then magnitudes, then durations; `progress` (if set) is
/// called after each cell. Throws std::invalid_argument on an empty or invalid grid, before
/// any walk.
std::vector<StabilityCell> runStabilityMap(
    const StabilityMapSetup& setup,
    const std::function<void(const StabilityCell&)>& progress = nullptr);

}  // namespace exorehab::sim
