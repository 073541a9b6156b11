// Foot force control (docs/design.md, "Foot force control"): the position-controlled legs are
// told where to hold each sole; these two admittances move those holds by a few millimetres and
// milliradians so that the measured forces follow the commanded ones, as force difference
// control and foot damping do on position-controlled humanoids (Kajita et al. 2010).
#pragma once

#include <Eigen/Core>
#include <array>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/state_estimator.hpp"
#include "exorehab/control/support_hull.hpp"
#include "exorehab/lip/support_polygon.hpp"

namespace exorehab::control {

/// Gains and limits of the foot force control (configs/controller.yaml, `foot_force`).
struct FootForceControlConfig {
  bool enabled = true;
  /// On in a stop's double support even when not `enabled`: standing to rest over both feet,
  /// where the CoP realised only through the contact wrench's split rocks the robot from foot
  /// to foot.
  bool in_stops = true;
  /// Where each sole's CoP is sent in double support: false, the point of the sole nearest u_d
  /// (each sole's edge facing u_d while u_d lies between them); true, the sole's centre moved by
  /// the part of u_d the weight split leaves over, p_i* = c_i + (u_d - s_L c_L - s_R c_R), so that
  /// the shares' mean of the targets is u_d and neither sole is rolled onto an edge to realise a
  /// CoP between them (the wrench distribution of lipm_walking_controller keeps each sole's CoP
  /// near its centre for the same reason).
  bool cop_from_weight_split = true;
  /// K_f of the force difference control [m/(N s)]: how fast the soles' height difference moves
  /// per newton of error in the left-right difference of their normal forces.
  double force_difference_admittance = 1e-4;
  /// K_c of the foot damping [rad/(N m s)]: how fast a sole tilts per newton-metre of error of
  /// its measured CoP torque.
  double cop_admittance = 0.002;
  /// T_l, the time constant of the leak that brings both offsets back to zero [s].
  double leak_time = 0.1;
  /// The largest height difference it may command [m] and the largest tilt of a sole [rad].
  double max_height_difference = 0.02;
  double max_tilt = 0.08;
};

/// What the foot force control holds between ticks: the offsets it adds to the held soles.
struct FootForceState {
  double height_difference = 0.0;  ///< dz = z_left - z_right added to the holds [m]
  /// Tilt of each sole's hold about its own x (roll) and y (pitch) axes [rad], by Side.
  std::array<Eigen::Vector2d, 2> tilt{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

/// What one tick of the foot force control reads (world frame).
struct FootForceInput {
  bool double_support;                         ///< both soles held on the ground
  const std::array<FramePlacement, 2>& soles;  ///< the holds, by Side
  const lip::SupportPolygon& sole;             ///< the sole's rectangle in its frame [m]
  const EstimatedState& estimate;              ///< its normal_force and sole_cop per sole
  double left_share;                           ///< s_L, the left sole's share of the weight [-]
  const Eigen::Vector2d& cop_command;          ///< u_d [m]
  SoleMargin margin;                           ///< shrink of the soles for the CoP targets [m]
  bool tilt_soles = true;                      ///< false: the foot damping only leaks to zero
};

/// One control period dt [s] of both admittances; in single support only the leaks act.
/// With F_i the measured normal forces, F = F_L + F_R:
///
///   dz'     = -K_f [ (2 s_L - 1) F - (F_L - F_R) ] - dz / T_l                (force difference)
///   theta_i' = K_c F_i R_i^T (p_i* - p_i) x (pitch: +x, roll: -y) - theta_i / T_l   (damping)
///
/// where p_i is sole i's measured CoP and p_i* its target, clamped into sole i (shrunk by the
/// margin): u_d itself, or with `cop_from_weight_split` c_i + (u_d - s_L c_L - (1 - s_L) c_R),
/// c_i the sole's centre (footForceCopTarget()). A sole asked for more load goes down, a sole
/// asked to move its CoP toward its toes pitches them down. In double support the height difference
/// acts even on a sole that carries nothing yet (the one that just landed is pushed to its share);
/// a sole the estimate does not count as loaded, or every sole without `tilt_soles`, keeps only
/// the leak of its tilt (its CoP is not measured, or not trusted). Both offsets are saturated at
/// the configured limits. Allocation-free, O(1).
void updateFootForceControl(const FootForceControlConfig& config, double period,
                            const FootForceInput& input, FootForceState& state) noexcept;

/// p_i*, where the foot damping sends the CoP of sole `side` [m, world]: u_d, or with
/// `cop_from_weight_split` c_i + (u_d - s_L c_L - (1 - s_L) c_R), c_i the centre of the sole at
/// its hold; then clamped into that sole shrunk by the margin. O(1).
Eigen::Vector2d footForceCopTarget(const FootForceControlConfig& config,
                                   const FootForceInput& input, Side side) noexcept;

/// The hold of sole `side` moved by the state: raised by +-dz / 2 (left +, right -) and tilted by
/// its (roll, pitch) about its own axes. O(1).
FramePlacement adjustedSole(const FramePlacement& held, Side side,
                            const FootForceState& state) noexcept;

}  // namespace exorehab::control
