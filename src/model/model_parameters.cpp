#include "exorehab/model/model_parameters.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace exorehab::model {
namespace {

// Relative slack of the triangle inequality of principal inertias (rounding in a YAML file).
constexpr double kInertiaTriangleSlack = 1e-9;
// Tolerance on the sum of the anthropometric mass fractions (table rounding).
constexpr double kMassFractionSumTolerance = 0.01;

void addSegment(std::vector<ParameterEntry>& table, const std::string& prefix, SegmentInertia& s) {
  table.push_back({prefix + ".mass", &s.mass, 0.0, 200.0, "kg"});
  table.push_back({prefix + ".com_x", &s.com_x, -1.0, 1.0, "m"});
  table.push_back({prefix + ".com_y", &s.com_y, -1.0, 1.0, "m"});
  table.push_back({prefix + ".com_z", &s.com_z, -1.0, 1.0, "m"});
  table.push_back({prefix + ".ixx", &s.ixx, 0.0, 100.0, "kg m^2"});
  table.push_back({prefix + ".iyy", &s.iyy, 0.0, 100.0, "kg m^2"});
  table.push_back({prefix + ".izz", &s.izz, 0.0, 100.0, "kg m^2"});
}

void addAnthropometric(std::vector<ParameterEntry>& table, const std::string& prefix,
                       AnthropometricSegment& s) {
  table.push_back({prefix + ".mass_fraction", &s.mass_fraction, 0.0, 1.0, "-"});
  table.push_back({prefix + ".com_fraction", &s.com_fraction, 0.0, 1.0, "-"});
  table.push_back({prefix + ".gyration_fraction", &s.gyration_fraction, 0.0, 1.0, "-"});
}

void addJoint(std::vector<ParameterEntry>& table, const std::string& prefix, JointParameters& j) {
  table.push_back({prefix + ".lower_deg", &j.lower_deg, -180.0, 180.0, "deg"});
  table.push_back({prefix + ".upper_deg", &j.upper_deg, -180.0, 180.0, "deg"});
  table.push_back({prefix + ".torque_limit", &j.torque_limit, 0.0, 2000.0, "N m"});
  table.push_back({prefix + ".armature", &j.armature, 0.0, 100.0, "kg m^2"});
  table.push_back({prefix + ".friction", &j.friction, 0.0, 200.0, "N m"});
  table.push_back({prefix + ".damping", &j.damping, 0.0, 1000.0, "N m s/rad"});
}

std::string formatEntry(const ParameterEntry& e, double value) {
  std::ostringstream out;
  out << "model parameter '" << e.key << "' = " << value << " " << e.unit << " is outside ["
      << e.lower << ", " << e.upper << "] " << e.unit;
  return out.str();
}

[[noreturn]] void reject(const std::string& key, const std::string& why) {
  throw std::invalid_argument("model parameter '" + key + "': " + why);
}

void checkTriangle(const std::string& key, const SegmentInertia& s) {
  const double slack = kInertiaTriangleSlack * (s.ixx + s.iyy + s.izz);
  if (s.ixx + s.iyy + slack < s.izz || s.iyy + s.izz + slack < s.ixx ||
      s.izz + s.ixx + slack < s.iyy) {
    reject(key + ".ixx", "principal inertias (" + std::to_string(s.ixx) + ", " +
                             std::to_string(s.iyy) + ", " + std::to_string(s.izz) +
                             ") kg m^2 violate the triangle inequality");
  }
}

double read(const ParameterEntry& e) {
  if (const auto* d = std::get_if<double*>(&e.value)) return **d;
  return static_cast<double>(*std::get<int*>(e.value));
}

}  // namespace

std::vector<ParameterEntry> parameterTable(ModelParameters& p) {
  std::vector<ParameterEntry> t;
  t.push_back({"patient.mass", &p.patient.mass, 30.0, 150.0, "kg"});
  t.push_back({"patient.height", &p.patient.height, 1.40, 2.10, "m"});

  AnthropometryParameters& a = p.anthropometry;
  addAnthropometric(t, "anthropometry.thigh", a.thigh);
  addAnthropometric(t, "anthropometry.shank", a.shank);
  addAnthropometric(t, "anthropometry.foot", a.foot);
  addAnthropometric(t, "anthropometry.head_arms_trunk", a.head_arms_trunk);
  t.push_back({"anthropometry.thigh_length_fraction", &a.thigh_length_fraction, 0.05, 0.5, "-"});
  t.push_back({"anthropometry.shank_length_fraction", &a.shank_length_fraction, 0.05, 0.5, "-"});
  t.push_back({"anthropometry.foot_length_fraction", &a.foot_length_fraction, 0.05, 0.5, "-"});
  t.push_back(
      {"anthropometry.hip_to_shoulder_fraction", &a.hip_to_shoulder_fraction, 0.05, 0.6, "-"});
  t.push_back({"anthropometry.axial_inertia_ratio", &a.axial_inertia_ratio, 0.0, 1.0, "-"});

  ExoskeletonParameters& e = p.exo;
  t.push_back({"exo.reference_patient_height", &e.reference_patient_height, 1.40, 2.10, "m"});
  t.push_back({"exo.thigh_length", &e.thigh_length, 0.2, 0.7, "m"});
  t.push_back({"exo.shank_length", &e.shank_length, 0.2, 0.7, "m"});
  t.push_back({"exo.hip_half_width", &e.hip_half_width, 0.05, 0.3, "m"});
  t.push_back({"exo.ankle_height", &e.ankle_height, 0.03, 0.3, "m"});
  t.push_back({"exo.imu_x", &e.imu_x, -0.5, 0.5, "m"});
  t.push_back({"exo.imu_z", &e.imu_z, -0.5, 0.5, "m"});
  addSegment(t, "exo.pelvis", e.pelvis);
  addSegment(t, "exo.hip_flexion_link", e.hip_flexion_link);
  addSegment(t, "exo.hip_abduction_link", e.hip_abduction_link);
  addSegment(t, "exo.thigh", e.thigh);
  addSegment(t, "exo.shank", e.shank);
  addSegment(t, "exo.ankle_link", e.ankle_link);
  addSegment(t, "exo.foot", e.foot);
  t.push_back({"exo.sole.length", &e.sole.length, 0.1, 0.6, "m"});
  t.push_back({"exo.sole.width", &e.sole.width, 0.05, 0.3, "m"});
  t.push_back({"exo.sole.back", &e.sole.back, 0.0, 0.6, "m"});
  t.push_back({"exo.sole.thickness", &e.sole.thickness, 0.002, 0.1, "m"});
  t.push_back({"exo.sole.friction", &e.sole.friction, 0.05, 3.0, "-"});
  t.push_back({"exo.sole.mass", &e.sole.mass, 0.01, 20.0, "kg"});

  JointSetParameters& j = p.joints;
  addJoint(t, "joints.hip_flexion", j.hip_flexion);
  addJoint(t, "joints.hip_abduction", j.hip_abduction);
  addJoint(t, "joints.hip_rotation", j.hip_rotation);
  addJoint(t, "joints.knee", j.knee);
  addJoint(t, "joints.ankle_flexion", j.ankle_flexion);
  addJoint(t, "joints.ankle_inversion", j.ankle_inversion);

  SimulationParameters& s = p.simulation;
  t.push_back({"simulation.timestep", &s.timestep, 1e-5, 0.01, "s"});
  t.push_back({"simulation.gravity", &s.gravity, 0.0, 20.0, "m/s^2"});
  t.push_back({"simulation.ground_friction", &s.ground_friction, 0.05, 3.0, "-"});
  t.push_back({"simulation.njmax", &s.njmax, 10.0, 100000.0, "-"});
  t.push_back({"simulation.nconmax", &s.nconmax, 1.0, 10000.0, "-"});
  t.push_back({"simulation.nstack", &s.nstack, 1000.0, 1e8, "-"});

  t.push_back({"standing.knee_flexion_deg", &p.standing.knee_flexion_deg, -10.0, 60.0, "deg"});
  t.push_back({"standing.hip_ahead_of_ankle", &p.standing.hip_ahead_of_ankle, -0.2, 0.2, "m"});
  return t;
}

void setParameter(ModelParameters& parameters, std::string_view key, double value) {
  for (const ParameterEntry& e : parameterTable(parameters)) {
    if (e.key != key) continue;
    if (auto* const* d = std::get_if<double*>(&e.value)) {
      **d = value;
    } else {
      if (!std::isfinite(value) || value != std::round(value) || std::abs(value) > 1e9) {
        reject(e.key, "expects a whole number, got " + std::to_string(value));
      }
      *std::get<int*>(e.value) = static_cast<int>(value);
    }
    return;
  }
  throw std::invalid_argument("unknown model parameter '" + std::string(key) + "'");
}

double getParameter(const ModelParameters& parameters, std::string_view key) {
  ModelParameters copy = parameters;
  for (const ParameterEntry& e : parameterTable(copy)) {
    if (e.key == key) return read(e);
  }
  throw std::invalid_argument("unknown model parameter '" + std::string(key) + "'");
}

void validate(const ModelParameters& parameters) {
  ModelParameters p = parameters;  // parameterTable needs a mutable object; we only read.
  for (const ParameterEntry& e : parameterTable(p)) {
    const double value = read(e);
    if (!std::isfinite(value)) reject(e.key, "is not a finite number");
    if (value < e.lower || value > e.upper) throw std::invalid_argument(formatEntry(e, value));
  }

  const auto checkJoint = [](const std::string& name, const JointParameters& j) {
    if (j.lower_deg > j.upper_deg) {
      reject("joints." + name + ".lower_deg", "lower limit " + std::to_string(j.lower_deg) +
                                                  " deg exceeds upper limit " +
                                                  std::to_string(j.upper_deg) + " deg");
    }
  };
  checkJoint("hip_flexion", p.joints.hip_flexion);
  checkJoint("hip_abduction", p.joints.hip_abduction);
  checkJoint("hip_rotation", p.joints.hip_rotation);
  checkJoint("knee", p.joints.knee);
  checkJoint("ankle_flexion", p.joints.ankle_flexion);
  checkJoint("ankle_inversion", p.joints.ankle_inversion);

  checkTriangle("exo.pelvis", p.exo.pelvis);
  checkTriangle("exo.hip_flexion_link", p.exo.hip_flexion_link);
  checkTriangle("exo.hip_abduction_link", p.exo.hip_abduction_link);
  checkTriangle("exo.thigh", p.exo.thigh);
  checkTriangle("exo.shank", p.exo.shank);
  checkTriangle("exo.ankle_link", p.exo.ankle_link);
  checkTriangle("exo.foot", p.exo.foot);

  // Moving bodies need a positive mass in MuJoCo.
  const auto checkMass = [](const std::string& key, const SegmentInertia& s) {
    if (s.mass <= 0.0 || s.ixx + s.iyy + s.izz <= 0.0) {
      reject(key + ".mass", "a moving body needs a positive mass and inertia");
    }
  };
  checkMass("exo.pelvis", p.exo.pelvis);
  checkMass("exo.hip_flexion_link", p.exo.hip_flexion_link);
  checkMass("exo.hip_abduction_link", p.exo.hip_abduction_link);
  checkMass("exo.thigh", p.exo.thigh);
  checkMass("exo.shank", p.exo.shank);
  checkMass("exo.ankle_link", p.exo.ankle_link);
  checkMass("exo.foot", p.exo.foot);

  if (p.exo.sole.back >= p.exo.sole.length) {
    reject("exo.sole.back", "the sole must extend ahead of the ankle (back < length)");
  }
  if (p.exo.sole.thickness >= p.exo.ankle_height) {
    reject("exo.sole.thickness",
           "the sole must lie below the ankle axis (thickness < ankle_height)");
  }

  const AnthropometryParameters& a = p.anthropometry;
  const double fraction_sum =
      a.head_arms_trunk.mass_fraction +
      2.0 * (a.thigh.mass_fraction + a.shank.mass_fraction + a.foot.mass_fraction);
  if (std::abs(fraction_sum - 1.0) > kMassFractionSumTolerance) {
    reject("anthropometry.head_arms_trunk.mass_fraction",
           "mass fractions sum to " + std::to_string(fraction_sum) +
               " (head_arms_trunk + 2 (thigh + shank + foot) must be 1)");
  }

  const auto checkStandingJoint = [](const std::string& joint, double angle_deg,
                                     const JointParameters& j) {
    if (angle_deg < j.lower_deg || angle_deg > j.upper_deg) {
      reject("standing.knee_flexion_deg", "the standing posture puts " + joint + " at " +
                                              std::to_string(angle_deg) +
                                              " deg, outside its joint range");
    }
  };
  checkStandingJoint("the knee", p.standing.knee_flexion_deg, p.joints.knee);
}

}  // namespace exorehab::model
