# Walking controller of exorehab (docs/design.md), read by `exorehab walk --config FILE`.
# One key per field of control::WalkControllerConfig (include/exorehab/control/walk_controller.hpp);
# every key is optional and the values below are the built-in defaults (a test checks they agree).
# Out-of-range values and unknown keys are refused, naming the key.
# Joint vectors: one number for every joint, or a list in model joint order (hip_flexion,
# hip_abduction, hip_rotation, knee, ankle_flexion, ankle_inversion); 12-joint lists give the left
# leg, then the right leg.

strategy: op              # reference strategy: op (online planning) | tr (time rescaling);
                          # `exorehab walk --strategy` overrides it
planning_start: previous  # LIP state OP plans from each tick: previous (the previous plan
                          # evaluated one tick later; the step's first plan from the transfer's
                          # last sample) | estimated (the estimated CoM state)
double_support: nominal   # OP's double support: nominal (the nominal transfer, moved with the
                          # landing errors of both soles) | planned (Problem 1 once at the phase
                          # start, in a rectangle of the soles' hull along the DCM's way, else
                          # nominal); README compares them
target_time: nominal_profile  # OP's target duration T_t: path_speed ((L_max - sigma*) / v_t, the
                          # paper's) | nominal_profile (the rest of the nominal speed profile
                          # scaled by the patient's ratio v_t / s')
planned_transfer:         # the planned double support (double_support: planned)
  corridor_half_width: 0.6  # corridor between the sole centres, the last rectangle tried: its
                          # half-width over the sole's half-width inside the margin [-]; the
                          # narrower, the further it reaches past the centres when the feet are
                          # a step apart
  pace_min: 0.25          # saturation of the previous step's mean pace (nominal / actual single
                          # support), the divisor of the transfer's nominal duration [-]; 0.25 =
                          # 1 / max_step_extension, the slowest a single support can end
  pace_max: 4.0           # [-]; above pace_max (1.4): an override may grant a step faster than
                          # the fastest v_t
take_off:                 # when a double support before a step may end
  max_wait: 0.8           # longest wait past its planned duration for the DCM [s]; 0: none
                          # (README: 0.3, 0.5 and 0.8 s measured on the fault campaign)
  dcm_tolerance: 0.03     # the step starts once |xi - xi*| is this small [m]
  forward_allowance: 0.1   # ... not counting a DCM lead along the walk up to this, which the
                          # step carries (README "Push margin": backward 278 -> 295 N) [m]
period: 0.001             # control period [s]; the simulator's control period is used in walks

guide:                    # virtual guide of the swing leg, eq. (1)
  stiffness: 3000         # Kp_sw, per swing-leg joint (6) [N m/rad]
  damping: 100            # Kd_sw, per swing-leg joint (6), all > 0 [N m s/rad]

support_stiffness: 20000  # Kp_sp of the joint PD (5), per joint (12) [N m/rad]
support_damping: 400      # Kd_sp of the joint PD (5), per joint (12) [N m s/rad]

admittance_x:             # DCM admittance (4), forward axis
  kp: 4.0                 # proportional gain [1/s]
  ki: 10.0                # integral gain [1/s^2]
  kd: 0.0                 # derivative gain [s]; with `published`, kd < 1/omega is required
  integral_leak: 1.0      # leak rate of the integral of (xi* - xi) [1/s]
  integral_limit: 0.03    # saturation of that integral [m s]
  convention: hrp4        # sign of the derivative term: hrp4 (- kd, Caron et al. 2019) |
                          # published (+ kd, as eq. (4) is written)
admittance_y:             # DCM admittance (4), lateral axis
  kp: 4.0                 # [1/s]
  ki: 10.0                # [1/s^2]
  kd: 0.0                 # [s]
  integral_leak: 1.0      # [1/s]
  integral_limit: 0.03    # [m s]
  convention: hrp4        # hrp4 | published

tasks:                    # task-space feedback of the stack of tasks (SoT1, SoT2)
  foot_stiffness: 400     # support / both feet pose [1/s^2]
  foot_damping: 40        # [1/s]
  swing_stiffness: 400    # swing-leg articular task P(sigma*) [1/s^2]
  swing_damping: 40       # [1/s]
  com_stiffness: 100      # CoM acceleration task [1/s^2]
  com_damping: 20         # [1/s]
  pelvis_stiffness: 100   # pelvis roll and pitch [1/s^2]
  pelvis_damping: 20      # [1/s]
  posture_stiffness: 25   # posture (standing configuration / nominal gait) [1/s^2]
  posture_damping: 10     # [1/s]

torque_observer:          # the swing leg's external joint torques (docs/design.md, "Patient
                          # torque observer"): the patient's, from the momentum balance
  enabled: true           # observe in every single support (the walk log's observed_* columns)
  feedforward: false      # feed the estimate forward: the support carries the reaction of the
                          # swing it drives (README "Patient torque observer": measured off)
  gain: 25                # K [1/s]: follows a torque step as 1 - exp(-K t) (40 ms)
  velocity_fusion_time: 0.02  # T [s]: the pelvis velocity it reads is the leg odometry's below
                          # 1 / T, the accelerometer's integral above (0: odometry alone)

foot_force:               # foot force control (docs/design.md): moves the soles' holds so that
                          # the measured forces follow the commanded ones
  enabled: true           # on in double support (leaks back to zero in single support);
                          # false: only in stops (in_stops)
  in_stops: true          # on in a stop's double support even when not enabled: standing to
                          # rest over both feet, where the robot otherwise rocks foot to foot
                          # (not once the IMU's attitude is distrusted: the holds tilt in the
                          # estimate's frame)
  cop_from_weight_split: true  # each sole's CoP target: false, u_d clamped into the sole
                          # (its edge facing u_d); true, its centre moved by what the weight split
                          # leaves of u_d (docs/design.md, "Foot force control")
  force_difference_admittance: 0.0001  # K_f: rate of the soles' height difference per newton of
                          # error in the difference of their normal forces [m/(N s)]
  cop_admittance: 0.002   # K_c: tilt rate of a sole per newton-metre of error of its CoP [rad/(N m s)]
  leak_time: 0.1          # time constant that brings both offsets back to zero [s]
  max_height_difference: 0.02  # largest height difference commanded [m]
  max_tilt: 0.08          # largest tilt of a sole [rad]

step_adaptation:          # the swing sole lands where the DCM error carries the DCM (docs/design.md)
  enabled: false          # true: on in every single support (README "Push margin": measured on,
                          # it catches larger forward pushes but is not a campaign win)
  gain: 1.0               # k: landing offset per metre of DCM error beyond the deadband [-]
  deadband: 0.03          # |xi - xi*| up to this is left to the admittance [m] (2 cm: a walk of
                          # the robustness set fell; 4 cm: less push margin)
  max_forward: 0.10       # largest offset forward [m]
  max_backward: 0.10      # largest offset backward [m]
  max_outward: 0.0        # largest offset away from the support sole, sideways [m] (0.08: the
                          # left push margin fell from 388 to 234 N, so sagittal only)
  max_inward: 0.0         # largest offset toward the support sole (the legs' clearance) [m]
  max_rate: 0.5           # the offset moves at most this fast [m/s]

swing_height:             # the swing sole's height kept in the world near the path's end
  enabled: true           # (docs/design.md, "Swing height"): the set point moved down by the
                          # gap between the target model's sole and the estimated one
  from_path_share: 0.6    # the correction starts at this share of the path [-] ...
  ramp_share: 0.2         # ... and is whole this much later [-]
  gain: 1.0               # share of the gap corrected [-]
  max_correction: 0.02    # largest correction either way [m]
  filter_time: 0.02       # low-pass time constant of the gap [s]; 0: none
  max_support_tilt: 0.12  # the gap measured only while the support sole's estimated tilt is
                          # within this [rad] (a 200 N push rolls it 3 deg; an IMU that jumps
                          # tilts it by its error)
  max_rate: 0.1           # the correction moves at most this fast [m/s]

unexpected_ground:        # a swing sole landing on ground higher than planned (docs/safety.md)
  enabled: true           # false: the single support goes on to the path's end
  min_path_share: 0.6     # a touch-down counts as one on higher ground from this share of the
                          # swing path on [-]
  min_height: 0.005       # with the sole's lowest corner this far above the support sole [m]
  press_depth: 0.005      # the landed sole is then held this far below where it stands, so that
                          # it stays loaded despite the odometry's millimetres of error [m]
  rest_on_flat_sole: true # the stop that follows rests on the other sole: the CoM at its point
                          # nearest the usual rest, the CoP kept on it (the raised sole may stand
                          # on the bump's edge; README "A stop that rests on the flat sole")

patient_landing:          # a loaded landing the patient has made before the granted path's end
  enabled: true           # (docs/design.md, "Landing"): the single support ends there
  min_path_share: 0.9     # once the patient's progress is at the path's end and the granted one
                          # at least this share of it [-] ...
  min_load_share: 0.5     # ... the swing sole carrying this share of both soles' force [-]

pace_min: 0.25            # lower saturation of v_t, fraction of the step's nominal speed [-]
pace_max: 1.4             # upper saturation of v_t, fraction of the step's mean nominal speed [-]:
                          # a little under the nominal profile's peak, so the fastest swings are
                          # slowed (README: above it the fastest swings landed late and fell in
                          # the transfer after them; 3.0 before)
polygon_margin:           # shrink of the sole for OP's planner, its LIP CoP u* and the transfers:
                          # the room u_d keeps from the sole's edges for the admittance [m]
  forward: 0.03           # at the toe and the heel [m] (README: the ablation of this margin)
  lateral: 0.03           # at the inner and outer edges [m]
touch_down_force: 60      # vertical sole force that counts as touch-down [N]
touch_down_wait: 0.03     # single support ends this long after sigma* = L_max without a
                          # touch-down [s]
landing_wait: 0.1         # a double support that starts before the swing sole carries
                          # touch_down_force holds its transfer's clock until it does, at most
                          # this long [s]; 0: the clock runs from the phase start (README "This
                          # release": right push margin 259 N without it, 300 N with it)
com_height_from_support: true  # the CoM height target above the support sole's estimated
                          # height (the odometry's anchor), not above the ground at the start:
                          # the leg odometry's vertical drift (a segment set too long adds ~2.5 mm
                          # a step) then moves the whole target, not the swing sole's landing
com_height_level_time: 2.0  # ... that height low-passed with this time constant [s] (about two
                          # steps: a re-anchoring a few mm off does not step the target; 0: as it
                          # is, which loses on the standard campaign; README, segment lengths)
max_latency_compensation: 0.005  # readings 2 ticks or more older than the controller's own
                          # clock are late: their time is moved forward to it by at most this [s]
                          # (0: never late) ...
late_readings_damping: 0.5  # ... and the joint PD's damping scaled by this [-] (its derivative
                          # term on late readings makes the stiff PD chatter)
max_step_extension: 4.0   # single support ends at the latest after this x its nominal
                          # duration [-]
landed_leg_from_encoders: false  # true: at the double support after a step the landed leg's
                          # joint targets start at its encoders, not at the swing path's targets
                          # (README, "The patient's landing": better on the segment grid and to
                          # the left, two fault cases worse)
finish_plan_after_landing: false  # true: a double support after a landing before sigma* =
                          # L_max first plays the rest of OP's single-support plan, then the
                          # transfer (README, "Measured and not kept: the rest of the plan")
feedforward: true         # add the floating-base inverse dynamics of the targets to the PD
feedforward_min_load_share: 0.05  # in double support the feedforward's weight split gives each
                          # foot at least this share (at most 1 minus it) [-]: a foot on the
                          # ground is never left without load in the split
planner_horizon: 5.0      # T_max, longest step duration OP searches [s]
tr_filter_time: 0.02      # TR: low-pass time constant of the nominal clock's acceleration [s]
com_velocity_filter_time: 0.01  # estimator: first-order low-pass of the CoM velocity [s]; 0 = raw
                          # (README's sensor-noise table measures both)
imu_orientation_filter_time: 0.02  # estimator: complementary attitude filter (gyroscope + IMU
                          # attitude) time constant [s]; 0 = the IMU attitude as it is
                          # (README's sensor-noise table measures both)
imu_tilt_correction_time: 0.3  # estimator: the IMU attitude's tilt offset is learned from the
                          # support sole, flat on level ground while it carries load with its
                          # CoP inside it, with this time constant [s]; 0 = off (the IMU
                          # trusted: a drifting or biased IMU then tilts the whole estimate)
imu_tilt_correction_margin: 0.02  # the CoP that far inside the sole's edges [m]: a sole rolling
                          # over an edge with the robot is not levelled
imu_tilt_correction_max_rate: 0.2  # the offset turns at most this fast [rad/s]: well above the
                          # IMU drifts of the fault campaign (0.02); a large IMU step (which
                          # the disagreement hazard stops the walk for) is levelled over ~1 s

safety:                   # hazard detection and the safe stop (docs/safety.md)
  safe_stop: true         # a stopping hazard ends the walk by a safe stop (false: log only)
  solve_stuck_joints: true  # a joint whose encoder is found stuck is solved from its loaded sole
                          # lying flat (at its target on a leg in the air) instead of read
  sensor_hold_time: 0.02  # NaN or out-of-range readings are bridged by the last safe torques
                          # this long at most; longer: sensors_lost, a stop and a fall warning [s]
  imu_coast_time: 0.2     # the IMU implausible, the encoders good: the walk goes on with the
                          # IMU's last plausible readings this long at most [s] (0: no coasting)
  force_coast_time: 0.2   # the same for the soles' force/torque sensors [s]
  max_joint_speed: 30     # an encoder rate above this is out of range [rad/s]
  max_imu_rate: 20        # a gyroscope rate above this is out of range [rad/s]
  max_specific_force: 100 # an accelerometer reading above this (about 10 g) [m/s^2]
  max_sole_force: 5000    # a sole force above this (about 7 body weights) [N]
  encoder_stuck_time: 0.02     # an encoder repeating its reading this long while the joint
  encoder_moving_speed: 0.05   # moves faster than this (measured or target rate) is stuck [s],
                               # [rad/s]: 1 mrad over the 20 ms, ten steps of a 16-bit encoder
  encoder_recovery_time: 0.02  # a stuck encoder whose reading then changes at every tick this
                               # long is read again [s]; 0: distrusted for the rest of the walk
  imu_disagreement: 0.1745     # the loaded support sole, through the IMU attitude and the
  imu_disagreement_time: 0.05  # encoders, tilts more than this (10 deg) this long [rad], [s]
  planner_infeasible_time: 0.15  # OP's planner infeasible this long in single support [s]; 0 off
  dcm_margin: 0.05        # the DCM further than this outside the hull of the support and the
                          # next sole: a fall warning and a stop [m]
  touch_down_deadline: 0.3  # the swung sole must carry touch_down_force this long after its
                          # single support ended, and before the next take-off [s]
  tick_budget: 0.001      # a tick's wall time above this overruns [s] (only checked when the
  tick_overruns: 5        # caller reports tick times: a real-time loop; so many in a row [-])
  support_tracking_error: 0.08  # a joint of a leg carrying the robot further than this from its
  support_tracking_time: 0.05   # target this long: the drive cannot hold it [rad], [s]; 0 off
  max_ground_tilt: 0.026  # standing before the first step, a loaded sole seen through the IMU's
  ground_tilt_time: 0.2   # own attitude tilted more than this [rad] for this long [s]: the ground
                          # is too steep to walk on (1.5 deg: the walk's measured limit,
                          # docs/faults.md; 2 deg until this release)
  max_uphill_tilt: 0.0236 # ... or its toe more than this above its heel [rad] (1.35 deg: the
                          # sole has 5.7 cm of room behind its frame; README "An uphill limit")
  actuator_deficit: 10.0  # a drive's delivered torque further than this from every command of
  actuator_deficit_time: 0.05  # the last 6 ticks (clamped to its rating) this long: it cannot
                          # deliver (a cut limit, lost power) [N m], [s]; 0 off
  drive_capacity_margin: 1.0  # a drive reports a limit below its rating and below this times
                          # the most the current and remaining single supports need of it
                          # (quasi-static): the walk stops, before its first step when the
                          # limit is known at the start [-]; 0 off
  late_readings_time: 0.1 # readings 2 ticks or more behind the controller's clock this long
                          # stop the walk (a latency on the sensor bus) [s]; 0: walked on
  max_imu_offset: 0.05    # the tilt offset learned to level the support sole turns the IMU's
                          # attitude further than this: a biased or drifting IMU [rad]; 0 off
  max_imu_offset_change: 0.02  # ... or turns it further than this from where it stood at the
                          # first take-off: an IMU bias step during the walk [rad]; 0 off
  max_sole_rise: 0.04     # in a double support the soles' height difference departs from the
  sole_rise_time: 0.02    # one they are held at by more than this, this long: a held sole has
                          # left the ground (rocking, rolling over a sole): a fall warning and a
                          # stop [m], [s]; 0 off
  stop_transfer_time: 0.8 # the safe stop's transfer from the state at the stop to rest [s]
