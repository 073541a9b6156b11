// YAML configuration of the walking controller (configs/controller.yaml) <-> the struct
// control::WalkControllerConfig. The YAML mirrors the struct: one top-level key per field, a
// nested map per nested struct, so that
//   admittance_x:
//     kp: 2.0   # [1/s]
// sets the dotted key "admittance_x.kp". A file need not list every key: absent keys keep their
// current value. Joint vectors take a list (6 swing-leg joints, or 12 joints: left leg then right
// leg, each in control::kLegJointNames order) or one number for every joint.
// Configuration time only: allocates and throws std::invalid_argument naming the key.
#pragma once

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "exorehab/control/walk_controller.hpp"

namespace exorehab::io {

/// One settable field of WalkControllerConfig: dotted key, where it lives, admissible range
/// (numbers and every element of a vector), unit.
struct ControllerParameterEntry {
  std::string key;  ///< e.g. "admittance_x.kp"
  std::variant<double*, guide::Vector6*, control::Vector12*, bool*, control::Strategy*,
               control::PlanningStart*, control::DerivativeConvention*,
               control::DoubleSupportReference*, control::TargetTime*>
      value;
  double lower = 0.0;            ///< admissible minimum
  double upper = 0.0;            ///< admissible maximum (inclusive)
  bool lower_exclusive = false;  ///< the minimum itself is not admissible
  std::string unit;              ///< e.g. "s", "-" for ratios; empty for words and flags
};

/// Table of every field of `config` (pointers into it), in the order of configs/controller.yaml.
std::vector<ControllerParameterEntry> controllerParameterTable(
    control::WalkControllerConfig& config);

/// Path of the project's default controller file (configs/controller.yaml in the source tree).
std::string defaultControllerConfigPath();

/// Applies every key of the YAML text to `config`. Throws std::invalid_argument naming the key
/// for an unknown key, a value of the wrong kind (a word where a number is expected, a list of
/// the wrong length, an unknown word) or malformed YAML. Range checks: see validate().
void applyControllerYaml(std::string_view yaml_text, control::WalkControllerConfig& config);

/// Checks every field against its range in controllerParameterTable() and the relations
/// between fields (pace_min < pace_max). Throws std::invalid_argument whose message names the
/// offending key. Gains whose admissible range depends on the gait (kd < 1/omega with the
/// published derivative convention) are checked when the controller is built.
void validate(const control::WalkControllerConfig& config);

/// Compiled defaults overridden by the YAML text, then validated.
control::WalkControllerConfig parseControllerConfig(std::string_view yaml_text);

/// parseControllerConfig() of the file at `path`; an unreadable file is an
/// std::invalid_argument too. Messages start with the path.
control::WalkControllerConfig loadControllerConfig(const std::string& path);

/// YAML text of `config` (every key, numbers in shortest round-trip form, no comments):
/// parseControllerConfig(toYaml(c)) gives back c exactly.
std::string controllerConfigToYaml(const control::WalkControllerConfig& config);

/// "op" / "tr" (as the command line writes them); throws std::invalid_argument otherwise.
control::Strategy parseStrategy(std::string_view text);
/// "estimated" / "previous"; throws std::invalid_argument otherwise.
control::PlanningStart parsePlanningStart(std::string_view text);
/// "estimated" / "previous".
const char* toString(control::PlanningStart start) noexcept;
/// "nominal" / "planned"; throws std::invalid_argument otherwise.
control::DoubleSupportReference parseDoubleSupportReference(std::string_view text);
/// "nominal" / "planned".
const char* toString(control::DoubleSupportReference reference) noexcept;
/// "path_speed" / "nominal_profile"; throws std::invalid_argument otherwise.
control::TargetTime parseTargetTime(std::string_view text);
/// "path_speed" / "nominal_profile".
const char* toString(control::TargetTime target_time) noexcept;
/// "published" / "hrp4"; throws std::invalid_argument otherwise.
control::DerivativeConvention parseDerivativeConvention(std::string_view text);
/// "published" / "hrp4".
const char* toString(control::DerivativeConvention convention) noexcept;

}  // namespace exorehab::io
