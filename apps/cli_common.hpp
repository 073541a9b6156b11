// Configuration steps shared by the subcommands: one place decides how a YAML file, the
// command-line patient and `key=value` overrides combine.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/model/model_parameters.hpp"

namespace exorehab::apps {

/// Model parameters: the YAML file `path` (configs/model.yaml when empty and present), then the
/// patient's mass [kg] and height [m] when given, then each model `key=value` override in
/// order; validated. Throws std::invalid_argument naming the parameter.
model::ModelParameters loadModelParameters(const std::string& path, std::optional<double> mass,
                                           std::optional<double> height,
                                           const std::vector<std::string>& overrides);

/// Gait parameters from the YAML file `path` (configs/gait.yaml when empty and present), not
/// validated yet (the caller applies its own options first).
gait::GaitParameters loadGaitParametersOrDefault(const std::string& path);

/// "I/N" with 0 <= I < N (the --shard option of campaign and map). Throws
/// std::invalid_argument "--shard: expected I/N ...".
std::pair<int, int> parseShard(const std::string& text);

}  // namespace exorehab::apps
