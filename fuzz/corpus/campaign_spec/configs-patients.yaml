# The standard robustness campaign: randomised patients driving 10-step walks with an effort
# that changes every step, both strategies on the same cases. Run it with
#   build/exorehab campaign configs/campaigns/patients.yaml -o runs/patients
# Every key of a spec, with its meaning and unit, is listed in README ("exorehab campaign").
name: patients
cases: 500
seed: 1
steps: 10
strategies: [op, tr]
patient:
  mass: {uniform: [60, 90]}           # [kg]
  height: {uniform: [1.60, 1.90]}     # [m]
  effort: {uniform: [0.5, 1.5]}       # own pace ratio, drawn anew for each step [-]
  behaviour: {choice: [insistent, adaptive]}
mismatch:
  probability: 0.3333                 # a third of the cases
  mass: {uniform: [-0.08, 0.08]}      # plant mass within +-8 % of the belief [-]
noise:
  scale: 1                            # the simulator YAML's default sensor noise
help:
  probability: 0                      # no practitioner
