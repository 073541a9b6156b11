#include "exorehab/model/model_summary.hpp"

#include <array>
#include <iomanip>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "exorehab/control/joint_names.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/model_layout.hpp"
#include "exorehab/model/standing_posture.hpp"

namespace exorehab::model {
namespace {

/// The exoskeleton's share of each body that carries one (the patient's segments share the
/// pelvis, thighs, shanks and feet): the layout's exoskeleton element, with its side's sign.
struct ExoskeletonPart {
  std::string name;
  const InertialElement* element;
  double side_sign;
};

std::vector<ExoskeletonPart> exoskeletonParts(const ModelLayout& l) {
  std::vector<ExoskeletonPart> parts{{"pelvis", &l.pelvis, 1.0}};
  const std::array<std::pair<const char*, const InertialElement*>, 7> leg{{
      {"_hip_flexion_link", &l.hip_flexion_link},
      {"_hip_abduction_link", &l.hip_abduction_link},
      {"_thigh", &l.thigh},
      {"_shank", &l.shank},
      {"_ankle_link", &l.ankle_link},
      {"_foot", &l.foot},
      {"_sole_plate", &l.sole},
  }};
  for (std::size_t side = 0; side < control::kSideNames.size(); ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    for (const auto& [suffix, element] : leg) {
      parts.push_back({std::string(control::kSideNames[side]) + suffix, element, sign});
    }
  }
  return parts;
}

/// Where the exoskeleton's own CoM is: its elements placed by their bodies' frames.
Eigen::Vector3d exoskeletonCenterOfMass(const mjModel& m, const mjData& d, const ModelLayout& l) {
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (const ExoskeletonPart& part : exoskeletonParts(l)) {
    const int body = mj_name2id(&m, mjOBJ_BODY, part.name.c_str());
    const Eigen::Map<const Eigen::Vector3d> origin(d.xpos + 3 * body);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rotation(d.xmat +
                                                                                  9 * body);
    const InertialElement e = mirrored(*part.element, part.side_sign);
    moment += e.mass * (origin + rotation * e.com);
    mass += e.mass;
  }
  return moment / mass;
}

}  // namespace

ModelSummary summarizeModel(const ModelParameters& parameters) {
  const GeneratedModel generated = generateModel(parameters);
  const MjModelPtr model = loadMjcfString(generated.mjcf);
  const MjDataPtr data(mj_makeData(model.get()));
  const mjModel& m = *model;
  mjData& d = *data;
  const Eigen::VectorXd q = standingConfiguration(generated.posture);
  Eigen::Map<Eigen::VectorXd>(d.qpos, m.nq) = q;
  mj_kinematics(&m, &d);
  mj_comPos(&m, &d);

  ModelSummary s;
  for (int b = 1; b < m.nbody; ++b) s.total_mass += m.body_mass[b];
  s.patient_mass = generated.layout.patient_mass;
  s.exoskeleton_mass = s.total_mass - s.patient_mass;
  const int pelvis = m.jnt_bodyid[0];  // root of the robot's tree: its subtree is everything
  s.com = Eigen::Map<const Eigen::Vector3d>(d.subtree_com + 3 * pelvis);
  s.exoskeleton_com = exoskeletonCenterOfMass(m, d, generated.layout);
  s.pelvis_height = q(2);

  const ModelLayout& layout = generated.layout;
  s.thigh_length = layout.thigh_length;
  s.shank_length = layout.shank_length;
  s.patient_thigh_length = layout.patient.thigh_length;
  s.patient_shank_length = layout.patient.shank_length;
  s.patient_foot_length = layout.patient.foot_length;
  s.hip_to_shoulder_length = layout.patient.hip_to_shoulder_length;
  const int left = mj_name2id(&m, mjOBJ_SITE, "left_sole");
  const int right = mj_name2id(&m, mjOBJ_SITE, "right_sole");
  s.step_width = d.site_xpos[3 * left + 1] - d.site_xpos[3 * right + 1];
  return s;
}

std::ostream& operator<<(std::ostream& out, const ModelSummary& s) {
  const auto flags = out.flags();
  const auto precision = out.precision();
  out << std::fixed << std::setprecision(3);
  out << "total mass            " << s.total_mass << " kg (exoskeleton " << s.exoskeleton_mass
      << " kg + patient " << s.patient_mass << " kg)\n";
  out << "CoM standing          " << s.com.z() << " m high, " << s.com.x()
      << " m ahead of the ankles (exoskeleton alone: " << s.exoskeleton_com.z() << " m high)\n";
  out << "pelvis height         " << s.pelvis_height << " m\n";
  out << "exo thigh / shank     " << s.thigh_length << " m / " << s.shank_length << " m\n";
  out << "patient thigh / shank " << s.patient_thigh_length << " m / " << s.patient_shank_length
      << " m, foot " << s.patient_foot_length << " m, hip-to-shoulder " << s.hip_to_shoulder_length
      << " m\n";
  out << "sole frames           " << s.step_width << " m apart\n";
  out.flags(flags);
  out.precision(precision);
  return out;
}

}  // namespace exorehab::model
