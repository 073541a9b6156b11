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
/// >= 0; control period in (0, 0.1] s; practitioner stiffness, damping >= 0, cap > 0, tilt
/// threshold in [0, 90] degrees, DCM margin in [0, 1] m, `mode` tipping or nominal_path; patient
/// gains >= 0, `torque_limit` one number (every joint) or a map of the six joint names, each in
/// [0, 1000] N m, `behaviour` insistent or adaptive, `effort_variation` constant, ramp or
/// random_walk, reaction delay in [0, 1] s, ramp in [-2, 2], walk intensity in [0, 10]
/// 1/sqrt(s), sideways and lift torques in [-1000, 1000] N m, adaptive gain in [0, 1000] 1/rad
/// and time in [0, 10] s; fall ratio in (0, 1), tilt in (0, 90] degrees; pushes with
/// start_time >= 0, duration > 0 and a finite force; the `faults:` section as
/// configs/simulator.yaml documents it (docs/faults.md). Throws std::invalid_argument naming the
/// key (unknown key, wrong kind, range; a word outside its set names the allowed words).
sim::SimulatorConfig parseSimulatorConfig(std::string_view yaml_text);

/// `config` with one key set from "KEY=VALUE" (KEY dotted as in the YAML file, e.g.
/// "faults.sensors.latency_ticks=2"; VALUE a YAML scalar or flow list), then validated as
/// parseSimulatorConfig() does. Throws std::invalid_argument naming the key.
sim::SimulatorConfig withSimulatorSetting(const sim::SimulatorConfig& config,
                                          const std::string& assignment);

/// parseSimulatorConfig() of the file at `path`; messages start with the path.
sim::SimulatorConfig loadSimulatorConfig(const std::string& path);

/// YAML text of `config` (every key, numbers in shortest round-trip form, enumerations as their
/// words, torque_limit as a map per joint): parseSimulatorConfig(simulatorConfigToYaml(c)) gives
/// back c exactly (the practitioner's `enabled` flag included).
std::string simulatorConfigToYaml(const sim::SimulatorConfig& config);

}  // namespace exorehab::io
