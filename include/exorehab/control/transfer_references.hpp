// The double-support references (docs/design.md, "Double support"): the nominal transfer moved
// with the landing errors of both soles (TR, and OP by default), and the transfer planned once
// at the phase start by Problem 1 (OP with `double_support: planned`).
#pragma once

#include <array>

#include "exorehab/control/reference_strategy.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// Where the support sole of step `step` actually is, minus its nominal place [m] (x, y).
Eigen::Vector2d landingError(const WalkReference& nominal,
                             const std::array<FramePlacement, 2>& feet, int step) noexcept;

/// Actual minus nominal midpoint of the final feet [m]: the final transfer and standing are
/// planned relative to where the feet are.
Eigen::Vector2d finalFeetShift(const WalkReference& nominal,
                               const std::array<FramePlacement, 2>& feet) noexcept;

/// Where a stop and the standing after it rest the CoM [m, world]: the nominal final CoM moved
/// by finalFeetShift; when `input.rest_sole` names one sole (the other landed on unexpected
/// ground), the point of that sole inside the margin nearest to it (`input.feet_hull` is then
/// that sole alone). O(vertices).
Eigen::Vector2d restCom(const WalkReference& nominal, const ReferenceInput& input) noexcept;

/// The nominal transfer replayed on the nominal clock, moved to where the feet are: between two
/// steps the landing error of the sole giving the weight is blended linearly into that of the
/// sole taking it (with s(t) = (1 - w) d_from + w d_to, c* + s, c*' + s', u* + s is again a LIP
/// trajectory, s'' = 0); the final transfer and standing follow the feet's midpoint
/// (docs/design.md, "Departures from the paper"). Two steps of the reference follow from it:
/// c*' (and xi*) steps by (d_to - d_from) / T_ds where a transfer between steps starts and ends,
/// and the final transfer starts with c* stepped by the difference between the feet's midpoint
/// shift and the last support sole's landing error (tests/core/walk_controller_stub_test.cpp).
class MovedNominalTransfer final : public ReferenceStrategy {
 public:
  explicit MovedNominalTransfer(const WalkReference& nominal) : nominal_(nominal) {}

  void startPhase(const ReferenceInput& input, ReferenceState& state) noexcept override;
  void update(const ReferenceInput& input, ReferenceState& state) noexcept override;

 private:
  const WalkReference& nominal_;
};

/// Problem 1 solved once at the phase start, from the estimated state to the next single
/// support's start state (relative to where its support sole is), in the nominal duration scaled
/// by the previous step's mean pace; in a rectangle inside the soles' hull (X/Y-decoupled
/// planning needs one) laid along the DCM's way, else in the corridor between the sole centres.
/// A phase without a plan replays the moved nominal transfer. A plan sets the phase's duration.
class PlannedTransfer final : public ReferenceStrategy {
 public:
  /// What the transfer reaches.
  enum class Goal {
    next_step,  ///< the next single support's start state, in its nominal duration scaled
    /// rest over both soles where the walk would end (the nominal final CoM moved with the feet's
    /// midpoint), in safety.stop_transfer_time: the safe stop (docs/safety.md). Without a plan it
    /// holds that rest point as its reference (the admittance then regulates the DCM to it).
    rest,
  };

  PlannedTransfer(const WalkControllerConfig& config, const WalkReference& nominal,
                  Goal goal = Goal::next_step);

  void startPhase(const ReferenceInput& input, ReferenceState& state) noexcept override;
  void update(const ReferenceInput& input, ReferenceState& state) noexcept override;

 private:
  /// The corridor between the sole centres, from the sole giving the weight to the sole taking
  /// it: its frame and its rectangle.
  void placeCorridor(const ReferenceInput& input) noexcept;
  /// The transfer to plan, in the world frame.
  struct Transfer {
    Eigen::Vector2d start_com, start_velocity;  ///< the estimated CoM state [m, m/s]
    Eigen::Vector2d goal_com, goal_velocity;    ///< the state to reach [m, m/s]
    double target_time = 0.0;                   ///< the duration asked for [s]
  };
  /// The transfer of this phase (goal and duration).
  Transfer transferOf(const ReferenceInput& input) const noexcept;
  /// One solve of `transfer` in the frame (rotation: world <- frame, origin [m]) and rectangle
  /// (that frame) given; a plan found is kept with its frame.
  planning::PlanStatus solveIn(const Eigen::Matrix2d& rotation, const Eigen::Vector2d& origin,
                               const planning::SupportPolygon& polygon,
                               const Transfer& transfer) noexcept;
  /// The rectangles along the DCM's way tried in turn, then the corridor.
  planning::PlanStatus solve(const ReferenceInput& input, const Transfer& transfer) noexcept;

  /// Rest at the feet's final point, as a LIP state that stays put (goal Goal::rest).
  LipReference restReference(const ReferenceInput& input) const noexcept;

  const WalkReference& nominal_;
  Goal goal_;
  double stop_time_;  ///< target duration of a transfer to rest [s]
  planning::PlannerModel planner_model_;
  SoleMargin polygon_margin_;   ///< shrink of the soles [m]
  double corridor_half_width_;  ///< over the sole's half-width inside the margin [-]
  double pace_min_, pace_max_;  ///< saturation of the previous step's mean pace [-]
  MovedNominalTransfer fallback_;
  planning::PlannerData plan_;
  bool has_plan_ = false;  ///< this phase's solve found a plan
  // plan_ lives in a frame of its own (along the DCM's way, or the corridor whose x axis runs
  // from the sole being left to the sole taking the weight; the LIP is isotropic, so the planner
  // works in any orthonormal frame).
  Eigen::Matrix2d plan_rotation_ = Eigen::Matrix2d::Identity();      ///< world <- frame of plan_
  Eigen::Vector2d plan_origin_ = Eigen::Vector2d::Zero();            ///< frame origin, world [m]
  Eigen::Matrix2d corridor_rotation_ = Eigen::Matrix2d::Identity();  ///< sole centre to centre
  Eigen::Vector2d corridor_origin_ = Eigen::Vector2d::Zero();        ///< [m]
  planning::SupportPolygon corridor_polygon_;                        ///< corridor frame [m]
};

}  // namespace exorehab::control
