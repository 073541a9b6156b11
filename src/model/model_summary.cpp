#include "exorehab/model/model_summary.hpp"

#include <iomanip>
#include <ostream>
#include <string_view>

#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/model_layout.hpp"
#include "exorehab/model/standing_posture.hpp"

namespace exorehab::model {
namespace {

bool isPatientBody(const mjModel& m, int body) {
  const char* name = mj_id2name(&m, mjOBJ_BODY, body);
  return name != nullptr && std::string_view(name).find("patient") != std::string_view::npos;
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
  Eigen::Vector3d exo_moment = Eigen::Vector3d::Zero();
  for (int b = 1; b < m.nbody; ++b) {
    const double mass = m.body_mass[b];
    s.total_mass += mass;
    if (isPatientBody(m, b)) {
      s.patient_mass += mass;
    } else {
      s.exoskeleton_mass += mass;
      exo_moment += mass * Eigen::Map<const Eigen::Vector3d>(d.xipos + 3 * b);
    }
  }
  const int pelvis = m.jnt_bodyid[0];  // root of the robot's tree: its subtree is everything
  s.com = Eigen::Map<const Eigen::Vector3d>(d.subtree_com + 3 * pelvis);
  s.exoskeleton_com = exo_moment / s.exoskeleton_mass;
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
