// Convex support polygon of the feet on the ground, fixed capacity (two rectangular soles).
#pragma once

#include <Eigen/Core>
#include <array>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// Convex hull of at most kCapacity points, counter-clockwise. No allocation.
struct SupportHull {
  static constexpr int kCapacity = 8;
  std::array<Eigen::Vector2d, kCapacity> vertex{};
  int count = 0;
};

/// Hull of `count` points (<= kCapacity) by Andrew's monotone chain. Cost: O(n^2), n <= 8.
SupportHull convexHull(const Eigen::Vector2d* points, int count) noexcept;

/// The point of the hull nearest to p: p itself when inside [m]. Cost: O(vertices).
Eigen::Vector2d projectOntoHull(const SupportHull& hull, const Eigen::Vector2d& p) noexcept;

/// Whether p lies in the hull (boundary included); false for fewer than 3 vertices.
/// Cost: O(vertices).
bool hullContains(const SupportHull& hull, const Eigen::Vector2d& p) noexcept;

/// Half-width [m] of the widest rectangle {origin + a axis + b axis_perp : -back <= a <= front,
/// |b| <= half-width} inside the hull (axis a unit vector; back, front [m]); 0 when not even
/// the segment fits. Bisection to 1e-12 m. Cost: O(40 x vertices).
double widestRectangleHalfWidth(const SupportHull& hull, const Eigen::Vector2d& origin,
                                const Eigen::Vector2d& axis, double back, double front) noexcept;

/// How far a sole's rectangle is shrunk [m]: at the toe and the heel (forward, along x) and at
/// its inner and outer edges (lateral, along y).
struct SoleMargin {
  double forward = 0.0;  ///< [m]
  double lateral = 0.0;  ///< [m]
};

/// A sole's rectangle (sole frame) placed at `origin` and shrunk by `margin` (forward at the toe
/// and the heel, lateral at both edges; world-aligned soles on flat ground) [m].
planning::SupportPolygon placedSole(const planning::SupportPolygon& sole,
                                    const Eigen::Vector3d& origin, SoleMargin margin) noexcept;

/// c = p + R (x_mid, y_mid, 0): the centre of the sole's rectangle (sole frame) at `hold`,
/// horizontal [m, world]. The sole frame sits under the ankle, not at this centre. O(1).
Eigen::Vector2d soleCentre(const planning::SupportPolygon& sole,
                           const FramePlacement& hold) noexcept;

/// The smallest rectangle holding both [m].
planning::SupportPolygon boundingBox(const planning::SupportPolygon& a,
                                     const planning::SupportPolygon& b) noexcept;

/// The point of the rectangle nearest to p: p itself when inside [m].
Eigen::Vector2d clampToPolygon(const Eigen::Vector2d& p,
                               const planning::SupportPolygon& u) noexcept;

}  // namespace exorehab::control
