"""A walk stepped from Python: reset() / step(), the action set each 1 ms tick.

First the patient's pace ratio: the patient hurries (1.3 x the nominal path speed) for the
first 300 ms of every single support. Then the patient's joint torques: with pace 'estimate' (eq. 2 reads v_t from the
swing leg), the patient pushes their swing hip forward with 15 N m.
"""
import numpy as np

import exorehab

sim = exorehab.Simulation("op", "nominal", steps=2, seed=1)
obs, info = sim.reset()
step, take_off = -1, 0.0
while True:
    if obs["step"] != step and obs["step"] >= 0:
        step, take_off = obs["step"], obs["time"]
    hurry = obs["phase"] == "single_support" and obs["time"] - take_off < 0.3
    obs, terminated, truncated, info = sim.step(pace_ratio=1.3 if hurry else 1.0)
    if terminated or truncated:
        break
print(f"pace ratio: {info['steps_completed']} steps in {obs['time']:.2f} s, "
      f"fell: {obs['fallen']}")

sim = exorehab.Simulation("op", "estimate", steps=2, seed=1)
hip = {"left": sim.joint_names.index("left_hip_flexion"),
       "right": sim.joint_names.index("right_hip_flexion")}
obs, info = sim.reset()
v_t = []
while True:
    torques = np.zeros(12)
    if obs["phase"] == "single_support":
        swing = "right" if obs["support"] == "left" else "left"
        torques[hip[swing]] = 15.0  # [N m], hip flexion: the leg forward
        v_t.append(obs["v_t"])
    obs, terminated, truncated, info = sim.step(patient_torques=torques)
    if terminated or truncated:
        break
print(f"patient torques: {info['steps_completed']} steps in {obs['time']:.2f} s, "
      f"mean v_t in single support {np.mean(v_t):.3f} rad/s")
print("summary:", sim.result().summary["outcome"])
