// `exorehab view`: the controlled walk live in a MuJoCo window (GLFW; on a headless machine under
// Xvfb). The walk runs in real time; the arrow keys push the pelvis, + and - change the
// patient's effort while it walks, Escape or q ends it. Every `walk` option applies.
// --duration ends it after so many simulated seconds, and --press TIME:KEY presses a key at a
// simulated time (scripted demonstrations and the test).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "command_registry.hpp"
#include "exorehab/io/walk_log.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/render/scene_renderer.hpp"
#include "exorehab/render/viewer_window.hpp"
#include "walk_setup_options.hpp"

namespace exorehab::apps {
namespace {

struct ViewOptions {
  std::string strategy = "op";
  std::string pace = "patient:1.0";
  WalkSetupOptions setup;
  double duration = 0.0;  // [s] simulated; 0: until the walk ends
  double frames_per_second = 30.0;
  double push_force = 60.0;    // [N]: a firm hand, well inside what the walk survives
  double push_duration = 0.2;  // [s]
  double effort_step = 0.1;    // [-] per key press
  int width = 1280, height = 720;
  std::vector<std::string> presses;  // "TIME:KEY"
  render::CameraSettings camera;
};

// Limits of the patient's effort scale: the simulated patient's pace stays positive and within
// what the campaigns draw.
constexpr double kMinEffortScale = 0.3, kMaxEffortScale = 2.0;

struct ScriptedPress {
  double time = 0.0;  // [s] simulated
  render::ViewKey key{};
};

std::vector<ScriptedPress> parsePresses(const std::vector<std::string>& presses) {
  std::vector<ScriptedPress> out;
  for (const std::string& text : presses) {
    const auto colon = text.find(':');
    if (colon == std::string::npos) {
      throw std::invalid_argument("--press: expected TIME:KEY, got '" + text + "'");
    }
    const double time = sim::parseNumberList(text.substr(0, colon), "--press TIME").front();
    out.push_back({time, render::parseViewKey(text.substr(colon + 1))});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  return out;
}

// The live walk: input from the keys, the frame drawn and shown at the frame rate, the clock
// held to real time.
class LiveView {
 public:
  LiveView(const ViewOptions& options, const std::string& mjcf, const std::string& strategy)
      : options_(options),
        presses_(parsePresses(options.presses)),
        window_(options.width, options.height, "exorehab view: " + strategy),
        renderer_(mjcf, window_.framebufferWidth(), window_.framebufferHeight(), options.camera),
        strategy_(strategy),
        wall_start_(std::chrono::steady_clock::now()) {}

  bool onTick(const sim::TickRow& row, sim::WalkInput& input) {
    const double now = row.log.time;
    if (now >= push_end_) input.push.setZero();
    while (next_press_ < presses_.size() && presses_[next_press_].time <= now) {
      if (!apply(presses_[next_press_++].key, now, input)) return false;
    }
    if (options_.duration > 0.0 && now >= options_.duration) return false;
    if (now < next_frame_) return true;
    next_frame_ = now + 1.0 / options_.frames_per_second;
    for (const render::ViewKey key : window_.poll()) {
      if (!apply(key, now, input)) return false;
    }
    std::this_thread::sleep_until(wall_start_ + std::chrono::duration<double>(now));
    renderer_.draw(row.q_truth, render::overlayOf(row.log), title(input), false);
    window_.present();
    ++frames_;
    return true;
  }

  void printSummary(const sim::WalkResult& result) const {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    std::printf(
        "view: %s, %.3f s simulated in %.3f s, %d frames, %d pushes, effort x%.2f, "
        "%d of %d steps, %s\n",
        strategy_.c_str(), result.simulated_time, wall, frames_, pushes_, effort_scale_,
        result.steps_completed, result.steps_planned, io::walkOutcome(result));
  }

 private:
  // Applies a key; false when it ends the view.
  bool apply(render::ViewKey key, double now, sim::WalkInput& input) {
    using render::ViewKey;
    const double f = options_.push_force;
    switch (key) {
      case ViewKey::push_forward:
        input.push = {f, 0, 0};
        break;
      case ViewKey::push_backward:
        input.push = {-f, 0, 0};
        break;
      case ViewKey::push_left:
        input.push = {0, f, 0};
        break;
      case ViewKey::push_right:
        input.push = {0, -f, 0};
        break;
      case ViewKey::effort_up:
      case ViewKey::effort_down: {
        const double step =
            key == ViewKey::effort_up ? options_.effort_step : -options_.effort_step;
        effort_scale_ = std::clamp(effort_scale_ + step, kMinEffortScale, kMaxEffortScale);
        input.effort_scale = effort_scale_;
        std::printf("view: %.3f s: effort x%.2f\n", now, effort_scale_);
        return true;
      }
      case ViewKey::quit:
        return false;
    }
    push_end_ = now + options_.push_duration;
    ++pushes_;
    std::printf("view: %.3f s: push %s, %.0f N for %.2f s\n", now, render::toString(key), f,
                options_.push_duration);
    return true;
  }

  std::string title(const sim::WalkInput& input) const {
    char text[128];
    std::snprintf(text, sizeof text, "%s, effort x%.2f (+/-)%s, arrows push", strategy_.c_str(),
                  effort_scale_, input.push.isZero() ? "" : ", PUSH");
    return text;
  }

  const ViewOptions& options_;
  std::vector<ScriptedPress> presses_;
  std::size_t next_press_ = 0;
  render::ViewerWindow window_;
  render::SceneRenderer renderer_;
  std::string strategy_;
  std::chrono::steady_clock::time_point wall_start_;
  double next_frame_ = 0.0, push_end_ = 0.0, effort_scale_ = 1.0;
  int frames_ = 0, pushes_ = 0;
};

void runView(const ViewOptions& options) {
  if (!(options.frames_per_second >= 1.0 && options.frames_per_second <= 240.0)) {
    throw std::invalid_argument("view: --fps must be in [1, 240]");
  }
  if (!(options.duration >= 0.0) || !(options.push_force >= 0.0) ||
      !(options.push_duration > 0.0) || !(options.effort_step > 0.0)) {
    throw std::invalid_argument(
        "view: --duration and --push-force must be >= 0, --push-duration and --effort-step > 0");
  }
  sim::WalkSetup setup = buildWalkSetup(options.setup, options.strategy);
  setup.pace = sim::parsePace(options.pace);
  setup.keep_log = false;
  parsePresses(options.presses);  // refused before the window opens
  LiveView view(options, model::generateMjcf(setup.plant_model), options.strategy);
  setup.on_tick = [&view](const sim::TickRow& row, sim::WalkInput& input) {
    return view.onTick(row, input);
  };
  view.printSummary(sim::runWalk(setup));
}

void setupView(CLI::App& sub) {
  auto options = std::make_shared<ViewOptions>();
  sub.add_option("--strategy", options->strategy, "reference strategy: op or tr")
      ->capture_default_str();
  sub.add_option("--pace", options->pace, "patient's pace, as for exorehab walk")
      ->capture_default_str();
  addWalkSetupOptions(sub, options->setup);
  sub.add_option("--duration", options->duration,
                 "end after this many simulated seconds (0: when the walk ends) [s]")
      ->capture_default_str();
  sub.add_option("--fps", options->frames_per_second, "frames drawn per second")
      ->capture_default_str();
  sub.add_option("--push-force", options->push_force, "force of an arrow key's push [N]")
      ->capture_default_str();
  sub.add_option("--push-duration", options->push_duration, "how long a push lasts [s]")
      ->capture_default_str();
  sub.add_option("--effort-step", options->effort_step,
                 "change of the patient's effort per + or - (a factor on their pace) [-]")
      ->capture_default_str();
  sub.add_option("--window-width", options->width, "window width [pixels]")->capture_default_str();
  sub.add_option("--window-height", options->height, "window height [pixels]")
      ->capture_default_str();
  sub.add_option("--press", options->presses,
                 "TIME:KEY, press KEY (up, down, left, right, plus, minus, quit) at TIME "
                 "simulated seconds (repeatable)");
  sub.callback([options] { runView(*options); });
}

const RegisterCommand registered{
    {"view", "watch a walk live in a window; arrows push the pelvis, +/- change the effort",
     setupView}};

}  // namespace
}  // namespace exorehab::apps
