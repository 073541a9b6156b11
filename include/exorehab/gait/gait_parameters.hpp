// Parameters of the nominal gait (docs/design.md, "Gait"): footsteps, timing, CoM/CoP plan, swing
// foot, inverse kinematics. Plain data with a dotted key per field ("timing.single_support",
// ...), through which configs/gait.yaml and the command line set it. Configuration time only:
// these functions allocate and throw.
#pragma once

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "exorehab/gait/support_side.hpp"
#include "exorehab/lip/pendulum.hpp"
#include "exorehab/lip/support_polygon.hpp"

namespace exorehab::gait {

/// Where the feet go: a straight walk starting and ending with the feet side by side.
struct FootstepParameters {
  int steps = 10;             ///< number of steps (single-support phases) [-]
  double step_length = 0.20;  ///< forward distance between successive footprints [m]
  /// Distance between the left and right sole frames [m]; 0 takes it from the model (the sole
  /// frames of its standing posture, i.e. its hip width).
  double lateral_spacing = 0.0;
  SupportSide first_swing = SupportSide::right;  ///< leg that swings first
};

/// Durations of the phases.
struct TimingParameters {
  double single_support = 0.9;    ///< one single-support phase [s]
  double double_support = 0.3;    ///< one double-support phase between two steps [s]
  double initial_transfer = 1.0;  ///< standing at rest -> first take-off (double support) [s]
  double final_transfer = 1.2;    ///< last touch-down -> standing at rest (double support) [s]
  double sample_rate = 1000.0;    ///< rate of the joint trajectory samples [Hz]
};

/// The CoM of the LIP (eq. (3), docs/design.md, "LIP and DCM") and the CoP profile driving it.
struct ComParameters {
  /// CoM height c_z below the model's CoM height in its standing posture [m]: bends the knees
  /// enough for the legs to reach the footprints of a step.
  double lowering = 0.02;
  double gravity = lip::kStandardGravity;  ///< [m/s^2]
  double standing_x = 0.0;  ///< CoM (= CoP) at rest, standing, in the sole frames, forward [m]
  /// CoP at take-off of the swing foot, support-sole frame, forward [m]. The CoP stays near the
  /// ankle (the sole reaches 0.057 m behind it) so that the CoM does too: a CoM far ahead of
  /// the support ankle, with a flat sole and a level pelvis, exceeds the ankle's dorsiflexion.
  double heel_x = -0.04;
  double toe_x = 0.06;            ///< CoP at touch-down of the swing foot, support-sole frame [m]
  double last_step_toe_x = 0.06;  ///< CoP at the last touch-down, support-sole frame [m]
  double inward_y = 0.0;          ///< CoP offset toward the other foot in single support [m]
};

/// The swing foot's motion: sole parallel to the ground, at rest at take-off and touch-down.
struct SwingParameters {
  double clearance = 0.05;  ///< highest lift of the sole above the ground [m]
  /// Fraction of the swing at which the lift peaks [-]. Later than mid-swing lifts the foot
  /// mostly once it has come forward under the hip, which keeps the flat swing sole within the
  /// ankle's dorsiflexion range.
  double lift_peak = 0.5;
};

/// Whole-body inverse kinematics (damped Gauss-Newton).
struct IkParameters {
  double tolerance = 1e-9;  ///< largest task error accepted [m, rad]
  int max_iterations = 50;  ///< Gauss-Newton iterations per solve [-]
  double damping = 1e-6;    ///< Levenberg-Marquardt damping lambda [-]
  /// Solve on every stride-th sample (and at every phase boundary); the samples between are
  /// the cubic Hermite of the solved q and v at both ends [-]. 5 at 1 kHz: 200 solves per
  /// second, within 3e-8 rad and 1e-5 rad/s of solving every sample (gait_nominal_test), a
  /// fifth of the solves.
  int stride = 5;
};

/// Everything the nominal gait needs.
struct GaitParameters {
  FootstepParameters footsteps;
  TimingParameters timing;
  ComParameters com;
  SwingParameters swing;
  IkParameters ik;
  /// The sole as support polygon U in the sole frame (origin under the ankle axis, x forward)
  /// [m]; must match the model's sole (docs/design.md, "The plant").
  lip::SupportPolygon sole{-0.057, 0.293, -0.061, 0.061};
};

/// One settable parameter: dotted key, where it lives, admissible range, unit.
struct GaitParameterEntry {
  std::string key;  ///< e.g. "timing.single_support"
  std::variant<double*, int*> value;
  double lower;      ///< admissible minimum (inclusive)
  double upper;      ///< admissible maximum (inclusive)
  std::string unit;  ///< e.g. "s"
};

/// Table of the numeric parameters of `parameters` (pointers into it); "footsteps.first_swing"
/// is the one non-numeric key ("left" or "right"). Allocates.
std::vector<GaitParameterEntry> gaitParameterTable(GaitParameters& parameters);

/// Sets the numeric parameter `key` (integers must be whole). Range checks are left to
/// validate(). Throws std::invalid_argument naming the key if it is unknown.
void setGaitParameter(GaitParameters& parameters, std::string_view key, double value);

/// Applies one "key=value" override (the form of `exorehab gait --set`): a numeric key, or
/// footsteps.first_swing=left|right. Range checks are left to validate(). Throws
/// std::invalid_argument naming the key when it is unknown or the value is not a number.
void applyGaitOverride(std::string_view assignment, GaitParameters& parameters);

/// Checks every field against its range and the relations between fields (CoP points inside
/// the sole, sole extents ordered, durations a whole number of samples...). Throws
/// std::invalid_argument whose message starts with the offending key. Cost: O(#parameters).
void validate(const GaitParameters& parameters);

/// Reads a YAML document (the layout of configs/gait.yaml) over the defaults: every key is
/// optional, an unknown key or a non-numeric value is rejected naming the key. Validates.
GaitParameters parseGaitParameters(std::string_view yaml_text);

/// parseGaitParameters() of the file at `path`; throws std::runtime_error if unreadable.
GaitParameters loadGaitParameters(const std::string& path);

/// Path of configs/gait.yaml in the source tree.
std::string defaultGaitConfigPath();

}  // namespace exorehab::gait
