// Options of a run -> its configuration (the command line's and the Python module's), and the
// walk's run directory.
#include "exorehab/io/run_setup.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "exorehab/common/atomic_file.hpp"
#include "exorehab/common/yaml_tree.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/io/replay_log.hpp"
#include "exorehab/io/simulator_config.hpp"
#include "exorehab/model/mjcf.hpp"

namespace exorehab::io {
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
  for (const std::string& assignment : options.plant_overrides) {
    try {
      applyParameterOverride(assignment, parameters);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--plant-set " + assignment + ": " + e.what());
    }
  }
  model::validate(parameters);
  return parameters;
}

gait::GaitParameters walkGaitParameters(const WalkSetupOptions& options) {
  gait::GaitParameters parameters = loadGaitParametersOrDefault(options.gait_config);
  if (options.steps) gait::setGaitParameter(parameters, "footsteps.steps", *options.steps);
  gait::validate(parameters);
  return parameters;
}

control::WalkControllerConfig controllerConfig(const WalkSetupOptions& options,
                                               const std::string& strategy) {
  control::WalkControllerConfig config;
  if (!options.config.empty()) {
    config = loadControllerConfig(options.config);
  } else if (std::filesystem::exists(defaultControllerConfigPath())) {
    config = loadControllerConfig(defaultControllerConfigPath());
  }
  try {
    config.strategy = parseStrategy(strategy);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--strategy: ") + e.what());
  }
  if (!options.planning_start.empty()) {
    config.planning_start = parsePlanningStart(options.planning_start);
  }
  validate(config);
  return config;
}

sim::SimulatorConfig simulatorConfig(const WalkSetupOptions& options) {
  const std::string path =
      options.sim_config.empty() ? defaultSimulatorConfigPath() : options.sim_config;
  sim::SimulatorConfig config = options.sim_config.empty() && !std::filesystem::exists(path)
                                    ? sim::SimulatorConfig{}
                                    : loadSimulatorConfig(path);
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
    config.noise = sim::SensorNoise::none(config.noise.seed);
  }
  for (const std::string& fault : options.faults) {
    try {
      config = withSimulatorSetting(config, "faults." + fault);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--fault " + fault + ": " + e.what());
    }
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

model::ModelParameters loadModelParameters(const std::string& path, std::optional<double> mass,
                                           std::optional<double> height,
                                           const std::vector<std::string>& overrides) {
  model::ModelParameters parameters;
  if (!path.empty()) {
    applyModelYamlFile(path, parameters);
  } else if (std::filesystem::exists(defaultModelConfigPath())) {
    applyModelYamlFile(defaultModelConfigPath(), parameters);
  }
  if (mass) model::setParameter(parameters, "patient.mass", *mass);
  if (height) model::setParameter(parameters, "patient.height", *height);
  for (const std::string& assignment : overrides) applyParameterOverride(assignment, parameters);
  model::validate(parameters);
  return parameters;
}

gait::GaitParameters loadGaitParametersOrDefault(const std::string& path) {
  if (!path.empty()) return gait::loadGaitParameters(path);
  if (std::filesystem::exists(gait::defaultGaitConfigPath())) {
    return gait::loadGaitParameters(gait::defaultGaitConfigPath());
  }
  return {};
}

gait::GaitParameters buildGaitParameters(const GaitSetupOptions& options) {
  gait::GaitParameters parameters = loadGaitParametersOrDefault(options.config);
  if (options.steps) gait::setGaitParameter(parameters, "footsteps.steps", *options.steps);
  if (options.step_length) {
    gait::setGaitParameter(parameters, "footsteps.step_length", *options.step_length);
  }
  if (options.single_support) {
    gait::setGaitParameter(parameters, "timing.single_support", *options.single_support);
  }
  if (options.double_support) {
    gait::setGaitParameter(parameters, "timing.double_support", *options.double_support);
  }
  for (const std::string& assignment : options.overrides) {
    gait::applyGaitOverride(assignment, parameters);
  }
  gait::validate(parameters);
  return parameters;
}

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
  setup.gait = walkGaitParameters(options);
  setup.simulator = simulatorConfig(options);
  for (const std::string& text : options.step_pushes) {
    setup.step_pushes.push_back(parseStepPush(text, setup.gait.footsteps.steps));
  }
  if (options.stop_at) {
    if (!(*options.stop_at >= 0.0) || !std::isfinite(*options.stop_at)) {
      throw std::invalid_argument("--stop-at: expected a time >= 0 [s], got " +
                                  common::formatNumber(*options.stop_at));
    }
    setup.stop_at = *options.stop_at;
  }
  return setup;
}

WalkRunInfo walkRunInfo(const sim::WalkSetup& setup, const std::string& pace) {
  WalkRunInfo info;
  info.strategy = control::toString(setup.controller.strategy);
  info.planning_start = toString(setup.controller.planning_start);
  info.pace = pace;
  info.seed = setup.simulator.noise.seed;
  info.help_force_cap =
      setup.simulator.practitioner.enabled ? setup.simulator.practitioner.force_cap : 0.0;
  info.patient_mass = setup.controller_model.patient.mass;
  info.patient_height = setup.controller_model.patient.height;
  info.plant_mass = setup.plant_model.patient.mass;
  info.plant_height = setup.plant_model.patient.height;
  return info;
}

Json writeWalkRun(const std::string& dir, const sim::WalkSetup& setup,
                  const sim::WalkResult& result, const WalkRunInfo& info) {
  // A stale summary goes first, so a summary always belongs to the log next to it; the new
  // summary is written last.
  const std::filesystem::path path(dir);
  std::filesystem::create_directories(path);
  common::removeStaleTemporaries(path.string());  // left by an earlier walk killed while writing
  std::filesystem::remove(path / "summary.json");
  common::writeFileAtomically((path / "controller.yaml").string(), [&setup](std::ostream& out) {
    out << "# controller configuration of this run (exorehab walk)\n"
        << controllerConfigToYaml(setup.controller);
  });
  common::writeFileAtomically((path / "simulator.yaml").string(), [&setup](std::ostream& out) {
    out << "# simulator configuration of this run (exorehab walk)\n"
        << simulatorConfigToYaml(setup.simulator);
  });
  // What a replay needs (exorehab render): the plant and its configuration over the walk.
  const std::string plant_mjcf = model::generateMjcf(setup.plant_model);
  common::writeFileAtomically((path / "plant.xml").string(),
                              [&plant_mjcf](std::ostream& out) { out << plant_mjcf; });
  writeReplayFile(result, (path / "replay.csv").string());
  writeWalkLogFile(result, (path / "log.csv").string());
  Json summary = walkSummaryJson(result, info);
  writeWalkSummaryFile(summary, (path / "summary.json").string());
  return summary;
}

}  // namespace exorehab::io
