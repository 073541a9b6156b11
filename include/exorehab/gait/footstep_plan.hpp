// Footsteps and phase timeline of a straight walk (docs/design.md, "Gait"): standing with the feet
// side by side, N steps of single support followed by double support, standing again.
// Configuration-time code: allocates.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/gait/support_side.hpp"

namespace exorehab::gait {

/// The other foot.
constexpr SupportSide opposite(SupportSide side) noexcept {
  return side == SupportSide::left ? SupportSide::right : SupportSide::left;
}

/// "left" or "right".
const char* toString(SupportSide side) noexcept;

/// Kind of a phase of the walk.
enum class PhaseKind { double_support, single_support };

/// One phase of the timeline. Times in seconds from the start of the walk.
struct GaitPhase {
  PhaseKind kind = PhaseKind::double_support;
  double start = 0.0;  ///< [s]
  double end = 0.0;    ///< [s]
  /// Index of the step: the single-support phase's own, or, for a double support, the step
  /// that follows it (steps for the final transfer).
  int step = 0;
  /// Single support: the support foot. Double support: the foot taking the weight, i.e. the
  /// next support foot (the last support foot for the final transfer).
  SupportSide support = SupportSide::left;
};

/// One step: a single-support phase and the footprints involved. Positions are sole-frame
/// origins in the world (on the ground, under the ankle axis; soles world-aligned) [m].
struct Step {
  int index = 0;
  SupportSide support = SupportSide::left;
  SupportSide swing = SupportSide::right;
  Eigen::Vector3d support_sole = Eigen::Vector3d::Zero();
  Eigen::Vector3d swing_start = Eigen::Vector3d::Zero();  ///< take-off footprint
  Eigen::Vector3d swing_end = Eigen::Vector3d::Zero();    ///< touch-down footprint
  double take_off = 0.0;                                  ///< start of single support [s]
  double touch_down = 0.0;                                ///< end of single support [s]
};

/// Footprints and timeline of the walk. Footprint k (landing of step k) is step_length ahead of
/// footprint k-1 along x, except the last one, which lands beside the support foot: the first
/// and last steps move the swing foot by one step length, the others by two.
struct FootstepPlan {
  double lateral_spacing = 0.0;  ///< distance between the left and right sole frames [m]
  Eigen::Vector3d initial_left = Eigen::Vector3d::Zero();
  Eigen::Vector3d initial_right = Eigen::Vector3d::Zero();
  Eigen::Vector3d final_left = Eigen::Vector3d::Zero();
  Eigen::Vector3d final_right = Eigen::Vector3d::Zero();
  std::vector<Step> steps;
  std::vector<GaitPhase> phases;  ///< contiguous, from 0 to duration
  double duration = 0.0;          ///< [s]

  /// The phase containing time t [s] (clamped to the walk; at a boundary, the later phase).
  /// O(log #phases).
  const GaitPhase& phaseAt(double time) const noexcept;
};

/// Builds the plan from validated parameters and the lateral spacing actually used [m] (the
/// parameter's, or the model's when the parameter is 0). Feet start at x = 0,
/// y = +-lateral_spacing / 2. Throws std::invalid_argument on a non-positive spacing. O(N).
FootstepPlan planFootsteps(const GaitParameters& parameters, double lateral_spacing);

}  // namespace exorehab::gait
