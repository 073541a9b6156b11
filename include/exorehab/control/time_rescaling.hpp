// Time rescaling (TR), the naive baseline (docs/design.md, "Time rescaling"): the nominal CoM
// replayed at the patient's pace, c*(t) = C(tau(t)), tau = s^-1(sigma*).
#pragma once

#include "exorehab/control/reference_strategy.hpp"

namespace exorehab::control {

/// TR in single support: grants v_t as it is (sigma*' = v_t) and replays the nominal CoM at the
/// nominal time tau that the swing path has reached, c* = C(tau), c*' = C' tau',
/// c*'' = C'' tau'^2 + C' tau'', u* = c* - c*'' / omega^2 (eq. (3)), moved with the support
/// sole's landing error. With a pre-recorded pace, tau is the patient's own clock.
class TimeRescalingReference final : public ReferenceStrategy {
 public:
  TimeRescalingReference(const WalkControllerConfig& config, const WalkReference& nominal);

  void startPhase(const ReferenceInput& input, ReferenceState& state) noexcept override;
  void update(const ReferenceInput& input, ReferenceState& state) noexcept override;
  bool followsPatientClock() const noexcept override { return true; }

 private:
  /// tau at the next tick, from sigma* = `path` [rad] advanced by v_t dt, or the patient's clock.
  double nextClock(const ReferenceStep& step, const ReferenceInput& input,
                   double path) const noexcept;
  /// tau' = (tau_next - tau) / dt, and tau'' low-passed over filter_time_:
  ///   tau'' += dt / (T + dt) ((tau'_next - tau') / dt - tau'').
  void advanceClockRates(double next_clock) noexcept;
  /// c*, c*', u*, xi* of the nominal gait at tau = clock_, moved to where the support sole is.
  void replayNominal(const ReferenceStep& step, const Eigen::Vector3d& support_origin,
                     LipReference& lip) const noexcept;

  const WalkReference& nominal_;
  double period_;                    ///< control period dt [s]
  double filter_time_;               ///< low-pass time constant of tau'' [s]
  double clock_ = 0.0;               ///< tau, nominal time within the step [s]
  double clock_rate_ = 0.0;          ///< tau' [-]
  double clock_acceleration_ = 0.0;  ///< tau'', low-passed [1/s]
};

}  // namespace exorehab::control
