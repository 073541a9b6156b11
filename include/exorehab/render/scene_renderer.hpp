// Draws the patient-exoskeleton in one configuration with the balance overlays, into the
// OpenGL context current on the calling thread (render/offscreen_context.hpp, or a GLFW window
// for `exorehab view`). MuJoCo's abstract scene (mjvScene) plus user geoms in a plane just above
// the feet: the support polygon (outline), the CoM, the DCM, the reference CoP u*, the commanded
// CoP u_d and the measured CoP (discs), seen through the robot, which is drawn translucent; text
// (mjr_overlay) with the time, the step, the patient's pace v_t and the granted velocity
// sigma*'. The camera tracks the pelvis.
// Outside exorehab::core and the real-time path: allocates, throws at construction.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

#include "exorehab/io/replay_log.hpp"
#include "exorehab/render/walk_replay.hpp"

namespace exorehab::render {

/// How the camera looks at the pelvis it tracks.
struct CameraSettings {
  double distance = 3.0;     ///< from the pelvis [m]: the whole body and both soles in view
  double azimuth = 160.0;    ///< [deg]: from the front, a little to the left
  double elevation = -45.0;  ///< [deg]: from above, so the ground overlays are visible
};

/// Renders frames of one model. Needs a current OpenGL context for its whole life.
class SceneRenderer {
 public:
  /// Compiles `mjcf` and builds MuJoCo's scene and rendering context for frames of `width` x
  /// `height` pixels (offscreen buffer sized to fit). Throws std::runtime_error when the model
  /// does not compile. Cost: one MJCF compilation, the GPU upload of the meshes.
  SceneRenderer(const std::string& mjcf, int width, int height, const CameraSettings& camera = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Draws configuration `q` with `overlay` and the `title` line into the offscreen buffer
  /// (offscreen = true) or the window's back buffer. Cost: forward kinematics and one render.
  void draw(const io::PlantConfiguration& q, const WalkOverlay& overlay, const std::string& title,
            bool offscreen = true);

  /// The last frame drawn offscreen as RGB bytes, bottom row first (OpenGL order),
  /// width x height x 3.
  const std::vector<unsigned char>& readPixels();

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  mjvCamera& camera() noexcept { return camera_; }

 private:
  void addGroundOverlays(const WalkOverlay& overlay);
  void addDisc(const Eigen::Vector2d& at, double radius, double lift, const float rgba[4]);
  void addSegment(const Eigen::Vector2d& from, const Eigen::Vector2d& to, const float rgba[4]);
  void drawText(const WalkOverlay& overlay, const std::string& title, mjrRect viewport);

  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  mjvScene scene_{};
  mjvCamera camera_{};
  mjvOption option_{};
  mjrContext context_{};
  int width_ = 0, height_ = 0;
  std::vector<unsigned char> pixels_;
};

}  // namespace exorehab::render
