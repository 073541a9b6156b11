// YAML configuration of the patient-exoskeleton model (configs/model.yaml) and command-line
// overrides "key=value". Nested YAML maps give the dotted keys of model_parameters.hpp:
//   patient:
//     mass: 75.0   # [kg]
// sets "patient.mass". A file need not list every key: absent keys keep their current value.
// Configuration time only: allocates and throws std::invalid_argument naming the parameter.
#pragma once

#include <string>
#include <string_view>

#include "exorehab/model/model_parameters.hpp"

namespace exorehab::io {

/// Path of the project's default model file (configs/model.yaml in the source tree).
std::string defaultModelConfigPath();

/// Applies every key of the YAML text to `parameters`. Throws std::invalid_argument for an
/// unknown key, a value that is not a number, a list where a number is expected, or malformed
/// YAML. Does not range-check (see model::validate).
void applyModelYaml(std::string_view yaml_text, model::ModelParameters& parameters);

/// Reads the YAML file at `path` and applies it (as applyModelYaml). Throws
/// std::invalid_argument if the file cannot be read or is invalid.
void applyModelYamlFile(const std::string& path, model::ModelParameters& parameters);

/// Compiled defaults overridden by the file at `path`, then validated.
model::ModelParameters loadModelParameters(const std::string& path);

/// Applies one "key=value" override (the form of `exorehab model --set`). Throws
/// std::invalid_argument naming the key when it is unknown or the value is not a number.
void applyParameterOverride(std::string_view assignment, model::ModelParameters& parameters);

/// Parses a whole decimal number (e.g. "75", "-1.5e-3"); throws std::invalid_argument
/// naming `key` if `text` is anything else (trailing characters, "nan", empty).
double parseParameterValue(std::string_view key, std::string_view text);

}  // namespace exorehab::io
