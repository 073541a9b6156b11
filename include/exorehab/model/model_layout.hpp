// Geometry and mass distribution derived from ModelParameters: the exoskeleton's segment lengths
// adjusted to the patient, and the patient's segments from the anthropometric table, each
// expressed in the frame of the exoskeleton body it is strapped to. Pure arithmetic; the MJCF
// generator and the standing posture both read it, so they agree by construction.
#pragma once

#include <Eigen/Core>

#include "exorehab/control/joint_names.hpp"
#include "exorehab/model/model_parameters.hpp"

namespace exorehab::model {

/// A rigid inertial element in its carrier body's frame (left leg; mirror y for the right).
struct InertialElement {
  double mass = 0.0;                              ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d principal_inertia =
      Eigen::Vector3d::Zero();  ///< about the CoM, body axes [kg m^2]
};

/// The patient's four segment types, placed in their carrier frames:
/// head-arms-trunk in the pelvis frame, thigh in the thigh frame (origin at the hip centre),
/// shank in the shank frame (origin at the knee), foot in the foot frame (origin at the ankle).
struct PatientSegments {
  InertialElement head_arms_trunk;
  InertialElement thigh;
  InertialElement shank;
  InertialElement foot;
  double thigh_length = 0.0;            ///< patient's thigh [m]
  double shank_length = 0.0;            ///< patient's shank [m]
  double foot_length = 0.0;             ///< patient's foot, heel to toe [m]
  double hip_to_shoulder_length = 0.0;  ///< [m]
};

/// Everything the generator places, for the left leg (the right leg mirrors it).
struct ModelLayout {
  double thigh_length = 0.0;    ///< exoskeleton hip centre to knee axis [m]
  double shank_length = 0.0;    ///< exoskeleton knee axis to ankle axis [m]
  double hip_half_width = 0.0;  ///< pelvis origin to hip centre, lateral [m]
  double ankle_height = 0.0;    ///< ankle axis above the sole bottom [m]
  InertialElement pelvis, hip_flexion_link, hip_abduction_link, thigh, shank, ankle_link, foot;
  InertialElement sole;  ///< in the sole frame (origin on the sole's top, below the ankle)
  PatientSegments patient;
  double exoskeleton_mass = 0.0;  ///< [kg]
  double patient_mass = 0.0;      ///< [kg]
};

/// Derives the layout from validated parameters (call validate() first). Cost: a few dozen flops.
ModelLayout computeLayout(const ModelParameters& parameters);

/// Principal moments of a solid box of mass m [kg] and full sides a, b, c [m] along x, y, z.
Eigen::Vector3d boxInertia(double mass, double a, double b, double c) noexcept;

}  // namespace exorehab::model
