#include "exorehab/sim/simulated_patient.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exorehab::sim {
namespace {

/// XORed into the seed so that the random walk's generator does not replay the sensor noise's
/// stream when both are given the same seed (an arbitrary odd 64-bit constant: the golden
/// ratio's fraction).
constexpr std::uint64_t kRandomWalkSeedSalt = 0x9E3779B97F4A7C15ULL;

/// Longest reaction delay the buffer is sized for [control periods]: 10 s at 1 kHz, far beyond
/// a human's 0.1-0.3 s, only a guard against a buffer of absurd size.
constexpr double kMaximumDelayTicks = 1e4;

/// Per-leg joint indices of the across-path torques (model joint order).
constexpr int kHipFlexion = 0;
constexpr int kHipAbduction = 1;
constexpr int kKneeFlexion = 3;
constexpr int kLegJoints = 6;

void requireNonNegative(double value, const char* field) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("simulated patient: ") + field +
                                " must be finite and >= 0, got " + std::to_string(value));
  }
}

void requireFinite(double value, const char* field) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("simulated patient: ") + field + " must be finite");
  }
}

}  // namespace

SimulatedPatient::SimulatedPatient(const SimulatedPatientGains& gains, double control_period,
                                   std::uint64_t seed)
    : gains_(gains), period_(control_period), rng_(seed ^ kRandomWalkSeedSalt) {
  if (!(control_period > 0.0) || !std::isfinite(control_period)) {
    throw std::invalid_argument("simulated patient: control_period must be > 0 [s]");
  }
  requireNonNegative(gains.stiffness, "stiffness");
  requireNonNegative(gains.damping, "damping");
  for (const double cap : gains.torque_limit) requireNonNegative(cap, "torque_limit");
  requireNonNegative(gains.reaction_delay, "reaction_delay");
  requireFinite(gains.effort_ramp, "effort_ramp");
  requireNonNegative(gains.effort_walk_std, "effort_walk_std");
  requireFinite(gains.sideways_torque, "sideways_torque");
  requireFinite(gains.lift_torque, "lift_torque");
  requireNonNegative(gains.adaptive_gain, "adaptive_gain");
  requireNonNegative(gains.adaptive_time, "adaptive_time");
  const double delay_ticks = std::round(gains.reaction_delay / control_period);
  if (delay_ticks > kMaximumDelayTicks) {
    throw std::invalid_argument("simulated patient: reaction_delay " +
                                std::to_string(gains.reaction_delay) + " s is too long");
  }
  delay_ticks_ = static_cast<int>(delay_ticks);
  history_.resize(static_cast<std::size_t>(delay_ticks_) + 1);
  sqrt_period_ = std::sqrt(control_period);
  easing_smoothing_ = control_period / (gains.adaptive_time + control_period);
}

void SimulatedPatient::startStep(const guide::ArcLengthPath& swing_path, control::Side swing,
                                 double step_ratio) noexcept {
  path_ = &swing_path;
  joint_offset_ = kLegJoints * static_cast<int>(swing);
  step_ratio_ = step_ratio;
  clock_ = 0.0;
  easing_ = 1.0;
  walk_ = 0.0;
  lag_ = 0.0;
}

double SimulatedPatient::effortRatio() noexcept {
  switch (gains_.effort_variation) {
    case EffortVariation::constant:
      return step_ratio_;
    case EffortVariation::ramp: {
      const double duration = path_->duration();
      const double fraction = duration > 0.0 ? std::min(clock_ / duration, 1.0) : 1.0;
      return std::max(step_ratio_ + gains_.effort_ramp * (fraction - 0.5), kMinimumPaceRatio);
    }
    case EffortVariation::random_walk:
      walk_ += gains_.effort_walk_std * sqrt_period_ * normal_(rng_);
      return std::max(step_ratio_ + walk_, kMinimumPaceRatio);
  }
  return step_ratio_;
}

const SimulatedPatient::LegState& SimulatedPatient::perceivedState() const noexcept {
  const int size = static_cast<int>(history_.size());
  const int back = std::min(delay_ticks_, recorded_ - 1);
  return history_[static_cast<std::size_t>((newest_ - back + size) % size)];
}

void SimulatedPatient::easeTowardLag() noexcept {
  const double target = 1.0 / (1.0 + gains_.adaptive_gain * lag_);
  easing_ += easing_smoothing_ * (target - easing_);
}

void SimulatedPatient::tick(const Vector12& joint_position, const Vector12& joint_velocity,
                            bool driving) noexcept {
  const int size = static_cast<int>(history_.size());
  newest_ = (newest_ + 1) % size;
  history_[static_cast<std::size_t>(newest_)] = {joint_position, joint_velocity};
  recorded_ = std::min(recorded_ + 1, size);
  torque_.setZero();
  largest_torque_ = 0.0;
  if (!driving || path_ == nullptr) return;

  const double ratio = effortRatio();
  pace_ratio_ = gains_.behaviour == PatientBehaviour::adaptive ? ratio * easing_ : ratio;
  clock_ += pace_ratio_ * period_;
  const double duration = path_->duration();
  const double tau = std::min(clock_, duration);
  path_->evaluate(path_->arcLength(tau), point_);
  const double speed = clock_ < duration ? pace_ratio_ * path_->speed(tau) : 0.0;  // [rad/s]

  guide::Vector6d across = guide::Vector6d::Zero();  // [N m]
  across[kHipFlexion] = gains_.lift_torque;
  across[kKneeFlexion] = gains_.lift_torque;
  across[kHipAbduction] = gains_.sideways_torque;
  const LegState& felt = perceivedState();
  double along = 0.0;  // T . (P - q) [rad]
  for (int i = 0; i < kLegJoints; ++i) {
    const double q = felt.position[joint_offset_ + i];
    const double v = felt.velocity[joint_offset_ + i];
    const double t = gains_.stiffness * (point_.position[i] - q) +
                     gains_.damping * (point_.tangent[i] * speed - v) + across[i];
    const double cap = gains_.torque_limit[static_cast<std::size_t>(i)];
    torque_[joint_offset_ + i] = std::clamp(t, -cap, cap);
    along += point_.tangent[i] * (point_.position[i] - q);
  }
  largest_torque_ = torque_.cwiseAbs().maxCoeff();
  lag_ = std::max(along, 0.0);
  if (gains_.behaviour == PatientBehaviour::adaptive) easeTowardLag();
}

}  // namespace exorehab::sim
