// Videos of a walk: frames rendered offscreen (render/offscreen_context.hpp) and piped as raw
// RGB to Debian's ffmpeg, which encodes them (H.264, MP4). Outside the real-time path.
#pragma once

#include <cstdio>
#include <string>

#include "exorehab/render/scene_renderer.hpp"
#include "exorehab/render/walk_replay.hpp"

namespace exorehab::render {

/// How a video is made.
struct VideoSettings {
  int width = 1280;                 ///< [pixels]
  int height = 720;                 ///< [pixels]
  double frames_per_second = 30.0;  ///< of the video [1/s]
  double speed = 1.0;  ///< simulated seconds per video second (0.25: four times slower)
  CameraSettings camera{};
};

/// Throws std::invalid_argument naming the bad setting (sizes even and 16..4096 pixels, as
/// H.264 in 4:2:0 needs even sizes; frame rate 1..240; speed in (0, 100]).
void checkVideoSettings(const VideoSettings& settings);

/// Number of frames of a video of `duration` simulated seconds: one frame every
/// speed / frames_per_second simulated seconds, the first at the start, the last at or before
/// the end, so the video lasts duration / speed seconds to within one frame.
int videoFrameCount(double duration, const VideoSettings& settings);

/// Raw RGB frames into ffmpeg, which writes the video to a temporary name next to `path`;
/// finish() renames it to `path`. Destroyed unfinished, it removes the temporary.
class VideoEncoder {
 public:
  /// Starts ffmpeg. Throws std::runtime_error when it cannot be started.
  VideoEncoder(const std::string& path, int width, int height, double frames_per_second);
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// One frame, width x height x 3 bytes, bottom row first (OpenGL order; ffmpeg flips it).
  /// Throws std::runtime_error when ffmpeg stopped reading (its messages are in the error).
  void write(const unsigned char* rgb);
  /// Closes the pipe, waits for ffmpeg and renames the video into place. Throws
  /// std::runtime_error with ffmpeg's messages when it failed.
  void finish();

 private:
  std::string ffmpegMessages() const;

  std::string path_, temporary_, log_;
  std::size_t frame_bytes_ = 0;
  std::FILE* pipe_ = nullptr;
};

/// Renders `replay` into the video `path` (settings checked first), with an OSMesa context of
/// its own: the camera follows the pelvis, frame k shows the simulated time
/// k x speed / frames_per_second after the start. Returns the number of frames. Cost: one
/// render and one encode per frame (software OpenGL: about 10-30 ms at 1280 x 720).
int renderWalkVideo(const WalkReplay& replay, const VideoSettings& settings,
                    const std::string& path);

}  // namespace exorehab::render
