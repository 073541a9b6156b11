#include "exorehab/sim/sensor_faults.hpp"

#include <Eigen/Geometry>
#include <limits>

namespace exorehab::sim {
namespace {

/// Added to the sensor-noise seed for the faults' own stream: any fixed odd constant keeps the
/// two streams apart (this one is the golden ratio's 64-bit fraction, a common choice).
constexpr std::uint64_t kFaultStreamSalt = 0x9E3779B97F4A7C15ULL;

Eigen::Vector3d unitAxis(FaultAxis axis) noexcept {
  switch (axis) {
    case FaultAxis::y:
      return Eigen::Vector3d::UnitY();
    case FaultAxis::z:
      return Eigen::Vector3d::UnitZ();
    case FaultAxis::x:
      break;
  }
  return Eigen::Vector3d::UnitX();
}

}  // namespace

const char* toString(FaultAxis axis) noexcept {
  switch (axis) {
    case FaultAxis::x:
      return "x";
    case FaultAxis::y:
      return "y";
    case FaultAxis::z:
      return "z";
  }
  return "x";
}

const char* toString(SensorGroup group) noexcept {
  switch (group) {
    case SensorGroup::all:
      return "all";
    case SensorGroup::joints:
      return "joints";
    case SensorGroup::imu:
      return "imu";
    case SensorGroup::force:
      return "force";
  }
  return "all";
}

const char* toString(EncoderFaultMode mode) noexcept {
  switch (mode) {
    case EncoderFaultMode::stuck:
      return "stuck";
    case EncoderFaultMode::noisy:
      return "noisy";
  }
  return "stuck";
}

bool SensorFaults::any() const noexcept {
  return (force_dropout.side >= 0 && force_dropout.window.duration > 0.0) ||
         imu_bias.angle != 0.0 || imu_drift.rate != 0.0 ||
         (encoder.joint >= 0 && encoder.window.duration > 0.0) || nan_burst.window.duration > 0.0 ||
         latency_ticks > 0 || drop_probability > 0.0;
}

SensorFaultInjector::SensorFaultInjector(const SensorFaults& faults, std::uint64_t noise_seed)
    : faults_(faults), rng_(noise_seed + kFaultStreamSalt) {}

void SensorFaultInjector::reset() noexcept {
  ticks_ = 0;
}

void SensorFaultInjector::apply(control::SensorReadings& readings) noexcept {
  if (!faults_.any()) return;
  applyEncoder(readings);
  applyImu(readings);
  const ForceDropout& dropout = faults_.force_dropout;
  if (dropout.side >= 0 && dropout.window.contains(readings.time)) {
    control::SoleWrench& sole = readings.sole[static_cast<std::size_t>(dropout.side)];
    sole.force.setZero();
    sole.torque.setZero();
  }
  applyNanBurst(readings);
  applyDelayAndDrop(readings);
  ++ticks_;
}

void SensorFaultInjector::applyEncoder(control::SensorReadings& r) noexcept {
  const EncoderFault& fault = faults_.encoder;
  if (fault.joint < 0) return;
  const int j = fault.joint;
  if (!fault.window.contains(r.time)) {
    held_position_ = r.joint_position[j];
    held_velocity_ = r.joint_velocity[j];
    return;
  }
  if (fault.mode == EncoderFaultMode::stuck) {
    // Stuck from the first tick of the walk: the reading it started with.
    if (ticks_ == 0) {
      held_position_ = r.joint_position[j];
      held_velocity_ = r.joint_velocity[j];
    }
    r.joint_position[j] = held_position_;
    r.joint_velocity[j] = held_velocity_;
  } else if (fault.noise > 0.0) {
    r.joint_position[j] += fault.noise * normal_(rng_);
  }
}

void SensorFaultInjector::applyImu(control::SensorReadings& r) const noexcept {
  double bias = 0.0;
  if (faults_.imu_bias.angle != 0.0 && r.time >= faults_.imu_bias.start_time) {
    bias = faults_.imu_bias.angle;
  }
  double drift = 0.0;
  if (faults_.imu_drift.rate != 0.0 && r.time >= faults_.imu_drift.start_time) {
    drift = faults_.imu_drift.rate * (r.time - faults_.imu_drift.start_time);
  }
  if (bias != 0.0) {
    r.imu_orientation = r.imu_orientation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                bias, unitAxis(faults_.imu_bias.axis)));
  }
  if (drift != 0.0) {
    r.imu_orientation = r.imu_orientation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                drift, unitAxis(faults_.imu_drift.axis)));
  }
}

void SensorFaultInjector::applyNanBurst(control::SensorReadings& r) const noexcept {
  if (!faults_.nan_burst.window.contains(r.time)) return;
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  const SensorGroup group = faults_.nan_burst.group;
  if (group == SensorGroup::all || group == SensorGroup::joints) {
    r.joint_position.setConstant(kNan);
    r.joint_velocity.setConstant(kNan);
    r.joint_torque.setConstant(kNan);  // the drives report over the same bus
    r.joint_torque_limit.setConstant(kNan);
  }
  if (group == SensorGroup::all || group == SensorGroup::imu) {
    r.imu_orientation.coeffs().setConstant(kNan);
    r.imu_angular_velocity.setConstant(kNan);
    r.imu_linear_acceleration.setConstant(kNan);
  }
  if (group == SensorGroup::all || group == SensorGroup::force) {
    for (control::SoleWrench& sole : r.sole) {
      sole.force.setConstant(kNan);
      sole.torque.setConstant(kNan);
    }
  }
}

void SensorFaultInjector::applyDelayAndDrop(control::SensorReadings& r) noexcept {
  if (faults_.latency_ticks > 0) {
    constexpr long kRing = kMaxLatencyTicks + 1;
    if (ticks_ == 0) ring_.fill(r);  // before any history: the first readings
    ring_[static_cast<std::size_t>(ticks_ % kRing)] = r;
    const long delayed = ticks_ >= faults_.latency_ticks ? ticks_ - faults_.latency_ticks : 0;
    r = ring_[static_cast<std::size_t>(delayed % kRing)];
  }
  if (faults_.drop_probability > 0.0) {
    // One draw every tick (also the first), so that the drops depend on the tick only.
    const bool dropped = uniform_(rng_) < faults_.drop_probability;
    if (dropped && ticks_ > 0) r = previous_;
  }
  previous_ = r;
}

}  // namespace exorehab::sim
