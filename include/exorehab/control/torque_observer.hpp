// Generalized-momentum observer of the external joint torques on the swing leg (docs/design.md,
// "Patient torque observer"): what acts on the leg's joints besides the drives, which in single
// support is the patient's muscle torque (plus the joints' own friction, which no model here
// holds). State estimation: it reads the estimate (q, v) and the drives' torque readings only.
#pragma once

#include <Eigen/Core>

#include "exorehab/control/robot_model.hpp"

namespace exorehab::control {

/// Configuration (configs/controller.yaml, `torque_observer`).
struct TorqueObserverConfig {
  bool enabled = true;  ///< runs in every single support (costs a mass matrix per tick)
  /// Feeds the estimate forward into the whole-body torques: the swing leg's extra acceleration
  /// it causes, M_ss^-1 tau_hat, is added to the inverse dynamics' targets and tau_hat taken
  /// off the swing leg's feedforward, so the support leg and the contact wrench carry the
  /// reaction of the patient's swing while the swing leg's own torque is unchanged.
  bool feedforward = false;
  /// K, the observer's gain [1/s]: the estimate follows a torque step as 1 - exp(-K t), and
  /// the encoders' rate noise through the leg's inertia in proportion to K. 25 1/s (40 ms, a
  /// bandwidth of 4 Hz against a swing's 0.9 s) had the smallest error on the patient's hip
  /// torque of 15, 25, 35 and 50 1/s in a 1.2x patient's walk (4.4 N m mean; 50: 5.4).
  double gain = 25.0;
  /// T of fuseBaseVelocity() [s]: below 1 / T the pelvis's linear velocity is the leg
  /// odometry's, above it the accelerometer's integral. The odometry carries the encoders'
  /// rate noise through the support leg, which the leg's rows of M multiply by several kg m
  /// and the observer by K: in a 1.2x patient's walk (K = 50 1/s) the hip's mean error was
  /// 7.6 N m with odometry alone and 5.4 N m with T = 20, 50 or 100 ms (the rest is the swing
  /// leg's own rate noise; without any, 2.5 N m). 0: odometry alone.
  double velocity_fusion_time = 0.02;
};

/// Most velocities the observer's fixed-capacity rows hold (the floating-base model has 18).
inline constexpr int kMaxObserverVelocities = 24;

using ObserverVector = Eigen::Matrix<double, RobotModel::kLegJointCount, 1>;
/// The leg's rows of the mass matrix (6 x nv), stored without the heap.
using ObserverRows = Eigen::Matrix<double, RobotModel::kLegJointCount, Eigen::Dynamic, 0,
                                   RobotModel::kLegJointCount, kMaxObserverVelocities>;

/// What the observer holds between ticks, sized once.
struct TorqueObserverData {
  /// Sizes the buffers for `velocity_size` (nv <= kMaxObserverVelocities). Configuration time;
  /// throws std::invalid_argument beyond the capacity.
  explicit TorqueObserverData(int velocity_size);

  Eigen::MatrixXd mass;        ///< nv x nv scratch: M(q)
  Eigen::VectorXd effects;     ///< nv scratch: h(q, v) = C(q, v) v + g(q)
  ObserverRows previous_rows;  ///< the leg's rows of M at the previous update
  ObserverVector initial_momentum = ObserverVector::Zero();  ///< p(t_0) [N m s]
  ObserverVector integral = ObserverVector::Zero();          ///< int (tau - beta + r) dt [N m s]
  ObserverVector estimate = ObserverVector::Zero();          ///< r, the external torques [N m]
  int leg = -1;          ///< the observed leg (0 left, 1 right); -1 when idle
  bool started = false;  ///< the first update after start has set p(t_0)
  /// fuseBaseVelocity()'s state: the IMU origin's velocity (world) [m/s], once it has one.
  Eigen::Vector3d imu_velocity = Eigen::Vector3d::Zero();
  bool fusing = false;
  Eigen::VectorXd velocity;  ///< nv: the estimate's v with the fused base velocity
};

/// What fuseBaseVelocity() reads, every vector in the world frame but `specific_force`.
struct BaseVelocityInput {
  const Eigen::Vector3d& odometry_velocity;  ///< the pelvis origin's, by leg odometry [m/s]
  const Eigen::Matrix3d& attitude;           ///< the pelvis's (and the IMU's) estimated attitude
  const Eigen::Vector3d& angular_velocity;   ///< the pelvis's, in its frame (the gyro) [rad/s]
  const Eigen::Vector3d& specific_force;     ///< the accelerometer's, IMU frame [m/s^2]
  const Eigen::Vector3d& imu_position;       ///< the IMU's origin in the pelvis frame [m]
};

/// Standard gravity of the accelerometer's model [m/s^2]: it reads f = R^T (a - g).
inline constexpr double kStandardGravity = 9.81;

/// The pelvis origin's linear velocity from the leg odometry and the accelerometer, by a
/// complementary filter on the IMU origin's velocity v_i (world), with r = R r_imu and
/// w = R w_pelvis:
///   v_i <- v_i + (R f + g) dt,  v_i <- v_i + a (v_odo + w x r - v_i),  a = dt / (T + dt),
///   returned v = v_i - w x r,
/// T = config.velocity_fusion_time [s] (0: v_odo itself), dt [s]. The first call starts v_i
/// at the odometry's. O(1), no allocation.
Eigen::Vector3d fuseBaseVelocity(const TorqueObserverConfig& config, const BaseVelocityInput& input,
                                 double dt, TorqueObserverData& data) noexcept;

/// Starts observing the joints of leg `leg` (0 left, 1 right) from zero: at a take-off.
void startTorqueObserver(int leg, TorqueObserverData& data) noexcept;
/// Stops observing (at a touch-down): the estimate goes to zero and the observer idles.
void stopTorqueObserver(TorqueObserverData& data) noexcept;

/// One step of the generalized-momentum observer (De Luca and Mattone 2003) on the rows of the
/// observed leg's joints, with p = (M v)_leg and beta = (h - dM/dt v)_leg:
///   r_k = K (p_k - p_0 - sum_{j=1..k} (tau_j - beta_j + r_{j-1}) dt),
/// so that r' = K (tau_ext - r) for the true dynamics M v' + h = S^T tau + tau_ext + J_c^T f:
/// r follows the external joint torques tau_ext with time constant 1 / K, without
/// accelerations. The leg's rows need no contact force (no contact Jacobian of the support
/// sole has a column on the other leg's joints) and no base acceleration. dM/dt is the
/// difference of the leg's rows of M between updates over `dt`.
/// Inputs: `robot` updated at the estimate (q, v) (the base's position does not matter),
/// `velocity` that v (nv), `joint_torque` the torques the drives delivered over the last period
/// (12, joints' order) [N m], `dt` the time since the last update [s].
/// Cost: one mass matrix and one Newton-Euler pass of `robot`, O(6 nv). No allocation. Does
/// nothing while idle or when dt <= 0; returns false (and keeps the estimate) when an input is
/// not finite.
bool updateTorqueObserver(const TorqueObserverConfig& config, const RobotModel& robot,
                          const Eigen::Ref<const Eigen::VectorXd>& velocity,
                          const Eigen::Matrix<double, 12, 1>& joint_torque, double dt,
                          TorqueObserverData& data) noexcept;

}  // namespace exorehab::control
