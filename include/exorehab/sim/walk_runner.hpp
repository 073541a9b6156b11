// One closed-loop walk in simulation: the nominal gait built on the controller's model, the
// MuJoCo plant (possibly a different patient), the controller at 1 kHz, the pace source.
#pragma once

#include <functional>
#include <istream>
#include <memory>
#include <optional>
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

struct TickRow;

/// Live input to a running walk (exorehab view): what a user changes while it walks.
struct WalkInput {
  /// Multiplies the patient's pace: a pre-recorded ratio at once, a simulated patient's step
  /// ratio from their next take-off on [-].
  double effort_scale = 1.0;
  Eigen::Vector3d push = Eigen::Vector3d::Zero();  ///< extra force on the pelvis, world [N]
  bool stop = false;  ///< ask the controller for a safe stop (a practitioner's stop button)
};

/// Called after every tick with its row (also without keep_log) and the input that the next
/// tick uses; returning false ends the walk there (outcome incomplete unless it had finished).
using TickCallback = std::function<bool(const TickRow& row, WalkInput& input)>;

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
  /// A practitioner presses the stop button at this time [s] (a safe stop, docs/safety.md);
  /// < 0: never.
  double stop_at = -1.0;
  TickCallback on_tick;  ///< empty: the walk runs on its own (every batch walk)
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

/// Coordinates of the plant's configuration q: the pelvis (position, quaternion), then the joints.
inline constexpr int kPlantConfigurationSize =
    control::RobotModel::kBaseCoordinateCount + control::RobotModel::kJointCount;

/// One row of the tick log.
struct TickRow {
  control::TickLog log;
  double tick_us = 0.0;  ///< whole controller tick [us]
  bool fallen = false;
  double help_force = 0.0;          ///< practitioner's horizontal force [N]
  double patient_torque = 0.0;      ///< largest |tau_u| of the tick [N m]
  double patient_hip_torque = 0.0;  ///< tau_u of the swing leg's hip flexion (0 in double support)
  std::array<Eigen::Vector3d, 2> sole_truth{};          ///< simulator's sole frames [m]
  std::array<bool, 2> contact_truth{};                  ///< simulator's sole contacts
  Eigen::Vector3d com_truth = Eigen::Vector3d::Zero();  ///< [m]
  /// The plant's configuration after the tick (pelvis position, quaternion, 12 joints): what a
  /// replay of the walk draws (exorehab render) [m, -, rad].
  Eigen::Matrix<double, kPlantConfigurationSize, 1> q_truth =
      Eigen::Matrix<double, kPlantConfigurationSize, 1>::Zero();
};

/// What a walk produced.
struct WalkResult {
  bool completed = false;  ///< all steps done and standing still at the end
  /// A safe stop (docs/safety.md) ended the walk short of its steps, standing still, no fall
  /// (a stop in the last step or the final transfer leaves the walk completed).
  bool stopped_safely = false;
  /// What started the safe stop; meaningful when stop_time >= 0.
  control::Hazard stop_reason = control::Hazard::stop_requested;
  double stop_time = -1.0;              ///< when the controller decided to stop [s]; < 0 none
  double fall_warning_time = -1.0;      ///< the controller's first fall warning [s]; < 0 none
  control::HazardSet hazards_seen = 0;  ///< every hazard the controller found
  FallReason fall = FallReason::none;
  double fall_time = 0.0;  ///< [s]
  int steps_completed = 0;
  int steps_planned = 0;
  int patient_landings = 0;  ///< single supports ended at a patient's landing (docs/design.md)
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
  /// The plant's contact solver load; overflowed means the physics is invalid from then on.
  PlantLoad plant_load;
  std::vector<TickRow> rows;
};

/// Runs the walk: prepareWalk(setup), then the walk on it. Configuration errors throw before
/// anything runs.
WalkResult runWalk(const WalkSetup& setup);

/// Runs the walk of `setup` on its prepared patient (`prepared.matches(setup)`, else
/// std::invalid_argument): the same result as runWalk(setup), without the set-up cost.
WalkResult runWalk(const PreparedWalk& prepared, const WalkSetup& setup);

/// What the caller imposes on one tick of a SteppedWalk; each part unset leaves the set-up's.
struct TickCommand {
  /// The patient's pace ratio to the nominal path speed for this tick [-] (finite: a
  /// pre-recorded pace; NaN: eq. (2) reads v_t from the swing leg); unset: setup.pace.
  std::optional<double> pace_ratio;
  /// The patient's muscle torques tau_u on the 12 joints for this tick [N m], left leg first,
  /// in place of the simulated patient's (which then still runs, its torques unused).
  std::optional<Eigen::Matrix<double, 12, 1>> patient_torque;
};

/// One walk advanced tick by tick by its caller (the Python module's reset()/step()); runWalk()
/// is this loop with no command. Each tick(): the sensors -> the controller (with the pace
/// ratio) -> the simulated patient, step pushes, practitioner -> one plant step of the control
/// period -> the fall and end checks. Construction builds every object (configuration time,
/// throws); tick() runs the real-time loop body plus the log row when setup.keep_log. Not
/// copyable or movable: the controller keeps references to the models it owns.
class SteppedWalk {
 public:
  /// A walk of `setup` on `prepared` (`prepared->matches(setup)`, which the caller checks), at
  /// time 0, standing in the gait's first configuration.
  SteppedWalk(std::shared_ptr<const PreparedWalk> prepared, const WalkSetup& setup);
  ~SteppedWalk();
  SteppedWalk(const SteppedWalk&) = delete;
  SteppedWalk& operator=(const SteppedWalk&) = delete;

  /// Whether the walk goes on: no fall, not settled after the last step, and before the time
  /// limit (time_limit_factor x the nominal duration + settle_time).
  bool running() const noexcept;
  /// One control tick (only while running()).
  void tick(const TickCommand& command = {});
  /// The figures of the walk so far (rows included when keep_log); the walk may go on.
  WalkResult result() const;
  /// The same, the rows moved out (no copy); the walk ends (running() is false after it).
  WalkResult finish();

  const Simulator& simulator() const noexcept;
  const control::WalkController& controller() const noexcept;
  /// The last tick's row (what log.csv writes); default before the first tick.
  const TickRow& lastRow() const noexcept;
  /// Exoskeleton torques of the last tick [N m]; patient torques applied in it [N m].
  const Eigen::Matrix<double, 12, 1>& exoskeletonTorques() const noexcept;
  const Eigen::Matrix<double, 12, 1>& patientTorques() const noexcept;
  /// The pace ratio given to the controller at the last tick [-] (NaN: eq. 2).
  double lastPaceRatio() const noexcept;
  /// Ticks run so far.
  long ticks() const noexcept;
  const WalkSetup& setup() const noexcept;
  const PreparedWalk& prepared() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Distance of p outside the polygon (0 inside) [m].
double distanceOutside(const Eigen::Vector2d& p, const planning::SupportPolygon& polygon) noexcept;

}  // namespace exorehab::sim
