#include "cli_common.hpp"

#include <filesystem>

#include "exorehab/io/model_config.hpp"

namespace exorehab::apps {

model::ModelParameters loadModelParameters(const std::string& path, std::optional<double> mass,
                                           std::optional<double> height,
                                           const std::vector<std::string>& overrides) {
  model::ModelParameters parameters;
  if (!path.empty()) {
    io::applyModelYamlFile(path, parameters);
  } else if (std::filesystem::exists(io::defaultModelConfigPath())) {
    io::applyModelYamlFile(io::defaultModelConfigPath(), parameters);
  }
  if (mass) model::setParameter(parameters, "patient.mass", *mass);
  if (height) model::setParameter(parameters, "patient.height", *height);
  for (const std::string& assignment : overrides) {
    io::applyParameterOverride(assignment, parameters);
  }
  model::validate(parameters);
  return parameters;
}

gait::GaitParameters loadGaitParametersOrDefault(const std::string& path) {
  if (!path.empty()) return gait::loadGaitParameters(path);
  if (std::filesystem::exists(gait::defaultGaitConfigPath())) {
    return gait::loadGaitParameters(gait::defaultGaitConfigPath());
  }
  return {};
}

}  // namespace exorehab::apps
