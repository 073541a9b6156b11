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
  joint_torque: 0.5           # the drives' delivered-torque readings [N m] (a generator of their
                              # own: the other sensors' noise is the same with or without them)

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

faults:                       # faults of the plant (docs/faults.md); all off here. Sensor faults
                              # change the readings handed to the controller, after the noise;
                              # times are of the simulated clock [s]; a window of duration 0 is off.
                              # `exorehab walk --fault KEY=VALUE` sets any of these, e.g.
                              # --fault sensors.latency_ticks=2
  sensors:
    force_dropout:            # one sole's force/torque sensor reads zero force and torque
      side: none              # none, left or right
      start_time: 0           # [s]
      duration: 0             # [s]
    imu_bias:                 # attitude bias step: the IMU's orientation turned by angle about
      axis: x                 # its axis x, y or z (the pelvis frame),
      angle: 0                # [rad] (0: off),
      start_time: 0           # from this time on [s]
    imu_drift:                # slow attitude drift: turned by rate x (t - start_time)
      axis: x                 # about x, y or z
      rate: 0                 # [rad/s] (0: off)
      start_time: 0           # [s]
    encoder:                  # one encoder faulty during the window:
      joint: none             # none or a joint name (left_knee, right_hip_flexion, ...)
      mode: stuck             # stuck: position and velocity held at their last values;
                              # noisy: extra Gaussian noise on the position
      noise: 0                # noisy: its standard deviation [rad]
      start_time: 0           # [s]
      duration: 0             # [s]
    nan_burst:                # every reading of the group NaN during the window
      group: all              # all, joints, imu or force
      start_time: 0           # [s]
      duration: 0             # [s]
    latency_ticks: 0          # readings delayed by whole control periods [ticks], 0 to 3
    drop_probability: 0       # per tick, chance that the packet is lost and the previous
                              # readings repeated [-] (seeded from noise.seed)
  actuators:
    torque_limit:             # one joint's exoskeleton torque limit reduced for the whole walk
      joint: none             # none or a joint name
      fraction: 1             # of its actuator's limit [-], in [0, 1]
    torque_loss:              # one joint's exoskeleton torque zero during the window
      joint: none
      start_time: 0           # [s]
      duration: 0             # [s]
  ground:                     # the plant's floor only (the controller keeps its flat ground)
    slope_pitch_deg: 0        # floor tilted about the world origin's y axis, > 0 uphill [deg]
    slope_roll_deg: 0         # and about x, > 0 rising to the left [deg]; each within +-10
    bump:                     # a box lying on the floor, e.g. under one foot's landing
      height: 0               # [m] (0: none), at most 0.1
      x: 0                    # its centre, world frame [m]
      y: 0                    # [m] (the left sole walks at y > 0)
      length: 0.3             # along x [m]
      width: 0.2              # along y [m]

pushes: []                    # impulses on the pelvis, e.g.
                              # - {start_time: 5.0, duration: 0.1, force: [0, 80, 0]}  # [s, s, N]
