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

std::pair<int, int> parseShard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used_i = 0, used_n = 0;
    const int i = std::stoi(text.substr(0, slash), &used_i);
    const int n = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1 || n < 1 || i < 0 || i >= n) {
      throw std::invalid_argument("range");
    }
    return {i, n};
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard: expected I/N with 0 <= I < N (e.g. 0/4), got '" + text +
                                "'");
  }
}

}  // namespace exorehab::apps
