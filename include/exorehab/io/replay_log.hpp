// RUN_DIR/replay.csv of `exorehab walk`: the plant's configuration over the walk, what
// `exorehab render` draws a saved run from (with RUN_DIR/plant.xml, the plant's MJCF, and the
// overlays of RUN_DIR/log.csv).
//
// replay.csv: a header line, then one row every `period` of simulated time (the first tick, every
// tick whose time passes the next multiple of the period, and the last tick): time [s];
// pelvis_x, pelvis_y, pelvis_z [m] (world frame); pelvis_qw, pelvis_qx, pelvis_qy, pelvis_qz [-]
// (unit quaternion); then the 12 joint angles [rad] in model order ("left_hip_flexion", ...).
// Numbers in shortest round-trip form: the configuration reads back bit-exact.
//
// Not on the real-time path: allocates and throws.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::io {

/// Sampling period of replay.csv [s]: 200 frames per simulated second, so a video slowed down
/// to --speed 0.15 at 30 frames per second still shows a new configuration in every frame.
inline constexpr double kReplayPeriod = 0.005;

/// One plant configuration (sim::kPlantConfigurationSize coordinates).
using PlantConfiguration = Eigen::Matrix<double, sim::kPlantConfigurationSize, 1>;

/// The configurations of a walk, in time order.
struct ReplayTrajectory {
  std::vector<double> time;                       ///< [s], increasing
  std::vector<PlantConfiguration> configuration;  ///< q at each time [m, -, rad]

  /// Index of the last sample at or before `t` (0 before the first) [s]. Cost O(log n).
  std::size_t sampleAt(double t) const;
};

/// Column names of replay.csv, in order.
std::vector<std::string> replayColumns();

/// The rows of `result` (its tick log, keep_log) sampled every `period` [s], written to `path`
/// atomically. Throws std::invalid_argument without rows or for a period <= 0.
void writeReplayFile(const sim::WalkResult& result, const std::string& path,
                     double period = kReplayPeriod);

/// Reads replay.csv at `path`. Throws std::runtime_error naming the file and line when it is
/// missing, its header is not replayColumns(), a row has the wrong number of fields, a field is
/// not a finite number or times do not increase.
ReplayTrajectory readReplayFile(const std::string& path);

}  // namespace exorehab::io
