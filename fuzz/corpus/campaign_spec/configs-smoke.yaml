# Smoke campaign for the tests: 20 short walks of randomised patients, both strategies.
# Every key of a spec, with its meaning and unit, is listed in README ("exorehab campaign").
name: smoke
cases: 20
seed: 7
steps: 3
strategies: [op, tr]
patient:
  mass: {uniform: [60, 90]}           # [kg]
  height: {uniform: [1.60, 1.90]}     # [m]
  effort: {uniform: [0.6, 1.3]}       # own pace ratio of each step [-]
  behaviour: {choice: [insistent, adaptive]}
mismatch:
  probability: 0.3
  mass: {uniform: [-0.08, 0.08]}      # plant mass / belief - 1 [-]
push:
  probability: 0.2
  force: {uniform: [40, 120]}         # [N]
  direction: {uniform: [0, 360]}      # [deg], 0 forward, 90 to the left
  step: 1
  phase: {uniform: [0.3, 0.7]}        # of the nominal single support [-]
  duration: 0.1                       # [s]
