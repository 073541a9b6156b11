// Actuator faults of the simulated plant (docs/faults.md): what a failing exoskeleton drive does
// to the torque it applies. The controller's command is untouched; the plant applies less.
#pragma once

#include "exorehab/sim/sensor_faults.hpp"

namespace exorehab::sim {

/// One joint's torque limit reduced to `fraction` of its actuator's limit, for the whole walk.
struct TorqueLimitFault {
  int joint = -1;         ///< model joint order, -1 none
  double fraction = 1.0;  ///< of the actuator's ctrlrange [-], in [0, 1]
  bool operator==(const TorqueLimitFault&) const = default;
};

/// One joint's torque lost (zero) during the window.
struct TorqueLossFault {
  int joint = -1;  ///< model joint order, -1 none
  FaultWindow window;
  bool operator==(const TorqueLossFault&) const = default;
};

struct ActuatorFaults {
  TorqueLimitFault torque_limit;
  TorqueLossFault torque_loss;
  bool any() const noexcept;
  bool operator==(const ActuatorFaults&) const = default;
};

/// The torque limit joint `joint`'s drive reports applying [N m], given its actuator's rated
/// limit `limit` [N m]: fraction x limit under a reduced limit (a drive knows what it derates
/// to), else `limit`, also while its torque is lost (a power loss the drive does not see).
double reportedTorqueLimit(const ActuatorFaults& faults, int joint, double limit) noexcept;

/// The torque joint `joint`'s drive applies at `time` [s] for the command `torque` [N m], given
/// its actuator's limit `limit` [N m] (> 0): zero while its torque is lost, clamped to
/// fraction x limit under a reduced limit, else `torque` unchanged (the actuator's own clamp
/// still follows in MuJoCo). Cost: a few comparisons.
double faultyTorque(const ActuatorFaults& faults, int joint, double time, double torque,
                    double limit) noexcept;

}  // namespace exorehab::sim
