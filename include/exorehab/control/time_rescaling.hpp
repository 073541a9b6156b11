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
  const WalkReference& nominal_;
  double period_;                    ///< control period dt [s]
  double filter_time_;               ///< low-pass time constant of tau'' [s]
  double clock_ = 0.0;               ///< tau, nominal time within the step [s]
  double clock_rate_ = 0.0;          ///< tau' [-]
  double clock_acceleration_ = 0.0;  ///< tau'', low-passed [1/s]
};

}  // namespace exorehab::control
