// One closed-loop walk in simulation: the nominal gait built on the controller's model, the
// MuJoCo plant (possibly a different patient), the controller at 1 kHz, the pace source.
#pragma once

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

/// Parses "nominal", "estimate", "square:MAGNITUDE,DURATION_MS", "patient:R1,R2,..." (a
/// simulated patient whose own pace in step k is R_(k mod n) x nominal) or a CSV file path with
/// a header line and rows "time_s,ratio". Throws std::invalid_argument naming what is wrong.
PaceProfile parsePace(const std::string& text);

/// Everything one walk needs.
struct WalkSetup {
  model::ModelParameters controller_model;  ///< what the controller believes
  model::ModelParameters plant_model;       ///< the simulated patient-exoskeleton
  gait::GaitParameters gait;
  control::WalkControllerConfig controller;
  SimulatorConfig simulator;
  PaceProfile pace;
  double settle_time = 1.0;        ///< standing after the last phase [s]
  double still_velocity = 0.05;    ///< CoM speed below which the robot stands still [m/s]
  double time_limit_factor = 3.0;  ///< abort after this x the nominal duration [-]
  bool keep_log = true;            ///< keep every tick in the result
};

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
  double simulated_time = 0.0;  ///< [s]
  double wall_time = 0.0;       ///< [s]
  std::vector<TickRow> rows;
};

/// Runs the walk. Configuration errors throw before anything runs.
WalkResult runWalk(const WalkSetup& setup);

/// Distance of p outside the polygon (0 inside) [m].
double distanceOutside(const Eigen::Vector2d& p, const planning::SupportPolygon& polygon) noexcept;

}  // namespace exorehab::sim
