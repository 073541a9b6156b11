# The fault campaign (issue 11, docs/faults.md): randomised patients walking 10 steps, each fault
# family in a share of the cases at the default ranges: sensors (a sole's force/torque dropout,
# an IMU bias step or drift, a stuck or noisy encoder, a NaN burst, 1-3 ticks of latency, lost
# packets), actuators (one joint's torque limit halved, or its torque lost for 5-50 ms), ground
# (friction 0.3-1.0 in every case; a slope within +-3 deg or a 1-2 cm bump under one landing),
# model (patient mass within +-20 %, thigh and shank lengths within +-5 %) and pushes at the
# pelvis. summary.json counts each family apart (classes.faults). Run it with
#   build/exorehab campaign configs/campaigns/faults.yaml -o runs/faults
# Every key of a spec, with its meaning and unit, is listed in README ("exorehab campaign").
name: faults
cases: 600
seed: 11
steps: 10
strategies: [op, tr]
patient:
  mass: {uniform: [60, 90]}           # [kg]
  height: {uniform: [1.60, 1.90]}     # [m]
  effort: {uniform: [0.8, 1.2]}       # own pace ratio, drawn anew for each step [-]
mismatch:
  probability: 0.2
  mass: {uniform: [-0.2, 0.2]}        # plant mass / belief - 1 [-]
push:
  probability: 0.2
  force: {uniform: [40, 120]}         # [N]
  direction: {uniform: [-180, 180]}   # [deg]
  step: {uniform: [1, 8]}
  phase: {uniform: [0.1, 0.9]}
ground:
  friction: {uniform: [0.3, 1.0]}     # [-]
faults:
  sensor:
    probability: 0.3                  # every kind equally likely (faults.sensor.kind's default)
    start_time: {uniform: [1, 10]}    # [s], within the 10 steps (about 1.2 s each)
  actuator:
    probability: 0.2
    start_time: {uniform: [1, 10]}    # [s]
  ground:
    probability: 0.2
    bump_step: {uniform: [1, 8]}
  model:
    probability: 0.2
