#include "exorehab/io/model_config.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

#include "exorehab/common/yaml_tree.hpp"

namespace exorehab::io {

std::string defaultModelConfigPath() {
#ifdef EXOREHAB_SOURCE_DIR
  return std::string(EXOREHAB_SOURCE_DIR) + "/configs/model.yaml";
#else
  return "configs/model.yaml";
#endif
}

double parseParameterValue(std::string_view key, std::string_view text) {
  return common::parseFiniteNumber(text, "model parameter '" + std::string(key) + "'");
}

void applyModelYaml(std::string_view yaml_text, model::ModelParameters& parameters) {
  const YAML::Node root = common::parseYaml(yaml_text, "model configuration");
  common::forEachLeaf(
      root, "model configuration", "model parameter",
      [&](const std::string& key, const YAML::Node& node) {
        if (!node.IsScalar()) {
          throw std::invalid_argument("model parameter '" + key + "' must be a number, not a list");
        }
        // Fail on an unknown key before complaining about its value.
        (void)model::getParameter(parameters, key);
        model::setParameter(parameters, key, parseParameterValue(key, node.Scalar()));
      });
}

void applyModelYamlFile(const std::string& path, model::ModelParameters& parameters) {
  const std::string text = common::readTextFile(path, "model configuration");
  try {
    applyModelYaml(text, parameters);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

model::ModelParameters loadModelParameters(const std::string& path) {
  model::ModelParameters parameters;
  applyModelYamlFile(path, parameters);
  model::validate(parameters);
  return parameters;
}

void applyParameterOverride(std::string_view assignment, model::ModelParameters& parameters) {
  const auto equal = assignment.find('=');
  if (equal == std::string_view::npos) {
    throw std::invalid_argument("model parameter override '" + std::string(assignment) +
                                "' must read key=value");
  }
  const std::string key = common::trimmed(assignment.substr(0, equal));
  (void)model::getParameter(parameters, key);  // unknown key: throws, naming it
  model::setParameter(parameters, key, parseParameterValue(key, assignment.substr(equal + 1)));
}

}  // namespace exorehab::io
