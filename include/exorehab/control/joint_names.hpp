// The names of the legs and of the actuated joints, in model order (docs/design.md, "The
// plant"): the one table the MJCF generator, the simulator, the gait, the state estimator and
// the configuration readers name joints and frames from. A joint of the model is "<side>_<leg
// joint>", e.g. "left_knee".
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace exorehab::control {

/// The legs, in model order (left first): prefixes of the per-leg names of the model.
inline constexpr std::array<std::string_view, 2> kSideNames{"left", "right"};

/// Joint names of one leg, in model order (prefix "left_" or "right_").
inline constexpr std::array<std::string_view, 6> kLegJointNames{
    "hip_flexion", "hip_abduction", "hip_rotation", "knee", "ankle_flexion", "ankle_inversion"};

/// Number of actuated joints of the model: both legs.
inline constexpr std::size_t kModelJointCount = kSideNames.size() * kLegJointNames.size();

/// "<side>_<name>", e.g. sideName(0, "sole") = "left_sole". `side` < 2.
inline std::string sideName(std::size_t side, std::string_view name) {
  return std::string(kSideNames[side]) + "_" + std::string(name);
}

/// Name of actuated joint `index` (< kModelJointCount) in model order: "left_hip_flexion", ...,
/// "right_ankle_inversion".
inline std::string jointName(std::size_t index) {
  return sideName(index / kLegJointNames.size(), kLegJointNames[index % kLegJointNames.size()]);
}

}  // namespace exorehab::control
