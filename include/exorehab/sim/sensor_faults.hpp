// Sensor faults of the simulated plant (docs/faults.md): what a failing sensor does to the
// readings the simulator hands to the controller. Applied after the sensor noise, on the readings
// only: the plant itself is untouched. All off by default; a walk without faults is bit-identical
// to one built without this file.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "exorehab/control/sensor_readings.hpp"

namespace exorehab::sim {

/// A time window [start_time, start_time + duration) of the simulated clock; duration 0: never.
struct FaultWindow {
  double start_time = 0.0;  ///< [s]
  double duration = 0.0;    ///< [s]

  bool contains(double time) const noexcept {
    return duration > 0.0 && time >= start_time && time < start_time + duration;
  }
  bool operator==(const FaultWindow&) const = default;
};

/// An axis of the IMU's frame (the pelvis frame).
enum class FaultAxis { x, y, z };
/// Lower-case name ("x", "y", "z").
const char* toString(FaultAxis axis) noexcept;

/// Which readings a NaN burst replaces.
enum class SensorGroup { all, joints, imu, force };
/// Lower-case name ("all", "joints", "imu", "force").
const char* toString(SensorGroup group) noexcept;

/// What a faulty encoder does.
enum class EncoderFaultMode {
  stuck,  ///< position and velocity readings held at their last values before the window
  noisy,  ///< extra zero-mean Gaussian noise of std `noise` on the position reading
};
/// Lower-case name ("stuck", "noisy").
const char* toString(EncoderFaultMode mode) noexcept;

/// One sole's force/torque sensor reads zero force and torque during the window.
struct ForceDropout {
  int side = -1;  ///< 0 left, 1 right, -1 none
  FaultWindow window;
  bool operator==(const ForceDropout&) const = default;
};

/// An attitude bias step of the IMU: from start_time on, the orientation reading is turned by
/// `angle` about the IMU's `axis` (q_read = q x R(axis, angle)).
struct ImuBias {
  double angle = 0.0;  ///< [rad]; 0: off
  FaultAxis axis = FaultAxis::x;
  double start_time = 0.0;  ///< [s]
  bool operator==(const ImuBias&) const = default;
};

/// A slow attitude drift of the IMU: from start_time on, the orientation reading is turned by
/// rate x (t - start_time) about the IMU's `axis`.
struct ImuDrift {
  double rate = 0.0;  ///< [rad/s]; 0: off
  FaultAxis axis = FaultAxis::x;
  double start_time = 0.0;  ///< [s]
  bool operator==(const ImuDrift&) const = default;
};

/// One encoder stuck or noisy during the window.
struct EncoderFault {
  int joint = -1;  ///< index in the model's joint order (control::jointName), -1 none
  EncoderFaultMode mode = EncoderFaultMode::stuck;
  double noise = 0.0;  ///< noisy: standard deviation of the extra noise [rad]
  FaultWindow window;
  bool operator==(const EncoderFault&) const = default;
};

/// Every reading of `group` NaN during the window (the time stamp stays valid).
struct NanBurst {
  SensorGroup group = SensorGroup::all;
  FaultWindow window;
  bool operator==(const NanBurst&) const = default;
};

/// Most whole control periods the readings can be delayed by (the ring buffer's size - 1).
inline constexpr int kMaxLatencyTicks = 3;

/// Every sensor fault of one walk.
struct SensorFaults {
  ForceDropout force_dropout;
  ImuBias imu_bias;
  ImuDrift imu_drift;
  EncoderFault encoder;
  NanBurst nan_burst;
  /// The readings handed out at tick k are those taken at tick k - latency_ticks (the first
  /// ones until there are enough), time stamp included [control periods], 0 to kMaxLatencyTicks.
  int latency_ticks = 0;
  /// Per tick, the probability that the packet is lost and the previous readings handed out
  /// again (time stamp included) [-]; drawn from a stream seeded by the sensor-noise seed.
  double drop_probability = 0.0;

  /// Whether any fault is configured (false: the readings pass untouched).
  bool any() const noexcept;
  bool operator==(const SensorFaults&) const = default;
};

/// Applies SensorFaults to each tick's readings, in this order: the encoder, the IMU bias and
/// drift, the force dropout, the NaN burst, then the latency and the dropped packets. Holds a
/// fixed ring of kMaxLatencyTicks + 1 readings and its own random stream (seeded from the
/// sensor-noise seed, apart from the noise's stream so that the noise is the same with and
/// without faults). apply() allocates nothing and throws nothing.
class SensorFaultInjector {
 public:
  SensorFaultInjector(const SensorFaults& faults, std::uint64_t noise_seed);

  /// Forgets the history (the next apply() starts the ring and the stuck values afresh).
  void reset() noexcept;

  /// Turns the noisy readings `readings` taken at readings.time into what the controller gets.
  /// Cost: a few dozen flops, one copy of SensorReadings per tick.
  void apply(control::SensorReadings& readings) noexcept;

 private:
  void applyEncoder(control::SensorReadings& r) noexcept;
  void applyImu(control::SensorReadings& r) const noexcept;
  void applyNanBurst(control::SensorReadings& r) const noexcept;
  void applyDelayAndDrop(control::SensorReadings& r) noexcept;

  SensorFaults faults_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::array<control::SensorReadings, kMaxLatencyTicks + 1> ring_{};
  long ticks_ = 0;                                    ///< readings seen since reset()
  control::SensorReadings previous_;                  ///< last readings handed out
  double held_position_ = 0.0, held_velocity_ = 0.0;  ///< the stuck encoder's values
};

}  // namespace exorehab::sim
