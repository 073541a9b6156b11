// The walking controller of SYSTEM.md sections 4-6 at 1 kHz: estimation -> phase machine ->
// pace -> reference (TR or OP) -> DCM admittance -> stack of tasks -> joint PD and virtual guide.
#pragma once

#include <Eigen/Core>
#include <array>

#include "exorehab/control/dcm_admittance.hpp"
#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/control/stack_of_tasks.hpp"
#include "exorehab/control/state_estimator.hpp"
#include "exorehab/control/support_hull.hpp"
#include "exorehab/control/walk_reference.hpp"
#include "exorehab/guide/virtual_guide.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

using Vector12 = Eigen::Matrix<double, 12, 1>;

/// The reference strategy of SYSTEM.md section 6.
enum class Strategy {
  time_rescaling,   ///< TR: the nominal CoM replayed at the patient's pace
  online_planning,  ///< OP: Problem 1 re-solved every tick in single support
};

/// From which LIP state OP plans each tick.
enum class PlanningStart {
  estimated_state,  ///< the estimated CoM state (feedback through re-planning)
  previous_plan,    ///< the previous plan evaluated one tick later (feedback by the admittance)
};

/// OP's reference in double support.
enum class DoubleSupportReference {
  nominal,  ///< the nominal transfer, moved with the landing errors of both soles
  planned,  ///< Problem 1 solved once at the phase start (SYSTEM.md section 6), else nominal
};

/// Gains of the tasks of the stack (accelerations [1/s^2] and [1/s]).
struct TaskGains {
  double foot_stiffness = 400.0, foot_damping = 40.0;
  double swing_stiffness = 400.0, swing_damping = 40.0;
  double com_stiffness = 100.0, com_damping = 20.0;
  double pelvis_stiffness = 100.0, pelvis_damping = 20.0;
  double posture_stiffness = 25.0, posture_damping = 10.0;
};

/// Configuration of the controller (all of it can come from configs/controller.yaml).
struct WalkControllerConfig {
  Strategy strategy = Strategy::online_planning;
  PlanningStart planning_start = PlanningStart::previous_plan;
  DoubleSupportReference double_support = DoubleSupportReference::nominal;  ///< OP only
  double period = 0.001;                                                    ///< control period [s]
  guide::VirtualGuideGains guide;                            ///< eq. (1) on the swing leg
  Vector12 support_stiffness = Vector12::Constant(20000.0);  ///< Kp_sp of eq. (5) [N m/rad]
  Vector12 support_damping = Vector12::Constant(400.0);      ///< Kd_sp [N m s/rad]
  AdmittanceGains admittance_x, admittance_y;                ///< eq. (4) per axis
  TaskGains tasks;
  double pace_min = 0.25;           ///< saturation of v_t, fraction of the step's nominal speed [-]
  double pace_max = 3.0;            ///< [-]
  double polygon_margin = 0.01;     ///< shrink of the sole for the planner and u_d [m]
  double touch_down_force = 60.0;   ///< sole force that counts as touch-down [N]
  double touch_down_wait = 0.03;    ///< SS ends this long after sigma* = L_max without it [s]
  double max_step_extension = 4.0;  ///< SS ends at the latest after this x nominal duration [-]
  bool feedforward = true;          ///< add floating-base inverse dynamics of the targets to the PD
  double planner_horizon = 5.0;     ///< T_max [s]
  double tr_filter_time = 0.02;     ///< TR: low-pass time constant of tau'' [s]
  double com_velocity_filter_time = 0.01;  ///< estimator: low-pass of the CoM velocity [s], 0 off
  double imu_orientation_filter_time = 0.02;  ///< estimator: complementary attitude filter [s]
};

/// Status of one tick.
enum class TickStatus {
  ok,
  held_invalid_sensors,  ///< a reading was NaN/Inf: the last safe torques are held
  finished,              ///< the walk is over, the robot stands
};

/// Everything one tick decided, for the tick log.
struct TickLog {
  double time = 0.0;
  PhaseKind phase = PhaseKind::double_support;
  Side support = Side::left;
  int step = -1;
  double sigma = 0.0;                     ///< the patient's progress, int v_t [rad]
  double sigma_ref = 0.0;                 ///< sigma* [rad]
  double target_velocity = 0.0;           ///< v_t [rad/s]
  double granted_velocity = 0.0;          ///< sigma*' [rad/s]
  double target_time = 0.0;               ///< T_t [s]
  double planned_time = 0.0;              ///< T_opt [s]
  double band_min = 0.0, band_max = 0.0;  ///< feasible-velocity band [rad/s] (first range)
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), com_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero(), dcm_ref = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_ref = Eigen::Vector2d::Zero();
  Eigen::Vector3d com_target = Eigen::Vector3d::Zero();  ///< CoM of the integrated targets [m]
  double joint_error = 0.0;                              ///< largest |q* - q| over the joints [rad]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();         ///< measured [m]
  Eigen::Vector2d cop_cmd = Eigen::Vector2d::Zero();     ///< u_d [m]
  Eigen::Vector2d cop_ref = Eigen::Vector2d::Zero();     ///< u* [m]
  planning::SupportPolygon polygon;                      ///< world frame [m]
  planning::PlanStatus planner_status = planning::PlanStatus::invalid;
  double solve_us = 0.0;  ///< planner solve time [us] (filled by the caller's clock)
  TickStatus status = TickStatus::ok;
};

/// What stays constant during a walk: the configuration, the nominal reference and the robot's
/// description as the controller uses it (frame ids, sizes). Built once, at configuration time.
struct WalkControllerModel {
  WalkControllerConfig config;
  const WalkReference& reference;  ///< the nominal gait; outlives the controller
  EstimatorModel estimator;        ///< frame ids of the soles and pelvis, sensor height, filters
  int velocity_size = 0;           ///< nv of both robot models (18)
};

/// What each tick writes: the controller's state and its working memory, sized once by the
/// constructor (no tick resizes anything).
struct WalkControllerData {
  /// Sizes every buffer for `velocity_size` (nv); the planner on `planner_model`. Configuration
  /// time.
  WalkControllerData(int velocity_size, const planning::PlannerModel& planner_model);

  EstimatorData estimator;  ///< estimation's memory and the estimated state
  StackOfTasks stack;
  planning::OnlinePlanner planner;
  planning::PlannerData ds_plan;
  AdmittanceState admittance_x, admittance_y;

  Eigen::VectorXd q_target, v_target, acceleration;
  Eigen::MatrixXd jacobian, com_jacobian;
  Eigen::VectorXd generalized;                                 ///< nv: M a + h
  Eigen::Matrix<double, 12, Eigen::Dynamic> contact_jacobian;  ///< rows of the feet on ground
  int contact_count = 0;
  Vector12 feedforward = Vector12::Zero();  ///< inverse-dynamics torques [N m]
  guide::PathPoint swing_point;             ///< P(sigma*), T(sigma*) of this tick
  std::array<FramePlacement, 2> foot_reference{};
  Vector12 torque = Vector12::Zero();
  Vector12 posture = Vector12::Zero();

  int phase_index = 0;
  double phase_start = 0.0;     ///< actual start of the current phase [s]
  double phase_duration = 0.0;  ///< planned duration of the current phase [s]
  double path_done_at = -1.0;   ///< when sigma* reached L_max in this step [s]
  bool finished = false;
  int steps_completed = 0;
  double sigma = 0.0, sigma_ref = 0.0, sigma_rate = 0.0;
  double previous_step_mean_rate_ratio = 1.0;  ///< mean pace of the previous step / nominal
  Eigen::Vector3d sole_origin = Eigen::Vector3d::Zero();  ///< planner frame origin (world)
  double plan_age = 0.0;   ///< time since the stored plan was solved [s]
  bool ds_solved = false;  ///< OP's double-support solve of this phase was attempted
  // Planned double support: ds_plan lives in a frame of its own (along the DCM's way, or the
  // corridor whose x axis runs from the sole being left to the sole taking the weight; the LIP
  // is isotropic, so the planner works in any orthonormal frame).
  Eigen::Matrix2d ds_rotation = Eigen::Matrix2d::Identity();        ///< world <- frame of ds_plan
  Eigen::Vector2d ds_origin = Eigen::Vector2d::Zero();              ///< frame origin, world [m]
  Eigen::Matrix2d corridor_rotation = Eigen::Matrix2d::Identity();  ///< sole centre to centre
  Eigen::Vector2d corridor_origin = Eigen::Vector2d::Zero();        ///< [m]
  planning::SupportPolygon corridor_polygon;                        ///< [m]
  SupportHull ds_hull;  ///< hull of both soles (shrunk by the margin), where u_d may go
  bool ds_has_plan = false;
  double tau = 0.0, tau_rate = 0.0;  ///< TR: nominal time within the step and its rate
  double tau_acceleration = 0.0;     ///< TR: low-passed tau'' [1/s]
  double patient_clock = 0.0;        ///< nominal time of the pre-recorded pace [s]
  Eigen::Vector2d com_ref = Eigen::Vector2d::Zero(), com_ref_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_ref = Eigen::Vector2d::Zero(), dcm_ref = Eigen::Vector2d::Zero();
  std::vector<double> ss_durations;
  std::vector<double> end_errors;
  TickLog log;
};

/// The controller: a WalkControllerModel and a WalkControllerData, and two robot models (one
/// description, two evaluations, as Pinocchio's one Model and two Data): `estimation_robot` is
/// updated only by the state estimation, at the estimated configuration; `target_robot` only at
/// the targets q*, v* of the kinematic integration. No result depends on the order of the two.
/// Construction sizes everything (may allocate and throw); tick() allocates nothing and never
/// throws.
class WalkController {
 public:
  /// Throws std::invalid_argument on a reference without phases, a bad period or pace range,
  /// bad admittance gains, a negative filter time, or two robot models that differ in size or
  /// frames.
  WalkController(const WalkControllerConfig& config, RobotModel& estimation_robot,
                 RobotModel& target_robot, const WalkReference& reference,
                 const Eigen::VectorXd& initial_q);

  /// One control tick on the sensor readings: returns the 12 joint torques [N m].
  /// `pace_ratio`, when finite, replaces the estimate (2) by a pre-recorded pace: the patient's
  /// own clock advances at that ratio of the nominal one, and v_t is the nominal path speed
  /// at that clock times the ratio (ratio 1 is the nominal gait's timing exactly).
  const Vector12& tick(const SensorReadings& sensors, double pace_ratio) noexcept;

  const TickLog& log() const noexcept { return data_.log; }
  bool finished() const noexcept { return data_.finished; }
  int stepsCompleted() const noexcept { return data_.steps_completed; }
  /// Measured single-support durations so far [s] (fixed capacity: one per step).
  const std::vector<double>& singleSupportDurations() const noexcept { return data_.ss_durations; }
  /// CoM error to the nominal end-of-step state at each touch-down [m].
  const std::vector<double>& endOfStepComErrors() const noexcept { return data_.end_errors; }
  const EstimatedState& estimate() const noexcept { return data_.estimator.state; }
  /// Target configuration of the kinematic integration (19) [m, -, rad].
  const Eigen::VectorXd& targetConfiguration() const noexcept { return data_.q_target; }

  /// Cost of the last planner solve measured inside tick() [us].
  double lastSolveMicroseconds() const noexcept { return data_.log.solve_us; }

  const WalkControllerModel& model() const noexcept { return model_; }
  const WalkControllerData& data() const noexcept { return data_; }

 private:
  void startPhase(int index, double now) noexcept;
  void updatePhase(double now) noexcept;
  void referenceSingleSupport(double now, double v_t, double patient_time) noexcept;
  void referenceDoubleSupport(double now) noexcept;
  void doubleSupportFrame(Side taking_weight) noexcept;
  /// Where the support sole of step `step` actually is, minus its nominal place [m] (x, y).
  Eigen::Vector2d landingError(int step) const noexcept;
  /// Actual minus nominal midpoint of the final feet [m]: the final transfer and standing are
  /// planned relative to where the feet are.
  Eigen::Vector2d finalFeetShift() const noexcept;
  void fillTasks(double now) noexcept;
  void computeTorques(const SensorReadings& sensors) noexcept;
  void computeFeedforward() noexcept;
  double nominalTime(double now) const noexcept;

  const WalkControllerModel model_;
  WalkControllerData data_;
  RobotModel& estimation_robot_;  ///< evaluated at the estimated configuration only
  RobotModel& target_robot_;      ///< evaluated at the targets q*, v* only
};

/// Lower-case names for logs.
const char* toString(Strategy strategy) noexcept;
const char* toString(PhaseKind phase) noexcept;

}  // namespace exorehab::control
