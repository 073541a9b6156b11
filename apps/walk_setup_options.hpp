// The flags that configure a simulated walk (patient, gait, controller, simulator), shared by
// `exorehab walk` and `exorehab map`; io/run_setup.hpp decides how the YAML files and the flags
// combine (the Python module uses it too).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "exorehab/io/run_setup.hpp"

namespace exorehab::apps {

using io::buildWalkSetup;
using io::checkOutputDirectory;
using io::WalkSetupOptions;

/// Adds --steps, --mass, --height, --plant-mass, --plant-height, --help-force,
/// --planning-start, --config, --gait-config, --model-config, --set, --sim-config, --seed and
/// --noiseless, --step-push to `sub`, writing into `options`.
void addWalkSetupOptions(CLI::App& sub, WalkSetupOptions& options);

}  // namespace exorehab::apps
