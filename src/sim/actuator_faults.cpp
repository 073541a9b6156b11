#include "exorehab/sim/actuator_faults.hpp"

#include <algorithm>

namespace exorehab::sim {

bool ActuatorFaults::any() const noexcept {
  return (torque_limit.joint >= 0 && torque_limit.fraction < 1.0) ||
         (torque_loss.joint >= 0 && torque_loss.window.duration > 0.0);
}

double reportedTorqueLimit(const ActuatorFaults& faults, int joint, double limit) noexcept {
  return joint == faults.torque_limit.joint ? faults.torque_limit.fraction * limit : limit;
}

double faultyTorque(const ActuatorFaults& faults, int joint, double time, double torque,
                    double limit) noexcept {
  if (joint == faults.torque_loss.joint && faults.torque_loss.window.contains(time)) return 0.0;
  if (joint == faults.torque_limit.joint) {
    const double reduced = reportedTorqueLimit(faults, joint, limit);
    return std::clamp(torque, -reduced, reduced);
  }
  return torque;
}

}  // namespace exorehab::sim
