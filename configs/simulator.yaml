# Simulated plant of exorehab (issue 4), read by `exorehab walk --sim-config FILE`.
# One key per field of sim::SimulatorConfig (include/exorehab/sim/simulator.hpp); every key is
# optional and the values below are the built-in defaults (a test checks they agree). Unknown
# keys and out-of-range values are refused, naming the key.

control_period: 0.001         # one controller tick [s]; the physics steps at the model's timestep

noise:                        # seeded Gaussian noise on the sensors (standard deviations; 0 = off)
  seed: 1                     # `exorehab walk --seed` overrides it
  joint_position: 0.0001      # encoders [rad] (the step of a 16-bit absolute encoder)
  joint_velocity: 0.01        # joint rates [rad/s]
  imu_orientation: 0.001      # pelvis IMU attitude, small-angle rotation [rad]
  imu_angular_velocity: 0.005 # gyroscope [rad/s]
  imu_linear_acceleration: 0.05  # accelerometer [m/s^2]
  force: 2.0                  # sole force/torque sensors, force [N]
  torque: 0.2                 # and torque [N m]

practitioner:                 # light help at the pelvis handles: spring-damper toward the nominal
  enabled: false              # pelvis path, saturated; `exorehab walk --help-force N` enables it
  stiffness: 400              # [N/m]
  damping: 80                 # [N s/m]
  force_cap: 20               # saturation of the horizontal force [N]

patient:                      # the simulated patient of `exorehab walk --pace patient:R1,R2,...`:
  stiffness: 400              # a PD on each swing-leg joint toward the patient's own point of
  damping: 20                 # the swing path [N m/rad], [N m s/rad],
  torque_limit:               # saturated per joint [N m]
    hip_flexion: 40
    hip_abduction: 40
    hip_rotation: 40
    knee: 40
    ankle_flexion: 40
    ankle_inversion: 40

fall:                         # the robot has fallen when
  pelvis_height_ratio: 0.7    # the pelvis is below this fraction of its initial height [-]
  pelvis_tilt_deg: 30         # or the pelvis tilts more than this [deg]
                              # (or any body other than a sole touches the ground)

pushes: []                    # impulses on the pelvis, e.g.
                              # - {start_time: 5.0, duration: 0.1, force: [0, 80, 0]}  # [s, s, N]
