#include "exorehab/render/video.hpp"

#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "exorehab/render/offscreen_context.hpp"

namespace exorehab::render {
namespace {

// Limits of the settings: what ffmpeg's H.264 encoder and a sensible video accept.
constexpr int kMinSize = 16, kMaxSize = 4096;       // [pixels]
constexpr double kMinRate = 1.0, kMaxRate = 240.0;  // [frames/s]
constexpr double kMaxSpeed = 100.0;                 // [-]
// Frames at the end closer than this fraction of a frame period to the end are still drawn:
// rounding of the simulated duration must not drop the last frame.
constexpr double kFrameTolerance = 1e-9;

// A shell word: single-quoted, embedded quotes escaped.
std::string shellWord(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void checkVideoSettings(const VideoSettings& s) {
  const auto size_ok = [](int n) { return n >= kMinSize && n <= kMaxSize && n % 2 == 0; };
  if (!size_ok(s.width) || !size_ok(s.height)) {
    throw std::invalid_argument("video: width and height must be even and in [16, 4096], got " +
                                std::to_string(s.width) + " x " + std::to_string(s.height));
  }
  if (!(s.frames_per_second >= kMinRate && s.frames_per_second <= kMaxRate)) {
    throw std::invalid_argument("video: --fps must be in [1, 240], got " +
                                std::to_string(s.frames_per_second));
  }
  if (!(s.speed > 0.0 && s.speed <= kMaxSpeed)) {
    throw std::invalid_argument("video: --speed must be in (0, 100], got " +
                                std::to_string(s.speed));
  }
}

int videoFrameCount(double duration, const VideoSettings& settings) {
  const double frame_period = settings.speed / settings.frames_per_second;  // simulated [s]
  return static_cast<int>(std::floor(duration / frame_period + kFrameTolerance)) + 1;
}

VideoEncoder::VideoEncoder(const std::string& path, int width, int height, double frames_per_second)
    : path_(path),
      frame_bytes_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3) {
  const std::filesystem::path target(path);
  // Hidden names next to the video, unique to this process.
  std::string stem(".");
  stem.append(target.filename().string()).append(".").append(std::to_string(getpid()));
  temporary_ = (target.parent_path() / (stem + ".tmp.mp4")).string();
  log_ = (target.parent_path() / (stem + ".ffmpeg.log")).string();
  std::ostringstream command;
  command << "ffmpeg -nostdin -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s "
          << width << "x" << height << " -r " << frames_per_second
          << " -i - -vf vflip -c:v libx264 -preset veryfast -pix_fmt yuv420p -f mp4 "
          << shellWord(temporary_) << " 2>" << shellWord(log_);
  // A failed ffmpeg closes the pipe: the write must then fail with its message, not kill the
  // process with SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  pipe_ = popen(command.str().c_str(), "w");
  if (!pipe_) throw std::runtime_error("video: cannot start ffmpeg (Debian package ffmpeg)");
}

VideoEncoder::~VideoEncoder() {
  if (pipe_) pclose(pipe_);
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
  std::filesystem::remove(log_, ignored);
}

std::string VideoEncoder::ffmpegMessages() const {
  std::ifstream in(log_);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str().empty() ? "no message" : text.str();
}

void VideoEncoder::write(const unsigned char* rgb) {
  if (std::fwrite(rgb, 1, frame_bytes_, pipe_) != frame_bytes_) {
    throw std::runtime_error("video: ffmpeg stopped reading frames: " + ffmpegMessages());
  }
}

void VideoEncoder::finish() {
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  if (status != 0) {
    throw std::runtime_error("video: ffmpeg failed (status " + std::to_string(status) +
                             "): " + ffmpegMessages());
  }
  std::filesystem::rename(temporary_, path_);
}

int renderWalkVideo(const WalkReplay& replay, const VideoSettings& settings,
                    const std::string& path) {
  checkVideoSettings(settings);
  OffscreenContext context(settings.width, settings.height);
  SceneRenderer renderer(replay.plant_mjcf, settings.width, settings.height, settings.camera);
  VideoEncoder encoder(path, settings.width, settings.height, settings.frames_per_second);
  const int frames = videoFrameCount(replay.duration(), settings);
  const double start = replay.trajectory.time.front();
  for (int k = 0; k < frames; ++k) {
    const double t = start + k * settings.speed / settings.frames_per_second;
    const std::size_t sample = replay.trajectory.sampleAt(t);
    renderer.draw(replay.trajectory.configuration[sample], replay.overlayAt(t), replay.title);
    encoder.write(renderer.readPixels().data());
  }
  encoder.finish();
  return frames;
}

}  // namespace exorehab::render
