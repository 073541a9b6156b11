"""The model generator and the nominal gait, as arrays.

Generates the patient-exoskeleton model of a 65 kg, 1.65 m patient and the nominal gait of a
3-step walk on it; prints the model's masses and the gait's timing and joint ranges.
"""
import exorehab

model = exorehab.generate_model(mass=65.0, height=1.65)
summary = model.summary()
print(f"model: {summary['total_mass_kg']:.1f} kg in all "
      f"({summary['exoskeleton_mass_kg']:.1f} kg exoskeleton), "
      f"pelvis at {summary['pelvis_height_m']:.3f} m, MJCF {len(model.mjcf)} characters")

gait = exorehab.nominal_gait(steps=3, mass=65.0, height=1.65)
samples = gait.samples
print(f"gait: {len(samples['time'])} samples over {gait.duration:.2f} s, "
      f"CoM height {gait.com_height:.3f} m (omega {gait.omega:.3f} rad/s)")
for step in gait.steps:
    print(f"  step {step['index']}: {step['support']} support "
          f"{step['take_off_s']:.2f} .. {step['touch_down_s']:.2f} s, "
          f"L_max {step['path_length_rad']:.3f} rad")
joints = samples["joints"]
for name, low, high in zip(gait.joint_names, joints.min(axis=0), joints.max(axis=0)):
    print(f"  {name:22s} {low:+.3f} .. {high:+.3f} rad")
