// MJCF (MuJoCo XML) generation of the patient-exoskeleton for Debian's MuJoCo 2.2.2, and
// loading of MJCF text into an mjModel. Configuration time: these functions allocate and throw.
//
// Names in the generated model (left_ shown; right_ mirrors it):
//   bodies  pelvis, left_hip_flexion_link, left_hip_abduction_link, left_thigh, left_shank,
//           left_ankle_link, left_foot, left_sole_plate (16 in all); the patient's segments
//           share the bodies they are strapped to (head-arms-trunk the pelvis, thigh, shank and
//           foot the exoskeleton's), one composite inertial each
//   joints  root (free), left_hip_flexion, left_hip_abduction, left_hip_rotation, left_knee,
//           left_ankle_flexion, left_ankle_inversion (actuators: same names, torque motors)
//   sites   pelvis (pelvis body origin), imu (pelvis), pelvis_handle (the exoskeleton pelvis's
//           CoM, where pushes and the practitioner act), left_ankle (ankle axes' intersection),
//           left_ft (top of the sole plate, below the ankle: F/T sensor between foot and sole),
//           left_sole (bottom of the sole, below the ankle; x forward, z up)
//   geoms   floor, left_sole_plate (the only geoms meant to touch the floor while walking)
//   contact pairs floor against each robot geom that may touch it (collision="predefined": no
//           other collision is checked)
//   sensors <joint>_pos, <joint>_vel, imu_quat, imu_gyro, imu_accel, left_ft_force,
//           left_ft_torque (all noise-free)
//   keyframe standing
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "exorehab/model/model_layout.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/model/standing_posture.hpp"

namespace exorehab::model {

/// One model generated from its parameters, each part computed once: the layout, the standing
/// posture (the MJCF's keyframe, and the start of a gait) and the MJCF text written from them.
struct GeneratedModel {
  ModelLayout layout;
  StandingPosture posture;
  std::string mjcf;
};

/// What a generated model is for. `display` writes every geom: the model a user opens in
/// mujoco-simulate and the renderer draws. `simulation` leaves out the draw-only geoms (class
/// `visual`: massless, in no collision pair), which change no quantity of the dynamics, the
/// contacts or the sensors, and which mj_kinematics would place at every step (about 2 % of a
/// simulated walk's time).
enum class ModelUse { display, simulation };

/// Validates `parameters` once, computes the layout and the standing posture once, and writes
/// the MJCF text from them. Throws std::invalid_argument naming a parameter when one is out of
/// range or the standing posture is unreachable. Cost: builds a ~20 kB string.
GeneratedModel generateModel(const ModelParameters& parameters, ModelUse use = ModelUse::display);

/// generateModel(parameters, use).mjcf: the MJCF text of the model. Throws like generateModel.
std::string generateMjcf(const ModelParameters& parameters, ModelUse use = ModelUse::display);

/// Writes generateMjcf(parameters) to `path` atomically (a temporary file in the same
/// directory, then a rename). Throws std::invalid_argument (bad parameter) or
/// std::runtime_error (I/O).
void writeMjcfFile(const ModelParameters& parameters, const std::string& path);

/// Frees an mjModel.
struct MjModelDeleter {
  void operator()(mjModel* model) const noexcept;
};
/// Frees an mjData.
struct MjDataDeleter {
  void operator()(mjData* data) const noexcept;
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Compiles MJCF text with MuJoCo (through its in-memory file system). Throws
/// std::runtime_error carrying MuJoCo's message if the text does not compile.
MjModelPtr loadMjcfString(const std::string& mjcf);

/// Compiles an MJCF file. Throws std::runtime_error carrying MuJoCo's message.
MjModelPtr loadMjcfFile(const std::string& path);

}  // namespace exorehab::model
