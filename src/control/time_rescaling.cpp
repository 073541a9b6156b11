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

double TimeRescalingReference::nextClock(const ReferenceStep& step, const ReferenceInput& input,
                                         double path) const noexcept {
  // tau = s^-1(sigma*) one tick on; with a pre-recorded pace tau is the patient's own clock
  // (sigma* = s(tau) exactly, no division by s' where the nominal swing is at rest).
  const double length = step.swing_path.length();
  if (std::isfinite(input.patient_time)) return input.patient_time;
  if (path >= length) return clock_ + period_;
  return step.swing_path.timeAt(std::min(path + input.target_velocity * period_, length));
}

void TimeRescalingReference::advanceClockRates(double next_clock) noexcept {
  const double dt = period_;
  const double rate = (next_clock - clock_) / dt;
  const double blend = dt / (filter_time_ + dt);
  clock_acceleration_ += blend * ((rate - clock_rate_) / dt - clock_acceleration_);
  clock_rate_ = rate;
}

void TimeRescalingReference::replayNominal(const ReferenceStep& step,
                                           const Eigen::Vector3d& support_origin,
                                           LipReference& lip) const noexcept {
  const double omega = nominal_.omega;
  const WalkReference::SamplePoint at = nominal_.samplePoint(step.take_off + clock_);
  const Eigen::Vector2d c = nominal_.interpolate(nominal_.com, at);
  const Eigen::Vector2d cd = nominal_.interpolate(nominal_.com_velocity, at);
  const Eigen::Vector2d u = nominal_.interpolate(nominal_.cop, at);
  const Eigen::Vector2d cdd = omega * omega * (c - u);
  // c*(t) = C(tau(t)): c*' = C' tau', c*'' = C'' tau'^2 + C' tau''.
  lip.com = c - step.support_sole.head<2>() + support_origin.head<2>();
  lip.com_velocity = cd * clock_rate_;
  const Eigen::Vector2d acceleration =
      cdd * clock_rate_ * clock_rate_ +
      cd * std::clamp(clock_acceleration_, -kMaxClockAcceleration, kMaxClockAcceleration);
  lip.cop = lip.com - acceleration / (omega * omega);
  lip.dcm = lip.com + lip.com_velocity / omega;
}

void TimeRescalingReference::update(const ReferenceInput& input, ReferenceState& state) noexcept {
  const ReferenceStep& step = nominal_.steps[input.phase.step];
  // v_t granted as it is; the nominal CoM replayed at the clock it has reached, u* from eq. (3).
  state.path_rate = input.target_velocity;
  const double next_clock = nextClock(step, input, state.path);
  advanceClockRates(next_clock);
  replayNominal(step, input.support_origin, state.lip);
  clock_ = next_clock;
  state.plan.planned_time = state.plan.target_time;
  state.plan.status = planning::PlanStatus::granted;  // TR grants v_t by construction
  state.plan.planned = true;  // no band: the report's zeros from the phase's start stay
  state.plan.solve_us = 0.0;
  const guide::ArcLengthPath& path = step.swing_path;
  state.path = std::isfinite(input.patient_time)
                   ? path.arcLength(std::min(clock_, path.duration()))
                   : std::min(state.path + state.path_rate * period_, path.length());
  state.step_time = clock_;
}

}  // namespace exorehab::control
