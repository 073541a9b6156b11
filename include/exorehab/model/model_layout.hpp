// Geometry and mass distribution derived from ModelParameters: the exoskeleton's segment lengths
// adjusted to the patient, and the patient's segments from the anthropometric table, each
// expressed in the frame of the exoskeleton body it is strapped to. Pure arithmetic; the MJCF
// generator and the standing posture both read it, so they agree by construction.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <initializer_list>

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

/// Mass, CoM and inertia tensor about the CoM of rigid elements fixed in one frame.
struct CompositeInertia {
  double mass = 0.0;                                  ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about `com`, frame axes [kg m^2]
};

/// The elements mirrored to a side: y -> side_sign y for each CoM (a mirror leaves principal
/// moments along the frame's axes unchanged).
InertialElement mirrored(const InertialElement& element, double side_sign) noexcept;

/// Parallel-axis sum of rigid elements fixed in one frame, each with its principal axes along
/// the frame's:
///   m = sum m_i,  c = sum m_i c_i / m,
///   I = sum [ diag(I_i) + m_i (|d_i|^2 E - d_i d_i^T) ],  d_i = c_i - c.
/// An empty or massless set gives zeros. Cost: O(elements).
CompositeInertia combineInertias(std::initializer_list<InertialElement> elements) noexcept;

/// An inertia tensor's principal frame: I = R diag(moments) R^T with R = rotation (proper).
struct PrincipalInertia {
  Eigen::Vector3d moments = Eigen::Vector3d::Zero();             ///< [kg m^2], ascending
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< principal axes in the frame
};

/// The principal moments and axes of a symmetric inertia tensor (a symmetric eigen-decomposition,
/// accurate to rounding: MuJoCo 2.2.2's own diagonalisation of `fullinertia` is good to about
/// 1e-8 only). Cost: one 3 x 3 eigen-decomposition.
PrincipalInertia principalInertia(const Eigen::Matrix3d& inertia) noexcept;

/// Principal moments of a solid box of mass m [kg] and full sides a, b, c [m] along x, y, z.
Eigen::Vector3d boxInertia(double mass, double a, double b, double c) noexcept;

}  // namespace exorehab::model
