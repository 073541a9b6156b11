// Parameters of the patient-exoskeleton model (docs/design.md, "The plant"): patient,
// anthropometric table, exoskeleton segments, joints, soles, simulation options. Plain data; every
// field has a dotted key ("patient.mass", "joints.knee.upper_deg", ...) through which the YAML file
// and the command line set it. Configuration time only: these functions may allocate and throw.
#pragma once

#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace exorehab::model {

/// Inertial data of one rigid element, expressed in the frame of the body carrying it.
/// For a leg element, the numbers describe the left leg; the right leg is its mirror (y -> -y).
struct SegmentInertia {
  double mass = 0.0;   ///< [kg]
  double com_x = 0.0;  ///< CoM, forward [m]
  double com_y = 0.0;  ///< CoM, lateral (left leg: +y; mirrored for the right leg) [m]
  double com_z = 0.0;  ///< CoM, up [m]
  double ixx = 0.0;    ///< principal moment of inertia about the CoM, x axis [kg m^2]
  double iyy = 0.0;    ///< principal moment of inertia about the CoM, y axis [kg m^2]
  double izz = 0.0;    ///< principal moment of inertia about the CoM, z axis [kg m^2]
};

/// The patient: the two numbers the anthropometric table scales.
struct PatientParameters {
  double mass = 75.0;    ///< body mass [kg]
  double height = 1.75;  ///< standing height [m]
};

/// One row of Winter's table 4.1 (fractions of body mass and of the segment length).
struct AnthropometricSegment {
  double mass_fraction = 0.0;      ///< segment mass / body mass [-]
  double com_fraction = 0.0;       ///< CoM distance from the proximal end / segment length [-]
  double gyration_fraction = 0.0;  ///< transverse radius of gyration about the CoM / length [-]
};

/// Anthropometric fractions (Winter, Biomechanics and Motor Control of Human Movement).
struct AnthropometryParameters {
  AnthropometricSegment thigh{0.100, 0.433, 0.323};
  AnthropometricSegment shank{0.0465, 0.433, 0.302};
  AnthropometricSegment foot{0.0145, 0.50, 0.475};
  AnthropometricSegment head_arms_trunk{0.678, 0.626, 0.496};
  double thigh_length_fraction = 0.245;     ///< thigh length / height [-]
  double shank_length_fraction = 0.246;     ///< shank length / height [-]
  double foot_length_fraction = 0.152;      ///< foot length (heel to toe) / height [-]
  double hip_to_shoulder_fraction = 0.288;  ///< hip-to-shoulder length / height [-]
  /// (longitudinal radius of gyration / transverse radius of gyration)^2 [-]: Winter's table
  /// gives only the transverse radius; the inertia about the segment's long axis is this ratio
  /// times the transverse one.
  double axial_inertia_ratio = 0.25;
};

/// Flat rectangular sole under each foot (a child body of the foot: the F/T sensor between).
struct SoleParameters {
  double length = 0.35;     ///< [m]
  double width = 0.122;     ///< [m]
  double back = 0.057;      ///< extent behind the ankle axis [m] (ahead: length - back)
  double thickness = 0.02;  ///< [m]
  double friction = 1.0;    ///< sliding friction coefficient against the ground [-]
  double mass = 1.8;        ///< [kg], box inertia computed from the dimensions
};

/// Exoskeleton structure. Lengths "at the reference height" are scaled by
/// patient height / reference_patient_height (the exoskeleton's telescopic segments are
/// adjusted to the patient); masses are not scaled.
struct ExoskeletonParameters {
  double reference_patient_height = 1.75;  ///< height at which the nominal lengths hold [m]
  double thigh_length = 0.432;             ///< hip centre to knee axis, at the reference [m]
  double shank_length = 0.426;             ///< knee axis to ankle axis, at the reference [m]
  double hip_half_width = 0.10;            ///< pelvis origin to each hip centre, lateral [m]
  double ankle_height = 0.10;              ///< ankle axis above the sole's bottom surface [m]
  double imu_x = -0.08;                    ///< IMU site on the pelvis, forward [m]
  double imu_z = 0.10;                     ///< IMU site on the pelvis, up [m]
  SegmentInertia pelvis{24.0, -0.03, 0.0, 0.105, 1.1, 0.75, 0.85};
  SegmentInertia hip_flexion_link{2.0, 0.0, 0.03, 0.02, 0.006, 0.006, 0.005};
  SegmentInertia hip_abduction_link{2.5, -0.03, 0.0, 0.0, 0.008, 0.008, 0.006};
  /// com_z of thigh and shank is given at the reference length and scaled with it.
  SegmentInertia thigh{9.0, 0.0, 0.04, -0.151, 0.16, 0.16, 0.03};
  SegmentInertia shank{6.0, 0.0, 0.03, -0.149, 0.10, 0.10, 0.02};
  SegmentInertia ankle_link{1.2, 0.0, 0.0, 0.0, 0.002, 0.002, 0.002};
  SegmentInertia foot{2.9, 0.06, 0.0, -0.05, 0.004, 0.02, 0.02};
  SoleParameters sole;
};

/// One joint type (the same numbers for the left and the right leg).
/// Angles follow the anatomical signs: flexion, abduction, internal rotation, knee flexion,
/// dorsiflexion and inversion are positive.
struct JointParameters {
  double lower_deg = 0.0;     ///< joint limit, lower [deg]
  double upper_deg = 0.0;     ///< joint limit, upper [deg]
  double torque_limit = 0.0;  ///< actuator torque limit [N m]
  double armature = 0.0;      ///< reflected rotor inertia [kg m^2]
  double friction = 0.0;      ///< dry friction (MuJoCo frictionloss) [N m]
  double damping = 0.0;       ///< viscous damping [N m s/rad]
};

/// The six joint types of a leg, in the joint order of the model.
struct JointSetParameters {
  JointParameters hip_flexion{-30.0, 110.0, 200.0, 0.30, 1.0, 0.5};
  JointParameters hip_abduction{-20.0, 30.0, 200.0, 0.30, 1.0, 0.5};
  JointParameters hip_rotation{-30.0, 30.0, 100.0, 0.15, 0.8, 0.5};
  JointParameters knee{-2.0, 110.0, 200.0, 0.30, 1.0, 0.5};
  JointParameters ankle_flexion{-30.0, 35.0, 150.0, 0.20, 0.8, 0.5};
  JointParameters ankle_inversion{-20.0, 20.0, 100.0, 0.15, 0.8, 0.5};
};

/// Options of the generated MuJoCo model.
struct SimulationParameters {
  double timestep = 0.001;       ///< integration step [s]
  double gravity = 9.81;         ///< magnitude of gravity, along -z [m/s^2]
  double ground_friction = 1.0;  ///< sliding friction of the ground plane [-]
  /// MuJoCo <size njmax>: max constraint rows [-]. A walk uses at most about 50 (44 in a
  /// nominal, pushed, falling, bump or slope walk; 52 in the fault campaign's falls), so 200
  /// leaves a margin of 4; the buffers scale with it (efc_AR is njmax^2 doubles: 8 MB at 1000,
  /// cleared at every mjData's creation, a third of a one-step walk process's time).
  int njmax = 200;
  int nconmax = 50;  ///< MuJoCo <size nconmax>: max contacts [-] (a walk uses at most 10)
  /// MuJoCo <size nstack>: the solver's scratch stack [doubles]. MuJoCo's default for njmax 1000
  /// is 5.2 M (41 MB, cleared at every mjData's creation: 7 % of a walk's time); a fallen robot
  /// uses about 1.5 k, so 200 k leaves a margin of over 100.
  int nstack = 200000;
};

/// The standing posture: level pelvis, feet flat on the ground under the hips.
struct StandingParameters {
  double knee_flexion_deg = 5.0;     ///< knee flexion [deg]
  double hip_ahead_of_ankle = 0.05;  ///< hip centre forward of the ankle axis [m]
};

/// Everything the model generator needs.
struct ModelParameters {
  PatientParameters patient;
  AnthropometryParameters anthropometry;
  ExoskeletonParameters exo;
  JointSetParameters joints;
  SimulationParameters simulation;
  StandingParameters standing;
};

/// One settable parameter: its dotted key, where it lives, its admissible range, its unit.
struct ParameterEntry {
  std::string key;  ///< e.g. "patient.mass"
  std::variant<double*, int*> value;
  double lower;      ///< admissible minimum (inclusive)
  double upper;      ///< admissible maximum (inclusive)
  std::string unit;  ///< e.g. "kg"
};

/// Table of all parameters of `parameters` (pointers into it). Configuration time: allocates.
std::vector<ParameterEntry> parameterTable(ModelParameters& parameters);

/// Sets the parameter named `key` to `value` (integers must be whole numbers). Range checks
/// are left to validate(). Throws std::invalid_argument naming the key if it is unknown.
void setParameter(ModelParameters& parameters, std::string_view key, double value);

/// Value of the parameter named `key`; throws std::invalid_argument if it is unknown.
double getParameter(const ModelParameters& parameters, std::string_view key);

/// Checks every parameter against its range (finite, within [lower, upper]) and the relations
/// between parameters (joint lower <= upper, sole extents, triangle inequality of inertias).
/// Throws std::invalid_argument whose message starts with the offending key. Cost: O(#params).
void validate(const ModelParameters& parameters);

}  // namespace exorehab::model
