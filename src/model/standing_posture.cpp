#include "exorehab/model/standing_posture.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "exorehab/model/model_layout.hpp"

namespace exorehab::model {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

void checkLimit(const char* joint, double angle_rad, const JointParameters& j) {
  const double deg = angle_rad / kDegToRad;
  if (deg < j.lower_deg || deg > j.upper_deg) {
    throw std::invalid_argument(
        std::string("model parameter 'standing.hip_ahead_of_ankle': the standing posture puts ") +
        joint + " at " + std::to_string(deg) + " deg, outside its joint range [" +
        std::to_string(j.lower_deg) + ", " + std::to_string(j.upper_deg) + "] deg");
  }
}

}  // namespace

StandingPosture computeStandingPosture(const ModelParameters& parameters) {
  validate(parameters);
  return computeStandingPosture(parameters, computeLayout(parameters));
}

StandingPosture computeStandingPosture(const ModelParameters& parameters,
                                       const ModelLayout& layout) {
  const double a = layout.thigh_length;
  const double b = layout.shank_length;
  const double knee = parameters.standing.knee_flexion_deg * kDegToRad;
  const double d = parameters.standing.hip_ahead_of_ankle;

  // Ankle relative to the hip centre, sagittal plane, hip flexion h, knee flexion k:
  //   x = a sin(h) + b sin(h - k),  z = -a cos(h) - b cos(h - k).
  // x = -d  <=>  R sin(h - phi) = -d,  R = |(a + b cos k, b sin k)|, phi = atan2(b sin k, a + b cos
  // k).
  const double cx = a + b * std::cos(knee);
  const double sx = b * std::sin(knee);
  const double r = std::hypot(cx, sx);
  if (std::abs(d) >= r) {
    throw std::invalid_argument("model parameter 'standing.hip_ahead_of_ankle': " +
                                std::to_string(d) + " m is longer than the leg can reach");
  }
  StandingPosture posture;
  posture.knee_flexion = knee;
  posture.hip_flexion = std::atan2(sx, cx) + std::asin(-d / r);
  posture.ankle_flexion = knee - posture.hip_flexion;
  const double h = posture.hip_flexion;
  posture.pelvis_x = d;
  posture.pelvis_z = a * std::cos(h) + b * std::cos(h - knee) + layout.ankle_height;

  checkLimit("hip flexion", posture.hip_flexion, parameters.joints.hip_flexion);
  checkLimit("the knee", posture.knee_flexion, parameters.joints.knee);
  checkLimit("ankle flexion", posture.ankle_flexion, parameters.joints.ankle_flexion);
  for (const JointParameters* j :
       {&parameters.joints.hip_abduction, &parameters.joints.hip_rotation,
        &parameters.joints.ankle_inversion}) {
    checkLimit("a frontal/transverse joint", 0.0, *j);
  }
  return posture;
}

Eigen::VectorXd standingConfiguration(const ModelParameters& parameters) {
  return standingConfiguration(computeStandingPosture(parameters));
}

Eigen::VectorXd standingConfiguration(const StandingPosture& posture) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(19);
  q(0) = posture.pelvis_x;
  q(2) = posture.pelvis_z;
  q(3) = 1.0;  // identity quaternion (w, x, y, z)
  for (int leg = 0; leg < 2; ++leg) {
    const int base = 7 + 6 * leg;
    q(base + 0) = posture.hip_flexion;
    q(base + 3) = posture.knee_flexion;
    q(base + 4) = posture.ankle_flexion;
  }
  return q;
}

}  // namespace exorehab::model
