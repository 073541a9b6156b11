"""The planner: solve one request, sample the plan, read the feasible band.

The step of README's `exorehab plan` example: the patient asks for 0.3 s, the pendulum needs at
least 0.4975 s with its CoP inside the sole, so the planner overrides the wish.
"""
import numpy as np

import exorehab

plan = exorehab.plan(
    x0=[-0.1, 0.0, 0.37345, 0.0],        # CoM [m, m] and its velocity [m/s, m/s]
    xf=[0.1, 0.0, 0.37345, 0.0],         # the nominal end-of-step state
    polygon=[-0.057, 0.293, -0.061, 0.061],  # support sole [xmin, xmax, ymin, ymax] [m]
    target_time=0.3,                     # what the patient asks for [s]
    omega=3.4,                           # sqrt(g / c_z) [rad/s]
    remaining_path=0.6,                  # L_max - sigma [rad]: adds the velocity band
)
print(f"{plan.status}: T_opt = {plan.time:.4f} s ({plan.message})")
print("feasible durations [s]:", plan.intervals.tolist())
print("feasible path velocities [rad/s]:", plan.band.tolist())
samples = plan.sample(np.linspace(0.0, plan.time, 5))
for t, com, cop in zip(samples["t"], samples["com"], samples["cop"]):
    print(f"t = {t:.3f} s  CoM x = {com[0]:+.4f} m  CoP u*x = {cop[0]:+.4f} m")
