// Experiment E2 (the stability map) as a campaign over a grid: its cells run on the campaign's
// worker processes (one prepared patient per worker), one record per finished cell
// (DIR/cells/cell-NNNNNN.json, atomic), so a map is resumable, sharded (--shard I/N) and merged
// like a campaign. Configuration-time I/O: allocates and throws.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "exorehab/sim/stability_map.hpp"

namespace exorehab::campaign {

/// Options of one map run.
struct MapRunOptions {
  std::string output;  ///< DIR
  int jobs = 1;
  int shard = 0, shards = 1;
  /// Called in the parent after each cell and about every second: cells done, cells of the run.
  std::function<void(int done, int total)> progress;
};

/// What a map run did.
struct MapRunResult {
  int cells_in_shard = 0;
  int cells_skipped = 0;  ///< already in DIR
  bool interrupted = false;
  std::vector<std::string> failures;
  /// Every cell of the grid in the map's order (strategies, magnitudes, durations); a cell of
  /// another shard, or not yet run, has `done` false.
  std::vector<sim::StabilityCell> cells;
  std::vector<bool> done;
};

/// The map's identity: grid, help cap and what the walks depend on (DIR/map.yaml). A resumed or
/// merged map must have the same.
std::string mapIdentityText(const sim::StabilityMapSetup& setup);

/// Runs the shard's cells not yet in DIR on worker processes, then reads every cell of DIR
/// back. Throws std::invalid_argument for a DIR of another map, or an invalid grid.
MapRunResult runMap(const sim::StabilityMapSetup& setup, const MapRunOptions& options);

/// Joins map directories of one grid into `output` (its cells; map.yaml). Returns the cells as
/// runMap() does. Throws std::invalid_argument when the inputs hold different maps.
MapRunResult mergeMaps(const std::vector<std::string>& inputs, const std::string& output);

/// The map's identity text read back into the grid (strategies, magnitudes, durations) of
/// DIR/map.yaml, for merge. Throws std::invalid_argument.
sim::StabilityMapSetup mapGridFromIdentity(const std::string& text);

}  // namespace exorehab::campaign
