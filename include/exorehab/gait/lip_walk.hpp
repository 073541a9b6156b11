// A nominal straight LIP walk and the planner's query stream along it, at a patient's pace.
//
// The walk is the steady state of the Linear Inverted Pendulum (eq. (3), docs/design.md, "LIP and
// DCM") under a periodic, piecewise-linear CoP: in single support the CoP rolls from heel to toe
// along the support sole; in double support it moves linearly onto the next sole. Its
// single-support phases give the start state x_0 and the end-of-step state x_f of Problem 1
// (docs/design.md, "Online planning"). The query stream replays these phases at 1 kHz as the
// controller would: every tick asks the online planner for the patient's target time and advances
// the state along the answer.
// Configuration-time code: it allocates, and throws std::invalid_argument / std::runtime_error.
#pragma once

#include <span>
#include <vector>

#include "exorehab/gait/support_side.hpp"
#include "exorehab/lip/pendulum.hpp"
#include "exorehab/lip/support_polygon.hpp"
#include "exorehab/planning/online_planner.hpp"
#include "exorehab/planning/time_intervals.hpp"

namespace exorehab::gait {

/// Parameters of the nominal walk. Lengths in the world frame unless stated.
struct LipWalkParameters {
  int steps = 10;                          ///< single-support phases in the walk
  double step_length = 0.20;               ///< forward distance between successive soles [m]
  double lateral_spacing = 0.20;           ///< distance between the left and right sole origins [m]
  double single_support = 0.9;             ///< nominal single-support duration [s]
  double double_support = 0.2;             ///< nominal double-support duration [s]
  double com_height = 0.85;                ///< constant CoM height c_z; omega = sqrt(g / c_z) [m]
  double gravity = lip::kStandardGravity;  ///< [m/s^2]
  /// Support polygon U in the support-sole frame (origin at the ankle, x forward) [m].
  lip::SupportPolygon sole{-0.057, 0.293, -0.061, 0.061};
  double cop_heel_x = 0.05;        ///< CoP at touch-down, sole frame [m]
  double cop_toe_x = 0.19;         ///< CoP at the end of single support, sole frame [m]
  double cop_inward_y = 0.0;       ///< CoP offset toward the other foot, sole frame [m]
  bool first_support_left = true;  ///< side of the first single-support phase
};

/// One single-support phase of the nominal walk.
struct LipWalkStep {
  SupportSide side = SupportSide::left;
  double sole_x = 0.0;       ///< sole origin in the world [m]
  double sole_y = 0.0;       ///< sole origin in the world [m]
  lip::PlanarState start;    ///< nominal x_0 at touch-down, support-sole frame [m, m/s]
  lip::PlanarState goal;     ///< nominal end-of-step state x_f, support-sole frame
  double cop_start_x = 0.0;  ///< nominal CoP at the start of the phase, sole frame [m]
  double cop_end_x = 0.0;    ///< nominal CoP at its end (moves linearly in between) [m]
  double cop_y = 0.0;        ///< nominal lateral CoP, constant, sole frame [m]
};

/// The nominal periodic walk.
struct LipWalk {
  LipWalkParameters parameters;
  double omega = 0.0;  ///< sqrt(g / c_z) [rad/s]
  std::vector<LipWalkStep> steps;
};

/// Builds the walk in closed form: per axis, the DCM xi and the convergent component zeta of
/// the periodic steady state, xi backward and zeta forward over one two-step cycle (the stable
/// directions), under a CoP that is linear in time on each phase: on a phase of duration tau
/// with CoP u(t) = u_a + r t,  xi(tau) = u_b + r/w + e^{w tau} (xi_a - u_a - r/w).
/// Throws std::invalid_argument on non-positive durations, lengths or CoM height, or a CoP
/// outside the sole. Cost: a few dozen exponentials.
LipWalk makeLipWalk(const LipWalkParameters& parameters = {});

/// Nominal state of a single-support phase at time t in [0, single_support] [s] after
/// touch-down, support-sole frame: exact propagation under the nominal linear CoP.
lip::PlanarState nominalState(const LipWalk& walk, const LipWalkStep& step, double t);

/// How the query stream is ticked.
struct QueryStreamOptions {
  double tick = 1e-3;             ///< control period [s]
  double path_length = 1.0;       ///< L_max of the guide path of one step [rad]
  double min_target_time = 1e-4;  ///< floor of T_t near the end of a step [s]
  double horizon = 5.0;           ///< T_max of the planner [s]
};

/// What the planner answered to one query while the stream was generated.
struct QueryAnswer {
  planning::PlanStatus status = planning::PlanStatus::invalid;
  double time = 0.0;  ///< T_opt [s]
};

/// Summary of one step of the stream, in the order of the walk.
struct QueryStreamStep {
  int step = 0;                     ///< index into LipWalk::steps
  double pace = 1.0;                ///< patient's pace factor p (1 = nominal)
  int first_query = 0;              ///< index of its first query in QueryStream::requests
  int query_count = 0;              ///< ticks of the single-support phase
  int granted = 0;                  ///< ticks whose target time was feasible
  int overridden = 0;               ///< ticks whose target time was moved to the nearest feasible
  int kept = 0;                     ///< ticks without a new plan (infeasible): previous plan kept
  double requested_duration = 0.0;  ///< T_nominal / p [s]
  double planned_duration = 0.0;    ///< first tick's T_opt [s]
  double realised_duration = 0.0;   ///< time until the plan ran out [s]
  planning::TimeIntervals feasible_at_start;  ///< TT at the first tick [s]
  planning::VelocityBand band_at_start;       ///< v = L_max / T over it [rad/s]
  lip::PlanarState end_state;                 ///< where the last plan ends: x_f to its accuracy
};

/// The queries of a real walk, in the order a controller issues them.
struct QueryStream {
  std::vector<planning::PlanRequest> requests;
  std::vector<QueryAnswer> answers;  ///< same size as requests
  std::vector<QueryStreamStep> steps;
};

/// Generates the query stream of the walk's single-support phases at the given paces (step k
/// uses paces[k % paces.size()]). Per tick, with r the remaining fraction of the path:
///   T_t = max(r T_ss / p, min_target_time), remaining_path = r L_max,
/// solve; then x_0 <- samplePlan(data, tick) and r <- r (1 - tick / T_opt), as the controller
/// advances its reference by one tick. When a solve finds no plan, the previous plan is kept
/// and followed. A step ends when its plan runs out within the tick (remaining time <= tick).
/// The planner is run on every query, starting cold: replaying `requests` in order on a fresh
/// planner reproduces `answers` (warm starts included).
/// Throws std::invalid_argument on an empty or non-positive pace list or bad options, and
/// std::runtime_error when a step starts infeasible or does not end within 10 horizons.
QueryStream makeQueryStream(const LipWalk& walk, std::span<const double> paces,
                            const QueryStreamOptions& options = {});

}  // namespace exorehab::gait
