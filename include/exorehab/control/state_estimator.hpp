// State estimation from the sensors (docs/design.md, "State estimation"): base orientation from the
// IMU, base position and velocity by leg odometry from the support sole, CoM and its velocity
// from the model, measured CoP from the sole force/torque sensors.
#pragma once

#include <Eigen/Core>
#include <array>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/sensor_readings.hpp"
#include "exorehab/lip/support_polygon.hpp"

namespace exorehab::control {

/// Fixed data of the estimator. Built once from the model at configuration time.
struct EstimatorModel {
  std::array<int, 2> sole_frame{-1, -1};  ///< RobotModel frame ids of left_sole, right_sole
  int pelvis_frame = -1;                  ///< frame id of the pelvis origin
  /// The IMU's origin in the pelvis frame [m] (frame `imu`; zero in a model without one).
  Eigen::Vector3d imu_position = Eigen::Vector3d::Zero();
  double sensor_height = 0.02;  ///< F/T sensor origin above the sole bottom [m]
  double contact_force = 30.0;  ///< vertical force above which a sole is loaded [N]
  /// Time constant of the first-order low-pass on the CoM velocity, c'_f += a (c' - c'_f) with
  /// a = dt / (T + dt) [s]; 0 keeps the raw c' = J_com v (whose noise is the joint-rate noise
  /// through the CoM Jacobian, straight into the DCM).
  double com_velocity_filter_time = 0.0;
  /// Time constant of the complementary attitude filter [s]: the previous attitude turned by
  /// the gyroscope, pulled toward the IMU's attitude by a = dt / (T + dt); 0 takes the IMU's
  /// attitude as it is.
  double imu_orientation_filter_time = 0.0;
  /// Time constant of the IMU attitude's tilt offset learned from the loaded support sole [s]:
  /// a sole carrying load lies flat on the (level) ground, so the tilt the estimate gives it is
  /// the IMU's error (a bias, a drift). 0 = off: the IMU's attitude is trusted as it is.
  double imu_tilt_correction_time = 0.0;
  /// The sole in its own frame [m], and how far inside its edges the support sole's CoP must be
  /// for the tilt offset to learn [m]: a sole whose CoP reaches an edge may be rolling over it
  /// with the whole robot, and levelling it would hide the tilt of a fall.
  lip::SupportPolygon sole;
  double imu_tilt_correction_margin = 0.02;
  double imu_tilt_correction_max_rate = 0.2;  ///< w_max of learnImuTiltOffset [rad/s]
};

/// Builds the estimator's model from a RobotModel (frame ids, sensor height from the distance
/// between the `<side>_ft` and `<side>_sole` frames at q). Throws std::invalid_argument when a
/// frame is missing. Configuration time.
EstimatorModel makeEstimatorModel(RobotModel& model, const Eigen::VectorXd& q);

/// What the estimator believes, refreshed every tick.
struct EstimatedState {
  Eigen::VectorXd q;  ///< 19: pelvis position [m], quaternion, joints [rad]
  Eigen::VectorXd
      v;  ///< 18: pelvis linear velocity (world) [m/s], angular (pelvis) [rad/s], joints
  Eigen::Vector3d com = Eigen::Vector3d::Zero();           ///< [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();  ///< measured CoP in the world, ground plane [m]
  std::array<Eigen::Vector2d, 2> sole_cop{};      ///< each sole's CoP in the world [m]
  std::array<double, 2> normal_force{};           ///< each sole's vertical force [N]
  std::array<bool, 2> loaded{};                   ///< normal force above contact_force
  std::array<FramePlacement, 2> sole{};           ///< sole placements in the world (estimated)
  bool valid = false;                             ///< false when a reading was NaN or Inf
};

/// Working memory of the estimator, sized once.
struct EstimatorData {
  EstimatedState state;
  Eigen::VectorXd q_local;                           ///< q with the pelvis at the origin
  Eigen::MatrixXd jacobian;                          ///< 6 x nv
  Eigen::MatrixXd com_jacobian;                      ///< 3 x nv
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  ///< world position of the support sole [m]
  Side anchor_side = Side::left;
  Eigen::Vector3d raw_com_velocity = Eigen::Vector3d::Zero();       ///< J_com v before the filter
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< pelvis attitude used
  /// World-frame correction of the IMU's attitude, R_imu,corrected = R_offset R_imu: identity
  /// unless imu_tilt_correction_time > 0 (learnImuTiltOffset).
  Eigen::Quaterniond imu_offset = Eigen::Quaterniond::Identity();
  double last_time = -1.0;  ///< sensor time of the previous estimate [s]; < 0: none yet
  /// Bit j: joint j's encoder is not trusted (found stuck). On a leg whose sole was loaded at the
  /// previous estimate, estimate() solves such a joint from that sole's tilt instead
  /// (levelSupportJoint()); elsewhere it keeps the reading it is given.
  unsigned distrusted_joints = 0;
};

/// Sizes the data for `model` and anchors the odometry at the sole `side`, whose world position
/// is `sole_position` [m] (e.g. from the standing posture). Configuration time.
EstimatorData makeEstimatorData(const RobotModel& model, Side side,
                                const Eigen::Vector3d& sole_position);

/// Moves the odometry anchor to `side` (a new support sole), keeping the current estimate of
/// its position. Call at touch-down, after estimate(). No allocation.
void reanchor(EstimatorData& data, Side side) noexcept;

/// The IMU tilt offset's update from a loaded support sole whose estimated orientation is
/// `sole_rotation` (world): with C the smallest rotation taking the sole's normal n onto the
/// world's vertical e_z (angle theta = acos(n . e_z) about a horizontal axis: no yaw),
///   R_offset <- (C^f) R_offset,  f = min(a theta, w_max dt) / theta,  a = dt / (T + dt),
/// a first-order pull (time constant T [s]) of the IMU's corrected attitude toward the one that
/// levels the sole, turning at most w_max = `max_rate` [rad/s]: the offset follows a drift of
/// rate r < w_max within r T, and a large step of the IMU (which the disagreement hazard
/// reports) does not swing the estimated CoM across the sole in a fraction of a second.
/// Cost: a few dozen flops.
void learnImuTiltOffset(const Eigen::Matrix3d& sole_rotation, double dt, double time_constant,
                        double max_rate, Eigen::Quaterniond& imu_offset) noexcept;

/// Gauss-Newton iterations of levelSupportJoint(): from the controller's target, within a few
/// hundredths of a radian of the solution, two iterations of a near-linear 1-D problem leave
/// an error far below the encoder's noise; three bound the cost.
inline constexpr int kLevelingIterations = 3;
/// Below this |a_j x n|^2 the joint hardly tilts the sole and is left as given [-]: the solve
/// divides the attitude's error by |a_j x n|, so 0.25 at most doubles the IMU's noise on the
/// joint. A flat sole's hip rotation (|a_j x n| about 0.015 standing) is not solved.
inline constexpr double kLevelingMinCurvature = 0.25;

/// A distrusted joint j of the leg of `sole_frame`'s sole, solved from that sole lying flat:
/// with n(q) the sole's normal (world, pelvis attitude from the IMU) and a_j the world axis of
/// joint j (the angular rows of the sole's Jacobian), Gauss-Newton on e(q_j) = n(q) - e_z,
///   q_j <- q_j - (g . e) / (g . g),  g = a_j x n,
/// kLevelingIterations times from the given q_j (a joint that hardly tilts the sole,
/// |g|^2 < kLevelingMinCurvature, is left as given). Leaves `model` updated at the q before the
/// last step (update it at the returned q before use). Cost: one position-level update and one
/// Jacobian per iteration. No allocation.
void levelSupportJoint(RobotModel& model, int sole_frame, int joint, Eigen::VectorXd& q,
                       Eigen::MatrixXd& jacobian) noexcept;

/// One tick: base orientation from the IMU quaternion (times the learned tilt offset); joints from
/// the encoders; base position p_b = p_anchor - p_sole(q with the pelvis at the origin); base
/// velocity from the support sole at rest, J_sole,lin v = 0 with the IMU's angular velocity; CoM
/// and c' = J_com v from the model; each sole's CoP from its wrench,
///   p_x = (-tau_y - h f_x) / f_z,  p_y = (tau_x - h f_y) / f_z  (h: sensor height),
/// mapped to the world and averaged by normal force. With com_velocity_filter_time T > 0, c'
/// is low-passed over the sensor-time steps (the first estimate starts the filter at J_com v). A
/// non-finite reading leaves the previous estimate in place with valid = false. No allocation.
/// Cost: one position-level model update.
bool estimate(const EstimatorModel& estimator, RobotModel& model, const SensorReadings& sensors,
              EstimatorData& data) noexcept;

}  // namespace exorehab::control
