// `exorehab demo`: the online planner alone (no simulation) along a built-in 10-step LIP walk
// whose patient changes pace from step to step, and what it granted and overrode. `make demo`
// runs the simulated walk (`exorehab walk`) instead.
#include <cstdio>
#include <string>
#include <vector>

#include "command_registry.hpp"
#include "exorehab/gait/lip_walk.hpp"

namespace exorehab::apps {
namespace {

struct DemoOptions {
  std::vector<double> paces{1.0, 0.6, 1.4, 0.4, 2.0, 0.8, 1.7, 0.5, 1.2, 1.0};
  int steps = 10;
};

/// "0.62-2.31" style band of feasible velocities [rad/s]; "none" when empty.
std::string bandText(const planning::VelocityBand& band) {
  if (band.count == 0) return "none";
  std::string text;
  for (int i = 0; i < band.count; ++i) {
    const auto& r = band.range[static_cast<std::size_t>(i)];
    char buffer[48];
    std::snprintf(buffer, sizeof buffer, "%s%.2f-%.2f", i == 0 ? "" : ", ", r.lower, r.upper);
    text += buffer;
  }
  return text;
}

double percent(int part, int whole) {
  return whole > 0 ? 100.0 * part / whole : 0.0;
}

int runDemo(const DemoOptions& options) {
  gait::LipWalkParameters parameters;
  parameters.steps = options.steps;
  const gait::LipWalk walk = gait::makeLipWalk(parameters);
  const gait::QueryStreamOptions stream_options;
  const gait::QueryStream stream = gait::makeQueryStream(walk, options.paces, stream_options);
  const double nominal = parameters.single_support;
  const double nominal_velocity = stream_options.path_length / nominal;

  std::printf("exorehab demo: the online balance planner along a built-in %d-step LIP walk\n",
              options.steps);
  std::printf(
      "(no simulator yet: the patient is a pace factor per step; 1 kHz ticks in single "
      "support)\n");
  std::printf(
      "walk: %.2f m steps, %.2f s nominal single support, CoM height %.2f m "
      "(omega %.2f rad/s), sole %.3f..%.3f x %.3f..%.3f m\n",
      parameters.step_length, nominal, parameters.com_height, walk.omega, parameters.sole.x_min,
      parameters.sole.x_max, parameters.sole.y_min, parameters.sole.y_max);
  std::printf("velocity along the step's path: nominal %.2f rad/s (path %.1f rad)\n\n",
              nominal_velocity, stream_options.path_length);
  std::printf("%4s %5s %5s | %9s %8s %9s | %7s %10s | %s\n", "step", "foot", "pace", "requested",
              "planned", "realised", "granted", "overridden",
              "feasible velocity at touch-down [rad/s]");
  int ticks = 0;
  int granted = 0;
  int overridden = 0;
  int kept = 0;
  for (const gait::QueryStreamStep& s : stream.steps) {
    const gait::LipWalkStep& step = walk.steps[static_cast<std::size_t>(s.step)];
    std::printf("%4d %5s %4.1fx | %7.3f s %6.3f s %7.3f s | %5.0f %% %8.0f %% | %s\n", s.step + 1,
                step.side == gait::SupportSide::left ? "left" : "right", s.pace,
                s.requested_duration, s.planned_duration, s.realised_duration,
                percent(s.granted, s.query_count), percent(s.overridden, s.query_count),
                bandText(s.band_at_start).c_str());
    ticks += s.query_count;
    granted += s.granted;
    overridden += s.overridden;
    kept += s.kept;
  }
  std::printf(
      "\n%d ticks: %d granted (%.0f %%), %d overridden to the nearest feasible duration "
      "(%.0f %%), %d without a feasible plan\n",
      ticks, granted, percent(granted, ticks), overridden, percent(overridden, ticks), kept);
  std::printf(
      "granted: the patient's target time keeps the CoP in the sole; overridden: it "
      "would not, the planner chose the closest duration that does.\n");
  std::printf(
      "feasible velocity: path / T over the feasible single-support durations T in "
      "(0, %.0f s].\n",
      stream_options.horizon);
  return 0;
}

void setupDemo(CLI::App& sub) {
  static DemoOptions options;
  sub.add_option("--paces", options.paces,
                 "Patient's pace factor per step, comma-separated, cycled (1 = nominal)")
      ->delimiter(',')
      ->check(CLI::Number)
      ->check(CLI::Range(0.05, 20.0))
      ->capture_default_str();
  sub.add_option("--steps", options.steps, "Steps of the walk")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub.callback([] { runDemo(options); });
}

const RegisterCommand registered{
    {"demo",
     "The planner alone along a built-in LIP walk whose patient changes pace (no simulation)",
     setupDemo}};

}  // namespace
}  // namespace exorehab::apps
