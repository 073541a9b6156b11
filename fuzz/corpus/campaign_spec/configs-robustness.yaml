# The robustness set (formerly scripts/robustness.sh), drawn instead of enumerated: the
# patients 65 / 75 / 85 kg and 1.65 / 1.75 / 1.85 m, an 85 kg plant under a 75 kg belief in some
# cases (+13 %), the practitioner's 20 N help in some, and a simulated patient whose effort is
# one of 40 / 60 / 80 / 100 / 130 / 160 % for the whole walk, with a new noise seed per case.
#   build/exorehab campaign configs/campaigns/robustness.yaml -o runs/robustness
name: robustness
cases: 84
seed: 3
steps: 10
strategies: [op, tr]
patient:
  mass: {choice: [65, 75, 85]}        # [kg]
  height: {choice: [1.65, 1.75, 1.85]}  # [m]
  effort: {choice: [0.4, 0.6, 0.8, 1.0, 1.3, 1.6]}  # own pace ratio [-]
  effort_draw: per_case               # one effort for the whole walk
mismatch:
  probability: 0.15
  mass: 0.1333                        # 85 kg plant under a 75 kg belief [-]
help:
  probability: 0.1
  force_cap: 20                       # [N]
