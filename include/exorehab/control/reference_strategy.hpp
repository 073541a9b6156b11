// The reference strategies of the walk controller behind one interface: each gives the tick's
// LIP reference c*, c*', u*, xi* (docs/design.md, "Time rescaling", "Online planning", "Double
// support"). The controller holds one strategy for the single supports and one for the double
// supports, chosen by the configuration in makeSingleSupportReference() and
// makeDoubleSupportReference(); a new strategy is one new type and one line there.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/state_estimator.hpp"
#include "exorehab/control/support_hull.hpp"
#include "exorehab/control/walk_controller_config.hpp"
#include "exorehab/control/walk_reference.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// Whether a solve left a plan to follow: its target time granted, or overridden.
constexpr bool hasPlan(planning::PlanStatus status) noexcept {
  return status == planning::PlanStatus::granted || status == planning::PlanStatus::overridden;
}

/// The LIP reference of one tick, in the world frame.
struct LipReference {
  Eigen::Vector2d com = Eigen::Vector2d::Zero();           ///< c* [m]
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();  ///< c*' [m/s]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();           ///< u* [m]
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();           ///< xi* = c* + c*' / omega [m]
};

/// What the planner (or the strategy standing in for it) decided, for the tick log. It persists
/// between the ticks of a phase; the controller resets it at every phase's start, so that a
/// phase whose strategy plans nothing (the moved nominal transfer) logs "none" (`planned`
/// false) instead of the last plan's status.
struct PlanReport {
  double target_time = 0.0;   ///< T_t, the duration the patient asks for [s]
  double planned_time = 0.0;  ///< T_opt, the duration granted [s]
  double band_min = 0.0;  ///< feasible-velocity band, lowest velocity of its first range [rad/s]
  double band_max = 0.0;  ///< and highest of its last range [rad/s]
  int band_count = 0;     ///< number of disjoint ranges of the band [-]
  double band_gap_min = 0.0;  ///< with two or more ranges: the gap between the first two, from
  double band_gap_max = 0.0;  ///< the first range's upper to the second's lower bound [rad/s]
  planning::PlanStatus status = planning::PlanStatus::invalid;
  bool planned = false;   ///< this phase's strategy planned (or, TR, granted): `status` is its own
  double solve_us = 0.0;  ///< cost of this tick's solve [us]; 0 when the tick solved nothing
};

/// What the strategies write, kept in the controller's data between ticks.
struct ReferenceState {
  LipReference lip;             ///< this tick's reference
  double path = 0.0;            ///< sigma*, the progress granted along the swing path [rad]
  double path_rate = 0.0;       ///< sigma*', its rate [rad/s]
  double step_time = 0.0;       ///< tau, the nominal time reached within the step [s]
  double phase_duration = 0.0;  ///< planned duration of the current phase [s]
  PlanReport plan;
};

/// What a strategy reads at a tick (world frame), gathered by the controller.
struct ReferenceInput {
  const ReferencePhase& phase;  ///< the current phase of the nominal timeline
  bool finished;                ///< the walk is over: the robot stands
  double elapsed;               ///< time since the phase's actual start [s]
  double nominal_time;          ///< the nominal gait's clock (double support, standing) [s]
  const EstimatedState& estimate;
  const std::array<FramePlacement, 2>& soles;  ///< the soles held on the ground, by Side
  const SupportHull& feet_hull;                ///< both soles shrunk by the margin
  const Eigen::Vector3d& support_origin;  ///< the support sole at take-off: the step's frame [m]
  double target_velocity;                 ///< v_t the strategy is asked to grant [rad/s]
  double pace_ratio;          ///< r = v_t / s'(tau*), the patient's ratio to the nominal speed [-]
  double patient_time;        ///< the pre-recorded pace's clock in the step [s]; NaN without one
  double previous_step_pace;  ///< nominal / actual duration of the last single support [-]
  /// A stop's rest over one sole (by Side: the other landed on unexpected ground); -1: over both
  /// (the nominal final stance moved with the feet).
  int rest_sole = -1;
};

/// One reference strategy. Constructed at configuration time (may allocate and throw);
/// startPhase() and update() allocate nothing and never throw.
class ReferenceStrategy {
 public:
  virtual ~ReferenceStrategy() = default;

  /// At the start of a phase the strategy serves, before its first update(); the controller has
  /// reset `state.plan` (and, for a single support, the path, path rate and step time) and set
  /// the phase's nominal duration.
  virtual void startPhase(const ReferenceInput& input, ReferenceState& state) noexcept = 0;

  /// One tick: writes `state.lip` and what the strategy decided.
  virtual void update(const ReferenceInput& input, ReferenceState& state) noexcept = 0;

  /// Whether a pre-recorded pace drives the strategy's own clock (the patient's v_t taken as it
  /// is, at the patient's clock) rather than through sigma* (v_t saturated, at s^-1(sigma*)).
  virtual bool followsPatientClock() const noexcept { return false; }

  /// A single support that ends before its plan does (a landing before sigma* = L_max): the
  /// plan's time left at the phase's last tick [s]; 0 for a strategy that keeps no plan.
  virtual double planTimeLeft() const noexcept { return 0.0; }

  /// One tick of that rest, played after the phase ended (docs/design.md, "Landing"): the plan
  /// sampled one period further on, no solve; writes `state.lip`. Only called after a
  /// planTimeLeft() > 0.
  virtual void followPlanRest(const ReferenceInput& /*input*/, ReferenceState& /*state*/) noexcept {
  }
};

/// The single-support strategy of `config.strategy`. Configuration time.
std::unique_ptr<ReferenceStrategy> makeSingleSupportReference(const WalkControllerConfig& config,
                                                              const WalkReference& nominal);

/// The double-support strategy of `config` (the planned transfer for OP with
/// `double_support: planned`, else the moved nominal transfer). Configuration time.
std::unique_ptr<ReferenceStrategy> makeDoubleSupportReference(const WalkControllerConfig& config,
                                                              const WalkReference& nominal);

/// The safe stop's double support, for both strategies (docs/safety.md): Problem 1 from the
/// estimated state to rest over both soles. Configuration time.
std::unique_ptr<ReferenceStrategy> makeStopReference(const WalkControllerConfig& config,
                                                     const WalkReference& nominal);

}  // namespace exorehab::control
