// The options that shape a video (`exorehab render` and `exorehab walk --video`): frame size,
// frame rate, speed and camera, in one place.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "exorehab/render/video.hpp"

namespace exorehab::apps {

/// Adds --PREFIXspeed, --PREFIXfps, --PREFIXwidth, --PREFIXheight, --PREFIXcamera-distance,
/// --PREFIXcamera-azimuth and --PREFIXcamera-elevation to `sub`, writing into `settings`; the
/// prefix is empty for render and "video-" for walk (whose --height is the patient's).
void addVideoOptions(CLI::App& sub, render::VideoSettings& settings, const std::string& prefix);

/// Renders the saved run RUN_DIR into `video` and prints what it wrote (frames, duration).
void renderRunVideo(const std::string& run_dir, const render::VideoSettings& settings,
                    const std::string& video);

}  // namespace exorehab::apps
