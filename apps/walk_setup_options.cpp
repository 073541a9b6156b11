#include "walk_setup_options.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "cli_common.hpp"
#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/io/simulator_config.hpp"

namespace exorehab::apps {
namespace {

model::ModelParameters controllerModel(const WalkSetupOptions& options) {
  return loadModelParameters(options.model_config, options.mass, options.height, options.overrides);
}

model::ModelParameters plantModel(const WalkSetupOptions& options,
                                  const model::ModelParameters& belief) {
  model::ModelParameters parameters = belief;
  if (options.plant_mass) model::setParameter(parameters, "patient.mass", *options.plant_mass);
  if (options.plant_height) {
    model::setParameter(parameters, "patient.height", *options.plant_height);
  }
  model::validate(parameters);
  return parameters;
}

gait::GaitParameters gaitParameters(const WalkSetupOptions& options) {
  gait::GaitParameters parameters = loadGaitParametersOrDefault(options.gait_config);
  if (options.steps) gait::setGaitParameter(parameters, "footsteps.steps", *options.steps);
  gait::validate(parameters);
  return parameters;
}

control::WalkControllerConfig controllerConfig(const WalkSetupOptions& options,
                                               const std::string& strategy) {
  control::WalkControllerConfig config;
  if (!options.config.empty()) {
    config = io::loadControllerConfig(options.config);
  } else if (std::filesystem::exists(io::defaultControllerConfigPath())) {
    config = io::loadControllerConfig(io::defaultControllerConfigPath());
  }
  try {
    config.strategy = io::parseStrategy(strategy);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--strategy: ") + e.what());
  }
  if (!options.planning_start.empty()) {
    config.planning_start = io::parsePlanningStart(options.planning_start);
  }
  io::validate(config);
  return config;
}

sim::SimulatorConfig simulatorConfig(const WalkSetupOptions& options) {
  const std::string path =
      options.sim_config.empty() ? io::defaultSimulatorConfigPath() : options.sim_config;
  sim::SimulatorConfig config = options.sim_config.empty() && !std::filesystem::exists(path)
                                    ? sim::SimulatorConfig{}
                                    : io::loadSimulatorConfig(path);
  if (options.help_force) {
    const double force = *options.help_force;
    if (!(force >= 0.0) || !std::isfinite(force)) {
      throw std::invalid_argument("--help-force: expected a force >= 0 [N], got " +
                                  std::to_string(force));
    }
    config.practitioner.enabled = force > 0.0;
    if (config.practitioner.enabled) config.practitioner.force_cap = force;
  }
  if (options.seed) config.noise.seed = *options.seed;
  if (options.noiseless) {
    const std::uint64_t seed = config.noise.seed;
    config.noise = sim::SensorNoise{0, 0, 0, 0, 0, 0, 0, seed};
  }
  return config;
}

// "STEP,PHASE,DURATION_S,FX_N,FY_N": a push on the pelvis timed by the step.
sim::StepPush parseStepPush(const std::string& text, int steps) {
  const std::string what = "--step-push STEP,PHASE,DURATION_S,FX_N,FY_N";
  const std::vector<double> v = sim::parseNumberList(text, what);
  if (v.size() != 5) throw std::invalid_argument(what + ": expected 5 numbers, got '" + text + "'");
  if (v[0] < 0 || std::floor(v[0]) != v[0] || v[0] >= steps) {
    throw std::invalid_argument(what + ": STEP must be a whole number in 0.." +
                                std::to_string(steps - 1) + ", got '" + text + "'");
  }
  if (!(v[1] >= 0.0 && v[1] <= 1.0)) {
    throw std::invalid_argument(what + ": PHASE must be in [0, 1], got '" + text + "'");
  }
  if (!(v[2] > 0.0))
    throw std::invalid_argument(what + ": DURATION_S must be > 0, got '" + text + "'");
  sim::StepPush push;
  push.step = static_cast<int>(v[0]);
  push.phase = v[1];
  push.duration = v[2];
  push.force = Eigen::Vector3d(v[3], v[4], 0.0);
  return push;
}

}  // namespace

void checkOutputDirectory(const std::string& output) {
  namespace fs = std::filesystem;
  if (output.empty()) throw std::invalid_argument("-o RUN_DIR must not be empty");
  const fs::path target = fs::absolute(output);
  if (fs::exists(target) && !fs::is_directory(target)) {
    throw std::invalid_argument("-o " + output + ": exists and is not a directory");
  }
  fs::path existing = target;
  while (!fs::exists(existing) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing) || ::access(existing.c_str(), W_OK | X_OK) != 0) {
    throw std::invalid_argument("-o " + output + ": cannot create or write into '" +
                                existing.string() + "'");
  }
}

sim::WalkSetup buildWalkSetup(const WalkSetupOptions& options, const std::string& strategy) {
  sim::WalkSetup setup;
  setup.controller = controllerConfig(options, strategy);
  setup.controller_model = controllerModel(options);
  setup.plant_model = plantModel(options, setup.controller_model);
  setup.gait = gaitParameters(options);
  setup.simulator = simulatorConfig(options);
  for (const std::string& text : options.step_pushes) {
    setup.step_pushes.push_back(parseStepPush(text, setup.gait.footsteps.steps));
  }
  return setup;
}

void addWalkSetupOptions(CLI::App& sub, WalkSetupOptions& options) {
  sub.add_option("--steps", options.steps, "number of steps (gait: footsteps.steps)")
      ->check(CLI::Range(1, 1000));
  sub.add_option("--mass", options.mass,
                 "patient body mass [kg], for the plant and the controller's model");
  sub.add_option("--height", options.height,
                 "patient height [m], for the plant and the controller's model");
  sub.add_option("--plant-mass", options.plant_mass,
                 "body mass of the simulated patient only [kg] (the controller keeps --mass)");
  sub.add_option("--plant-height", options.plant_height,
                 "height of the simulated patient only [m] (the controller keeps --height)");
  sub.add_option("--help-force", options.help_force,
                 "practitioner's light help at the pelvis, saturated at N [N]; 0 = off "
                 "(default: the simulator YAML, off). In the YAML's default tipping mode the "
                 "practitioner acts only while the pelvis tilts past practitioner."
                 "tilt_threshold_deg or the DCM leaves the soles in contact by more than "
                 "practitioner.dcm_margin, pulling the pelvis over the soles' centre; "
                 "nominal_path mode pulls it along the nominal pelvis path at all times");
  sub.add_option("--planning-start", options.planning_start,
                 "LIP state OP plans from: estimated or previous (default: the controller YAML)")
      ->check(CLI::IsMember({"estimated", "previous"}));
  sub.add_option("--config", options.config,
                 "controller YAML (default: " + io::defaultControllerConfigPath() + ")");
  sub.add_option("--gait-config", options.gait_config,
                 "gait YAML (default: " + gait::defaultGaitConfigPath() + ")");
  sub.add_option("--model-config", options.model_config,
                 "model YAML (default: " + io::defaultModelConfigPath() + ")");
  sub.add_option("--set", options.overrides,
                 "override a model YAML key for the plant and the controller's model, e.g. "
                 "--set exo.sole.friction=0.8 (repeatable)")
      ->take_all();
  sub.add_option("--sim-config", options.sim_config,
                 "simulator YAML: sensor noise, practitioner, fall criteria, pushes (default: " +
                     io::defaultSimulatorConfigPath() + ")");
  sub.add_option("--seed", options.seed, "seed of the sensor noise (default: the simulator YAML)");
  sub.add_flag("--noiseless", options.noiseless, "sensors without noise (every deviation 0)");
  sub.add_option("--step-push", options.step_pushes,
                 "a push on the pelvis timed by a step: STEP,PHASE,DURATION_S,FX_N,FY_N (starts "
                 "PHASE x the nominal single support after step STEP's take-off; repeatable)")
      ->take_all();
}

}  // namespace exorehab::apps
