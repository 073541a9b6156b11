// `exorehab gait`: the nominal gait (docs/design.md, "Gait") on the patient-exoskeleton model,
// written as CSV, with a summary on stdout. Parameters: configs/gait.yaml (or --config), then
// the options below, then each --set key=value in order; the model from configs/model.yaml
// (or --model-config) with --mass/--height.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "command_registry.hpp"
#include "exorehab/gait/gait_csv.hpp"
#include "exorehab/gait/gait_model.hpp"
#include "exorehab/io/model_config.hpp"

namespace exorehab::apps {
namespace {

struct GaitOptions {
  std::string config;
  std::string model_config;
  std::optional<int> steps;
  std::optional<double> step_length;     // [m]
  std::optional<double> single_support;  // [s]
  std::optional<double> double_support;  // [s]
  std::optional<double> mass;            // [kg]
  std::optional<double> height;          // [m]
  std::vector<std::string> overrides;
  std::string output = "gait.csv";
};

model::ModelParameters modelParameters(const GaitOptions& options) {
  return loadModelParameters(options.model_config, options.mass, options.height, {});
}

gait::GaitParameters gaitParameters(const GaitOptions& options) {
  io::GaitSetupOptions setup;
  setup.config = options.config;
  setup.steps = options.steps;
  setup.step_length = options.step_length;
  setup.single_support = options.single_support;
  setup.double_support = options.double_support;
  setup.overrides = options.overrides;
  return io::buildGaitParameters(setup);
}

void printSummary(const gait::NominalGait& gait, const model::ModelParameters& model,
                  const std::string& output) {
  const auto& p = gait.parameters();
  const auto& t = p.timing;
  const auto& ik = gait.ikStatistics();
  std::printf("wrote %s (%d samples at %g Hz)\n", output.c_str(), gait.sampleCount(),
              t.sample_rate);
  std::printf("patient: %.1f kg, %.2f m\n", model.patient.mass, model.patient.height);
  std::printf("steps: %d, step length %.3f m, lateral spacing %.3f m, first swing %s\n",
              p.footsteps.steps, p.footsteps.step_length, gait.lateralSpacing(),
              gait::toString(p.footsteps.first_swing));
  std::printf(
      "durations: single support %.3f s, double support %.3f s, initial transfer "
      "%.3f s, final transfer %.3f s, total %.3f s\n",
      t.single_support, t.double_support, t.initial_transfer, t.final_transfer, gait.duration());
  std::printf("CoM height c_z %.4f m (omega %.4f rad/s), swing clearance %.3f m\n",
              gait.com().height(), gait.com().omega(), p.swing.clearance);
  std::printf(
      "IK: largest task error %.2e, largest CoM error %.2e m, iterations per solve "
      "max %d, mean %.2f\n",
      ik.max_task_error, ik.max_com_error, ik.max_iterations, ik.mean_iterations);
  std::printf("%4s %7s %9s %10s %11s   %s\n", "step", "support", "take-off", "touch-down", "L_max",
              "x_f in the support-sole frame");
  std::printf("%4s %7s %9s %10s %11s   %s\n", "", "", "[s]", "[s]", "[rad]",
              "(c_x [m], c_y [m], v_x [m/s], v_y [m/s])");
  for (const gait::StepGait& step : gait.steps()) {
    std::printf("%4d %7s %9.3f %10.3f %11.4f   (%+.4f, %+.4f, %+.4f, %+.4f)\n", step.index,
                gait::toString(step.support), step.take_off, step.touch_down,
                step.swing_path.length(), step.goal.x.position, step.goal.y.position,
                step.goal.x.velocity, step.goal.y.velocity);
  }
}

void runGait(const GaitOptions& options) {
  const gait::GaitParameters parameters = gaitParameters(options);
  const model::ModelParameters model = modelParameters(options);
  const gait::NominalGait gait = gait::buildNominalGait(parameters, model);
  gait::writeGaitCsvFile(gait, options.output);
  printSummary(gait, model, options.output);
}

void setupGait(CLI::App& sub) {
  auto options = std::make_shared<GaitOptions>();
  sub.add_option("--config", options->config,
                 "gait YAML to start from (default: " + gait::defaultGaitConfigPath() + ")");
  sub.add_option("--model-config", options->model_config,
                 "model YAML (default: " + io::defaultModelConfigPath() + ")");
  sub.add_option("--steps", options->steps, "number of steps (footsteps.steps)");
  sub.add_option("--step-length", options->step_length,
                 "distance between successive footprints [m] (footsteps.step_length)");
  sub.add_option("--single-support", options->single_support,
                 "single-support duration [s] (timing.single_support)");
  sub.add_option("--double-support", options->double_support,
                 "double-support duration [s] (timing.double_support)");
  sub.add_option("--mass", options->mass, "patient body mass [kg] (model: patient.mass)");
  sub.add_option("--height", options->height, "patient height [m] (model: patient.height)");
  sub.add_option("--set", options->overrides,
                 "override any gait YAML key, e.g. --set swing.clearance=0.04 (repeatable)")
      ->take_all();
  sub.add_option("-o,--output", options->output, "CSV file to write")->capture_default_str();
  sub.callback([options] { runGait(*options); });
}

const RegisterCommand registered{
    {"gait", "compute the nominal gait (footsteps, LIP CoM, swing, whole-body IK) as CSV",
     setupGait}};

}  // namespace
}  // namespace exorehab::apps
