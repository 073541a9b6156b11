// Every fault the simulated plant can inject (docs/faults.md): sensors, actuators, ground.
#pragma once

#include "exorehab/sim/actuator_faults.hpp"
#include "exorehab/sim/ground_faults.hpp"
#include "exorehab/sim/sensor_faults.hpp"

namespace exorehab::sim {

/// The `faults:` section of the simulator configuration; all off by default.
struct SimulatorFaults {
  SensorFaults sensors;
  ActuatorFaults actuators;
  GroundFaults ground;
  bool operator==(const SimulatorFaults&) const = default;
};

}  // namespace exorehab::sim
