// `exorehab render RUN_DIR -o walk.mp4`: the video of a walk saved by `exorehab walk`, replayed
// from RUN_DIR/plant.xml (the plant), RUN_DIR/replay.csv (its configuration every 5 ms) and
// RUN_DIR/log.csv (the overlays), rendered offscreen (OSMesa) and encoded by ffmpeg. Nothing is
// simulated again.
#include <memory>
#include <string>

#include "command_registry.hpp"
#include "video_options.hpp"

namespace exorehab::apps {
namespace {

struct RenderOptions {
  std::string run_dir;
  std::string output;
  render::VideoSettings video;
};

void setupRender(CLI::App& sub) {
  auto options = std::make_shared<RenderOptions>();
  sub.add_option("RUN_DIR", options->run_dir, "run directory written by exorehab walk")->required();
  sub.add_option("-o,--output", options->output, "video file to write (MP4, H.264)")->required();
  addVideoOptions(sub, options->video, "");
  sub.callback([options] { renderRunVideo(options->run_dir, options->video, options->output); });
}

const RegisterCommand registered{
    {"render", "render the video of a saved walk (camera on the pelvis, balance overlays)",
     setupRender}};

}  // namespace
}  // namespace exorehab::apps
