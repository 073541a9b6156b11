// Online planning (OP) in single support (docs/design.md, "Online planning"): Problem 1 solved
// every tick, from the current LIP state to the nominal end-of-step state.
#pragma once

#include "exorehab/control/reference_strategy.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// OP in single support: every tick asks the planner for the duration nearest to the patient's
/// T_t = (L_max - sigma*) / v_t that the LIP can realise inside the support sole, grants
/// sigma*' = (L_max - sigma*) / T_opt and follows the plan's c*, c*', u*, xi*. A tick without a
/// feasible plan keeps following the previous one; before the step's first plan, the reference
/// is the measured state (so that the admittance does not fight the start).
class OnlinePlanningReference final : public ReferenceStrategy {
 public:
  OnlinePlanningReference(const WalkControllerConfig& config, const WalkReference& nominal);

  void startPhase(const ReferenceInput& input, ReferenceState& state) noexcept override;
  void update(const ReferenceInput& input, ReferenceState& state) noexcept override;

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
  void followPlan(const ReferenceInput& input, ReferenceState& state) const noexcept;

  const WalkReference& nominal_;
  double period_;          ///< control period dt [s]
  double polygon_margin_;  ///< shrink of the sole for the planner [m]
  PlanningStart planning_start_;
  planning::OnlinePlanner planner_;
  double plan_age_ = 0.0;  ///< time since the stored plan was solved [s]
};

}  // namespace exorehab::control
