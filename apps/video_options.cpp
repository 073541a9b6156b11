#include "video_options.hpp"

#include <chrono>
#include <cstdio>

namespace exorehab::apps {

void addVideoOptions(CLI::App& sub, render::VideoSettings& settings, const std::string& prefix) {
  const std::string flag = "--" + prefix;
  sub.add_option(flag + "speed", settings.speed,
                 "simulated seconds per video second: 1 is real time, 0.25 four times slower")
      ->capture_default_str();
  sub.add_option(flag + "fps", settings.frames_per_second, "frames per second of the video")
      ->capture_default_str();
  sub.add_option(flag + "width", settings.width, "frame width [pixels], even")
      ->capture_default_str();
  sub.add_option(flag + "height", settings.height, "frame height [pixels], even")
      ->capture_default_str();
  sub.add_option(flag + "camera-distance", settings.camera.distance,
                 "camera distance to the pelvis it follows [m]")
      ->capture_default_str();
  sub.add_option(flag + "camera-azimuth", settings.camera.azimuth,
                 "camera azimuth [deg] (90: from the left of the walking direction)")
      ->capture_default_str();
  sub.add_option(flag + "camera-elevation", settings.camera.elevation,
                 "camera elevation [deg] (negative: from above)")
      ->capture_default_str();
}

void renderRunVideo(const std::string& run_dir, const render::VideoSettings& settings,
                    const std::string& video) {
  render::checkVideoSettings(settings);
  const render::WalkReplay replay = render::loadWalkReplay(run_dir);
  const auto start = std::chrono::steady_clock::now();
  const int frames = render::renderWalkVideo(replay, settings, video);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "wrote %s: %d frames of %d x %d at %.0f frames/s (%.2f s of video, %.3f s of walk "
      "at speed %g) in %.1f s\n",
      video.c_str(), frames, settings.width, settings.height, settings.frames_per_second,
      frames / settings.frames_per_second, replay.duration(), settings.speed, wall);
}

}  // namespace exorehab::apps
