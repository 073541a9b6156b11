// The static standing configuration: level pelvis, both soles flat on the ground plane z = 0,
// legs in the sagittal plane with a slight knee flexion. Used by tests, by the simulator's
// initial state and as the posture task's set-point.
#pragma once

#include <Eigen/Core>

#include "exorehab/model/model_parameters.hpp"

namespace exorehab::model {

struct ModelLayout;

/// Sagittal joint angles of the standing posture (identical for both legs) and the pelvis pose.
struct StandingPosture {
  double hip_flexion = 0.0;    ///< [rad]
  double knee_flexion = 0.0;   ///< [rad]
  double ankle_flexion = 0.0;  ///< dorsiflexion, = knee - hip so that the sole is level [rad]
  double pelvis_x = 0.0;       ///< pelvis origin, forward of the ankle axes [m]
  double pelvis_z = 0.0;       ///< pelvis origin height above the ground [m]
};

/// Solves the standing posture: knee flexion from standing.knee_flexion_deg, hip flexion such
/// that the hip centre is standing.hip_ahead_of_ankle forward of the ankle axis, ankle
/// flexion levelling the sole, pelvis height putting the soles on z = 0. The ankles (and the
/// sole frames) are at x = 0, y = +-hip_half_width. Throws std::invalid_argument naming a
/// standing.* key when the posture is unreachable or violates a joint limit. Cost: O(1).
StandingPosture computeStandingPosture(const ModelParameters& parameters);

/// The same for parameters already validated, from their layout (computeLayout(parameters)), for
/// callers that have computed it: no second validation, no second layout. Throws like
/// computeStandingPosture when the posture is unreachable. Cost: O(1).
StandingPosture computeStandingPosture(const ModelParameters& parameters,
                                       const ModelLayout& layout);

/// The same posture as a configuration vector q (size 19, RobotModel conventions: pelvis
/// position [m], quaternion w,x,y,z, 12 joint angles [rad], left leg first). Throws like
/// computeStandingPosture. Allocates the returned vector.
Eigen::VectorXd standingConfiguration(const ModelParameters& parameters);

/// `posture` as a configuration vector q (as above). Allocates the returned vector.
Eigen::VectorXd standingConfiguration(const StandingPosture& posture);

}  // namespace exorehab::model
