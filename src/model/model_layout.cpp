#include "exorehab/model/model_layout.hpp"

#include <Eigen/Eigenvalues>

namespace exorehab::model {
namespace {

InertialElement fromSegment(const SegmentInertia& s) {
  InertialElement e;
  e.mass = s.mass;
  e.com = Eigen::Vector3d(s.com_x, s.com_y, s.com_z);
  e.principal_inertia = Eigen::Vector3d(s.ixx, s.iyy, s.izz);
  return e;
}

// A limb segment hanging down its carrier's -z axis from the proximal joint: mass
// fraction * body mass, CoM at com_fraction of `carrier_length` (the patient's joints coincide
// with the exoskeleton's), inertia from the patient's own segment length.
InertialElement hangingSegment(const AnthropometricSegment& row, double body_mass,
                               double segment_length, double carrier_length, double axial_ratio) {
  InertialElement e;
  e.mass = row.mass_fraction * body_mass;
  e.com = Eigen::Vector3d(0.0, 0.0, -row.com_fraction * carrier_length);
  const double radius = row.gyration_fraction * segment_length;
  const double transverse = e.mass * radius * radius;
  e.principal_inertia = Eigen::Vector3d(transverse, transverse, axial_ratio * transverse);
  return e;
}

}  // namespace

Eigen::Vector3d boxInertia(double mass, double a, double b, double c) noexcept {
  const double k = mass / 12.0;
  return Eigen::Vector3d(k * (b * b + c * c), k * (a * a + c * c), k * (a * a + b * b));
}

InertialElement mirrored(const InertialElement& element, double side_sign) noexcept {
  InertialElement out = element;
  out.com.y() *= side_sign;
  return out;
}

CompositeInertia combineInertias(std::initializer_list<InertialElement> elements) noexcept {
  CompositeInertia total;
  for (const InertialElement& e : elements) {
    total.mass += e.mass;
    total.com += e.mass * e.com;
  }
  if (!(total.mass > 0.0)) return CompositeInertia{};
  total.com /= total.mass;
  for (const InertialElement& e : elements) {
    const Eigen::Vector3d d = e.com - total.com;
    total.inertia += e.principal_inertia.asDiagonal();
    total.inertia += e.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return total;
}

PrincipalInertia principalInertia(const Eigen::Matrix3d& inertia) noexcept {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertia);
  Eigen::Matrix3d axes = eigen.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);  // a rotation, not a reflection
  PrincipalInertia out;
  out.moments = eigen.eigenvalues();
  out.rotation = Eigen::Quaterniond(axes).normalized();
  return out;
}

ModelLayout computeLayout(const ModelParameters& p) {
  ModelLayout layout;
  const ExoskeletonParameters& exo = p.exo;
  const double scale = p.patient.height / exo.reference_patient_height;
  layout.thigh_length = exo.thigh_length * scale;
  layout.shank_length = exo.shank_length * scale;
  layout.hip_half_width = exo.hip_half_width;
  layout.ankle_height = exo.ankle_height;

  layout.pelvis = fromSegment(exo.pelvis);
  layout.hip_flexion_link = fromSegment(exo.hip_flexion_link);
  layout.hip_abduction_link = fromSegment(exo.hip_abduction_link);
  layout.thigh = fromSegment(exo.thigh);
  layout.thigh.com.z() *= scale;
  layout.shank = fromSegment(exo.shank);
  layout.shank.com.z() *= scale;
  layout.ankle_link = fromSegment(exo.ankle_link);
  layout.foot = fromSegment(exo.foot);

  const SoleParameters& sole = exo.sole;
  layout.sole.mass = sole.mass;
  layout.sole.com = Eigen::Vector3d(0.5 * sole.length - sole.back, 0.0, -0.5 * sole.thickness);
  layout.sole.principal_inertia = boxInertia(sole.mass, sole.length, sole.width, sole.thickness);

  const AnthropometryParameters& a = p.anthropometry;
  const double m = p.patient.mass;
  const double h = p.patient.height;
  PatientSegments& patient = layout.patient;
  patient.thigh_length = a.thigh_length_fraction * h;
  patient.shank_length = a.shank_length_fraction * h;
  patient.foot_length = a.foot_length_fraction * h;
  patient.hip_to_shoulder_length = a.hip_to_shoulder_fraction * h;

  patient.thigh =
      hangingSegment(a.thigh, m, patient.thigh_length, layout.thigh_length, a.axial_inertia_ratio);
  patient.shank =
      hangingSegment(a.shank, m, patient.shank_length, layout.shank_length, a.axial_inertia_ratio);

  // Head-arms-trunk stands up from the hip centres' midpoint (the pelvis origin).
  patient.head_arms_trunk.mass = a.head_arms_trunk.mass_fraction * m;
  patient.head_arms_trunk.com =
      Eigen::Vector3d(0.0, 0.0, a.head_arms_trunk.com_fraction * patient.hip_to_shoulder_length);
  {
    const double r = a.head_arms_trunk.gyration_fraction * patient.hip_to_shoulder_length;
    const double transverse = patient.head_arms_trunk.mass * r * r;
    patient.head_arms_trunk.principal_inertia =
        Eigen::Vector3d(transverse, transverse, a.axial_inertia_ratio * transverse);
  }

  // Foot: long axis along x. The heel sits in the exoskeleton's heel cup, at the sole's rear
  // edge; the CoM is at com_fraction of the foot length from the heel, halfway between the
  // sole's top surface and the ankle axis.
  patient.foot.mass = a.foot.mass_fraction * m;
  {
    const double ankle_above_sole_top = exo.ankle_height - sole.thickness;
    patient.foot.com = Eigen::Vector3d(-sole.back + a.foot.com_fraction * patient.foot_length, 0.0,
                                       -0.5 * ankle_above_sole_top);
    const double r = a.foot.gyration_fraction * patient.foot_length;
    const double transverse = patient.foot.mass * r * r;
    patient.foot.principal_inertia =
        Eigen::Vector3d(a.axial_inertia_ratio * transverse, transverse, transverse);
  }

  layout.exoskeleton_mass =
      layout.pelvis.mass +
      2.0 * (layout.hip_flexion_link.mass + layout.hip_abduction_link.mass + layout.thigh.mass +
             layout.shank.mass + layout.ankle_link.mass + layout.foot.mass + layout.sole.mass);
  layout.patient_mass = patient.head_arms_trunk.mass +
                        2.0 * (patient.thigh.mass + patient.shank.mass + patient.foot.mass);
  return layout;
}

}  // namespace exorehab::model
