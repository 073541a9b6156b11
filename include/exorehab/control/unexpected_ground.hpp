// Ground higher than planned (docs/safety.md, hazard `unexpected_ground`): the gait is planned on
// a flat floor, so that every swing sole lands level with its support sole at its path's end. A
// swing sole that carries the touch-down force before its path ends, clearly above that level,
// has met higher ground (a bump, a step up): going on down to the path's end would drive the leg
// into it and lift the body off the support sole. The single support ends there, the sole is
// held where it stands, and the walk stops safely on both feet.
#pragma once

#include "exorehab/control/robot_model.hpp"
#include "exorehab/lip/support_polygon.hpp"

namespace exorehab::control {

/// Thresholds (configs/controller.yaml, `unexpected_ground`).
struct UnexpectedGroundConfig {
  bool enabled = true;
  /// A touch-down on higher ground counts from this share of the swing path on [-] (earlier, a
  /// loaded swing sole is a stumble, not a landing).
  double min_path_share = 0.6;
  /// The sole's lowest corner must be this far above the expected landing height [m]: the
  /// leg odometry's drift and a sole's rolling stay within a few millimetres on flat ground.
  double min_height = 0.005;
  /// The landed sole is held this far below where it stands [m], so that it stays loaded
  /// despite the odometry's millimetres of error (0 and 5 mm both stop every bump case of the
  /// bump-only campaign, docs/faults.md).
  double press_depth = 0.005;
  /// The stop that follows rests over the other sole, the one on the expected ground: its rest
  /// point at that sole's point (inside the margin) nearest the usual rest, the CoP kept on it. The
  /// raised sole's real support is only what of it stands on the bump, which the controller does
  /// not know (README, "A stop that rests on the flat sole").
  bool rest_on_flat_sole = true;
};

/// Height of the lowest corner of the sole rectangle `shape` (sole frame: x forward, y left)
/// placed at `sole` (world) [m]: min over the corners c of (p + R c)_z. Cost: a few flops.
double lowestCornerHeight(const FramePlacement& sole, const lip::SupportPolygon& shape) noexcept;

/// Whether the swing sole has landed on ground higher than expected: it carries the touch-down
/// force (`touched`), the path is at least min_path_share done (`path_share` = sigma* / L_max)
/// and not over, and its lowest corner is more than min_height above `expected_height`, the
/// support sole's [m].
bool raisedTouchDown(const UnexpectedGroundConfig& config, double path_share, bool touched,
                     double lowest_corner_height, double expected_height) noexcept;

}  // namespace exorehab::control
