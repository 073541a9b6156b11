// `exorehab walk`: one closed-loop walk in simulation (issue 4), written to RUN_DIR as
//   controller.yaml  the controller configuration the run used (every key),
//   log.csv          one row per control tick (columns: include/exorehab/io/walk_log.hpp),
//   summary.json     the outcome and the figures of the run, written last,
// each under a temporary name, then renamed. Everything the command line and the YAML files say
// is read and checked before the walk starts; nothing is written when any of it is wrong.
// Parameters: configs/model.yaml (or --model-config), --mass/--height, each --set (both the
// controller's model and the plant), then --plant-mass/--plant-height (the plant only);
// configs/gait.yaml (or --gait-config), --steps; configs/controller.yaml (or --config),
// --strategy, --planning-start; configs/simulator.yaml (or --sim-config), --help-force, --seed,
// --noiseless. RUN_DIR/simulator.yaml records the simulator configuration used.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "command_registry.hpp"
#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/io/simulator_config.hpp"
#include "exorehab/io/walk_log.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::apps {
namespace {

struct WalkOptions {
  std::string strategy;
  std::string pace = "nominal";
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
  std::optional<std::uint64_t> seed;  // absent: the simulator YAML's
  bool noiseless = false;
  std::string output;
};

model::ModelParameters controllerModel(const WalkOptions& options) {
  return loadModelParameters(options.model_config, options.mass, options.height, options.overrides);
}

model::ModelParameters plantModel(const WalkOptions& options,
                                  const model::ModelParameters& belief) {
  model::ModelParameters parameters = belief;
  if (options.plant_mass) model::setParameter(parameters, "patient.mass", *options.plant_mass);
  if (options.plant_height) {
    model::setParameter(parameters, "patient.height", *options.plant_height);
  }
  model::validate(parameters);
  return parameters;
}

gait::GaitParameters gaitParameters(const WalkOptions& options) {
  gait::GaitParameters parameters = loadGaitParametersOrDefault(options.gait_config);
  if (options.steps) gait::setGaitParameter(parameters, "footsteps.steps", *options.steps);
  gait::validate(parameters);
  return parameters;
}

control::WalkControllerConfig controllerConfig(const WalkOptions& options) {
  control::WalkControllerConfig config;
  if (!options.config.empty()) {
    config = io::loadControllerConfig(options.config);
  } else if (std::filesystem::exists(io::defaultControllerConfigPath())) {
    config = io::loadControllerConfig(io::defaultControllerConfigPath());
  }
  try {
    config.strategy = io::parseStrategy(options.strategy);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--strategy: ") + e.what());
  }
  if (!options.planning_start.empty()) {
    config.planning_start = io::parsePlanningStart(options.planning_start);
  }
  io::validate(config);
  return config;
}

/// Refuses an output that can never be written (an existing file, a read-only parent) before
/// the walk rather than after it.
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

double mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

void printSummary(const sim::WalkResult& r, const io::WalkRunInfo& info,
                  const std::string& output) {
  std::printf("walk: %s, pace %s, planning from the %s, %d steps planned\n", info.strategy.c_str(),
              info.pace.c_str(), info.planning_start == "previous" ? "previous plan" : "estimate",
              r.steps_planned);
  std::printf("patient %.1f kg, %.2f m (plant %.1f kg, %.2f m)\n", info.patient_mass,
              info.patient_height, info.plant_mass, info.plant_height);
  const std::string outcome = io::walkOutcome(r);
  if (r.fall != sim::FallReason::none) {
    std::printf("outcome: fell (%s) at %.3f s, %d of %d steps completed\n", sim::toString(r.fall),
                r.fall_time, r.steps_completed, r.steps_planned);
  } else {
    std::printf("outcome: %s, %d of %d steps completed\n", outcome.c_str(), r.steps_completed,
                r.steps_planned);
  }
  const auto& ss = r.single_support_durations;
  if (!ss.empty()) {
    const auto [lo, hi] = std::minmax_element(ss.begin(), ss.end());
    std::printf("single support: %.3f .. %.3f s (mean %.3f s)\n", *lo, *hi, mean(ss));
  }
  const auto& errors = r.end_of_step_com_errors;
  if (!errors.empty()) {
    std::printf("end-of-step CoM error: max %.4f m, mean %.4f m\n",
                *std::max_element(errors.begin(), errors.end()), mean(errors));
  }
  std::printf("reference CoP outside the support polygon: at most %.4f m\n",
              r.max_reference_cop_outside);
  std::printf("controller tick [us]: min %.1f, mean %.1f, p99 %.1f, max %.1f\n", r.tick_min_us,
              r.tick_mean_us, r.tick_p99_us, r.tick_max_us);
  std::printf("simulated %.3f s in %.3f s (%.1fx real time)\n", r.simulated_time, r.wall_time,
              r.wall_time > 0.0 ? r.simulated_time / r.wall_time : 0.0);
  if (info.help_force_cap > 0.0) {
    std::printf("practitioner help: cap %.1f N, largest force %.1f N\n", info.help_force_cap,
                r.max_help_force);
  } else {
    std::printf("practitioner help: off\n");
  }
  std::printf("wrote %s/log.csv (%zu ticks), %s/summary.json\n", output.c_str(), r.rows.size(),
              output.c_str());
}

sim::SimulatorConfig simulatorConfig(const WalkOptions& options) {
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

void runWalkCommand(const WalkOptions& options) {
  // 1. Everything read and checked: nothing runs or is written before this passes.
  sim::WalkSetup setup;
  setup.controller = controllerConfig(options);
  setup.pace = sim::parsePace(options.pace);
  setup.controller_model = controllerModel(options);
  setup.plant_model = plantModel(options, setup.controller_model);
  setup.gait = gaitParameters(options);
  setup.simulator = simulatorConfig(options);
  setup.keep_log = true;
  checkOutputDirectory(options.output);

  io::WalkRunInfo info;
  info.strategy = control::toString(setup.controller.strategy);
  info.planning_start = io::toString(setup.controller.planning_start);
  info.pace = options.pace;
  info.seed = setup.simulator.noise.seed;
  info.help_force_cap =
      setup.simulator.practitioner.enabled ? setup.simulator.practitioner.force_cap : 0.0;
  info.patient_mass = setup.controller_model.patient.mass;
  info.patient_height = setup.controller_model.patient.height;
  info.plant_mass = setup.plant_model.patient.mass;
  info.plant_height = setup.plant_model.patient.height;

  // 2. The walk (its own configuration errors throw before the first tick).
  const sim::WalkResult result = sim::runWalk(setup);

  // 3. Outputs: a stale summary goes first, so a summary always belongs to the log next to it;
  //    the new summary is written last.
  const std::filesystem::path dir(options.output);
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / "summary.json");
  io::writeFileAtomically((dir / "controller.yaml").string(), [&setup](std::ostream& out) {
    out << "# controller configuration of this run (exorehab walk)\n"
        << io::controllerConfigToYaml(setup.controller);
  });
  io::writeFileAtomically((dir / "simulator.yaml").string(), [&setup](std::ostream& out) {
    out << "# simulator configuration of this run (exorehab walk)\n"
        << io::simulatorConfigToYaml(setup.simulator);
  });
  io::writeWalkLogFile(result, (dir / "log.csv").string());
  io::writeWalkSummaryFile(io::walkSummaryJson(result, info), (dir / "summary.json").string());
  printSummary(result, info, options.output);
}

void setupWalk(CLI::App& sub) {
  auto options = std::make_shared<WalkOptions>();
  sub.add_option("--strategy", options->strategy,
                 "reference strategy: op (online planning) or tr (time rescaling)")
      ->required();
  sub.add_option("--pace", options->pace,
                 "patient's pace: nominal, estimate (eq. 2 on the swing leg), "
                 "square:MAGNITUDE,DURATION_MS (ratio MAGNITUDE over the first DURATION_MS of "
                 "each single support) or a CSV file of 'time_s,ratio' rows after a header")
      ->capture_default_str();
  sub.add_option("--steps", options->steps, "number of steps (gait: footsteps.steps)")
      ->check(CLI::Range(1, 1000));
  sub.add_option("--mass", options->mass,
                 "patient body mass [kg], for the plant and the controller's model");
  sub.add_option("--height", options->height,
                 "patient height [m], for the plant and the controller's model");
  sub.add_option("--plant-mass", options->plant_mass,
                 "body mass of the simulated patient only [kg] (the controller keeps --mass)");
  sub.add_option("--plant-height", options->plant_height,
                 "height of the simulated patient only [m] (the controller keeps --height)");
  sub.add_option("--help-force", options->help_force,
                 "practitioner's light help at the pelvis, saturated at N [N]; 0 = off "
                 "(default: the simulator YAML, off)");
  sub.add_option("--planning-start", options->planning_start,
                 "LIP state OP plans from: estimated or previous (default: the controller YAML)")
      ->check(CLI::IsMember({"estimated", "previous"}));
  sub.add_option("--config", options->config,
                 "controller YAML (default: " + io::defaultControllerConfigPath() + ")");
  sub.add_option("--gait-config", options->gait_config,
                 "gait YAML (default: " + gait::defaultGaitConfigPath() + ")");
  sub.add_option("--model-config", options->model_config,
                 "model YAML (default: " + io::defaultModelConfigPath() + ")");
  sub.add_option("--set", options->overrides,
                 "override a model YAML key for the plant and the controller's model, e.g. "
                 "--set exo.sole.friction=0.8 (repeatable)")
      ->take_all();
  sub.add_option("--sim-config", options->sim_config,
                 "simulator YAML: sensor noise, practitioner, fall criteria, pushes (default: " +
                     io::defaultSimulatorConfigPath() + ")");
  sub.add_option("--seed", options->seed, "seed of the sensor noise (default: the simulator YAML)");
  sub.add_flag("--noiseless", options->noiseless, "sensors without noise (every deviation 0)");
  sub.add_option("-o,--output", options->output, "run directory to write (created if needed)")
      ->required();
  sub.callback([options] { runWalkCommand(*options); });
}

const RegisterCommand registered{
    {"walk", "simulate one walk (TR or OP) and write its tick log and summary", setupWalk}};

}  // namespace
}  // namespace exorehab::apps
