// The walking controller at 1 kHz (docs/design.md): state estimation -> phase machine -> the
// patient's pace -> reference (time rescaling or online planning in single support, the moved
// nominal or planned transfer in double support; reference_strategy.hpp) -> DCM admittance
// (eq. (4)) -> stack of tasks -> joint PD (eq. (5)) and virtual guide (eq. (1)).
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "exorehab/control/dcm_admittance.hpp"
#include "exorehab/control/reference_strategy.hpp"
#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/safety_monitor.hpp"
#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/control/stack_of_tasks.hpp"
#include "exorehab/control/state_estimator.hpp"
#include "exorehab/control/support_hull.hpp"
#include "exorehab/control/torque_observer.hpp"
#include "exorehab/control/walk_controller_config.hpp"
#include "exorehab/control/walk_reference.hpp"
#include "exorehab/guide/virtual_guide.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// Status of one tick.
enum class TickStatus {
  ok,
  held_invalid_sensors,  ///< a reading was NaN/Inf or out of range: the last safe torques held
  stopping,              ///< a safe stop is under way (docs/safety.md)
  finished,              ///< the walk is over, the robot stands
  stopped,               ///< the safe stop is over, the robot stands
};

/// Everything one tick decided, for the tick log.
struct TickLog {
  double time = 0.0;
  PhaseKind phase = PhaseKind::double_support;
  Side support = Side::left;
  int step = -1;
  double sigma = 0.0;                             ///< the patient's progress, int v_t [rad]
  double sigma_ref = 0.0;                         ///< sigma* [rad]
  double target_velocity = 0.0;                   ///< v_t [rad/s]
  double granted_velocity = 0.0;                  ///< sigma*' [rad/s]
  double target_time = 0.0;                       ///< T_t [s]
  double planned_time = 0.0;                      ///< T_opt [s]
  double band_min = 0.0, band_max = 0.0;          ///< feasible-velocity band's hull [rad/s]
  int band_count = 0;                             ///< its number of disjoint ranges [-]
  double band_gap_min = 0.0, band_gap_max = 0.0;  ///< gap between its first two ranges [rad/s]
  Eigen::Vector2d landing_offset = Eigen::Vector2d::Zero();  ///< step adaptation's [m]
  /// The torque observer's estimate of the swing leg's external joint torques (the patient's,
  /// and the joints' friction), hip flexion first; zero in double support [N m].
  ObserverVector observed_torque = ObserverVector::Zero();
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), com_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero(), dcm_ref = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_ref = Eigen::Vector2d::Zero();
  Eigen::Vector3d com_target = Eigen::Vector3d::Zero();  ///< CoM of the integrated targets [m]
  double joint_error = 0.0;                              ///< largest |q* - q| over the joints [rad]
  std::array<double, 2> sole_force{};                    ///< measured normal forces, by Side [N]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();         ///< measured [m]
  Eigen::Vector2d cop_cmd = Eigen::Vector2d::Zero();     ///< u_d [m]
  Eigen::Vector2d cop_ref = Eigen::Vector2d::Zero();     ///< u* [m]
  planning::SupportPolygon polygon;                      ///< world frame [m]
  planning::PlanStatus planner_status = planning::PlanStatus::invalid;
  bool planned = false;   ///< this phase's strategy planned: planner_status is its own
  double solve_us = 0.0;  ///< planner solve time [us] (filled by the caller's clock)
  TickStatus status = TickStatus::ok;
  HazardSet hazards = 0;      ///< what the safety monitor found at this tick
  bool fall_warning = false;  ///< a fall is warned of (kFallWarningHazards found)
};

/// What stays constant during a walk: the configuration, the nominal reference and the robot's
/// description as the controller uses it (frame ids, sizes). Built once, at configuration time.
struct WalkControllerModel {
  WalkControllerConfig config;
  const WalkReference& reference;  ///< the nominal gait; outlives the controller
  EstimatorModel estimator;        ///< frame ids of the soles and pelvis, sensor height, filters
  int velocity_size = 0;           ///< nv of both robot models (18)
  /// The drives' rated torque limits (RobotModel::jointTorqueLimit(), joints' order) [N m].
  Eigen::Matrix<double, 12, 1> drive_torque_limit =
      Eigen::Matrix<double, 12, 1>::Constant(std::numeric_limits<double>::infinity());
  /// Per step k of the reference: the most the single supports from step k on need of each
  /// drive, quasi-static (supportTorqueNeeds(), max over steps k..N-1) [N m].
  std::vector<Eigen::Matrix<double, 12, 1>> support_torque_need{};
};

/// Contact wrenches: 6 per foot on the ground (force; torque, world-aligned at the sole frame)
/// [N, N m], left foot first when both are on the ground.
using ContactWrenches = Eigen::Matrix<double, 12, 1>;

/// Jacobians of the soles on the ground, 6 rows per sole (left first), nv columns.
using ContactJacobian = Eigen::Matrix<double, 12, Eigen::Dynamic>;

/// The contact wrenches f that carry the floating-base rows of the inverse dynamics,
///   A f = b,  A = J_c,base^T (6 x 6 per foot: the first 6 columns of `contact_jacobian`),
///   b = (M a + h)_base,
/// for `contact_count` feet on the ground: one foot, f = A^-1 b exactly; two, the least-norm
/// solution weighted by the load shares, f = W A^T (A W A^T)^-1 b with W = diag(w 1_6,
/// (1 - w) 1_6), w = `left_share` in (0, 1). The entries of absent feet are zero. No allocation.
ContactWrenches splitContactWrench(const ContactJacobian& contact_jacobian, int contact_count,
                                   const Eigen::Matrix<double, 6, 1>& base_effort,
                                   double left_share) noexcept;

/// What each tick writes: the controller's state and its working memory, sized once by the
/// constructor (no tick resizes anything).
struct WalkControllerData {
  /// Sizes every buffer for `velocity_size` (nv). Configuration time.
  explicit WalkControllerData(int velocity_size);

  // Estimation and phases.
  EstimatorData estimator;        ///< estimation's memory and the estimated state
  int phase_index = 0;            ///< the current phase of the nominal timeline
  double phase_start = 0.0;       ///< its actual start [s]
  bool awaiting_landing = false;  ///< the transfer's clock waits for the landing sole
  /// Until phase_start, the double support plays the rest of the single support's plan
  /// (config.finish_plan_after_landing); the transfer's clock starts at phase_start.
  bool playing_plan_rest = false;
  double landing_waited = 0.0;      ///< how long the clock has waited [s]
  bool finished = false;            ///< the last phase is over: the robot stands
  int steps_completed = 0;          ///< single supports ended
  int patient_landings = 0;         ///< ... of which at a patient's landing (patient_landing)
  double path_end_time = -1.0;      ///< when sigma* reached L_max in this step [s]; < 0 not yet
  double previous_step_pace = 1.0;  ///< nominal / actual duration of the last single support
  std::vector<double> single_support_durations;  ///< per step, measured [s]
  std::vector<double> end_of_step_com_errors;    ///< per step, CoM to the nominal goal [m]

  // The patient's pace and the reference.
  double patient_path = 0.0;     ///< sigma, the patient's progress, int v_t [rad]
  double patient_clock = 0.0;    ///< nominal time of the pre-recorded pace in the step [s]
  double patient_ratio = 1.0;    ///< r = v_t / s'(tau*), held where s' is too low to measure it [-]
  double target_velocity = 0.0;  ///< v_t of this tick, saturated [rad/s]; 0 in double support
  Eigen::Vector3d support_origin = Eigen::Vector3d::Zero();  ///< the step's frame origin (world)
  std::array<FramePlacement, 2> held_soles{};  ///< where the contact task holds each sole
  FootForceState foot_force;                   ///< the foot force control's offsets of those holds
  SupportHull feet_hull;  ///< hull of both soles shrunk by the margin: the transfers' u*
  /// Hull of both whole soles, where u_d may go in double support (as the whole sole in single
  /// support): the margin keeps u* off the edges so that the admittance has that room.
  SupportHull cop_hull;
  ReferenceState reference;          ///< what the reference strategies wrote
  guide::PathPoint swing_set_point;  ///< P(sigma*), T(sigma*) at this tick's sigma*
  /// Step adaptation: where the swing sole will land, from its nominal landing (world) [m].
  Eigen::Vector2d landing_offset = Eigen::Vector2d::Zero();
  /// Step adaptation: where the swing sole starts, from its nominal start: minus the last
  /// step's landing offset (the new support landed there, the swing sole did not move) [m].
  Eigen::Vector2d start_offset = Eigen::Vector2d::Zero();
  /// Swing height: the target model's swing sole height minus the estimated one, low-passed
  /// (world) [m]; 0 at each take-off.
  double swing_height_gap = 0.0;
  /// Swing height, in the double support after a step: how far below its held placement the
  /// landed sole is held while it does not carry touch_down_force (the same gap, corrected
  /// whole), kept while it does and measured again if it bounces off, 0 from the next take-off
  /// (world) [m].
  std::array<double, 2> landing_press{};
  /// Swing height: the correction applied, rate-limited (world) [m]; 0 at each take-off.
  double swing_height_dz = 0.0;

  // DCM admittance, eq. (4).
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();  ///< measured xi = c + c'/omega [m]
  AdmittanceState admittance_x, admittance_y;
  /// The support sole in single support, the box around both soles in double support (world,
  /// unshrunk) [m]; u_d stays in the sole (single support) or the hull (double support).
  planning::SupportPolygon support_polygon;
  Eigen::Vector2d cop_command = Eigen::Vector2d::Zero();  ///< u_d [m]

  // Stack of tasks and the kinematic integration of its targets.
  StackOfTasks stack;
  Eigen::VectorXd q_target;             ///< q* (19) [m, -, rad]
  Eigen::VectorXd v_target;             ///< v* (18) [m/s, rad/s]
  Eigen::VectorXd target_acceleration;  ///< v*' the stack solved for (18) [m/s^2, rad/s^2]
  Eigen::MatrixXd frame_jacobian;       ///< 6 x nv scratch: a sole's or the pelvis's Jacobian
  Eigen::MatrixXd com_jacobian;         ///< 3 x nv scratch
  ContactJacobian contact_jacobian;     ///< the soles on the ground, 6 rows each
  int contact_count = 0;                ///< soles on the ground in the contact task (1 or 2)
  Vector12 posture_target = Vector12::Zero();  ///< the nominal joints at the nominal time [rad]
  Eigen::Vector3d com_target = Eigen::Vector3d::Zero();  ///< CoM of the targets q* [m]

  // Torques.
  TorqueObserverData
      torque_observer;               ///< the swing leg's external torques (config.torque_observer)
  Eigen::VectorXd inverse_dynamics;  ///< M a + h at the targets (nv) [N, N m]
  Eigen::VectorXd feedforward_acceleration;         ///< the a of that inverse dynamics (nv)
  Vector12 feedforward_torques = Vector12::Zero();  ///< inverse-dynamics torques [N m]
  Vector12 joint_torques = Vector12::Zero();        ///< the tick's command [N m]
  double joint_error = 0.0;                         ///< largest |q* - q| over the joints [rad]
  /// The joint PD's errors q* - q, v* - v of the last tick with plausible readings [rad],
  /// [rad/s]: what the held torques carry through a burst of implausible readings.
  Vector12 held_position_error = Vector12::Zero();
  Vector12 held_velocity_error = Vector12::Zero();
  bool readings_held = false;  ///< the last tick's readings were implausible: torques held

  // Safety (safety_monitor.hpp, docs/safety.md).
  SafetyMonitorData safety;
  bool stop_transfer = false;  ///< the current double support is the stop's transfer to rest
  Hazard stop_reason = Hazard::stop_requested;  ///< what started the stop
  double stop_time = -1.0;                      ///< when the stop was decided [s]; < 0: no stop
  double tick_seconds = 0.0;                    ///< the previous tick's wall time, as reported [s]
  bool tick_reported = false;                   ///< a tick time was reported since the last tick
  bool landing_pending = false;  ///< the swung sole has not carried touch_down_force yet
  /// The last single support ended on a touch-down on higher ground (unexpected_ground): the
  /// double support holds that sole where it stands.
  bool raised_landing = false;
  /// The sole (by Side) that last landed on higher ground; -1: none. A stop rests on the other
  /// (unexpected_ground.rest_on_flat_sole).
  int raised_sole = -1;
  /// The estimator's IMU tilt offset at the first take-off (identity before it).
  Eigen::Quaterniond take_off_imu_offset = Eigen::Quaterniond::Identity();
  double com_ground_level = 0.0;  ///< the CoM height target's ground level [m]
  double landing_deadline = 0.0;  ///< by when it must [s]

  // Latency (config.max_latency_compensation): the controller's own clock is the first
  // reading's time plus its ticks since; readings older than it are moved forward to it.
  long ticks_run = 0;                  ///< ticks run so far
  double clock_start = 0.0;            ///< the first reading's time [s]
  SensorReadings compensated_sensors;  ///< this tick's readings moved to the own clock
  SensorReadings coasted_sensors;      ///< this tick's readings with a group's held (withCoasting)
  /// The last plausible readings of the groups that are coasted (the IMU, the soles), and since
  /// when each has been missing [s] (< 0: it is not).
  struct CoastedReadings {
    SensorReadings last;  ///< its IMU and sole fields: the last plausible ones
    bool has_imu = false, has_soles = false;
    double imu_lost_since = -1.0, soles_lost_since = -1.0;
  } coasted;
  bool readings_late = false;  ///< this tick's readings lag by kLateReadingTicks or more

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
  /// Throws std::invalid_argument on a reference without phases, a bad period, pace range or
  /// planned-transfer setting, bad admittance gains, a negative filter time, or two robot
  /// models that differ in size or frames.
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
  /// Single supports ended at a loaded landing the patient made before sigma* = L_max.
  int patientLandings() const noexcept { return data_.patient_landings; }
  /// Measured single-support durations so far [s] (fixed capacity: one per step).
  const std::vector<double>& singleSupportDurations() const noexcept {
    return data_.single_support_durations;
  }
  /// CoM error to the nominal end-of-step state at each touch-down [m].
  const std::vector<double>& endOfStepComErrors() const noexcept {
    return data_.end_of_step_com_errors;
  }
  const EstimatedState& estimate() const noexcept { return data_.estimator.state; }
  /// Target configuration of the kinematic integration (19) [m, -, rad].
  const Eigen::VectorXd& targetConfiguration() const noexcept { return data_.q_target; }

  /// Asks for a safe stop (a practitioner's stop button): the step under way ends, then both
  /// feet carry the robot to rest and it stands (docs/safety.md). No effect once stopping.
  void requestStop() noexcept;
  /// The wall time of the tick just run [s], for the tick-budget detector (a real-time loop
  /// reports every tick; without reports the detector stays silent).
  void reportTickTime(double seconds) noexcept;
  /// Whether a safe stop is under way or over.
  bool stopping() const noexcept { return data_.stop_time >= 0.0; }
  /// Whether the foot force control acts at this tick: `foot_force.enabled`, or a stop with
  /// `foot_force.in_stops`; in either case not once the IMU and the leg odometry disagreed. The
  /// attitude is then wrong by more than a sole may tilt, and so are the estimated CoM and the
  /// weight split the force difference control asks for (a 0.25 rad bias about x, its split
  /// followed, tips the standing robot over the sole it unloads).
  bool footForceControlOn() const noexcept {
    const FootForceControlConfig& config = model_.config.foot_force;
    return (config.enabled || (config.in_stops && stopping())) &&
           (data_.safety.seen & bit(Hazard::imu_odometry_disagreement)) == 0;
  }
  /// Whether its foot damping may tilt the soles: not once the IMU's attitude is distrusted at
  /// all (also an IMU offset past its bounds of 1-3 deg), since the holds tilt in the
  /// estimate's frame. The force difference control reads only the soles' normal forces, and
  /// its split stays right within such an offset: it stays on (a stop over both feet without it
  /// rocks from foot to foot).
  bool footTiltsOn() const noexcept {
    constexpr HazardSet kAttitudeDistrusted =
        bit(Hazard::imu_odometry_disagreement) | bit(Hazard::imu_offset);
    return (data_.safety.seen & kAttitudeDistrusted) == 0;
  }
  /// Whether the safe stop is over: the robot stands, short of its steps.
  bool stopped() const noexcept { return stopping() && data_.finished; }
  /// What started the safe stop (meaningful when stopping()).
  Hazard stopReason() const noexcept { return data_.stop_reason; }
  /// When the stop was decided [s]; < 0 without one.
  double stopTime() const noexcept { return data_.stop_time; }
  /// Every hazard found so far, and the first fall warning's time.
  const SafetyMonitorData& safety() const noexcept { return data_.safety; }

  /// Cost of the last planner solve measured inside tick() [us].
  double lastSolveMicroseconds() const noexcept { return data_.log.solve_us; }

  const WalkControllerModel& model() const noexcept { return model_; }
  const WalkControllerData& data() const noexcept { return data_; }

 private:
  /// The patient's pace of one single-support tick.
  struct PatientPace {
    double target_velocity = 0.0;  ///< v_t, saturated [rad/s]
    double asked_velocity = 0.0;   ///< what the strategy is asked to grant [rad/s]
    double clock = 0.0;            ///< pre-recorded pace's clock in the step [s]; NaN without one
  };

  /// The readings on the controller's own clock: when they lag it by two ticks or more (a
  /// latency; a dropped packet lags by one), their time is moved forward by the lag (at most
  /// config.max_latency_compensation) and readings_late set, which scales the joint PD's
  /// damping by config.late_readings_damping; otherwise the readings themselves.
  const SensorReadings& compensateLatency(const SensorReadings& sensors) noexcept;
  /// The joints whose readings are replaced: bit j, joint j's encoder found stuck (when
  /// safety.solve_stuck_joints).
  unsigned distrustedJoints() const noexcept;
  /// Replaces the readings of distrustedJoints() (the last tick's findings) by their targets q*,
  /// v*, in a copy (the readings stay as they came). Returns `sensors` when there are none.
  const SensorReadings& withoutStuckEncoders(const SensorReadings& sensors) noexcept;
  /// While the IMU's readings are implausible, at most config.safety.imu_coast_time, and the
  /// soles' at most force_coast_time: the readings with that group's last plausible ones, in a
  /// copy (sensor_invalid or sensor_out_of_range recorded; the other readings are checked as
  /// they are). Else `sensors`, whose plausible groups are kept for later.
  const SensorReadings& withCoasting(const SensorReadings& sensors) noexcept;
  /// Keeps the IMU's readings (`imu`) and the soles' (`soles`) of `sensors` as the last
  /// plausible ones, and ends that group's coast.
  void rememberPlausibleGroups(const SensorReadings& sensors, bool imu, bool soles) noexcept;
  /// After estimate(): the distrusted joints' positions as estimated (solved from a flat loaded
  /// sole, else their targets), for the joint PD.
  void adoptEstimatedJoints() noexcept;
  /// The first tick after held readings: the body moved under the held torques, so the targets
  /// restart where it is, q* = q + e and v* = v + e' (the joints as read, with the PD errors e,
  /// e' of the last plausible tick; the base's attitude and rates as estimated, its position
  /// re-anchored), and both soles are held where they are estimated (flat, on the anchor's
  /// ground). The PD's torque then resumes from the held one instead of pulling the joints
  /// back to where they were when the readings went.
  void resumeAfterHeldReadings() noexcept;
  // Phase machine (walk_controller.cpp).
  bool inSingleSupport() const noexcept;
  /// The phase of the nominal timeline under way (the last one once finished).
  const ReferencePhase& currentPhase() const noexcept {
    return model_.reference.phases[data_.phase_index];
  }
  /// The nominal gait's time at `now` [s]: the step's take-off plus tau in single support, the
  /// phase's nominal clock (scaled to its planned duration) in double support.
  double nominalTime(double now) const noexcept;
  void updatePhase(double now) noexcept;
  /// Whether the single support is over: sigma* at L_max and the swing sole loaded (or waited
  /// for long enough), or the step stretched to its longest.
  bool singleSupportDone(const ReferenceStep& step, double now, double elapsed) noexcept;
  void recordStep(const ReferenceStep& step, double elapsed) noexcept;
  /// Whether the loaded swing sole `swing` has met ground higher than planned before its path's
  /// end (config.unexpected_ground); if so, raises unexpected_ground and marks the landing.
  bool raisedLanding(const ReferenceStep& step, int swing) noexcept;
  /// Whether the swing sole has landed, loaded, once the patient has swung the whole path and
  /// before the granted path's end (config.patient_landing).
  bool landedWithThePatient(const ReferenceStep& step, int swing) const noexcept;
  /// The landed leg's joint targets and rates set to the estimate's (its encoders), at the
  /// double support that follows a step (config.landed_leg_from_encoders).
  void adoptLandedLeg(Side landed) noexcept;
  void startPhase(int index, double now) noexcept;
  /// Starts the stop's transfer to rest in the current double support, from now.
  void startStopTransfer(double now) noexcept;
  /// At a double support after a step, with config.finish_plan_after_landing: the single
  /// support's plan time left is played first, the transfer's clock delayed by it.
  void playPlanRest(double now) noexcept;
  /// Begins a safe stop for `reason` at `now` [s] (once; config.safety.safe_stop).
  void beginStop(Hazard reason, double now) noexcept;
  /// The detectors that need the tick's estimate and reference, then the reaction to them.
  void monitorTick(const SensorReadings& sensors, double now) noexcept;
  /// Closes the monitor's tick into the log, and begins a safe stop on a stopping hazard.
  void reactToHazards(double now) noexcept;
  /// The hull the DCM must stay near: of the support and the next step's sole (world) [m].
  SupportHull dcmReach() const noexcept;
  /// Tracks the landed sole's first load after a single support (missed_touch_down).
  void checkLanding(double now) noexcept;
  /// Re-anchors the odometry and the targets on the sole `anchor` and holds both soles where
  /// they are estimated (flat).
  void anchorOn(Side anchor) noexcept;
  /// In a stop's double support the leg odometry moves its anchor to the other sole as soon
  /// as the anchor carries no load (at most contact_force) and the other does: the stop may
  /// come to rest on one foot, and the unloaded one may lift or roll.
  void anchorOnTheLoadedSole() noexcept;
  // Pace and reference (walk_controller.cpp).
  PatientPace patientPace(const ReferenceStep& step, const SensorReadings& sensors,
                          double pace_ratio) noexcept;
  /// T_t of Problem 1 [s] from the pace the strategy is asked to grant [rad/s], by
  /// config.target_time (path_speed or nominal_profile; updates data_.patient_ratio).
  double targetDuration(const guide::ArcLengthPath& path, double asked_velocity) noexcept;
  /// Holds the transfer's clock (phase_start moves with time) while the sole that just landed
  /// carries less than touch_down_force, for at most landing_wait.
  void waitForLanding() noexcept;
  /// A double support is over after its planned duration, and before a step only once
  /// |xi - xi*| <= take_off.dcm_tolerance or take_off.max_wait more has passed.
  bool doubleSupportDone(double elapsed) const noexcept;
  /// xi = c + c' / omega of the estimate [m].
  Eigen::Vector2d measuredDcm() const noexcept;
  /// The sole a stop rests on alone (by Side; the other landed on higher ground), or -1.
  int restSole() const noexcept;
  /// The foot force control's offsets of the held soles (config.foot_force), after u_d.
  void controlFootForces() noexcept;
  void referenceSingleSupport(const SensorReadings& sensors, double pace_ratio,
                              double now) noexcept;
  void referenceDoubleSupport(double now) noexcept;
  /// What the reference strategies read at time `now` [s], asked for `target_velocity` v_t
  /// [rad/s] with the pre-recorded pace's clock `patient_time` [s] (NaN without one).
  ReferenceInput referenceInput(double now, double target_velocity,
                                double patient_time) const noexcept;
  /// The hull of both held soles, each shrunk by `margin` [m].
  SupportHull feetHull(SoleMargin margin) const noexcept;
  /// At a double support's start: `feet_hull` (shrunk by the margin) and `cop_hull` (whole).
  void holdFeetHulls() noexcept;
  /// Eq. (4) per axis, then u_d kept in the support.
  void commandCop() noexcept;
  /// The tick log, written from the state (never read back).
  void writeLog() noexcept;
  // Stack of tasks, feedforward and torques (walk_controller_tasks.cpp).
  void integrateTargets(double now) noexcept;
  /// Step adaptation (config.step_adaptation): the landing offset from the DCM error, and the
  /// swing set point moved by it and by the take-off's start offset (after the target update).
  void adaptStep() noexcept;
  /// Swing height (config.swing_height): the swing set point moved vertically by the gap
  /// between the target model's swing sole and the estimated one, near the path's end.
  void correctSwingHeight() noexcept;
  /// Swing height in the double support after a step: landing_press of the sole that swung.
  void pressLandingSole() noexcept;
  /// Whether the swing height may follow the estimate this tick: valid, the IMU's attitude not
  /// distrusted by the safety monitor (footTiltsOn()), and the anchor sole's estimated tilt
  /// within the limit (an attitude gone wrong tilts it).
  bool swingHeightTrusted() const noexcept;
  /// Swing height: the gap of `sole` measured (when trusted) and filtered, and the correction
  /// at `path_share` moved toward it at most at max_rate; returns it [m].
  double updateSwingHeight(int sole, double path_share) noexcept;
  void fillContactLevel(bool single, Side support) noexcept;
  void fillComLevel() noexcept;
  /// The CoM height target's ground level this tick [m]: 0, or with com_height_from_support the
  /// anchor sole's estimated height z_a low-passed with T = com_height_level_time, which it
  /// advances by one period dt:  h_g <- h_g + a (z_a - h_g),  a = dt / (T + dt).  O(1).
  double comGroundLevel() noexcept;
  void fillPelvisLevel() noexcept;
  void fillPostureLevel(double now) noexcept;
  /// Share of the weight on the left foot in double support [-].
  double leftLoadShare() const noexcept;
  void computeFeedforward() noexcept;
  /// The torque observer's tick on the estimate, in single support (config.torque_observer):
  /// `estimation_robot` updated at the estimated (q, v) for its mass matrix.
  void observeSwingLeg(const SensorReadings& sensors) noexcept;
  /// With config.torque_observer.feedforward in single support: the target accelerations with
  /// the swing leg's share of the observed torque, a_s += M_ss^-1 tau_hat (M of the estimate),
  /// so that the inverse dynamics carries the swing's reaction on the base and the support.
  void addObservedSwingAcceleration() noexcept;
  void computeTorques(const SensorReadings& sensors) noexcept;

  const WalkControllerModel model_;
  WalkControllerData data_;
  RobotModel& estimation_robot_;  ///< evaluated at the estimated configuration only
  RobotModel& target_robot_;      ///< evaluated at the targets q*, v* only
  std::unique_ptr<ReferenceStrategy> single_support_reference_;  ///< TR or OP
  std::unique_ptr<ReferenceStrategy> double_support_reference_;  ///< moved nominal or planned
  std::unique_ptr<ReferenceStrategy> stop_reference_;            ///< the safe stop's transfer
};

/// The DCM error a take-off weighs (TakeOffConfig): for e = xi - xi* [m] with e_x along the walk
/// (the footstep plan walks along world x), |(e_x - clamp(e_x, 0, a), e_y)| with a =
/// `forward_allowance` [m]; a lead of the DCM up to a is the next step's to carry. O(1).
double takeOffDcmError(const Eigen::Vector2d& error, double forward_allowance) noexcept;

/// Lower-case names for logs.
const char* toString(Strategy strategy) noexcept;
const char* toString(PhaseKind phase) noexcept;

}  // namespace exorehab::control
