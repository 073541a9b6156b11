#include "exorehab/render/scene_renderer.hpp"

#include <array>
#include <cstdio>
#include <stdexcept>

#include "exorehab/model/mjcf.hpp"

namespace exorehab::render {
namespace {

// Room in the scene for the overlay geoms: 4 polygon edges and 5 discs, with margin.
constexpr int kOverlayGeoms = 32;

// Overlay look. Everything lies in a horizontal plane just above the feet (sole 2 cm and foot
// plate 2 cm thick), so that the support foot does not hide the CoP markers it stands on. Discs
// lie flat, each a little higher than the one before, so that overlapping discs do not flicker
// (depth fighting) and the smaller ones stay on top.
constexpr double kOverlayHeight = 0.05;       // [m] above the ground
constexpr double kDiscHalfHeight = 0.0005;    // [m]
constexpr double kDiscLift = 0.002;           // [m] between successive discs
constexpr double kEdgeWidth = 0.004;          // [m] radius of the polygon's edges
constexpr double kEdgeLift = kOverlayHeight;  // [m]
// Radii shrink from the bottom disc to the top one: where the points coincide (the CoPs mostly
// do), each shows as a ring around the next.
constexpr double kComRadius = 0.06, kDcmRadius = 0.05;                           // [m]
constexpr double kCopRefRadius = 0.04, kCopCmdRadius = 0.03, kCopRadius = 0.02;  // [m]

// Colours (RGBA), also named in the legend.
constexpr float kPolygonColour[4] = {0.1f, 0.9f, 0.9f, 1.0f};  // cyan
constexpr float kComColour[4] = {1.0f, 1.0f, 1.0f, 1.0f};      // white
constexpr float kDcmColour[4] = {0.2f, 0.4f, 1.0f, 1.0f};      // blue
constexpr float kCopRefColour[4] = {0.1f, 0.85f, 0.1f, 1.0f};  // green
constexpr float kCopCmdColour[4] = {1.0f, 0.6f, 0.0f, 1.0f};   // orange
constexpr float kCopColour[4] = {0.95f, 0.1f, 0.1f, 1.0f};     // red
const char* const kLegend =
    "CoM white, DCM blue, u* green, u_d orange, measured CoP red, support polygon cyan";

// Opacity of the patient-exoskeleton's geoms: the legs stand right over the CoP markers, which
// must show through them.
constexpr float kBodyOpacity = 0.45f;

// Rendering cost on a software OpenGL (OSMesa, llvmpipe): MuJoCo's default 4096 x 4096 shadow
// map dominated the frame time; 1024 keeps soft but visible shadows at a fraction of it. The
// floor's reflection (the scene drawn twice) and multisampling (4 samples per pixel) are off for
// the same reason.
constexpr int kShadowMapSize = 1024;
constexpr int kMultisamples = 0;
// Frames below this height get the small font, so that the text leaves the robot visible.
constexpr int kSmallFontBelowHeight = 600;
// A brighter headlight than MuJoCo's default (0.1 ambient, 0.4 diffuse): the model's overhead
// sun alone leaves the sides of the body dark.
constexpr float kHeadlightAmbient = 0.35f, kHeadlightDiffuse = 0.6f;

}  // namespace

SceneRenderer::SceneRenderer(const std::string& mjcf, int width, int height,
                             const CameraSettings& camera)
    : width_(width), height_(height) {
  model_ = model::loadMjcfString(mjcf).release();
  model_->vis.global.offwidth = width;
  model_->vis.global.offheight = height;
  model_->vis.quality.shadowsize = kShadowMapSize;
  model_->vis.quality.offsamples = kMultisamples;
  for (int i = 0; i < 3; ++i) {
    model_->vis.headlight.ambient[i] = kHeadlightAmbient;
    model_->vis.headlight.diffuse[i] = kHeadlightDiffuse;
  }
  data_ = mj_makeData(model_);
  if (!data_) throw std::runtime_error("render: MuJoCo could not allocate its data");
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_);
  mjv_makeScene(model_, &scene_, model_->ngeom + kOverlayGeoms);
  scene_.flags[mjRND_REFLECTION] = 0;
  mjr_makeContext(model_, &context_,
                  height < kSmallFontBelowHeight ? mjFONTSCALE_100 : mjFONTSCALE_150);
  camera_.type = mjCAMERA_TRACKING;
  camera_.trackbodyid = mj_name2id(model_, mjOBJ_BODY, "pelvis");
  if (camera_.trackbodyid < 0) throw std::runtime_error("render: the model has no body 'pelvis'");
  camera_.distance = camera.distance;
  camera_.azimuth = camera.azimuth;
  camera_.elevation = camera.elevation;
  pixels_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
}

SceneRenderer::~SceneRenderer() {
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void SceneRenderer::draw(const io::PlantConfiguration& q, const WalkOverlay& overlay,
                         const std::string& title, bool offscreen) {
  for (int i = 0; i < sim::kPlantConfigurationSize; ++i) data_->qpos[i] = q[i];
  mj_kinematics(model_, data_);
  mj_comPos(model_, data_);  // the tracking camera looks at the pelvis subtree's CoM
  mjv_updateScene(model_, data_, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  for (int i = 0; i < scene_.ngeom; ++i) {  // the moving bodies, not the floor
    if (scene_.geoms[i].category == mjCAT_DYNAMIC) scene_.geoms[i].rgba[3] = kBodyOpacity;
  }
  addGroundOverlays(overlay);
  mjr_setBuffer(offscreen ? mjFB_OFFSCREEN : mjFB_WINDOW, &context_);
  const mjrRect viewport{0, 0, width_, height_};
  mjr_render(viewport, &scene_, &context_);
  drawText(overlay, title, viewport);
}

const std::vector<unsigned char>& SceneRenderer::readPixels() {
  mjr_readPixels(pixels_.data(), nullptr, mjrRect{0, 0, width_, height_}, &context_);
  return pixels_;
}

void SceneRenderer::addGroundOverlays(const WalkOverlay& overlay) {
  const lip::SupportPolygon& u = overlay.polygon;
  const std::array<Eigen::Vector2d, 4> corners{
      Eigen::Vector2d(u.x_min, u.y_min), Eigen::Vector2d(u.x_max, u.y_min),
      Eigen::Vector2d(u.x_max, u.y_max), Eigen::Vector2d(u.x_min, u.y_max)};
  for (std::size_t i = 0; i < corners.size(); ++i) {
    addSegment(corners[i], corners[(i + 1) % corners.size()], kPolygonColour);
  }
  addDisc(overlay.com, kComRadius, 1 * kDiscLift, kComColour);
  addDisc(overlay.dcm, kDcmRadius, 2 * kDiscLift, kDcmColour);
  addDisc(overlay.cop_ref, kCopRefRadius, 3 * kDiscLift, kCopRefColour);
  addDisc(overlay.cop_cmd, kCopCmdRadius, 4 * kDiscLift, kCopCmdColour);
  addDisc(overlay.cop, kCopRadius, 5 * kDiscLift, kCopColour);
}

void SceneRenderer::addDisc(const Eigen::Vector2d& at, double radius, double lift,
                            const float rgba[4]) {
  if (scene_.ngeom >= scene_.maxgeom || !at.allFinite()) return;
  const mjtNum size[3] = {radius, radius, kDiscHalfHeight};
  const mjtNum pos[3] = {at.x(), at.y(), kOverlayHeight + lift};
  const mjtNum identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  mjvGeom* geom = scene_.geoms + scene_.ngeom++;
  mjv_initGeom(geom, mjGEOM_CYLINDER, size, pos, identity, rgba);
  geom->category = mjCAT_DECOR;
}

void SceneRenderer::addSegment(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                               const float rgba[4]) {
  if (scene_.ngeom >= scene_.maxgeom || !from.allFinite() || !to.allFinite()) return;
  mjvGeom* geom = scene_.geoms + scene_.ngeom++;
  mjv_initGeom(geom, mjGEOM_CAPSULE, nullptr, nullptr, nullptr, rgba);
  mjv_makeConnector(geom, mjGEOM_CAPSULE, kEdgeWidth, from.x(), from.y(), kEdgeLift, to.x(), to.y(),
                    kEdgeLift);
  geom->category = mjCAT_DECOR;
}

void SceneRenderer::drawText(const WalkOverlay& overlay, const std::string& title,
                             mjrRect viewport) {
  const std::string phase = overlay.single_support
                                ? "single support, step " + std::to_string(overlay.step)
                                : std::string("double support");
  char values[256];
  std::snprintf(values, sizeof values, "%s\n%.2f s\n%s\n%.2f rad/s\n%.2f rad/s", title.c_str(),
                overlay.time, phase.c_str(), overlay.target_velocity, overlay.granted_velocity);
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport,
              "run\ntime\nphase\npatient's pace v_t\ngranted sigma*'", values, &context_);
  mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport, kLegend, nullptr, &context_);
}

}  // namespace exorehab::render
