// The options that configure a simulated walk (patient, gait, controller, simulator), shared by
// `exorehab walk` and `exorehab map`: one place decides how the YAML files and the flags combine.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::apps {

struct WalkSetupOptions {
  std::optional<int> steps;
  std::optional<double> mass;          // [kg]
  std::optional<double> height;        // [m]
  std::optional<double> plant_mass;    // [kg]
  std::optional<double> plant_height;  // [m]
  std::optional<double> help_force;    // [N], 0 = no help; absent: the simulator YAML's
  std::string planning_start;          // empty: the controller YAML's
  std::string config;
  std::string gait_config;
  std::string model_config;
  std::string sim_config;
  std::vector<std::string> overrides;
  std::optional<std::uint64_t> seed;     // absent: the simulator YAML's
  std::vector<std::string> step_pushes;  // "STEP,PHASE,DURATION_S,FX_N,FY_N" each
  bool noiseless = false;
};

/// Adds --steps, --mass, --height, --plant-mass, --plant-height, --help-force,
/// --planning-start, --config, --gait-config, --model-config, --set, --sim-config, --seed and
/// --noiseless, --step-push to `sub`, writing into `options`.
void addWalkSetupOptions(CLI::App& sub, WalkSetupOptions& options);

/// The walk these options describe, for `strategy` ("op" or "tr"): configs/model.yaml (or
/// --model-config), --mass/--height, each --set (both the controller's model and the plant),
/// then --plant-mass/--plant-height (the plant only); configs/gait.yaml (or --gait-config),
/// --steps; configs/controller.yaml (or --config), --planning-start; configs/simulator.yaml (or
/// --sim-config), --help-force, --seed, --noiseless. Everything validated; throws
/// std::invalid_argument naming the flag or key.
sim::WalkSetup buildWalkSetup(const WalkSetupOptions& options, const std::string& strategy);

/// Refuses an output directory that can never be written (an existing file, a read-only
/// parent), before the work rather than after it.
void checkOutputDirectory(const std::string& output);

}  // namespace exorehab::apps
