# Simulated plant of exorehab (docs/design.md, "The plant"), read by
# `exorehab walk --sim-config FILE`.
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
  joint_torque: 0.5           # drives' delivered-torque readings [N m]

practitioner:                 # light help at the pelvis handles: a horizontal spring-damper,
  enabled: false              # saturated; `exorehab walk --help-force N` enables it
  mode: tipping               # tipping: acts only while the robot starts to tip (below), pulling
                              # the pelvis toward the point above the centre of the soles in
                              # contact, its velocity toward zero; nominal_path: always, toward
                              # the nominal pelvis at the nominal clock (the first model)
  stiffness: 400              # [N/m]
  damping: 80                 # [N s/m]
  force_cap: 20               # saturation of the horizontal force [N]
  tilt_threshold_deg: 5       # tipping: acts while the pelvis tilts more than this [deg]
                              # (nominal OP and TR walks never reach it)
  dcm_margin: 0.10            # tipping: or while the DCM lies more than this outside the
                              # rectangle covering the soles in contact [m]; a walk's DCM leaves
                              # the support sole toward the next foot late in every single
                              # support (about 7 cm at most in a nominal walk): with 0.10 the
                              # practitioner leaves nominal OP walks alone (TR: a few ticks)

patient:                      # the simulated patient of `exorehab walk --pace patient:R1,R2,...`:
  stiffness: 400              # a PD on each swing-leg joint toward the patient's own point of
  damping: 20                 # the swing path [N m/rad], [N m s/rad],
  torque_limit:               # saturated per joint [N m] (one number: every joint); 40 on each,
    hip_flexion: 40           # the first model's single cap
    hip_abduction: 40
    hip_rotation: 40
    knee: 40
    ankle_flexion: 40
    ankle_inversion: 40
  behaviour: insistent        # insistent: drives toward their own point whatever the guide does;
                              # adaptive: their pace eases while the leg lags their point
  adaptive_gain: 4            # adaptive: pace x 1 / (1 + gain x lag), lag the leg's distance
                              # behind their point along the path [1/rad]: 0.25 rad behind halves it
  adaptive_time: 0.1          # adaptive: time constant of that easing [s], of a human's reaction
  reaction_delay: 0           # the patient acts on the leg as it was this long ago [s], rounded
                              # to control periods (a human's reaction: 0.1-0.3 s)
  effort_variation: constant  # the pace ratio R of the step within it: constant; ramp (R - ramp/2
                              # at take-off to R + ramp/2 at the path's end); random_walk (R plus a
                              # random walk seeded from noise.seed); both kept above 0.05
  effort_ramp: 0              # ramp: change of the ratio over the step [-] (< 0: slowing down)
  effort_walk_std: 0          # random_walk: intensity [1/sqrt(s)] (standard deviation after t:
                              # effort_walk_std x sqrt(t))
  sideways_torque: 0          # added on hip abduction, foot outward (< 0: inward) [N m]
  lift_torque: 0              # added on hip and knee flexion, foot up (< 0: down) [N m]
                              # (both across the path, within torque_limit)

fall:                         # the robot has fallen when
  pelvis_height_ratio: 0.7    # the pelvis is below this fraction of its initial height [-]
  pelvis_tilt_deg: 30         # or the pelvis tilts more than this [deg]
                              # (or any body other than a sole touches the ground)

pushes: []                    # impulses on the pelvis, e.g.
                              # - {start_time: 5.0, duration: 0.1, force: [0, 80, 0]}  # [s, s, N]
