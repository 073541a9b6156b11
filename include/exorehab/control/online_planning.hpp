// Online planning (OP) in single support (docs/design.md, "Online planning"): Problem 1 solved
// every tick, from the current LIP state to the nominal end-of-step state.
#pragma once

#include "exorehab/control/reference_strategy.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// OP in single support: every tick asks the planner for the duration nearest to the patient's
/// T_t that the LIP can realise inside the support sole and follows the plan's c*, c*', u*, xi*.
/// The granted progress depends on config.target_time:
/// - path_speed (the paper): sigma*' = (L_max - sigma*) / T_opt, a uniform rate to the path's end;
/// - nominal_profile: the nominal clock tau* advanced at the granted ratio
///   r_g = (T - tau*) / T_opt, sigma* = s(tau*), so that the swing keeps the nominal speed
///   profile, scaled, and reaches L_max at T_opt.
/// With planning_start previous, each solve starts from the previous plan one tick on, and the
/// step's first from the reference of the tick before (the transfer's last sample at take-off).
/// A tick without a feasible plan keeps following the previous one at the previous rate; before
/// the step's first plan, the reference is the measured state (so that the admittance does not
/// fight the start) and the patient's pace is granted.
class OnlinePlanningReference final : public ReferenceStrategy {
 public:
  OnlinePlanningReference(const WalkControllerConfig& config, const WalkReference& nominal);

  void startPhase(const ReferenceInput& input, ReferenceState& state) noexcept override;
  void update(const ReferenceInput& input, ReferenceState& state) noexcept override;

  /// T_opt minus the stored plan's age [s] (0 without a plan).
  double planTimeLeft() const noexcept override;
  /// c*, c*', u*, xi* of the stored plan one period older, in the frame of the support sole at
  /// take-off (which the controller keeps until the next single support).
  void followPlanRest(const ReferenceInput& input, ReferenceState& state) noexcept override;

  const planning::OnlinePlanner& planner() const noexcept { return planner_; }

 private:
  /// The request of this tick, in the support sole's frame (origin at take-off).
  planning::PlanRequest request(const ReferenceInput& input, const ReferenceState& state,
                                double remaining_path) const noexcept;

  /// The planner's solve, timed; its status and band into `plan`.
  const planning::PlanResult& solveTimed(const planning::PlanRequest& request,
                                         PlanReport& plan) noexcept;
  /// c*, c*', u*, xi* of the stored plan at its age, or the measured state before the step's
  /// first plan (the patient's pace granted).
  void followPlan(const ReferenceInput& input, ReferenceState& state) noexcept;
  /// c*, c*', u*, xi* of the stored plan at its age, in the world frame (origin: the support
  /// sole at take-off).
  LipReference samplePlanAtAge(const Eigen::Vector3d& origin) const noexcept;
  /// sigma*, sigma*' and tau* one period on, at the granted rate (path_speed) or ratio
  /// (nominal_profile).
  void advance(const guide::ArcLengthPath& path, ReferenceState& state) const noexcept;

  const WalkReference& nominal_;
  double period_;              ///< control period dt [s]
  SoleMargin polygon_margin_;  ///< shrink of the sole for the planner [m]
  PlanningStart planning_start_;
  TargetTime target_time_;
  planning::OnlinePlanner planner_;
  double plan_age_ = 0.0;       ///< time since the stored plan was solved [s]
  double granted_ratio_ = 1.0;  ///< r_g, tau*'s rate under nominal_profile [-]
};

}  // namespace exorehab::control
