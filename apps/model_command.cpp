// `exorehab model`: generates the patient-exoskeleton MJCF (docs/design.md, "The plant") and prints
// a summary of it. Parameters: configs/model.yaml (or --config), then --mass/--height, then each
// --set key=value in order.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "command_registry.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/model_summary.hpp"

namespace exorehab::apps {
namespace {

struct ModelOptions {
  std::string config;
  std::optional<double> mass;    // [kg]
  std::optional<double> height;  // [m]
  std::vector<std::string> overrides;
  std::string output = "atalante.xml";
};

void runModel(const ModelOptions& options) {
  const model::ModelParameters parameters =
      loadModelParameters(options.config, options.mass, options.height, options.overrides);
  model::writeMjcfFile(parameters, options.output);
  // Check the written file compiles before claiming success.
  (void)model::loadMjcfFile(options.output);
  std::cout << "wrote " << options.output << "\n" << model::summarizeModel(parameters);
}

void setupModel(CLI::App& sub) {
  auto options = std::make_shared<ModelOptions>();
  sub.add_option("--config", options->config,
                 "model YAML to start from (default: " + io::defaultModelConfigPath() + ")");
  sub.add_option("--mass", options->mass, "patient body mass [kg] (patient.mass)");
  sub.add_option("--height", options->height, "patient height [m] (patient.height)");
  sub.add_option("--set", options->overrides,
                 "override any YAML key, e.g. --set joints.knee.upper_deg=100 (repeatable)")
      ->take_all();
  sub.add_option("-o,--output", options->output, "MJCF file to write")->capture_default_str();
  sub.callback([options] { runModel(*options); });
}

const RegisterCommand registered{
    {"model", "generate the patient-exoskeleton MuJoCo model (MJCF) and print its summary",
     setupModel}};

}  // namespace
}  // namespace exorehab::apps
