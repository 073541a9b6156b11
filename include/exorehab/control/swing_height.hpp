// The swing sole's height in the world (docs/design.md, "Swing height"): the swing leg follows
// its path in joint space, so when the body rolls or pitches over the support sole's edge
// (a push, the CoP at the edge) or the leg lags its targets, the sole ends the path above the
// ground in the world while it is on the ground in the target model. It then lands late, with
// the CoP still on the support sole while the DCM runs on. Near the path's end the swing set
// point is moved vertically by the gap between the target model's swing sole and the estimated
// one, so that the real sole meets the ground when the path does.
#pragma once

namespace exorehab::control {

/// Gains and limits (configs/controller.yaml, `swing_height`).
struct SwingHeightConfig {
  bool enabled = true;
  /// The correction starts at this share of the path sigma* / L [-] and reaches its whole
  /// weight `ramp_share` later (the descent: earlier the sole is well above the ground).
  double from_path_share = 0.6;
  double ramp_share = 0.2;  ///< [-]
  double gain = 1.0;        ///< share of the measured gap corrected [-]
  /// Largest correction either way [m]: a gap beyond it is a fault (an estimate off, a bump),
  /// which the safety monitor, not the swing, answers.
  double max_correction = 0.02;
  /// Low-pass time constant of the measured gap [s] (the encoders' and IMU's noise); 0: none.
  double filter_time = 0.02;
  /// The gap is measured only while the support sole's estimated tilt is within this [rad]: a
  /// sole rolling over its edge under a push tilts 3 deg (a 200 N push at mid single support)
  /// to 6 deg (230 N); an IMU whose attitude has jumped tilts it by its error, and the gap with
  /// it (by that angle times the soles' distance).
  double max_support_tilt = 0.12;
  /// The correction moves at most this fast [m/s]: the gap of a roll builds over the descent
  /// (6 mm in 0.3 s under a 200 N push), an estimate that jumps at once.
  double max_rate = 0.1;
};

/// The correction moved from `current` toward `wanted` by at most max_rate dt [m]:
/// current + clamp(wanted - current, -v dt, v dt).
double rateLimitedSwingHeight(const SwingHeightConfig& config, double dt, double current,
                              double wanted) noexcept;

/// Whether the support sole's estimated tilt, given by the z-z entry R_zz = cos(theta) of its
/// rotation [-], is within max_support_tilt: theta = acos(R_zz) <= theta_max. NaN gives false.
bool supportTiltTrusted(const SwingHeightConfig& config, double rotation_zz) noexcept;

/// The gap's low-pass update: e <- e + a (gap - e), a = dt / (T_f + dt), gap = z_target - z_est
/// [m] (the target model's swing sole height minus the estimated one, world). A non-finite gap
/// leaves e as it was.
double filteredSwingHeightGap(const SwingHeightConfig& config, double dt, double filtered,
                              double gap) noexcept;

/// The vertical offset [m] to add to the swing sole's set point at path share s = sigma* / L:
/// dz = w(s) k clamp(e, -dz_max, dz_max), w(s) = clamp((s - s_0) / s_r, 0, 1) (0 when disabled;
/// s_r = 0 gives a step at s_0).
double swingHeightCorrection(const SwingHeightConfig& config, double path_share,
                             double filtered_gap) noexcept;

}  // namespace exorehab::control
