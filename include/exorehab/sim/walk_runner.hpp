// One closed-loop walk in simulation: the nominal gait built on the controller's model, the
// MuJoCo plant (possibly a different patient), the controller at 1 kHz, the pace source.
#pragma once

#include <istream>
#include <memory>
#include <string>
#include <vector>

#include "exorehab/control/walk_controller.hpp"
#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/sim/simulator.hpp"

namespace exorehab::sim {

/// Where the patient's pace comes from.
struct PaceProfile {
  enum class Kind {
    nominal,   ///< the nominal gait's timing (ratio 1)
    square,    ///< ratio `magnitude` during the first `duration` of every single support
    table,     ///< ratio from a (time since take-off, ratio) table, linear in between
    estimate,  ///< eq. (2) on the measured swing leg (a patient must then drive it)
    patient,   ///< a simulated patient drives the swing leg (step_ratios); eq. (2) reads it
  };
  Kind kind = Kind::nominal;
  double magnitude = 1.0;           ///< [-]
  double duration = 0.0;            ///< [s]
  std::vector<double> table_time;   ///< [s], increasing
  std::vector<double> table_ratio;  ///< [-], > 0
  std::vector<double> step_ratios;  ///< patient: own pace of step k is step_ratios[k % n] [-]

  /// Ratio to the nominal path speed at `time_in_step` [s] after take-off; NaN for estimate and
  /// patient (eq. 2 then gives v_t).
  double ratioAt(double time_in_step) const noexcept;
};

/// Comma-separated positive finite numbers, e.g. "0.6,1.2" (nothing else in an item). Throws
/// std::invalid_argument "<what>: '<item>' is not a positive number", or "<what>: expected a
/// comma-separated list" when there is none.
std::vector<double> parsePositiveList(const std::string& text, const std::string& what);

/// The same for any finite numbers ("<what>: '<item>' is not a number"), or positive ones.
std::vector<double> parseNumberList(const std::string& text, const std::string& what,
                                    bool positive = false);

/// Parses "nominal", "estimate", "square:MAGNITUDE,DURATION_MS", "patient:R1,R2,..." (a
/// simulated patient whose own pace in step k is R_(k mod n) x nominal) or a CSV file path with
/// a header line and rows "time_s,ratio". Throws std::invalid_argument naming what is wrong.
PaceProfile parsePace(const std::string& text);

/// The rows of a pace CSV file (parsePace of a path): a header line, then "time_s,ratio" rows
/// with finite numbers (nothing else on the line), times increasing, ratios > 0; empty lines
/// skipped. `name` starts every message ("pace file NAME:LINE: ..."). Throws
/// std::invalid_argument.
PaceProfile parsePaceTable(std::istream& rows, const std::string& name);

/// A push timed by the walk rather than the clock: a constant horizontal force on the pelvis,
/// starting `phase` x the nominal single-support duration after the take-off of step `step`.
struct StepPush {
  int step = 0;           ///< single support it hits, from 0 [-]
  double phase = 0.5;     ///< fraction of the nominal single support after take-off [-]
  double duration = 0.1;  ///< [s]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< world frame [N]
};

/// Everything one walk needs.
struct WalkSetup {
  model::ModelParameters controller_model;  ///< what the controller believes
  model::ModelParameters plant_model;       ///< the simulated patient-exoskeleton
  gait::GaitParameters gait;
  control::WalkControllerConfig controller;
  SimulatorConfig simulator;
  PaceProfile pace;
  double settle_time = 1.0;           ///< standing after the last phase [s]
  double still_velocity = 0.05;       ///< CoM speed below which the robot stands still [m/s]
  double time_limit_factor = 3.0;     ///< abort after this x the nominal duration [-]
  bool keep_log = true;               ///< keep every tick in the result
  std::vector<StepPush> step_pushes;  ///< pushes timed by the steps (the simulator's are timed)
};

/// What a walk needs that depends on the patient only (the controller's model, the plant and
/// the gait), built once and shared by the walks of that patient: both compiled MuJoCo models,
/// the nominal gait's reference and its start configuration. Immutable once built; each walk
/// works on copies of the compiled models.
struct PreparedWalk {
  model::ModelParameters controller_model;
  model::ModelParameters plant_model;
  gait::GaitParameters gait;
  std::string belief_mjcf;                ///< MJCF text of the controller model
  std::string plant_mjcf;                 ///< MJCF text of the plant
  std::shared_ptr<const mjModel> belief;  ///< compiled controller model
  std::shared_ptr<const mjModel> plant;   ///< compiled plant (the same object when equal)
  control::WalkReference reference;
  Eigen::VectorXd start;  ///< first configuration of the gait (19) [m, -, rad]

  /// Whether `setup` describes this patient and gait: its models generate the same MJCF text
  /// (one generation each, no compilation) and its gait parameters are the same.
  bool matches(const WalkSetup& setup) const;
};

/// Builds the patient's part of a walk, each part once: generates each model (its layout and
/// standing posture computed once) and compiles it (the plant only once when it equals the
/// belief), and computes the nominal gait from the belief's standing posture (one IK per sample,
/// the main cost: about 0.3 s for 10 steps). Throws at configuration time.
std::shared_ptr<const PreparedWalk> prepareWalk(const WalkSetup& setup);

/// One row of the tick log.
struct TickRow {
  control::TickLog log;
  double tick_us = 0.0;  ///< whole controller tick [us]
  bool fallen = false;
  double help_force = 0.0;                              ///< practitioner's horizontal force [N]
  double patient_torque = 0.0;                          ///< largest |tau_u| of the tick [N m]
  std::array<Eigen::Vector3d, 2> sole_truth{};          ///< simulator's sole frames [m]
  std::array<bool, 2> contact_truth{};                  ///< simulator's sole contacts
  Eigen::Vector3d com_truth = Eigen::Vector3d::Zero();  ///< [m]
};

/// What a walk produced.
struct WalkResult {
  bool completed = false;  ///< all steps done and standing still at the end
  FallReason fall = FallReason::none;
  double fall_time = 0.0;  ///< [s]
  int steps_completed = 0;
  int steps_planned = 0;
  std::vector<double> single_support_durations;  ///< [s]
  std::vector<double> end_of_step_com_errors;    ///< [m]
  double max_reference_cop_outside = 0.0;        ///< largest distance of u* outside U [m]
  double max_help_force = 0.0;                   ///< [N]
  double tick_min_us = 0.0, tick_mean_us = 0.0, tick_p99_us = 0.0, tick_max_us = 0.0;
  double solve_p99_us = 0.0;          ///< planner solves of the walk, 99th percentile [us]
  double max_cop_tracking_error = 0;  ///< largest |measured CoP - u_d| while walking [m]
  double overridden_share = 0.0;      ///< share of single-support ticks the planner overrode [-]
  double push_time = -1.0;            ///< when the first step push started [s], -1 without
  double simulated_time = 0.0;        ///< [s]
  double wall_time = 0.0;             ///< [s]
  std::vector<TickRow> rows;
};

/// Runs the walk: prepareWalk(setup), then the walk on it. Configuration errors throw before
/// anything runs.
WalkResult runWalk(const WalkSetup& setup);

/// Runs the walk of `setup` on its prepared patient (`prepared.matches(setup)`, else
/// std::invalid_argument): the same result as runWalk(setup), without the set-up cost.
WalkResult runWalk(const PreparedWalk& prepared, const WalkSetup& setup);

/// Distance of p outside the polygon (0 inside) [m].
double distanceOutside(const Eigen::Vector2d& p, const planning::SupportPolygon& polygon) noexcept;

}  // namespace exorehab::sim
