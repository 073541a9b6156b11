// YAML configuration of the simulated plant's sensors, practitioner and fall criteria
// (configs/simulator.yaml) <-> sim::SimulatorConfig. Nested maps give dotted keys
// ("noise.force"); `pushes` is a list of {start_time, duration, force: [x, y, z]}. Absent keys
// keep the built-in defaults. Configuration time only: allocates and throws
// std::invalid_argument naming the key.
#pragma once

#include <string>
#include <string_view>

#include "exorehab/sim/simulator.hpp"

namespace exorehab::io {

/// Path of the project's default file (configs/simulator.yaml in the source tree).
std::string defaultSimulatorConfigPath();

/// Built-in defaults overridden by the YAML text, then validated: noise standard deviations
/// >= 0; control period in (0, 0.1] s; practitioner stiffness, damping >= 0 and cap > 0; fall
/// ratio in (0, 1), tilt in (0, 90] degrees; pushes with start_time >= 0, duration > 0 and a
/// finite force. Throws std::invalid_argument naming the key (unknown key, wrong kind, range).
sim::SimulatorConfig parseSimulatorConfig(std::string_view yaml_text);

/// parseSimulatorConfig() of the file at `path`; messages start with the path.
sim::SimulatorConfig loadSimulatorConfig(const std::string& path);

/// YAML text of `config` (every key, numbers in shortest round-trip form):
/// parseSimulatorConfig(simulatorConfigToYaml(c)) gives back c exactly (the practitioner's
/// `enabled` flag included).
std::string simulatorConfigToYaml(const sim::SimulatorConfig& config);

}  // namespace exorehab::io
