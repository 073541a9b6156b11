#include "walk_setup_options.hpp"

#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/io/simulator_config.hpp"

namespace exorehab::apps {

void addWalkSetupOptions(CLI::App& sub, WalkSetupOptions& options) {
  sub.add_option("--steps", options.steps, "number of steps (gait: footsteps.steps)")
      ->check(CLI::Range(1, io::kMaxWalkSteps));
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
  sub.add_option("--plant-set", options.plant_overrides,
                 "override a model YAML key for the plant only, after --plant-mass and "
                 "--plant-height, e.g. --plant-set exo.thigh_length=0.45 (repeatable)")
      ->take_all();
  sub.add_option("--sim-config", options.sim_config,
                 "simulator YAML: sensor noise, practitioner, fall criteria, pushes (default: " +
                     io::defaultSimulatorConfigPath() + ")");
  sub.add_option("--seed", options.seed, "seed of the sensor noise (default: the simulator YAML)");
  sub.add_flag("--noiseless", options.noiseless, "sensors without noise (every deviation 0)");
  sub.add_option("--stop-at", options.stop_at,
                 "a practitioner presses the stop button at this time [s]: the step under way "
                 "ends, then the robot comes to rest over both feet (docs/safety.md)");
  sub.add_option(
         "--fault", options.faults,
         "a fault of the plant, KEY=VALUE with KEY under the simulator YAML's faults: "
         "(e.g. --fault sensors.latency_ticks=2 --fault actuators.torque_loss.joint=left_knee;"
         " repeatable, applied after --sim-config)")
      ->take_all();
  sub.add_option("--step-push", options.step_pushes,
                 "a push on the pelvis timed by a step: STEP,PHASE,DURATION_S,FX_N,FY_N (starts "
                 "PHASE x the nominal single support after step STEP's take-off; repeatable)")
      ->take_all();
}

}  // namespace exorehab::apps
