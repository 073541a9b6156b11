// A few numbers that describe a generated patient-exoskeleton model, for `exorehab model` and
// for tests: the total mass from MuJoCo's bodies (the patient's from the layout: each of the
// patient's segments shares its carrier's body), CoM heights at the standing posture, lengths.
#pragma once

#include <Eigen/Core>
#include <iosfwd>

#include "exorehab/model/model_parameters.hpp"

namespace exorehab::model {

/// Figures of the model at its standing posture (computeStandingPosture).
struct ModelSummary {
  double total_mass = 0.0;                        ///< sum of MuJoCo body masses [kg]
  double exoskeleton_mass = 0.0;                  ///< bodies not named patient_* / *_patient [kg]
  double patient_mass = 0.0;                      ///< bodies of the patient [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< whole-body CoM [m]
  Eigen::Vector3d exoskeleton_com = Eigen::Vector3d::Zero();  ///< exoskeleton alone [m]
  double pelvis_height = 0.0;           ///< pelvis origin (hip centres) above the ground [m]
  double thigh_length = 0.0;            ///< exoskeleton, adjusted to the patient [m]
  double shank_length = 0.0;            ///< [m]
  double patient_thigh_length = 0.0;    ///< anthropometric [m]
  double patient_shank_length = 0.0;    ///< [m]
  double patient_foot_length = 0.0;     ///< [m]
  double hip_to_shoulder_length = 0.0;  ///< [m]
  double step_width = 0.0;              ///< lateral distance between the two sole frames [m]
};

/// Builds the MuJoCo model of `parameters`, puts it at the standing posture and measures it.
/// Throws like generateMjcf. Cost: one model compilation (a few ms).
ModelSummary summarizeModel(const ModelParameters& parameters);

/// Prints the summary as a few human-readable lines.
std::ostream& operator<<(std::ostream& out, const ModelSummary& summary);

}  // namespace exorehab::model
