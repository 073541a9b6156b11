// The nominal gait on the project's MuJoCo model.
#include "exorehab/gait/gait_model.hpp"

#include <stdexcept>
#include <string>

#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/standing_posture.hpp"

namespace exorehab::gait {

JointLimits jointLimits(const model::MujocoRobotModel& robot) {
  const mjModel& m = robot.mujocoModel();
  constexpr int kHinges = control::RobotModel::kJointCount;
  if (m.njnt != kHinges + 1) {
    throw std::invalid_argument("gait: expected a free joint and 12 hinges, the model has " +
                                std::to_string(m.njnt) + " joints");
  }
  JointLimits limits;
  const auto& names = jointNames();
  for (int j = 0; j < kHinges; ++j) {
    const int id = j + 1;
    if (!m.jnt_limited[id]) {
      throw std::invalid_argument("gait: joint " + names[static_cast<std::size_t>(j)] +
                                  " of the model has no range");
    }
    limits.lower(j) = m.jnt_range[2 * id];
    limits.upper(j) = m.jnt_range[2 * id + 1];
  }
  return limits;
}

NominalGait buildNominalGait(const GaitParameters& parameters,
                             const model::ModelParameters& model_parameters) {
  const model::GeneratedModel generated =
      model::generateModel(model_parameters, model::ModelUse::simulation);
  model::MujocoRobotModel robot(model::loadMjcfString(generated.mjcf));
  const Eigen::VectorXd standing = model::standingConfiguration(generated.posture);
  return NominalGait::build(parameters, robot, standing, jointLimits(robot));
}

}  // namespace exorehab::gait
