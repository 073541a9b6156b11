"""A walk with `exorehab walk`'s options: its summary as a dict, its log as numpy arrays.

OP with a patient who asks for 60 % of the nominal pace during the first 900 ms of each single
support (README's E2), two steps, a pelvis push in the second step.
"""
import numpy as np

import exorehab

run = exorehab.walk("op", "square:0.6,900", steps=2, seed=1, step_push=["1,0.5,0.1,40,0"])
summary = run.summary
print(f"outcome: {summary['outcome']}, {summary['steps_completed']} of "
      f"{summary['steps_planned']} steps, single supports {summary['single_support_durations_s']} s")

log = run.log  # column -> array, one element per 1 ms tick
single = log["phase"] == "single_support"
overridden = np.mean(log["planner_status"][single] == "overridden")
print(f"{len(log['time'])} ticks; the planner overrode the patient in {100 * overridden:.0f} % "
      f"of the single-support ticks")
print(f"largest |measured CoP - u_d|: "
      f"{np.max(np.hypot(log['cop_x'] - log['u_d_x'], log['cop_y'] - log['u_d_y'])):.4f} m")
records = run.log_records()  # the same as one structured array
print("record fields:", ", ".join(records.dtype.names[:8]), "...")
