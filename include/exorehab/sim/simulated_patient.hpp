// The simulated patient of `exorehab walk --pace patient:...`: the muscle torques tau_u a patient
// applies on the swing leg, driving it along the nominal swing path at their own pace. The
// controller never reads them; eq. (2) infers the pace from the leg they move.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/guide/arc_length_path.hpp"
#include "exorehab/sim/simulator.hpp"

namespace exorehab::sim {

/// The patient's leg as a saturated PD toward their own point of the current step's nominal
/// swing path P(sigma) (control::ReferenceStep::swing_path). The patient has their own clock
/// tau_p along the path's nominal time, advanced every control period dt by their own pace
/// ratio r (tau_p += r dt); their point is P(s(min(tau_p, T))), moving at r s'(tau_p) until
/// tau_p reaches the path's duration T, then at rest at its end. On swing-leg joint i:
///
///   tau_i = clamp(K (P_i - q_i) + D (T_i r s'(tau_p) - v_i) + a_i, -cap_i, cap_i)   [N m]
///
/// with K, D the gains, T the path's unit tangent, (q, v) the swing leg's joints as the patient
/// perceives them (the plant's truth `reaction_delay` ago), a the across-path torques
/// (`sideways_torque` on hip abduction, `lift_torque` on hip and knee flexion) and cap the
/// per-joint `torque_limit`.
///
/// The pace ratio r is the step's ratio R shaped within the step:
/// - effort_variation: constant gives R; ramp gives R + effort_ramp (tau_p / T - 1/2), from
///   R - effort_ramp / 2 at take-off to R + effort_ramp / 2 at the path's end; random_walk gives
///   R + w, w a Wiener process of intensity effort_walk_std [1/sqrt(s)] started at 0 at every
///   take-off (w(t) has standard deviation effort_walk_std sqrt(t)). The ramp and the random
///   walk are clamped at kMinimumPaceRatio, so that the clock always moves forward.
/// - behaviour: insistent uses that ratio whatever the leg does; adaptive multiplies it by an
///   easing factor e, low-passed (time constant adaptive_time) toward 1 / (1 + adaptive_gain
///   lag), where lag = max(0, T . (P - q)) [rad] is how far the perceived leg is behind the
///   patient's point along the path's tangent. That tangential component is the first-order
///   arc-length distance between the two (exact for a leg on the path near the point), and it
///   ignores the across-path error the patient's own sideways and lift torques create, so
///   only the guide's resistance along the path slows the patient down. With the leg on or ahead
///   of their point, e stays exactly 1 and the pace is the insistent one.
///
/// The across-path torques follow the model's anatomical joint convention (src/model/mjcf.cpp
/// mirrors the right leg's axes): positive hip abduction moves either foot outward and positive
/// hip and knee flexion lift it, so the same signs serve both legs.
///
/// Built at configuration time (sizes the reaction-delay buffer, allocates, throws); startStep()
/// and tick() are noexcept and allocate nothing. The random walk's generator is seeded once at
/// construction: a walk is deterministic for a seed.
class SimulatedPatient {
 public:
  using Vector12 = Eigen::Matrix<double, 12, 1>;

  /// Lowest pace ratio the ramp and the random walk may reach [-]: the patient's point keeps
  /// moving forward (a ratio of zero or below would stop or reverse their clock).
  static constexpr double kMinimumPaceRatio = 0.05;

  /// `gains` as in configs/simulator.yaml; `control_period` dt [s] > 0, the period of tick();
  /// `seed` seeds the random walk (the walk runner passes the sensor-noise seed, so that
  /// `--seed` varies both). The reaction delay is rounded to a whole number of control periods.
  /// Throws std::invalid_argument naming the field on a non-finite or out-of-range value.
  SimulatedPatient(const SimulatedPatientGains& gains, double control_period, std::uint64_t seed);

  /// Starts a step: the patient's clock at 0 on `swing_path` (kept by pointer: it must outlive
  /// the step), driving the `swing` leg at step ratio `step_ratio` R [-] > 0; the easing factor
  /// back to 1 and the random walk back to 0. The perceived-state buffer is kept (the patient's
  /// perception runs on across steps). O(1).
  void startStep(const guide::ArcLengthPath& swing_path, control::Side swing,
                 double step_ratio) noexcept;

  /// One control period: records the leg state (the 12 leg joints' truth positions [rad] and
  /// velocities [rad/s], in the model's joint order), then, when `driving` (single support of a
  /// started step), advances the clock and computes the torques from the state perceived
  /// `reaction_delay` ago (the oldest recorded while fewer periods have passed); otherwise the
  /// torques are zero and the clock holds. Cost: one path evaluation and a few dozen flops.
  void tick(const Vector12& joint_position, const Vector12& joint_velocity, bool driving) noexcept;

  /// tau_u of the last tick on all 12 joints (zero on the support leg) [N m].
  const Vector12& torques() const noexcept { return torque_; }
  /// Largest |tau_u| of the last tick [N m] (the walk log's patient_torque column).
  double largestTorque() const noexcept { return largest_torque_; }
  /// The patient's clock tau_p along the path's nominal time [s].
  double clock() const noexcept { return clock_; }
  /// The pace ratio the clock advanced by at the last tick (r times the easing factor) [-].
  double paceRatio() const noexcept { return pace_ratio_; }
  /// The lag T . (P - q) of the last tick, clamped at 0 [rad] (computed in either behaviour).
  double lag() const noexcept { return lag_; }
  /// Number of control periods the patient's perception is behind the plant.
  int delayTicks() const noexcept { return delay_ticks_; }

 private:
  /// One recorded leg state.
  struct LegState {
    Vector12 position = Vector12::Zero();  ///< [rad]
    Vector12 velocity = Vector12::Zero();  ///< [rad/s]
  };

  /// r before the easing, from the clock (ramp) or the random walk (advanced here) [-].
  double effortRatio() noexcept;
  /// The state recorded delay_ticks_ ticks before the newest (or the oldest one kept).
  const LegState& perceivedState() const noexcept;
  /// Moves the adaptive easing factor one period toward 1 / (1 + gain lag).
  void easeTowardLag() noexcept;

  SimulatedPatientGains gains_;
  double period_ = 0.001;          ///< [s]
  double sqrt_period_ = 0.0;       ///< sqrt(dt) for the random walk's increments [sqrt(s)]
  double easing_smoothing_ = 1.0;  ///< dt / (adaptive_time + dt) of the low-pass [-]
  int delay_ticks_ = 0;
  std::vector<LegState> history_;  ///< ring buffer of delay_ticks_ + 1 states
  int newest_ = -1;                ///< index of the newest state in history_
  int recorded_ = 0;               ///< states recorded so far, capped at history_.size()
  const guide::ArcLengthPath* path_ = nullptr;
  int joint_offset_ = 0;     ///< 0 for the left swing leg, 6 for the right
  double step_ratio_ = 1.0;  ///< R [-]
  double clock_ = 0.0;       ///< tau_p [s]
  double easing_ = 1.0;      ///< adaptive easing factor e [-]
  double walk_ = 0.0;        ///< random-walk offset w [-]
  double pace_ratio_ = 0.0;  ///< [-]
  double lag_ = 0.0;         ///< [rad]
  guide::PathPoint point_;
  Vector12 torque_ = Vector12::Zero();
  double largest_torque_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace exorehab::sim
