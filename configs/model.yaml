# Patient-exoskeleton model (docs/design.md, "The plant"): Atalante-class exoskeleton + patient.
# Read by `exorehab model` (and by anything building the model); each key can be overridden on
# the command line with `--set section.key=value` (e.g. --set joints.knee.upper_deg=100).
# A file given with --config may list only the keys it changes.
# Conventions: x forward, y left, z up. Leg numbers describe the LEFT leg; the right leg is its
# mirror image (y -> -y). Joint angles: flexion, abduction, internal rotation, knee flexion,
# dorsiflexion and inversion are positive.

patient:
  mass: 75.0                  # body mass [kg], accepted 30-150
  height: 1.75                # standing height [m], accepted 1.40-2.10

# Winter, Biomechanics and Motor Control of Human Movement, table 4.1.
anthropometry:
  thigh:
    mass_fraction: 0.100      # segment mass / body mass [-]
    com_fraction: 0.433       # CoM from the hip / segment length [-]
    gyration_fraction: 0.323  # radius of gyration about the CoM / segment length [-]
  shank:
    mass_fraction: 0.0465     # [-]
    com_fraction: 0.433       # CoM from the knee / segment length [-]
    gyration_fraction: 0.302  # [-]
  foot:
    mass_fraction: 0.0145     # [-]
    com_fraction: 0.50        # CoM from the heel / foot length [-]
    gyration_fraction: 0.475  # [-]
  head_arms_trunk:
    mass_fraction: 0.678      # [-]
    com_fraction: 0.626       # CoM from the hip / hip-to-shoulder length [-]
    gyration_fraction: 0.496  # [-]
  thigh_length_fraction: 0.245     # thigh length / height [-]
  shank_length_fraction: 0.246     # shank length / height [-]
  foot_length_fraction: 0.152      # foot length (heel to toe) / height [-]
  hip_to_shoulder_fraction: 0.288  # hip-to-shoulder length / height [-]
  axial_inertia_ratio: 0.25        # inertia about a segment's long axis / transverse inertia [-]

# Exoskeleton. Segment inertias: mass [kg], CoM (com_x forward, com_y lateral, com_z up) [m] in
# the frame of the joint that carries the segment, principal moments about the CoM [kg m^2].
# Default masses total 74.8 kg (pelvis 24.0 + 2 x 25.4), CoM about 0.72 m high standing.
exo:
  reference_patient_height: 1.75  # patient height at which thigh/shank lengths hold [m]
  thigh_length: 0.432         # hip centre to knee axis at the reference height [m]
  shank_length: 0.426         # knee axis to ankle axis at the reference height [m]
  hip_half_width: 0.10        # pelvis origin to each hip centre, lateral [m]
  ankle_height: 0.10          # ankle axis above the bottom of the sole [m]
  imu_x: -0.08                # IMU on the pelvis, forward of the pelvis origin [m]
  imu_z: 0.10                 # IMU on the pelvis, above the pelvis origin [m]
  pelvis:                     # pelvis, back structure, batteries, electronics
    mass: 24.0                # [kg]
    com_x: -0.03              # [m]
    com_y: 0.0                # [m]
    com_z: 0.105              # above the hip centres [m]
    ixx: 1.1                  # [kg m^2]
    iyy: 0.75                 # [kg m^2]
    izz: 0.85                 # [kg m^2]
  hip_flexion_link:           # hip flexion motor and yoke
    mass: 2.0                 # [kg]
    com_x: 0.0                # [m]
    com_y: 0.03               # lateral [m]
    com_z: 0.02               # [m]
    ixx: 0.006                # [kg m^2]
    iyy: 0.006                # [kg m^2]
    izz: 0.005                # [kg m^2]
  hip_abduction_link:         # hip abduction motor and yoke
    mass: 2.5                 # [kg]
    com_x: -0.03              # [m]
    com_y: 0.0                # [m]
    com_z: 0.0                # [m]
    ixx: 0.008                # [kg m^2]
    iyy: 0.008                # [kg m^2]
    izz: 0.006                # [kg m^2]
  thigh:                      # thigh tube, hip rotation and knee motors
    mass: 9.0                 # [kg]
    com_x: 0.0                # [m]
    com_y: 0.04               # lateral [m]
    com_z: -0.151             # below the hip, at the reference length (scaled with it) [m]
    ixx: 0.16                 # [kg m^2]
    iyy: 0.16                 # [kg m^2]
    izz: 0.03                 # [kg m^2]
  shank:                      # shank tube and the two ankle motors
    mass: 6.0                 # [kg]
    com_x: 0.0                # [m]
    com_y: 0.03               # lateral [m]
    com_z: -0.149             # below the knee, at the reference length (scaled with it) [m]
    ixx: 0.10                 # [kg m^2]
    iyy: 0.10                 # [kg m^2]
    izz: 0.02                 # [kg m^2]
  ankle_link:                 # ankle cross between the flexion and inversion axes
    mass: 1.2                 # [kg]
    com_x: 0.0                # [m]
    com_y: 0.0                # [m]
    com_z: 0.0                # [m]
    ixx: 0.002                # [kg m^2]
    iyy: 0.002                # [kg m^2]
    izz: 0.002                # [kg m^2]
  foot:                       # foot structure and binding (the sole plate is separate)
    mass: 2.9                 # [kg]
    com_x: 0.06               # forward of the ankle axis [m]
    com_y: 0.0                # [m]
    com_z: -0.05              # below the ankle axis [m]
    ixx: 0.004                # [kg m^2]
    iyy: 0.02                 # [kg m^2]
    izz: 0.02                 # [kg m^2]
  sole:                       # flat rigid sole plate, below the 6-axis force/torque sensor
    length: 0.35              # [m]
    width: 0.122              # [m]
    back: 0.057               # extent behind the ankle axis (ahead: length - back = 0.293) [m]
    thickness: 0.02           # [m]
    friction: 1.0             # sliding friction against the ground [-]
    mass: 1.8                 # [kg] (inertia of a solid box)

# Joints, the same for both legs: limits [deg], actuator torque limit [N m], reflected rotor
# inertia = rotor inertia x gear ratio^2 [kg m^2], dry friction [N m], viscous damping
# [N m s/rad].
joints:
  hip_flexion:
    lower_deg: -30.0          # extension [deg]
    upper_deg: 110.0          # flexion [deg]
    torque_limit: 200.0       # [N m]
    armature: 0.30            # [kg m^2]
    friction: 1.0             # [N m]
    damping: 0.5              # [N m s/rad]
  hip_abduction:
    lower_deg: -20.0          # adduction [deg]
    upper_deg: 30.0           # abduction [deg]
    torque_limit: 200.0       # [N m]
    armature: 0.30            # [kg m^2]
    friction: 1.0             # [N m]
    damping: 0.5              # [N m s/rad]
  hip_rotation:
    lower_deg: -30.0          # external rotation [deg]
    upper_deg: 30.0           # internal rotation [deg]
    torque_limit: 100.0       # [N m]
    armature: 0.15            # [kg m^2]
    friction: 0.8             # [N m]
    damping: 0.5              # [N m s/rad]
  knee:
    lower_deg: -2.0           # hyperextension [deg]
    upper_deg: 110.0          # flexion [deg]
    torque_limit: 200.0       # [N m]
    armature: 0.30            # [kg m^2]
    friction: 1.0             # [N m]
    damping: 0.5              # [N m s/rad]
  ankle_flexion:
    lower_deg: -30.0          # plantarflexion [deg]
    upper_deg: 35.0           # dorsiflexion [deg]: 35 lets the flat swing sole lift early
    torque_limit: 150.0       # [N m]
    armature: 0.20            # [kg m^2]
    friction: 0.8             # [N m]
    damping: 0.5              # [N m s/rad]
  ankle_inversion:
    lower_deg: -20.0          # eversion [deg]
    upper_deg: 20.0           # inversion [deg]
    torque_limit: 100.0       # [N m]
    armature: 0.15            # [kg m^2]
    friction: 0.8             # [N m]
    damping: 0.5              # [N m s/rad]

simulation:
  timestep: 0.001             # MuJoCo integration step [s]
  gravity: 9.81               # along -z [m/s^2]
  ground_friction: 1.0        # sliding friction of the floor [-] (MuJoCo uses the max of the pair)
  njmax: 200                  # MuJoCo <size njmax>: constraint rows [-] (a walk uses at most
                              # ~50; an overflow stops the walk with a message naming this key)
  nconmax: 50                 # MuJoCo <size nconmax>: contacts [-] (a walk uses at most ~10)
  nstack: 200000              # MuJoCo <size nstack>: solver scratch [doubles] (a fall uses ~1.5 k)

standing:
  knee_flexion_deg: 5.0       # knee flexion of the standing posture [deg]
  hip_ahead_of_ankle: 0.05    # hip centre forward of the ankle axis when standing [m]
