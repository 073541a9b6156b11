// The nominal gait on the project's MuJoCo model (model/): joint ranges read from the compiled
// model, and the one-call build used by `exorehab gait` and the tests.
#pragma once

#include "exorehab/gait/nominal_gait.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"

namespace exorehab::gait {

/// Ranges of the 12 hinge joints of a compiled model (mjModel::jnt_range of the joints after
/// the free joint, in model order) [rad]. Throws std::invalid_argument if a hinge is not
/// limited. O(1).
JointLimits jointLimits(const model::MujocoRobotModel& model);

/// Builds the MuJoCo model of `model_parameters` (a MujocoRobotModel, the controller's model),
/// and the nominal gait on it from its standing configuration. Throws like
/// NominalGait::build and the model's constructor. Cost: one model compilation plus the IK.
NominalGait buildNominalGait(const GaitParameters& parameters,
                             const model::ModelParameters& model_parameters);

}  // namespace exorehab::gait
