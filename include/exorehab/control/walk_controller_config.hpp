// Configuration of the walk controller: every number a walk may tune, with its unit (all of it
// can come from configs/controller.yaml; src/io/controller_config.cpp maps the keys).
#pragma once

#include <Eigen/Core>

#include "exorehab/control/dcm_admittance.hpp"
#include "exorehab/control/foot_force_control.hpp"
#include "exorehab/control/patient_landing.hpp"
#include "exorehab/control/safety_monitor.hpp"
#include "exorehab/control/step_adaptation.hpp"
#include "exorehab/control/support_hull.hpp"
#include "exorehab/control/swing_height.hpp"
#include "exorehab/control/torque_observer.hpp"
#include "exorehab/control/unexpected_ground.hpp"
#include "exorehab/guide/virtual_guide.hpp"

namespace exorehab::control {

using Vector12 = Eigen::Matrix<double, 12, 1>;

/// The single-support reference strategy (docs/design.md, "Time rescaling", "Online planning").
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
  planned,  ///< Problem 1 solved once at the phase start (docs/design.md, "Double support")
};

/// How OP turns the patient's pace v_t into the target duration T_t of Problem 1
/// (docs/design.md, "Online planning").
enum class TargetTime {
  /// T_t = (L_max - sigma*) / v_t: the patient keeps today's path speed to the step's end (the
  /// paper's choice).
  path_speed,
  /// T_t = (T - s^-1(sigma*)) / r, r = v_t / s'(s^-1(sigma*)): the rest of the nominal speed
  /// profile (which falls to rest at touch-down), scaled by the patient's pace ratio r.
  nominal_profile,
};

/// Gains of the tasks of the stack (accelerations [1/s^2] and [1/s]).
struct TaskGains {
  double foot_stiffness = 400.0, foot_damping = 40.0;
  double swing_stiffness = 400.0, swing_damping = 40.0;
  double com_stiffness = 100.0, com_damping = 20.0;
  double pelvis_stiffness = 100.0, pelvis_damping = 20.0;
  double posture_stiffness = 25.0, posture_damping = 10.0;
};

/// The planned transfer (OP with `double_support: planned`).
struct PlannedTransferConfig {
  /// Half-width of the corridor between the sole centres, as a share of the sole's half-width
  /// inside the margin [-].
  double corridor_half_width = 0.6;
  /// Saturation of the previous step's mean pace (nominal / actual single-support duration),
  /// which divides the transfer's nominal duration into its target duration [-].
  double pace_min = 0.25;
  double pace_max = 4.0;  ///< [-]
};

/// The take-off condition of a single support (docs/design.md, "Double support"): a double
/// support before a step lasts its planned duration and then, while the measured DCM is further
/// than `dcm_tolerance` from the reference's, at most `max_wait` more, holding the DCM reference.
/// A DCM ahead of the reference along the walk is the step's to carry: up to `forward_allowance`
/// of the error's component along the walk (world x, as the footstep plan walks) is not counted.
struct TakeOffConfig {
  double max_wait = 0.8;           ///< longest wait past the planned duration [s]; 0: none
  double dcm_tolerance = 0.03;     ///< |xi - xi*| at which the step may start [m]
  double forward_allowance = 0.1;  ///< DCM lead along x not counted in |xi - xi*| [m]
};

/// Configuration of the controller (all of it can come from configs/controller.yaml).
struct WalkControllerConfig {
  Strategy strategy = Strategy::online_planning;
  PlanningStart planning_start = PlanningStart::previous_plan;
  DoubleSupportReference double_support = DoubleSupportReference::nominal;  ///< OP only
  TargetTime target_time = TargetTime::nominal_profile;                     ///< OP only
  PlannedTransferConfig planned_transfer;
  TakeOffConfig take_off;
  double period = 0.001;                                     ///< control period [s]
  guide::VirtualGuideGains guide;                            ///< eq. (1) on the swing leg
  Vector12 support_stiffness = Vector12::Constant(20000.0);  ///< Kp_sp of eq. (5) [N m/rad]
  Vector12 support_damping = Vector12::Constant(400.0);      ///< Kd_sp [N m s/rad]
  AdmittanceGains admittance_x, admittance_y;                ///< eq. (4) per axis
  TaskGains tasks;
  FootForceControlConfig foot_force;         ///< force difference control and foot damping
  StepAdaptationConfig step_adaptation;      ///< the swing sole lands where the DCM error asks
  SwingHeightConfig swing_height;            ///< the swing sole's height kept in the world
  UnexpectedGroundConfig unexpected_ground;  ///< a landing on ground higher than planned
  PatientLandingConfig patient_landing;      ///< a loaded landing the patient has made early
  TorqueObserverConfig torque_observer;      ///< the swing leg's external torques, observed
  double pace_min = 0.25;  ///< saturation of v_t, fraction of the step's nominal speed [-]
  double pace_max = 1.4;   ///< [-] (README: above it the fastest swings landed late)
  /// Shrink of the sole for the planner, the LIP CoP and the transfers (forward: toe and heel,
  /// lateral: both edges) [m]: room left to the admittance and the CoP tracking.
  SoleMargin polygon_margin{.forward = 0.03, .lateral = 0.03};
  double touch_down_force = 60.0;  ///< sole force that counts as touch-down [N]
  double touch_down_wait = 0.03;   ///< SS ends this long after sigma* = L_max without it [s]
  /// A double support that starts before the swing sole carries touch_down_force holds its
  /// transfer's clock until it does, at most this long [s]; 0: the clock runs from the start.
  double landing_wait = 0.1;
  /// The CoM height target is the gait's height above the support sole's estimated height (the
  /// odometry's anchor) rather than above the ground at the start: the leg odometry's vertical
  /// drift then moves the whole target, not the legs' geometry and the swing sole's landing.
  bool com_height_from_support = true;
  /// With com_height_from_support: the target's ground level follows the anchor's estimated
  /// height through a first-order low-pass with this time constant [s], so that a re-anchoring
  /// (a new support sole estimated a few millimetres off) does not step the height target;
  /// 0 = the anchor's height as it is.
  double com_height_level_time = 2.0;
  /// Readings that lag the controller's own clock (the first reading's time plus period per
  /// tick) by two ticks or more are late: their time is moved forward to it, by at most this
  /// [s], and the joint PD's damping is scaled by late_readings_damping; 0: never late.
  double max_latency_compensation = 0.005;
  /// With 2-3 ticks of latency the stiff PD's derivative term, acting on late readings, makes
  /// the joints chatter; at half its gain 36 and 38 of two 40-walk latency campaigns complete
  /// against 21 and 17 (docs/faults.md) [-].
  double late_readings_damping = 0.5;
  double max_step_extension = 4.0;  ///< SS ends at the latest after this x nominal duration [-]
  bool feedforward = true;          ///< add floating-base inverse dynamics of the targets to the PD
  /// At the double support after a step, the landed leg's joint targets start at its measured
  /// joints instead of the swing path's targets (which a sole already on the ground cannot
  /// reach). Off: README, "The patient's landing", measures both.
  bool landed_leg_from_encoders = false;
  /// A double support after a step that ended before its plan did (a landing before
  /// sigma* = L_max) first plays the rest of that plan, then the transfer, whose clock starts
  /// there: the reference goes on from where the single support's plan was instead of jumping
  /// to the nominal end-of-step state (docs/design.md, "Landing"). OP with the moved nominal
  /// transfer only. Off: the campaigns do not move with it (README, "Measured and not kept:
  /// the rest of the plan").
  bool finish_plan_after_landing = false;
  /// In double support, the feedforward gives each foot at least this share of the weight, at
  /// most 1 minus it [-].
  double feedforward_min_load_share = 0.05;
  double planner_horizon = 5.0;            ///< T_max [s]
  double tr_filter_time = 0.02;            ///< TR: low-pass time constant of tau'' [s]
  double com_velocity_filter_time = 0.01;  ///< estimator: low-pass of the CoM velocity [s], 0 off
  double imu_orientation_filter_time = 0.02;  ///< estimator: complementary attitude filter [s]
  double imu_tilt_correction_time = 0.3;  ///< estimator: IMU tilt offset from the support sole [s]
  double imu_tilt_correction_margin = 0.02;   ///< its CoP this far inside the sole's edges [m]
  double imu_tilt_correction_max_rate = 0.2;  ///< the offset turns at most this fast [rad/s]
  SafetyConfig safety;  ///< hazard detection and the safe stop (docs/safety.md)
};

}  // namespace exorehab::control
