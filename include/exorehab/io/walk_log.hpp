// Outputs of `exorehab walk`: the tick log RUN_DIR/log.csv and the run's summary
// RUN_DIR/summary.json, each written atomically (a temporary name in the same directory, then a
// rename), so that an interrupted run never leaves a half file under the final name.
//
// log.csv: a header line, then one row per control tick; numbers in shortest round-trip form,
// words lower case. Columns, in order (frames: world, x forward, y left; units in brackets):
//   time [s]; phase (single_support|double_support); support (left|right: in SS the support
//   foot, in DS the foot taking the weight); step (the single support's index, -1 in double
//   support); sigma [rad] (the patient's progress); sigma_ref [rad] (sigma*); v_t [rad/s];
//   sigma_ref_rate [rad/s] (sigma*', the granted velocity); T_t [s]; T_opt [s]; band_min,
//   band_max [rad/s] (feasible-velocity band, from its first range's lower to its last range's
//   upper bound; band_count and the gap at the end); com_x, com_y [m], com_vx,
//   com_vy [m/s] (estimated CoM state); xi_x, xi_y, xi_ref_x, xi_ref_y [m] (DCM, reference
//   DCM); com_ref_x, com_ref_y [m] (x*); cop_x, cop_y [m] (measured CoP); u_d_x, u_d_y [m]
//   (commanded CoP); u_ref_x, u_ref_y [m] (u*); polygon_x_min, polygon_x_max, polygon_y_min,
//   polygon_y_max [m] (support polygon); planner_status (granted|overridden|infeasible|invalid,
//   of the last solve in this phase; none: the phase's strategy plans nothing, as the moved
//   nominal transfer of the default double support; TR: granted); solve_us [us] (planner); tick_us
//   [us] (whole controller tick); help_force [N] (practitioner, horizontal); fallen (0|1); then
//   tick_status (ok|held_invalid_sensors|stopping|finished|stopped); joint_error [rad] (largest |q*
//   - q|); com_truth_x, com_truth_y [m] (the simulator's CoM, never seen by the controller);
//   patient_torque [N m] (largest joint torque of the simulated patient, 0 without one);
//   force_left, force_right [N] (each sole's measured normal force, as the controller reads it);
//   sole_left_z, sole_right_z [m] (the simulator's sole frame heights, never seen by the
//   controller: the landing); hazards (what the safety monitor found at the tick, one bit per
//   control::Hazard in its declaration order, docs/safety.md; 0: nothing); fall_warning (0|1);
//   band_count (the band's number of disjoint ranges, 0 when empty or not planned);
//   band_gap_min, band_gap_max [rad/s] (with two ranges or more, the gap between the first two:
//   the band is [band_min, band_gap_min] and [band_gap_max, band_max]; 0, 0 otherwise);
//   step_offset_x, step_offset_y [m] (the step adaptation's landing offset; 0 while off);
//   observed_torque [N m] (the torque observer's largest |tau_hat| on the swing leg: the
//   patient's torque plus the joints' friction, as the controller estimates it; 0 in double
//   support); observed_hip_torque [N m] (its swing hip flexion); patient_hip_torque [N m] (the
//   simulated patient's swing hip flexion torque, never seen by the controller).
//
// Not on the real-time path: allocates and throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "exorehab/io/atomic_file.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::io {

/// JSON value of the outputs: keys keep their insertion order (the documented order).
using Json = nlohmann::ordered_json;

/// Column names of log.csv, in order.
const std::vector<std::string_view>& walkLogColumns();

/// Number of columns of log.csv.
inline constexpr std::size_t kWalkLogColumnCount = 56;

/// One cell of a log.csv row: a number, a whole number (step, fallen) or a word (phase, support,
/// planner_status, tick_status; a static string).
struct WalkLogCell {
  enum class Kind { number, integer, word };
  Kind kind = Kind::number;
  double number = 0.0;
  long integer = 0;
  const char* word = "";
};

/// The cells of one row, in the order of walkLogColumns().
using WalkLogCells = std::array<WalkLogCell, kWalkLogColumnCount>;

/// The cells of `row` (what writeWalkLogRow() writes, and the Python module's log arrays).
/// No allocation.
WalkLogCells walkLogCells(const sim::TickRow& row) noexcept;

/// Appends `value` to `line` in shortest round-trip form ("nan", "inf" when not finite): the
/// number format of the run directory's CSV files.
void appendNumber(std::string& line, double value);

/// The header line of log.csv (with its newline).
void writeWalkLogHeader(std::ostream& out);

/// One row of log.csv (with its newline).
void writeWalkLogRow(std::ostream& out, const sim::TickRow& row);

/// Header and every row of `result`.
void writeWalkLog(std::ostream& out, const sim::WalkResult& result);

/// "ok", "held_invalid_sensors", "finished".
const char* toString(control::TickStatus status) noexcept;

/// What the summary says about the run besides the WalkResult: how it was set up.
struct WalkRunInfo {
  std::string strategy = "op";              ///< "op" | "tr"
  std::string planning_start = "previous";  ///< "previous" | "estimated"
  std::string pace = "nominal";             ///< the --pace text as given
  std::uint64_t seed = 1;                   ///< sensor-noise seed
  double help_force_cap = 0.0;              ///< practitioner's cap [N]; 0 = no help
  double patient_mass = 0.0;                ///< the controller's model [kg]
  double patient_height = 0.0;              ///< [m]
  double plant_mass = 0.0;                  ///< the simulated patient [kg]
  double plant_height = 0.0;                ///< [m]
};

/// "completed" (all steps done, standing still), "fell", "stopped_safely" (a safe stop ended
/// the walk short of its steps, standing still), or "incomplete" (no fall, but the walk did not
/// finish or the robot did not come to rest within the time limit).
const char* walkOutcome(const sim::WalkResult& result) noexcept;

/// The names of the hazards of `hazards` joined by '+' in declaration order ("" for none).
std::string hazardNames(control::HazardSet hazards);

/// The summary object: outcome, strategy, pace, steps_completed, steps_planned,
/// single_support_durations_s, max_reference_cop_outside_m, end_of_step_com_error_m,
/// tick_us {min, mean, p99, max}, fall_reason and fall_time_s (null without a fall),
/// simulated_time_s, wall_time_s, realtime_factor, max_help_force_N, then "setup" (the rest of
/// `info`). Non-finite numbers are written as null.
Json walkSummaryJson(const sim::WalkResult& result, const WalkRunInfo& info);

/// writeWalkLog() into `path`, atomically.
void writeWalkLogFile(const sim::WalkResult& result, const std::string& path);

/// The summary, pretty-printed with a final newline, into `path`, atomically.
void writeWalkSummaryFile(const Json& summary, const std::string& path);

}  // namespace exorehab::io
