# The weak corner of the fault campaign's model family (README, "Known limits"): the plant's
# exoskeleton thigh set 3.5-5 % short and its shank 3.5-5 % long, under a controller that keeps
# the configured lengths. The fault campaign draws each length uniformly in +-5 %, so it puts
# about 2 % of its model cases here; this spec puts all of them here, with the fault campaign's
# patients and friction and no other fault, to measure a change that aims at this corner.
#   build/exorehab campaign configs/campaigns/segment_corner.yaml -o runs/segment_corner
name: segment_corner
cases: 100
seed: 5
steps: 10
strategies: [op]
patient:
  mass: {uniform: [60, 90]}           # [kg]
  height: {uniform: [1.60, 1.90]}     # [m]
  effort: {uniform: [0.8, 1.2]}       # own pace ratio, drawn anew for each step [-]
ground:
  friction: {uniform: [0.3, 1.0]}     # [-]
faults:
  model:
    probability: 1
    thigh_length: {uniform: [-0.05, -0.035]}  # plant / belief - 1 [-]
    shank_length: {uniform: [0.035, 0.05]}    # plant / belief - 1 [-]
