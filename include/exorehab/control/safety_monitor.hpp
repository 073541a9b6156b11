// Hazard detection of the walk controller (docs/safety.md): the plausibility of the sensor
// readings, the planner's feasibility over time, the DCM against what the supports can still
// recover, the landing, and the tick's time budget. Each detector is one function on the tick's
// inputs and a fixed-size memory; none allocates or throws. The controller turns what they find
// into its reactions (hold the last safe torques, safe stop, fall warning).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/control/support_hull.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::control {

/// What the monitor can find. Each is one bit of a HazardSet.
enum class Hazard : int {
  sensor_invalid,             ///< a reading is NaN or infinite
  sensor_out_of_range,        ///< a reading is beyond what the sensor or the robot can give
  sensors_lost,               ///< implausible readings for longer than the hold time
  encoder_stuck,              ///< a joint's encoder does not change while the joint moves
  imu_odometry_disagreement,  ///< the IMU's attitude tilts the loaded support sole
  planner_infeasible,         ///< the planner found no plan for many ticks in a row
  dcm_unrecoverable,          ///< the DCM is beyond the support and the next step's reach
  missed_touch_down,          ///< a single support ended without the swing sole's contact
  tick_over_budget,           ///< ticks took longer than their budget, many in a row
  stop_requested,             ///< the caller asked for a stop (a practitioner's button)
  support_tracking,           ///< a joint of a leg that carries the robot lags its target
  unexpected_ground,          ///< the swing sole landed on ground higher than planned
  ground_too_steep,           ///< the robot stands at the start on a slope beyond its limit
  actuator_deficit,           ///< a drive delivers less torque than asked, within its rating
  drive_capacity,             ///< a drive reports less than the remaining single supports need
  late_readings,              ///< the readings lag the controller's clock, for long
  imu_offset,                 ///< the IMU's attitude needs a large correction to level the sole
  sole_rise,                  ///< in double support a held sole leaves the ground
};

/// Number of hazards (one bit each).
inline constexpr int kHazardCount = 18;

/// A set of hazards, one bit per Hazard.
using HazardSet = std::uint32_t;

/// The bit of `hazard` in a HazardSet.
constexpr HazardSet bit(Hazard hazard) noexcept {
  return HazardSet{1} << static_cast<int>(hazard);
}

/// Lower-case name of a hazard, as in logs and summaries ("encoder_stuck").
const char* toString(Hazard hazard) noexcept;

/// The first hazard of `set` in declaration order (the set must not be empty).
Hazard firstHazard(HazardSet set) noexcept;

/// Thresholds of the detectors and which findings stop the walk (configs/controller.yaml,
/// `safety:`). Times are how long a condition must last before it counts.
struct SafetyConfig {
  /// React to a stopping hazard with a safe stop; false: detect and log only.
  bool safe_stop = true;
  /// A joint whose encoder was found stuck is no longer read: on a loaded leg it is solved from
  /// that sole lying flat (levelSupportJoint()), elsewhere it is taken at its target. False:
  /// the stuck reading stays in use (detect and stop only).
  bool solve_stuck_joints = true;
  /// Implausible readings are bridged by the last safe torques at most this long [s].
  double sensor_hold_time = 0.02;
  /// While the IMU's readings are implausible (NaN, out of range) and the encoders' are good,
  /// the controller goes on with the IMU's last plausible readings at most this long [s]
  /// (sensor_invalid or sensor_out_of_range is still recorded); longer, the readings count as
  /// implausible (torques held, then sensors_lost). 0: no coasting. The fault campaign's bursts
  /// last 0.01-0.2 s.
  double imu_coast_time = 0.2;
  /// The same for the soles' force/torque sensors (both, as one group) [s].
  double force_coast_time = 0.2;
  double max_joint_speed = 30.0;     ///< an encoder rate above this is out of range [rad/s]
  double max_imu_rate = 20.0;        ///< a gyroscope reading above this is out of range [rad/s]
  double max_specific_force = 100;   ///< an accelerometer reading above this (about 10 g) [m/s^2]
  double max_sole_force = 5000.0;    ///< a sole force above this (7 body weights) [N]
  double encoder_stuck_time = 0.02;  ///< an unchanged encoder while moving, this long [s]
  /// A joint moves when its measured or target rate exceeds this [rad/s]: an encoder that
  /// repeats its reading exactly for encoder_stuck_time while the joint turns at 0.05 rad/s has
  /// missed 1 mrad, ten steps of a 16-bit encoder (and ten times the simulated noise). Slow
  /// joints (hip rotation and abduction, ankle inversion: 0.05-0.15 rad/s in a step) count.
  double encoder_moving_speed = 0.05;
  /// A stuck encoder whose reading has changed at every tick this long is read again [s]: it
  /// came back (a glitch of some ms). 0: distrusted for the rest of the walk.
  double encoder_recovery_time = 0.02;
  /// The loaded support sole, seen through the IMU's attitude and the encoders, tilts more than
  /// this from the horizontal [rad] (10 deg: three times the steepest slope walked) ...
  double imu_disagreement = 0.1745;
  double imu_disagreement_time = 0.05;  ///< ... this long [s]
  /// The planner is infeasible in single support this long [s]; 0: never a hazard.
  double planner_infeasible_time = 0.15;
  /// The DCM lies further than this outside the hull of the support and the next sole [m].
  double dcm_margin = 0.05;
  /// The sole that a single support swung must carry touch_down_force this long after the
  /// single support ended, and before the next take-off [s]. Fast steps land late (their swing
  /// sole still 1-2 cm up at the path's end): 0.1 s stopped 18 of 218 walks of the standard
  /// campaign's first 250 cases that complete without a stop (docs/safety.md).
  double touch_down_deadline = 0.3;
  /// A tick's wall time above this overruns [s]. Checked only when the caller reports tick times
  /// (WalkController::reportTickTime(), a real-time loop): simulated walks do not, so that their
  /// outcome does not depend on the machine's load.
  double tick_budget = 0.001;
  double tick_overruns = 5;  ///< so many overruns in a row are a hazard [-]
  /// A joint of a leg carrying the robot (the support leg, both in double support) lies further
  /// than this from its target [rad] ... 0: never a hazard. A drive that cannot deliver its
  /// torque (a reduced limit) lets the body sag through that joint long before the DCM leaves:
  /// a hip abduction at half its limit passes 0.08 rad about 0.3 s into the first single
  /// support. No OP walk of the standard campaign (500 cases) or the robustness set comes
  /// within it; at 0.05 rad a TR walk of a pushing patient in the robustness set stopped.
  double support_tracking_error = 0.08;
  double support_tracking_time = 0.05;  ///< ... this long [s]
  /// Standing before the first step, a loaded sole seen through the IMU's own attitude (before
  /// the estimator's tilt offset levels it) and the encoders tilts more than this from the
  /// horizontal [rad] (1.5 deg: the walk's measured limit; the fault campaign drawn with seed
  /// 21 fell on 5 of its slopes of 1.5-2.1 deg, docs/faults.md; 2 deg until this release) ...
  double max_ground_tilt = 0.026;
  /// ... or its forward axis rises more than this (uphill) [rad]. The sole has 5.7 cm of room
  /// behind its frame and 29 cm ahead, so uphill is the short side: in three fault campaign
  /// draws every uphill walk of 1.42 deg or more fell and every one of 1.38 deg or less
  /// completed (README, "An uphill limit"). 1.35 deg: at 1.4 deg the walks of 1.42 and 1.44 deg
  /// were not caught, their sole's measured rise not above it for 0.2 s in a row.
  double max_uphill_tilt = 0.0236;
  double ground_tilt_time = 0.2;  ///< ... this long [s]
  /// A drive's delivered torque (its reading) lies further than this from every torque it was
  /// asked for over the last kTorqueHistoryTicks ticks, each clamped to its rated limit [N m]
  /// (20 times the reading's noise; a knee at half its rating falls short by 10-40 N m while
  /// it carries the body) ... 0: never a hazard.
  double actuator_deficit = 10.0;
  /// ... this long [s]: a drive that drops out for up to 50 ms is ridden through (the joint PD
  /// takes it up again), a sustained shortfall stops the walk.
  double actuator_deficit_time = 0.05;
  /// A drive reports a torque limit (SensorReadings::joint_torque_limit: a drive derating for
  /// heat, a limit set low) below its rating and below this times the most quasi-static torque
  /// the current and the remaining single supports need of it (supportTorqueNeeds()) [-]: the
  /// walk stops (before its first step when the limit is known at the start). A healthy drive
  /// is never too weak: the nominal walk's commands pass its rating at times (a support knee's
  /// quasi-static need is 130-182 N m of a 200 N m rating) and the joint PD takes up the rest.
  /// 0: never a hazard.
  double drive_capacity_margin = 1.0;
  /// Readings that lag the controller's own clock by two ticks or more (a latency on the
  /// sensor bus; WalkController::compensateLatency()) for longer than this stop the walk [s]:
  /// the joint PD then acts on states 2-5 ms old, which the walk was not validated for (the
  /// fault campaign's 2-3 tick latencies fell in 4 of 32 walks with the eased damping alone).
  /// 0: late readings are compensated and walked on.
  double late_readings_time = 0.1;
  /// The tilt offset the estimator learns to level the loaded support sole (EstimatorData::
  /// imu_offset) turns the IMU's attitude by more than this [rad]: the IMU is biased or drifts
  /// beyond what a walkable floor explains (the start refuses a slope over max_ground_tilt,
  /// 0.035 rad), so the attitude the balance runs on is in doubt. 0: never a hazard.
  double max_imu_offset = 0.05;
  /// ... or turns it by more than this [rad] from where it stood at the first take-off: the
  /// offset levels the floor the walk starts on within a few tenths of a second standing, and
  /// a uniform floor does not change it after; a bias step of the IMU during the walk does (the
  /// fault campaign's 0.03 rad pitch step of case 168 made OP hold a step back for 1.5 s and
  /// fall). 0: only max_imu_offset.
  double max_imu_offset_change = 0.02;
  /// In a double support (and standing), the soles' estimated height difference departs from
  /// the one they are held at by more than this [m] ... : a sole the controller holds on the
  /// ground has left it (the robot rocks from foot to foot or rolls over one sole; measured on
  /// the difference, so that a rising anchor sole shows as much as the other). The late-landing
  /// sole of a fast step is 1-2 cm up (17 mm in the 90th percentile, README); a staggered stance
  /// on a 3 deg slope holds its soles 2 cm apart in height. 0: never a hazard.
  double max_sole_rise = 0.04;
  double sole_rise_time = 0.02;  ///< ... this long [s]
  /// Duration of the stop transfer: from the state at the stop to rest over both soles [s].
  double stop_transfer_time = 0.8;
};

/// The hazards that stop the walk (every hazard but a NaN or out-of-range burst, which the last
/// safe torques bridge until it lasts `sensor_hold_time`).
inline constexpr HazardSet kStoppingHazards =
    ~(bit(Hazard::sensor_invalid) | bit(Hazard::sensor_out_of_range));

/// The hazards that warn of a fall: nothing the controller does can be trusted to stop it. A
/// loaded support sole that the estimate sees tilted past imu_disagreement is either the robot
/// rolling over the sole's edge or an IMU that no longer gives the attitude the balance is
/// estimated with: either way a fall may follow.
inline constexpr HazardSet kFallWarningHazards =
    bit(Hazard::sensors_lost) | bit(Hazard::dcm_unrecoverable) |
    bit(Hazard::imu_odometry_disagreement) | bit(Hazard::sole_rise);

/// Ticks of torque commands a drive's reading is compared with: the reading reports the
/// previous tick's command, a late one (latency, a dropped packet) an older one; 6 covers the
/// controller's largest latency compensation (5 ticks) and one more.
inline constexpr int kTorqueHistoryTicks = 6;

/// The last kTorqueHistoryTicks torque commands, each clamped to the drives' rated limits
/// [N m], one column per tick (a ring; `count` columns filled, the next written at `next`).
struct TorqueCommandHistory {
  Eigen::Matrix<double, 12, kTorqueHistoryTicks> command =
      Eigen::Matrix<double, 12, kTorqueHistoryTicks>::Zero();
  int count = 0;
  int next = 0;
};

/// The detectors' memory (fixed size) and what they found.
struct SafetyMonitorData {
  HazardSet active = 0;             ///< found at this tick
  HazardSet seen = 0;               ///< found at any tick so far
  double implausible_since = -1.0;  ///< first tick of the current implausible burst [s]; < 0 none
  Eigen::Matrix<double, 12, 1> last_joint_position =
      Eigen::Matrix<double, 12, 1>::Constant(std::numeric_limits<double>::quiet_NaN());
  std::array<double, 12> unchanged_since{};  ///< per joint, since when it repeats [s]
  std::array<double, 12> changing_since{};   ///< per joint, since when it changes every tick [s]
  unsigned stuck_encoders = 0;       ///< bit j: joint j's encoder is found stuck (until it is back)
  double disagreement_since = -1.0;  ///< IMU / odometry [s]; < 0 none
  double infeasible_since = -1.0;    ///< planner [s]; < 0 none
  double tracking_since = -1.0;      ///< loaded legs' tracking [s]; < 0 none
  double steep_since = -1.0;         ///< ground tilt at the start [s]; < 0 none
  double deficit_since = -1.0;       ///< a drive's torque deficit [s]; < 0 none
  double late_since = -1.0;          ///< late readings [s]; < 0 none
  double rise_since = -1.0;          ///< a held sole off the ground [s]; < 0 none
  TorqueCommandHistory torque_commands;  ///< what the drives were asked for
  int overruns = 0;                      ///< ticks over budget in a row
  double fall_warning_time = -1.0;       ///< first fall warning [s]; < 0 none
};

/// Resets the monitor to "nothing found, nothing remembered".
void resetSafetyMonitor(SafetyMonitorData& data) noexcept;

/// How one group of readings stands.
enum class ReadingCheck { plausible, non_finite, out_of_range };

/// The IMU's readings alone: finite, and within range (the gyroscope below max_imu_rate, the
/// accelerometer below max_specific_force, the quaternion of norm 0.5 to 1.5)?
ReadingCheck checkImu(const SafetyConfig& config, const SensorReadings& sensors) noexcept;

/// Both soles' force/torque readings alone: finite, and the forces below max_sole_force?
ReadingCheck checkSoles(const SafetyConfig& config, const SensorReadings& sensors) noexcept;

/// The hazard an implausible group records: sensor_invalid (NaN/Inf) or sensor_out_of_range.
Hazard hazardOf(ReadingCheck check) noexcept;

/// Whether every reading is finite (the drives' reported limits: not NaN; +infinity is "none
/// reported") and within range: joint rates below max_joint_speed, the gyroscope below
/// max_imu_rate, the accelerometer below max_specific_force, the sole forces
/// below max_sole_force, the IMU quaternion of norm about 1 (0.5 to 1.5). Adds sensor_invalid or
/// sensor_out_of_range to `data.active`, and sensors_lost once a burst lasts longer than
/// sensor_hold_time (`now` [s]). Cost: a pass over the readings.
bool readingsPlausible(const SafetyConfig& config, const SensorReadings& sensors, double now,
                       SafetyMonitorData& data) noexcept;

/// Stuck encoders: joint j's position reading is exactly the previous tick's for longer than
/// encoder_stuck_time while max(|measured rate_j|, |target rate_j|) > encoder_moving_speed
/// (sets bit j of `stuck_encoders`); a stuck joint's bit is cleared once its reading has
/// differed from the previous tick's at every tick for encoder_recovery_time (when > 0).
/// `target_joint_velocity`: the controller's v* of the joints [rad/s]. Call on plausible ticks.
void checkEncoders(const SafetyConfig& config, const SensorReadings& sensors,
                   const Eigen::Matrix<double, 12, 1>& target_joint_velocity, double now,
                   SafetyMonitorData& data) noexcept;

/// IMU against leg odometry: the tilt of the loaded support sole's estimated z axis from the
/// vertical, acos(R_zz) (R its world rotation, from the IMU attitude and the encoders), above
/// imu_disagreement for longer than imu_disagreement_time.
void checkImuOdometry(const SafetyConfig& config, const Eigen::Matrix3d& support_sole_rotation,
                      bool support_loaded, double now, SafetyMonitorData& data) noexcept;

/// Ground too steep to walk on: before the first step (`standing_at_start`), the loaded sole's
/// tilt from the vertical, acos(R_zz) (R its rotation through the IMU's own attitude and the
/// encoders, without the estimator's tilt offset), above max_ground_tilt, or its rise along the
/// sole's forward axis, asin(R_zx), above max_uphill_tilt, for longer than ground_tilt_time.
void checkGroundTilt(const SafetyConfig& config, const Eigen::Matrix3d& sole_rotation,
                     bool sole_loaded, bool standing_at_start, double now,
                     SafetyMonitorData& data) noexcept;

/// The planner's status in single support: infeasible (no plan) for longer than
/// planner_infeasible_time. Any other status, or double support, resets the count.
void checkPlanner(const SafetyConfig& config, planning::PlanStatus status, bool single_support,
                  double now, SafetyMonitorData& data) noexcept;

/// The DCM `dcm` [m] against `reach`, the convex hull [m] of the support (the support sole, or
/// both soles) and the next step's sole, all world frame: unrecoverable when the DCM lies
/// further than dcm_margin outside it, |xi - proj_hull(xi)| > dcm_margin. The hull, not the
/// box around it: with the feet a step apart, the box takes in corners that no CoP can reach.
/// Cost: O(vertices), at most 8.
void checkDcm(const SafetyConfig& config, const Eigen::Vector2d& dcm, const SupportHull& reach,
              SafetyMonitorData& data) noexcept;

/// The loaded legs' tracking: max_j |q*_j - q_j| [rad] over the six joints of each leg whose bit
/// is set in `loaded_legs` (bit 0 left, bit 1 right), q* the controller's joint targets and q
/// the encoders, above support_tracking_error for longer than support_tracking_time. The swing
/// leg, which the patient moves against the guide, is not checked. Cost: 12 comparisons.
void checkSupportTracking(const SafetyConfig& config,
                          const Eigen::Matrix<double, 12, 1>& target_joint_position,
                          const Eigen::Matrix<double, 12, 1>& joint_position, unsigned loaded_legs,
                          double now, SafetyMonitorData& data) noexcept;
/// Records this tick's torque command `command` [N m], clamped to +-`rated_limit` [N m] (what a
/// healthy drive delivers of it), for checkActuators() on the next ticks.
void recordTorqueCommand(const Eigen::Matrix<double, 12, 1>& command,
                         const Eigen::Matrix<double, 12, 1>& rated_limit,
                         SafetyMonitorData& data) noexcept;

/// Torque deficit of one drive: the distance of its delivered torque `delivered` [N m] from the
/// interval [lowest, highest] of the torques it was asked for [N m],
///   d = max(lowest - delivered, delivered - highest, 0).
double torqueDeficit(double lowest, double highest, double delivered) noexcept;

/// Drives that do not deliver: for some joint j, torqueDeficit() of its reading
/// `delivered_torque`_j against the recorded commands (recordTorqueCommand()) exceeds
/// actuator_deficit for longer than actuator_deficit_time. A drive whose limit has been cut
/// (heat, a fault) saturates below its rating; one that lost power delivers nothing. Needs a
/// recorded command; call on plausible ticks, before recording this tick's. Cost: 12 x
/// kTorqueHistoryTicks comparisons.
void checkActuators(const SafetyConfig& config,
                    const Eigen::Matrix<double, 12, 1>& delivered_torque, double now,
                    SafetyMonitorData& data) noexcept;

/// Drives too weak for the step: for some joint j, `reported_limit`_j (the drives' own limits
/// [N m]) is below `rated_limit`_j (their ratings [N m]) and below drive_capacity_margin x
/// `need`_j (the most the current and remaining single supports need of it [N m], zero for a
/// joint they do not load). A status reading, exact: found at once. Cost: 24 comparisons.
void checkDriveCapacity(const SafetyConfig& config,
                        const Eigen::Matrix<double, 12, 1>& reported_limit,
                        const Eigen::Matrix<double, 12, 1>& rated_limit,
                        const Eigen::Matrix<double, 12, 1>& need, SafetyMonitorData& data) noexcept;

/// A large IMU correction: `offset_angle` (the learned tilt offset's rotation angle [rad])
/// above max_imu_offset, or `offset_change_angle` (its rotation from the offset at the first
/// take-off [rad]; 0 before it) above max_imu_offset_change (when > 0). Found at once: the offset
/// itself moves slowly (at most imu_tilt_correction_max_rate).
void checkImuOffset(const SafetyConfig& config, double offset_angle, double offset_change_angle,
                    SafetyMonitorData& data) noexcept;

/// A held sole leaving the ground in double support: |dz - dz*| > max_sole_rise for longer than
/// sole_rise_time, with dz = z_left - z_right the soles' estimated heights and dz* those they
/// are held at [m] (`now` [s]). `double_support`: false in single support, where nothing is
/// checked and the count starts anew.
void checkSoleRise(const SafetyConfig& config, double height_difference,
                   double held_height_difference, bool double_support, double now,
                   SafetyMonitorData& data) noexcept;

/// Late readings: `late` (this tick's readings lag the controller's clock by two ticks or
/// more) for longer than late_readings_time (0: never).
void checkLateReadings(const SafetyConfig& config, bool late, double now,
                       SafetyMonitorData& data) noexcept;

/// The previous tick's wall time [s]: over tick_budget for tick_overruns ticks in a row.
void checkTickTime(const SafetyConfig& config, double tick_seconds,
                   SafetyMonitorData& data) noexcept;

/// Adds `hazard` to this tick's findings (missed_touch_down, stop_requested: the controller's).
void raise(Hazard hazard, SafetyMonitorData& data) noexcept;

/// Ends a tick: adds this tick's findings to `seen`, and records the first fall warning at
/// `now` [s]. Returns this tick's findings.
HazardSet closeTick(double now, SafetyMonitorData& data) noexcept;

}  // namespace exorehab::control
