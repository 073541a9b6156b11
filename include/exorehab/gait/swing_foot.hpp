// The swing foot's motion and the feet placements over the walk (docs/design.md, "Gait").
#pragma once

#include <Eigen/Core>

#include "exorehab/gait/footstep_plan.hpp"

namespace exorehab::gait {

/// Position [m] and velocity [m/s] of one sole frame in the world. Soles stay parallel to the
/// ground with the world's orientation throughout, so no orientation is carried.
struct FootState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

/// Both feet at one instant.
struct FeetState {
  FootState left;
  FootState right;
  const FootState& operator[](SupportSide side) const noexcept {
    return side == SupportSide::left ? left : right;
  }
};

/// Swing from `from` to `to` [m] over `duration` [s], at time t [s] since take-off (clamped),
/// with r = t / duration: horizontally p = from + (to - from) m(r), m(r) = 10 r^3 - 15 r^4 + 6 r^5;
/// vertically z = h (r / r*)^a ((1 - r) / (1 - r*))^3 with a = 3 r* / (1 - r*), which peaks at
/// z(r*) = h, the clearance [m], r* = lift_peak in [0.5, 1). Velocity and acceleration vanish
/// at take-off and touch-down. O(1).
FootState swingFoot(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double clearance,
                    double lift_peak, double duration, double time) noexcept;

/// Both feet of the plan at time t [s]: on their footprints, except the swing foot of a
/// single-support phase. O(log #phases).
FeetState feetAt(const FootstepPlan& plan, const SwingParameters& swing, double time) noexcept;

}  // namespace exorehab::gait
