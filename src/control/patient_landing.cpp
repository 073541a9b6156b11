#include "exorehab/control/patient_landing.hpp"

namespace exorehab::control {

namespace {
/// The patient's progress is clamped to L_max: its share may fall short of 1 by rounding.
constexpr double kPathEndRounding = 1e-9;
}  // namespace

bool patientLanded(const PatientLandingConfig& config, double patient_path_share,
                   double granted_path_share, double swing_force, double support_force) noexcept {
  if (!config.enabled) return false;
  const bool patient_done = patient_path_share >= 1.0 - kPathEndRounding;
  const bool late = granted_path_share >= config.min_path_share && granted_path_share < 1.0;
  const bool loaded =
      swing_force >= config.min_load_share * (swing_force + support_force) && swing_force > 0.0;
  return patient_done && late && loaded;
}

}  // namespace exorehab::control
