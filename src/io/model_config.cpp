#include "exorehab/io/model_config.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace exorehab::io {
namespace {

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(first, last - first + 1));
}

void applyNode(const YAML::Node& node, const std::string& prefix,
               model::ModelParameters& parameters) {
  if (node.IsNull()) {
    if (prefix.empty()) return;  // an empty file
    throw std::invalid_argument("model parameter '" + prefix + "' has no value");
  }
  if (node.IsMap()) {
    for (const auto& item : node) {
      const std::string key = item.first.as<std::string>();
      applyNode(item.second, prefix.empty() ? key : prefix + "." + key, parameters);
    }
    return;
  }
  if (prefix.empty()) throw std::invalid_argument("model configuration: expected a YAML map");
  if (!node.IsScalar()) {
    throw std::invalid_argument("model parameter '" + prefix + "' must be a number, not a list");
  }
  // Fail on an unknown key before complaining about its value.
  (void)model::getParameter(parameters, prefix);
  model::setParameter(parameters, prefix, parseParameterValue(prefix, node.Scalar()));
}

}  // namespace

std::string defaultModelConfigPath() {
#ifdef EXOREHAB_SOURCE_DIR
  return std::string(EXOREHAB_SOURCE_DIR) + "/configs/model.yaml";
#else
  return "configs/model.yaml";
#endif
}

double parseParameterValue(std::string_view key, std::string_view text) {
  const std::string value = trim(text);
  double result = 0.0;
  const char* begin = value.data();
  const char* end = value.data() + value.size();
  const auto [ptr, error] = std::from_chars(begin, end, result);
  if (value.empty() || error != std::errc() || ptr != end || !std::isfinite(result)) {
    throw std::invalid_argument("model parameter '" + std::string(key) + "': '" + value +
                                "' is not a number");
  }
  return result;
}

void applyModelYaml(std::string_view yaml_text, model::ModelParameters& parameters) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(std::string("model configuration: malformed YAML: ") + e.what());
  }
  applyNode(root, "", parameters);
}

void applyModelYamlFile(const std::string& path, model::ModelParameters& parameters) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("model configuration: cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    applyModelYaml(text.str(), parameters);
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
  const std::string key = trim(assignment.substr(0, equal));
  (void)model::getParameter(parameters, key);  // unknown key: throws, naming it
  model::setParameter(parameters, key, parseParameterValue(key, assignment.substr(equal + 1)));
}

}  // namespace exorehab::io
