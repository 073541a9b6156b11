// The simulated plant: the full-body MuJoCo patient-exoskeleton with real contacts and sensors
// (docs/design.md, "The plant"). The controller sees only SensorReadings; truth() is for logs and
// tests.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/sim/gaussian_noise.hpp"
#include "exorehab/sim/simulator_faults.hpp"

namespace exorehab::sim {

/// Standard deviations of the seeded Gaussian noise added to the sensors (MuJoCo's own sensor
/// noise is not used, so that runs are reproducible from `seed`). The defaults are of the order
/// of an exoskeleton's sensors (configs/simulator.yaml repeats them); all zero gives the
/// noiseless readings.
struct SensorNoise {
  double joint_position = 1e-4;           ///< [rad] (a 16-bit absolute encoder's step)
  double joint_velocity = 0.01;           ///< [rad/s]
  double imu_orientation = 1e-3;          ///< small-angle rotation noise [rad]
  double imu_angular_velocity = 5e-3;     ///< [rad/s]
  double imu_linear_acceleration = 0.05;  ///< [m/s^2]
  double force = 2.0;                     ///< [N]
  double torque = 0.2;                    ///< [N m]
  /// Drives' delivered-torque readings [N m] (about 0.5 % of a 100 N m drive's rating). Drawn
  /// from a generator of their own (seeded from `seed`), so the other sensors' noise is the
  /// same with or without them.
  double joint_torque = 0.5;
  std::uint64_t seed = 1;

  /// No noise on any sensor (the noiseless readings), drawn from `seed`.
  static SensorNoise none(std::uint64_t seed) noexcept {
    SensorNoise noise;
    noise.joint_position = noise.joint_velocity = noise.imu_orientation = 0.0;
    noise.imu_angular_velocity = noise.imu_linear_acceleration = 0.0;
    noise.force = noise.torque = noise.joint_torque = 0.0;
    noise.seed = seed;
    return noise;
  }
};

/// How the practitioner's hand on the pelvis handle acts.
enum class PractitionerMode {
  tipping,       ///< only while the robot starts to tip, toward upright over its own support
  nominal_path,  ///< always, toward the target the caller sets (the walk: the nominal pelvis)
};

/// The practitioner's light help at the pelvis handle: a horizontal spring-damper, saturated at
/// `force_cap`. Off unless enabled.
/// - `tipping` (the default): the practitioner walks behind the robot and acts only while it
///   starts to tip, judged on the truth: the pelvis z axis tilts more than `tilt_threshold_deg`
///   from the vertical, or the DCM, CoM + CoM' / omega with omega = sqrt(g / CoM height), lies
///   more than `dcm_margin` outside the rectangle covering the soles in contact (both soles when
///   none touches). The spring then pulls the pelvis toward the point above that rectangle's
///   centre and the damper pulls the pelvis velocity toward zero.
/// - `nominal_path`: always acting, spring toward the target of Simulator::setPractitionerTarget
///   and damper toward its velocity.
struct PractitionerHelp {
  bool enabled = false;
  PractitionerMode mode = PractitionerMode::tipping;
  double stiffness = 400.0;         ///< [N/m]
  double damping = 80.0;            ///< [N s/m]
  double force_cap = 20.0;          ///< saturation of the horizontal force [N]
  double tilt_threshold_deg = 5.0;  ///< tipping: acts above this pelvis tilt [deg]
  /// tipping: or with the DCM this far outside the support [m]. A walk's DCM leaves its support
  /// sole toward the next foot late in every single support (about 7 cm at most in a nominal
  /// walk): with 0.10 the practitioner leaves nominal OP walks alone (TR: a few ticks).
  double dcm_margin = 0.10;
};

/// Lower-case name of a practitioner mode ("tipping", "nominal_path").
const char* toString(PractitionerMode mode) noexcept;

/// An axis-aligned rectangle of the ground plane, world frame [m].
struct GroundRectangle {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
};

/// What the tipping practitioner looks at, from the truth at one instant.
struct TippingState {
  double pelvis_cos_tilt = 1.0;  ///< cosine of the pelvis z axis' angle to the vertical [-]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();              ///< whole-body CoM [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();     ///< [m/s]
  double gravity = 9.81;                                      ///< |g| [m/s^2]
  GroundRectangle support;                                    ///< covering the soles in contact
  Eigen::Vector3d pelvis_position = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d pelvis_velocity = Eigen::Vector3d::Zero();  ///< [m/s]
};

/// The tipping practitioner's force (PractitionerHelp, `tipping`): zero unless the pelvis tilt
/// exceeds help.tilt_threshold_deg or the DCM lies more than help.dcm_margin outside
/// state.support; then K (c - p) - D p', horizontal (c: the support's centre, p: the pelvis),
/// saturated at help.force_cap [N]. Returns whether the practitioner acts. A CoM at or below the
/// ground counts as tipping. Cost: a few dozen flops, one cosine.
bool tippingHelpForce(const PractitionerHelp& help, const TippingState& state,
                      Eigen::Vector3d& force) noexcept;

/// How the simulated patient's effort answers the exoskeleton.
enum class PatientBehaviour {
  insistent,  ///< keeps driving toward their own point of the path, whatever the guide does
  adaptive,   ///< eases their own pace while the guide resists (the leg lags their point)
};

/// Lower-case name of a patient behaviour ("insistent", "adaptive").
const char* toString(PatientBehaviour behaviour) noexcept;

/// How the patient's own pace ratio changes within one single support, around the step's ratio.
enum class EffortVariation {
  constant,     ///< the step's ratio R throughout
  ramp,         ///< from R - effort_ramp / 2 at take-off to R + effort_ramp / 2 at the path's end
  random_walk,  ///< R plus a seeded random walk of intensity effort_walk_std
};

/// Lower-case name of an effort variation ("constant", "ramp", "random_walk").
const char* toString(EffortVariation variation) noexcept;

/// The simulated patient's leg (walks whose pace is `patient:...`; sim::SimulatedPatient gives
/// the law): a saturated PD on the swing leg's joints toward the patient's own point of the
/// nominal swing path, which the patient moves along at their own pace; eq. (2) then reads that
/// intent from the leg. The torques act on the plant only; the controller never reads them. The
/// random walk of the effort is seeded from the sensor-noise seed (SensorNoise::seed), so that a
/// walk is deterministic for `--seed`.
struct SimulatedPatientGains {
  double stiffness = 400.0;  ///< per swing-leg joint [N m/rad]
  double damping = 20.0;     ///< [N m s/rad]
  /// Saturation of each swing-leg joint's torque, in the order hip_flexion, hip_abduction,
  /// hip_rotation, knee, ankle_flexion, ankle_inversion [N m].
  std::array<double, 6> torque_limit{40.0, 40.0, 40.0, 40.0, 40.0, 40.0};
  PatientBehaviour behaviour = PatientBehaviour::insistent;
  /// The patient acts on the leg state this long ago, rounded to control periods [s].
  double reaction_delay = 0.0;
  EffortVariation effort_variation = EffortVariation::constant;
  double effort_ramp = 0.0;      ///< ramp: change of the ratio over the step [-]
  double effort_walk_std = 0.0;  ///< random_walk: intensity of the ratio's walk [1/sqrt(s)]
  /// Across the path, added before the saturation: on hip abduction, foot outward [N m].
  double sideways_torque = 0.0;
  double lift_torque = 0.0;  ///< across the path: hip and knee flexion, foot up [N m]
  /// adaptive: pace eased toward 1 / (1 + gain x lag), lag the leg's tangential lag [1/rad].
  double adaptive_gain = 4.0;
  double adaptive_time = 0.1;  ///< adaptive: time constant of the easing's low-pass [s]
};

/// A push: a constant horizontal force on the pelvis over a short time (an impulse).
struct Push {
  double start_time = 0.0;                          ///< [s]
  double duration = 0.1;                            ///< [s]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< world frame [N]
};

/// When the robot counts as fallen.
struct FallCriteria {
  double pelvis_height_ratio = 0.7;  ///< fall below this fraction of the initial pelvis height
  double pelvis_tilt_deg = 30.0;     ///< fall above this tilt of the pelvis z axis [deg]
};

/// Configuration of one simulator.
struct SimulatorConfig {
  double control_period = 0.001;  ///< one step() [s]; physics runs at the model's timestep
  SensorNoise noise;
  PractitionerHelp practitioner;
  SimulatedPatientGains patient;
  std::vector<Push> pushes;
  FallCriteria fall;
  SimulatorFaults faults;  ///< all off by default (sensor_faults.hpp, actuator_faults.hpp, ...)
};

/// Why the robot counts as fallen (none while it stands or walks).
enum class FallReason { none, pelvis_low, pelvis_tilted, body_on_ground };

/// Lower-case name of a fall reason.
const char* toString(FallReason reason) noexcept;

/// Ground truth, for logs and tests only: never fed to the controller.
struct TruthState {
  double time = 0.0;                                             ///< [s]
  Eigen::VectorXd q;                                             ///< 19 [m, -, rad]
  Eigen::VectorXd v;                                             ///< 18 [m/s, rad/s]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();                 ///< whole-body CoM [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();        ///< [m/s]
  std::array<Eigen::Vector3d, 2> sole_position{};                ///< sole frames [m]
  std::array<bool, 2> sole_contact{};                            ///< sole touching the floor
  Eigen::Vector3d practitioner_force = Eigen::Vector3d::Zero();  ///< applied this tick [N]
  bool practitioner_acting = false;  ///< the practitioner's hand pushed in this tick's last substep
};

/// How hard the plant's contact solver worked since the last reset: the most contacts and
/// constraint rows of one physics step, and whether MuJoCo ran out of room for them (model
/// simulation.nconmax / njmax), which drops contacts or constraints and so invalidates the
/// physics from that step on.
struct PlantLoad {
  int max_contacts = 0;         ///< [-]
  int max_constraint_rows = 0;  ///< [-]
  bool overflowed = false;      ///< MuJoCo's contact or constraint buffer was full
};

/// What to tell the user of a walk whose plant overflowed (load.overflowed): which buffers, and
/// the model keys that size them.
std::string plantOverflowMessage(const PlantLoad& load);

/// MuJoCo plant stepped with mj_step1 / mj_step2 so that efforts set between the two act on
/// the same step. Construction compiles the model (allocates, may throw); step() and the
/// accessors allocate nothing.
class Simulator {
 public:
  /// Compiles the plant from withGroundFaults(generateMjcf(plant), config.faults.ground) (the real
  /// patient, which may differ from the controller's belief; its sole dimensions also give the
  /// tipping practitioner's support rectangle). Throws std::invalid_argument / std::runtime_error
  /// at configuration time.
  Simulator(const model::ModelParameters& plant, const SimulatorConfig& config);

  /// The same on `compiled`, the model already compiled from that MJCF (so that the walks of
  /// one patient compile it once).
  Simulator(const model::ModelParameters& plant, model::MjModelPtr compiled,
            const SimulatorConfig& config);

  /// Puts the robot at configuration q (19) with velocity v (18) and time 0; the nominal
  /// pelvis height for fall detection is taken from q.
  void reset(const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  /// q with its pelvis height changed so that the lower sole touches the ground (the same joint
  /// angles on a plant of other segment lengths); on a sloped floor (faults.ground) the whole
  /// robot is first turned with the floor about the point between its soles, so that both
  /// soles lie flat on it. Configuration time.
  Eigen::VectorXd placedOnGround(const Eigen::VectorXd& q);

  /// Exoskeleton torques for the next step [N m] (clamped by the actuators' limits).
  void setExoskeletonTorques(const Eigen::Matrix<double, 12, 1>& torque) noexcept;
  /// Patient muscle torques tau_u for the next step [N m], added on the joints.
  void setPatientTorques(const Eigen::Matrix<double, 12, 1>& torque) noexcept;
  /// Where the practitioner guides the pelvis in `nominal_path` mode (world, horizontal used)
  /// [m, m/s]; unused in `tipping` mode.
  void setPractitionerTarget(const Eigen::Vector3d& position,
                             const Eigen::Vector3d& velocity) noexcept;
  /// Extra horizontal force on the pelvis for the next step (a push the caller times, e.g. at a
  /// phase of a step) [N], world frame; added to the configured time pushes.
  void setPushForce(const Eigen::Vector3d& force) noexcept { push_force_ = force; }

  /// Advances the plant by one control period (physics substeps with mj_step1/mj_step2).
  void step() noexcept;

  /// Sensor readings at the current time, with the configured noise, then the sensor faults.
  const control::SensorReadings& sensors() const noexcept { return readings_; }
  /// Ground truth at the current time (refreshed by step()).
  const TruthState& truth() const noexcept { return truth_; }
  /// Fall check at the current time.
  FallReason fallReason() const noexcept { return fall_; }
  double time() const noexcept;

  /// The contact solver's load since reset() (PlantLoad).
  const PlantLoad& plantLoad() const noexcept { return load_; }

  const mjModel& mujocoModel() const noexcept { return *model_; }
  const mjData& mujocoData() const noexcept { return *data_; }

 private:
  void readSensors() noexcept;
  void updateTruth() noexcept;
  /// Folds the current step's contacts and constraint rows into load_.
  void updateLoad() noexcept;
  /// Whole-body CoM velocity from the current velocity stage [m/s].
  Eigen::Vector3d comVelocity() const noexcept;
  /// Which soles touch the floor now.
  std::array<bool, 2> soleContacts() const noexcept;
  /// The practitioner's force on the pelvis now (PractitionerHelp) [N]; sets `acting`.
  Eigen::Vector3d practitionerForce(bool& acting) const noexcept;
  /// The rectangle covering the soles in contact (both when none is) [m].
  GroundRectangle supportRectangle(const std::array<bool, 2>& contact) const noexcept;
  FallReason checkFall() const noexcept;
  /// Whether geom `geom` is ground (the floor or the bump of GroundFaults).
  bool isGround(int geom) const noexcept { return geom == floor_geom_ || geom == bump_geom_; }
  /// `force` [N, world] on the pelvis at the site pelvis_handle, as the pelvis body's wrench.
  void applyAtPelvisHandle(const Eigen::Vector3d& force) noexcept;
  /// The exoskeleton torque actuator i applies now, after the actuator faults [N m].
  double appliedTorque(int i) const noexcept;
  /// The sensors' noise but the drives' torques: sigma times a draw of their shared stream;
  /// 0 (and no draw) when sigma is 0.
  double gaussian(double sigma) noexcept { return noise_.scaled(sigma); }

  SimulatorConfig config_;
  model::MjModelPtr model_;
  model::MjDataPtr data_;
  int substeps_ = 1;
  int pelvis_body_ = -1;
  int pelvis_handle_site_ = -1;  ///< where pushes and the practitioner act
  int floor_geom_ = -1;
  int bump_geom_ = -1;  ///< -1: no bump
  std::array<int, 2> sole_geom_{-1, -1};
  std::array<int, 2> sole_site_{-1, -1};
  double sole_back_ = 0.0;        ///< sole extent behind its site, sole frame x [m]
  double sole_front_ = 0.0;       ///< ahead of its site [m]
  double sole_half_width_ = 0.0;  ///< on either side [m]
  std::array<int, 12> joint_pos_sensor_{};
  std::array<int, 12> joint_vel_sensor_{};
  int imu_quat_sensor_ = -1, imu_gyro_sensor_ = -1, imu_accel_sensor_ = -1;
  std::array<int, 2> force_sensor_{-1, -1};
  std::array<int, 2> torque_sensor_{-1, -1};
  double nominal_pelvis_height_ = 1.0;
  Eigen::Matrix<double, 12, 1> exo_torque_ = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Matrix<double, 12, 1> patient_torque_ = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Vector3d practitioner_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d practitioner_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_force_ = Eigen::Vector3d::Zero();
  GaussianNoise noise_;         ///< every sensor's noise but the drives' torques
  GaussianNoise torque_noise_;  ///< the drives' torque readings' own noise
  SensorFaultInjector sensor_faults_;
  control::SensorReadings readings_;
  TruthState truth_;
  FallReason fall_ = FallReason::none;
  PlantLoad load_;
};

}  // namespace exorehab::sim
