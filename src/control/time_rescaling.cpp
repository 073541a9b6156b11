#include "exorehab/control/time_rescaling.hpp"

#include <algorithm>
#include <cmath>

namespace exorehab::control {
namespace {

/// Bound on the low-passed tau'' [1/s]: tau = s^-1(sigma*) jumps where the nominal swing is at
/// rest (s' = 0); pace changes stay far below it (a step of 1.5 in tau' filters to 71 /s).
constexpr double kMaxClockAcceleration = 1e3;

}  // namespace

TimeRescalingReference::TimeRescalingReference(const WalkControllerConfig& config,
                                               const WalkReference& nominal)
    : nominal_(nominal), period_(config.period), filter_time_(config.tr_filter_time) {}

void TimeRescalingReference::startPhase(const ReferenceInput& /*input*/,
                                        ReferenceState& /*state*/) noexcept {
  clock_ = 0.0;
  clock_rate_ = 1.0;  // the nominal clock's rate, as in the double support before
  clock_acceleration_ = 0.0;
}

void TimeRescalingReference::update(const ReferenceInput& input, ReferenceState& state) noexcept {
  const ReferenceStep& step = nominal_.steps[input.phase.step];
  const double length = step.swing_path.length();
  const double dt = period_;
  const double omega = nominal_.omega;
  const double v_t = input.target_velocity;
  const double patient_time = input.patient_time;
  state.path_rate = v_t;
  // Nominal CoM replayed at the patient's pace: tau = s^-1(sigma*), u* from eq. (3). With a
  // pre-recorded pace tau is the patient's own clock (sigma* = s(tau) exactly, no division
  // by s' where the nominal swing is at rest).
  const double tau_next = std::isfinite(patient_time) ? patient_time
                          : state.path >= length
                              ? clock_ + dt
                              : step.swing_path.timeAt(std::min(state.path + v_t * dt, length));
  const double rate = (tau_next - clock_) / dt;
  const double blend = dt / (filter_time_ + dt);
  clock_acceleration_ += blend * ((rate - clock_rate_) / dt - clock_acceleration_);
  const double tau_acceleration = clock_acceleration_;
  clock_rate_ = rate;
  const WalkReference::SamplePoint at = nominal_.samplePoint(step.take_off + clock_);
  const Eigen::Vector2d c = nominal_.interpolate(nominal_.com, at);
  const Eigen::Vector2d cd = nominal_.interpolate(nominal_.com_velocity, at);
  const Eigen::Vector2d u = nominal_.interpolate(nominal_.cop, at);
  const Eigen::Vector2d cdd = omega * omega * (c - u);
  // c*(t) = C(tau(t)): c*' = C' tau', c*'' = C'' tau'^2 + C' tau''.
  LipReference& lip = state.lip;
  lip.com = c - step.support_sole.head<2>() + input.support_origin.head<2>();
  lip.com_velocity = cd * clock_rate_;
  const Eigen::Vector2d acceleration =
      cdd * clock_rate_ * clock_rate_ +
      cd * std::clamp(tau_acceleration, -kMaxClockAcceleration, kMaxClockAcceleration);
  lip.cop = lip.com - acceleration / (omega * omega);
  lip.dcm = lip.com + lip.com_velocity / omega;
  state.plan.planned_time = state.plan.target_time;
  state.plan.status = planning::PlanStatus::granted;
  state.plan.band_min = 0.0;
  state.plan.band_max = 0.0;
  state.plan.solve_us = 0.0;
  clock_ = tau_next;
  if (std::isfinite(patient_time)) {
    state.path = step.swing_path.arcLength(std::min(clock_, step.swing_path.duration()));
  } else {
    state.path = std::min(state.path + state.path_rate * dt, length);
  }
  state.step_time = clock_;
}

}  // namespace exorehab::control
