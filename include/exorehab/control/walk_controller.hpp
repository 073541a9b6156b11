// The walking controller of SYSTEM.md sections 4-6 at 1 kHz: estimation -> phase machine ->
// pace -> reference (TR or OP) -> DCM admittance -> stack of tasks -> joint PD and virtual guide.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "exorehab/control/dcm_admittance.hpp"
#include "exorehab/control/reference_strategy.hpp"
#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/control/stack_of_tasks.hpp"
#include "exorehab/control/state_estimator.hpp"
#include "exorehab/control/support_hull.hpp"
#include "exorehab/control/walk_controller_config.hpp"
#include "exorehab/control/walk_reference.hpp"
#include "exorehab/guide/virtual_guide.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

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
  /// Sizes every buffer for `velocity_size` (nv). Configuration time.
  explicit WalkControllerData(int velocity_size);

  EstimatorData estimator;  ///< estimation's memory and the estimated state
  StackOfTasks stack;
  AdmittanceState admittance_x, admittance_y;

  Eigen::VectorXd q_target, v_target, acceleration;
  Eigen::MatrixXd jacobian, com_jacobian;
  Eigen::VectorXd generalized;                                 ///< nv: M a + h
  Eigen::Matrix<double, 12, Eigen::Dynamic> contact_jacobian;  ///< 6 rows per foot on the ground
  int contact_count = 0;
  Vector12 feedforward = Vector12::Zero();  ///< inverse-dynamics torques [N m]
  guide::PathPoint swing_point;             ///< P(sigma*), T(sigma*) of this tick
  std::array<FramePlacement, 2> foot_reference{};
  Vector12 torque = Vector12::Zero();
  Vector12 posture = Vector12::Zero();

  int phase_index = 0;
  double phase_start = 0.0;    ///< actual start of the current phase [s]
  double path_done_at = -1.0;  ///< when sigma* reached L_max in this step [s]
  bool finished = false;
  int steps_completed = 0;
  double sigma = 0.0;               ///< the patient's progress along the swing path [rad]
  double patient_clock = 0.0;       ///< nominal time of the pre-recorded pace [s]
  double previous_step_pace = 1.0;  ///< nominal / actual duration of the previous single support
  Eigen::Vector3d support_origin = Eigen::Vector3d::Zero();  ///< the step's frame origin (world)
  SupportHull feet_hull;         ///< hull of both soles (shrunk by the margin), where u_d may go
  ReferenceState reference;      ///< what the reference strategies wrote
  double target_velocity = 0.0;  ///< v_t of this tick, saturated [rad/s]; 0 in double support
  /// The support sole in single support, the box around both soles in double support (world,
  /// unshrunk) [m]; u_d stays in the sole (single support) or the hull (double support).
  planning::SupportPolygon support_polygon;
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();          ///< measured xi = c + c'/omega [m]
  Eigen::Vector2d cop_command = Eigen::Vector2d::Zero();  ///< u_d of eq. (4) [m]
  Eigen::Vector3d com_target = Eigen::Vector3d::Zero();   ///< CoM of the targets q* [m]
  double joint_error = 0.0;  ///< largest |q* - q| over the joints [rad]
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
  /// What the reference strategies read at time `now` [s], asked for `target_velocity` v_t
  /// [rad/s] with the pre-recorded pace's clock `patient_time` [s] (NaN without one).
  ReferenceInput referenceInput(double now, double target_velocity,
                                double patient_time) const noexcept;
  /// The hull of both soles where they are held, shrunk by the margin.
  SupportHull feetHull() const noexcept;
  void fillTasks(double now) noexcept;
  void computeTorques(const SensorReadings& sensors) noexcept;
  void computeFeedforward() noexcept;
  /// The tick log, written from the state (never read back).
  void writeLog() noexcept;
  double nominalTime(double now) const noexcept;

  const WalkControllerModel model_;
  WalkControllerData data_;
  RobotModel& estimation_robot_;  ///< evaluated at the estimated configuration only
  RobotModel& target_robot_;      ///< evaluated at the targets q*, v* only
  std::unique_ptr<ReferenceStrategy> single_support_reference_;  ///< TR or OP
  std::unique_ptr<ReferenceStrategy> double_support_reference_;  ///< moved nominal or planned
};

/// Lower-case names for logs.
const char* toString(Strategy strategy) noexcept;
const char* toString(PhaseKind phase) noexcept;

}  // namespace exorehab::control
