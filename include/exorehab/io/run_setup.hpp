// How the options of a run become its configuration, in one place for the command line
// (apps/) and the Python module (bindings/python/): the model (YAML file, patient, `key=value`
// overrides), the gait (YAML file, options, overrides), a walk (model, gait, controller and
// simulator YAML files, flags) and a walk's run directory (controller.yaml, simulator.yaml,
// log.csv, summary.json). Configuration time only: allocates and throws std::invalid_argument
// naming the flag or key that is wrong.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/io/walk_log.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::io {

/// Model parameters: the YAML file `path` (configs/model.yaml when empty and present), then the
/// patient's mass [kg] and height [m] when given, then each model `key=value` override in
/// order; validated. Throws std::invalid_argument naming the parameter.
model::ModelParameters loadModelParameters(const std::string& path, std::optional<double> mass,
                                           std::optional<double> height,
                                           const std::vector<std::string>& overrides);

/// Gait parameters from the YAML file `path` (configs/gait.yaml when empty and present), not
/// validated yet (the caller applies its own options first).
gait::GaitParameters loadGaitParametersOrDefault(const std::string& path);

/// The options of `exorehab gait`.
struct GaitSetupOptions {
  std::string config;                    ///< gait YAML; empty: configs/gait.yaml
  std::optional<int> steps;              ///< footsteps.steps
  std::optional<double> step_length;     ///< footsteps.step_length [m]
  std::optional<double> single_support;  ///< timing.single_support [s]
  std::optional<double> double_support;  ///< timing.double_support [s]
  std::vector<std::string> overrides;    ///< gait `key=value`, applied last, in order
};

/// The gait these options describe: the YAML file, then steps, step length, single- and
/// double-support durations, then each override; validated.
gait::GaitParameters buildGaitParameters(const GaitSetupOptions& options);

/// Most steps a walk may have (--steps): far beyond any rehabilitation session [-].
inline constexpr int kMaxWalkSteps = 1000;

/// The options that configure a simulated walk (patient, gait, controller, simulator), shared
/// by `exorehab walk`, `exorehab map` and exorehab.walk() in Python.
struct WalkSetupOptions {
  std::optional<int> steps;
  std::optional<double> mass;          ///< [kg]
  std::optional<double> height;        ///< [m]
  std::optional<double> plant_mass;    ///< [kg]
  std::optional<double> plant_height;  ///< [m]
  std::optional<double> help_force;    ///< [N], 0 = no help; absent: the simulator YAML's
  std::string planning_start;          ///< empty: the controller YAML's
  std::string config;
  std::string gait_config;
  std::string model_config;
  std::string sim_config;
  std::vector<std::string> overrides;
  /// Model `key=value` overrides of the plant only (e.g. a segment-length fault), applied after
  /// --plant-mass/--plant-height.
  std::vector<std::string> plant_overrides;
  std::optional<std::uint64_t> seed;     ///< absent: the simulator YAML's
  std::vector<std::string> step_pushes;  ///< "STEP,PHASE,DURATION_S,FX_N,FY_N" each
  bool noiseless = false;
  std::optional<double> stop_at;  ///< a practitioner's stop button at this time [s]
  /// "KEY=VALUE" each, KEY under the simulator YAML's `faults:` (e.g. "sensors.latency_ticks=2"),
  /// applied last, in order.
  std::vector<std::string> faults;
};

/// The walk these options describe, for `strategy` ("op" or "tr"): configs/model.yaml (or
/// --model-config), --mass/--height, each --set (both the controller's model and the plant),
/// then --plant-mass/--plant-height and each --plant-set (the plant only); configs/gait.yaml (or
/// --gait-config),
/// --steps; configs/controller.yaml (or --config), --planning-start; configs/simulator.yaml (or
/// --sim-config), --help-force, --seed, --noiseless, each --fault. Everything validated; throws
/// std::invalid_argument naming the flag or key. The pace is left nominal (sim::parsePace).
sim::WalkSetup buildWalkSetup(const WalkSetupOptions& options, const std::string& strategy);

/// Refuses an output directory that can never be written (an existing file, a read-only
/// parent), before the work rather than after it.
void checkOutputDirectory(const std::string& output);

/// What the summary records of a walk's set-up; `pace` is the pace text as given.
WalkRunInfo walkRunInfo(const sim::WalkSetup& setup, const std::string& pace);

/// Writes a walk's run directory `dir` (created if needed): a stale summary.json is removed
/// first, then controller.yaml and simulator.yaml (the configurations used), log.csv and, last,
/// summary.json, each atomically. Returns the summary written.
Json writeWalkRun(const std::string& dir, const sim::WalkSetup& setup,
                  const sim::WalkResult& result, const WalkRunInfo& info);

}  // namespace exorehab::io
