// A saved walk as `exorehab render` draws it: the plant's MJCF (RUN_DIR/plant.xml), its
// configuration over time (RUN_DIR/replay.csv, include/exorehab/io/replay_log.hpp) and, per
// control tick, what the overlays show (RUN_DIR/log.csv, include/exorehab/io/walk_log.hpp).
// Outside exorehab::core and the real-time path: reads files, allocates, throws.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "exorehab/control/walk_controller.hpp"
#include "exorehab/io/replay_log.hpp"
#include "exorehab/lip/support_polygon.hpp"

namespace exorehab::render {

/// What the overlays of one frame show, from one row of log.csv (world frame, on the ground).
struct WalkOverlay {
  double time = 0.0;                                  ///< [s]
  Eigen::Vector2d com = Eigen::Vector2d::Zero();      ///< estimated CoM [m]
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();      ///< estimated DCM xi [m]
  Eigen::Vector2d cop_ref = Eigen::Vector2d::Zero();  ///< reference CoP u* [m]
  Eigen::Vector2d cop_cmd = Eigen::Vector2d::Zero();  ///< commanded CoP u_d [m]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();      ///< measured CoP [m]
  lip::SupportPolygon polygon{};                      ///< support polygon [m]
  double target_velocity = 0.0;                       ///< patient's pace v_t [rad/s]
  double granted_velocity = 0.0;                      ///< granted sigma*' [rad/s]
  int step = -1;                                      ///< single support's index, -1 in DS
  bool single_support = false;
};

/// The overlay of a tick of a running walk (the same quantities log.csv records).
WalkOverlay overlayOf(const control::TickLog& log);

/// A walk to draw.
struct WalkReplay {
  std::string plant_mjcf;             ///< the simulated patient-exoskeleton
  io::ReplayTrajectory trajectory;    ///< its configuration over time
  std::vector<WalkOverlay> overlays;  ///< one per control tick, in time order
  std::string title;                  ///< e.g. "op, pace nominal" (from summary.json)

  /// Simulated duration covered by the trajectory [s].
  double duration() const { return trajectory.time.back() - trajectory.time.front(); }
  /// The overlay of the last tick at or before `t` [s]. Cost O(log n).
  const WalkOverlay& overlayAt(double t) const;
};

/// The overlays of log.csv at `path`, read by column name (a log without one of the columns
/// used, a row of the wrong width or a field that is not a number throws std::runtime_error
/// naming the file, line and column).
std::vector<WalkOverlay> readWalkOverlays(const std::string& path);

/// Loads RUN_DIR: plant.xml, replay.csv, log.csv and summary.json (strategy and pace for the
/// title). A missing file throws std::runtime_error saying which and that `exorehab walk` writes
/// it (runs saved before replay.csv existed cannot be replayed: walk them again).
WalkReplay loadWalkReplay(const std::string& run_dir);

}  // namespace exorehab::render
