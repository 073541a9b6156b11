// Step adaptation (docs/design.md, "Step adaptation"): when the measured DCM has left its
// reference by more than the ankle and the admittance can correct, the swing sole lands where
// the error carries the DCM (the capture-point argument: a foot placed under the displaced DCM
// leaves the next step the relation to its support that it was planned with), within the reach
// the leg allows. The offset is phased into the swing leg's joint-space path along the path, so
// that the sole ends at the moved landing; after an adapted step the next path starts moved by
// minus that offset (the new support landed moved, the sole now swinging did not) and blends
// back to the nominal path.
#pragma once

#include <Eigen/Core>

#include "exorehab/control/sensor_readings.hpp"

namespace exorehab::control {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// Gains and limits (configs/controller.yaml, `step_adaptation`). Straight walks along world x.
/// Off by default: on, it raises the forward push margin (350 N to 378 N) and leaves OP's
/// campaigns as they are, but one square-pace walk of the behaviour set then stops safely and
/// TR loses on the fault campaign (README, "Push margin"). The limits below are those measured.
struct StepAdaptationConfig {
  bool enabled = false;
  /// k: landing offset per metre of DCM error beyond the deadband [-].
  double gain = 1.0;
  /// d: |xi - xi*| up to this is left to the admittance [m]. A nominal walk stays within 1.6 cm
  /// forward and 1.8 cm sideways; at 2 cm one walk of the robustness set fell, at 4 cm the
  /// forward push margin gained less (369 N against 378 N).
  double deadband = 0.03;
  double max_forward = 0.10;   ///< largest offset toward +x [m]
  double max_backward = 0.10;  ///< toward -x [m]
  /// Away from the support sole, sideways [m]. 0: sideways offsets made the left push margin
  /// fall from 388 N to 234 N (a push toward the swing side), so the adaptation is sagittal.
  double max_outward = 0.0;
  double max_inward = 0.0;  ///< toward the support sole (the legs' clearance) [m]
  double max_rate = 0.5;    ///< the offset moves at most this fast [m/s]
};

/// The landing offset the DCM error asks for [m], in the world's horizontal plane:
/// dp = clamp(k e (1 - d / |e|)) for |e| > d, else 0, with e = xi - xi* the measured DCM's error;
/// the clamp is the box [-max_backward, max_forward] x the lateral limits, outward being +y for a
/// left swing sole and -y for a right one. Cost: a few flops.
Eigen::Vector2d landingOffset(const StepAdaptationConfig& config, const Eigen::Vector2d& dcm_error,
                              Side swing) noexcept;

/// `current` moved toward `target` by at most max_rate * dt [m] (a rate limit on the offset, so
/// that the swing sole is never jolted).
Eigen::Vector2d rateLimitedOffset(const Eigen::Vector2d& current, const Eigen::Vector2d& target,
                                  double max_rate, double dt) noexcept;

/// Weight w(s) = 3 s^2 - 2 s^3 of the landing offset at the share s = sigma / L of the path
/// (s clamped to [0, 1]); the start offset has weight 1 - w. Smooth at both ends.
double adaptationWeight(double path_share) noexcept;

/// Joint offsets [rad] of the swing leg that move its sole by (dp, 0) with its orientation kept:
/// the solution of J dq = (dp_x, dp_y, 0, 0, 0, 0), J being the 6 x 6 Jacobian of the swing
/// sole (rows: linear [m/s]; angular [rad/s], world-aligned) with respect to the swing leg's
/// joints. Zero when J is singular (rank below 6). Cost: one 6 x 6 LU, no allocation.
Vector6 legOffset(const Matrix6& swing_jacobian, const Eigen::Vector2d& offset) noexcept;

/// The same for a move (dp_x, dp_y, dp_z) of the sole [m]: J dq = (dp, 0, 0, 0).
Vector6 legOffset(const Matrix6& swing_jacobian, const Eigen::Vector3d& offset) noexcept;

}  // namespace exorehab::control
