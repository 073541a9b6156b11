# Nominal gait of exorehab (docs/design.md, "Gait"): a straight walk that starts and ends standing
# at rest with the feet side by side. Read by `exorehab gait --config FILE`; every key is
# optional (the defaults below are the built-in ones) and can be overridden on the command line.
# Frames: world x forward, y left, z up; a sole frame has its origin on the ground under the
# ankle axis and the world's orientation.

footsteps:
  steps: 10               # number of steps (single-support phases) [-]
  step_length: 0.20       # forward distance between successive footprints [m]
  lateral_spacing: 0.0    # distance between the left and right sole frames [m]; 0 = the model's
                          # (its standing posture: twice the hip half-width)
  first_swing: right      # leg that swings first: left | right

timing:
  single_support: 0.9     # duration of one single-support phase [s]
  double_support: 0.3     # duration of one double-support phase between two steps [s]
  initial_transfer: 1.0   # standing at rest -> first take-off, feet together [s]
  final_transfer: 1.2     # last touch-down -> standing at rest, feet together [s]
  sample_rate: 1000       # joint trajectory samples per second [Hz]

com:
  lowering: 0.02          # CoM height c_z below the model's standing CoM height [m]: bends the
                          # knees enough for the rear leg to reach at the end of double support
  gravity: 9.81           # [m/s^2]; omega = sqrt(gravity / c_z)
  standing_x: 0.0         # CoM = CoP at rest, forward of the ankle axes [m]
  heel_x: -0.04           # CoP at take-off, support-sole frame, forward of the ankle [m]
  toe_x: 0.06             # CoP at touch-down, support-sole frame [m]. Kept near the ankle: a
                          # CoM far ahead of the support ankle, flat sole and level pelvis,
                          # overflexes the ankle.
  last_step_toe_x: 0.06   # CoP at the last touch-down [m]: rolling on like the other steps leaves
                          # the DCM inside the sole for the final transfer (braking on the heel
                          # would leave it on the heel's edge, with no margin)
  inward_y: 0.0           # CoP offset toward the other foot in single support [m]

swing:
  clearance: 0.05         # highest lift of the swing sole above the ground [m]
  lift_peak: 0.5          # fraction of the swing at which the lift peaks [-], in [0.5, 0.85]:
                          # mid-swing; a later peak keeps the sole within a few mm of the
                          # ground early in the swing, where it scuffs in simulation

sole:                     # support polygon U in the sole frame; must match the model's sole [m]
  x_min: -0.057           # heel, behind the ankle axis [m]
  x_max: 0.293            # toe, ahead of the ankle axis [m]
  y_min: -0.061           # half the sole width (0.122 m) [m]
  y_max: 0.061            # [m]

ik:                       # whole-body inverse kinematics, damped Gauss-Newton per sample
  tolerance: 1.0e-9       # largest task error accepted [m, rad]
  max_iterations: 50      # iterations per sample [-]
  damping: 1.0e-6         # Levenberg-Marquardt damping [-]
  stride: 5               # solve every 5th sample (and each phase boundary); the samples
                          # between are the cubic Hermite of the solved q and v [samples]
