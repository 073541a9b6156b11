// A landing the patient has already made (docs/design.md, "Landing"): OP may grant the swing leg
// less progress sigma* than the patient's own sigma, to keep the balance. When the patient has
// swung the whole path and the swing sole, late in the granted path, already carries half of the
// robot's weight, the sole is down: the plant's legs are a little longer than the model's, or
// the ground a little higher. Going on with the single support would keep the load on the
// support sole against a sole that is already on the ground (the stack lifts it off again), so
// the single support ends there and the transfer starts.
#pragma once

namespace exorehab::control {

/// Thresholds (configs/controller.yaml, `patient_landing`).
struct PatientLandingConfig {
  bool enabled = true;
  /// The landing counts from this share of the granted path sigma* / L on [-]: earlier, a
  /// loaded swing sole is a stumble, not a landing.
  double min_path_share = 0.9;
  /// ... with the swing sole carrying at least this share of both soles' normal force [-].
  double min_load_share = 0.5;
};

/// Whether the single support ends at a landing the patient has made before the granted path's
/// end: the patient's progress is at the path's end (`patient_path_share` = sigma / L >= 1, up to
/// rounding: 1e-9), the
/// granted progress is at least min_path_share and not over (`granted_path_share` = sigma* / L
/// in [min_path_share, 1)), and the swing sole's normal force is at least min_load_share of
/// both soles' together (F_swing >= s (F_swing + F_support), forces in [N]). NaN gives false.
bool patientLanded(const PatientLandingConfig& config, double patient_path_share,
                   double granted_path_share, double swing_force, double support_force) noexcept;

}  // namespace exorehab::control
