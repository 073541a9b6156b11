// `exorehab walk`: one closed-loop walk in simulation (docs/design.md, "One tick"), written
// to RUN_DIR as
//   controller.yaml  the controller configuration the run used (every key),
//   log.csv          one row per control tick (columns: include/exorehab/io/walk_log.hpp),
//   plant.xml        the plant's MJCF, and replay.csv, its configuration every 5 ms (what
//                    `exorehab render` replays; include/exorehab/io/replay_log.hpp),
//   summary.json     the outcome and the figures of the run, written last,
// each under a temporary name, then renamed. Everything the command line and the YAML files say
// is read and checked before the walk starts; nothing is written when any of it is wrong.
// Parameters: configs/model.yaml (or --model-config), --mass/--height, each --set (both the
// controller's model and the plant), then --plant-mass/--plant-height (the plant only);
// configs/gait.yaml (or --gait-config), --steps; configs/controller.yaml (or --config),
// --strategy, --planning-start; configs/simulator.yaml (or --sim-config), --help-force, --seed,
// --noiseless. RUN_DIR/simulator.yaml records the simulator configuration used.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "command_registry.hpp"
#include "exorehab/io/run_setup.hpp"
#include "exorehab/io/walk_log.hpp"
#include "exorehab/sim/walk_runner.hpp"
#include "video_options.hpp"
#include "walk_setup_options.hpp"

namespace exorehab::apps {
namespace {

struct WalkOptions {
  std::string strategy;
  std::string pace = "nominal";
  WalkSetupOptions setup;
  std::string output;
  std::string video;  // empty: no video
  render::VideoSettings video_settings;
};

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
  if (r.stop_time >= 0.0) {
    std::printf("safe stop: %s at %.3f s\n", control::toString(r.stop_reason), r.stop_time);
  }
  if (r.fall_warning_time >= 0.0) {
    std::printf("fall warning at %.3f s\n", r.fall_warning_time);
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
  if (r.plant_load.overflowed) {
    std::fprintf(stderr, "warning: %s\n", sim::plantOverflowMessage(r.plant_load).c_str());
  }
  std::printf("simulated %.3f s in %.3f s (%.1fx real time)\n", r.simulated_time, r.wall_time,
              r.wall_time > 0.0 ? r.simulated_time / r.wall_time : 0.0);
  if (info.help_force_cap > 0.0) {
    std::printf("practitioner help: cap %.1f N, largest force %.1f N\n", info.help_force_cap,
                r.max_help_force);
  } else {
    std::printf("practitioner help: off\n");
  }
  std::printf("wrote %s/log.csv (%zu ticks), %s/summary.json, replay.csv and plant.xml\n",
              output.c_str(), r.rows.size(), output.c_str());
}

void runWalkCommand(const WalkOptions& options) {
  // 1. Everything read and checked: nothing runs or is written before this passes.
  sim::WalkSetup setup = buildWalkSetup(options.setup, options.strategy);
  setup.pace = sim::parsePace(options.pace);
  setup.keep_log = true;
  checkOutputDirectory(options.output);
  if (!options.video.empty()) render::checkVideoSettings(options.video_settings);

  const io::WalkRunInfo info = io::walkRunInfo(setup, options.pace);

  // 2. The walk (its own configuration errors throw before the first tick).
  const sim::WalkResult result = sim::runWalk(setup);

  // 3. Outputs (summary.json last).
  io::writeWalkRun(options.output, setup, result, info);
  printSummary(result, info, options.output);
  if (!options.video.empty()) renderRunVideo(options.output, options.video_settings, options.video);
}

void setupWalk(CLI::App& sub) {
  auto options = std::make_shared<WalkOptions>();
  sub.add_option("--strategy", options->strategy,
                 "reference strategy: op (online planning) or tr (time rescaling)")
      ->required();
  sub.add_option("--pace", options->pace,
                 "patient's pace: nominal, estimate (eq. 2 on the swing leg), "
                 "square:MAGNITUDE,DURATION_MS (ratio MAGNITUDE over the first DURATION_MS of "
                 "each single support), patient:R1,R2,... (a simulated patient on the swing leg, "
                 "own pace R_(k mod n) in step k, read by eq. 2; the simulator YAML's patient "
                 "keys set their gains, per-joint torque_limit, behaviour insistent|adaptive, "
                 "reaction_delay, effort_variation constant|ramp|random_walk, sideways_torque "
                 "and lift_torque) or a CSV file of 'time_s,ratio' rows after a header")
      ->capture_default_str();
  addWalkSetupOptions(sub, options->setup);
  sub.add_option("-o,--output", options->output, "run directory to write (created if needed)")
      ->required();
  sub.add_option("--video", options->video,
                 "also render the walk into this video file (MP4; as exorehab render RUN_DIR)");
  addVideoOptions(sub, options->video_settings, "video-");
  sub.callback([options] { runWalkCommand(*options); });
}

const RegisterCommand registered{
    {"walk", "simulate one walk (TR or OP) and write its tick log and summary", setupWalk}};

}  // namespace
}  // namespace exorehab::apps
