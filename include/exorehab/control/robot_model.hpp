// The controller's view of the robot's kinematics and inertia. Eigen only: the MuJoCo
// implementation lives in model/, so the control code never sees a simulator.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string_view>

namespace exorehab::control {

/// Placement of a frame in the world: position [m] and orientation (rotation matrix).
struct FramePlacement {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

/// Kinematics and inertia of the patient-exoskeleton for a given configuration.
///
/// Conventions (those of MuJoCo's free joint, so that q and v come straight from a simulator or
/// an estimator): q = (pelvis position [m] (3), pelvis quaternion w,x,y,z (4), 12 joint angles
/// [rad]); v = (pelvis linear velocity in the world [m/s] (3), pelvis angular velocity in the
/// pelvis frame [rad/s] (3), 12 joint rates [rad/s]). Joint order, per leg, left leg first:
/// hip flexion, hip abduction, hip rotation, knee, ankle flexion, ankle inversion.
/// Jacobians map v to world-aligned velocities: rows (linear [m/s]; angular [rad/s]).
///
/// update() computes everything for one (q, v); the queries then read from preallocated data.
/// After construction, no method allocates (frameId excepted: configuration time).
class RobotModel {
 public:
  virtual ~RobotModel() = default;

  static constexpr int kJointCount = 12;
  static constexpr int kLegJointCount = 6;        ///< joints of one leg
  static constexpr int kBaseCoordinateCount = 7;  ///< q: pelvis position (3), quaternion (4)
  static constexpr int kBaseVelocityCount = 6;    ///< v: pelvis linear (3), angular (3)
  static constexpr int kFrameRowCount = 6;  ///< rows of a frame Jacobian: linear (3), angular (3)

  /// Size of q (19) and of v (18).
  virtual int configurationSize() const noexcept = 0;
  virtual int velocitySize() const noexcept = 0;

  /// Index of a named frame ("pelvis", "left_sole", "right_sole", ...), or -1. Configuration time.
  virtual int frameId(std::string_view name) const = 0;

  /// Computes kinematics at q, v; dynamic quantities follow from it. Cost: one forward
  /// kinematics pass.
  virtual void update(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& v) noexcept = 0;

  /// The position-level part of update() only: frame placements and Jacobians, CoM and its
  /// Jacobian at q, as update(q, 0) for the velocity-dependent queries. For estimators, which
  /// need no dynamics. Cost: at most that of update().
  virtual void updateKinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept = 0;

  /// Placement of frame `frame` at the last update().
  virtual FramePlacement framePlacement(int frame) const noexcept = 0;

  /// 6 x nv Jacobian of frame `frame` (rows: linear, angular; world-aligned) at the last update().
  virtual void frameJacobian(int frame, Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept = 0;

  /// Whole-body centre of mass [m] at the last update().
  virtual Eigen::Vector3d centerOfMass() const noexcept = 0;

  /// 3 x nv Jacobian of the whole-body centre of mass at the last update().
  virtual void centerOfMassJacobian(Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept = 0;

  /// nv x nv joint-space mass matrix M(q) [kg, kg m, kg m^2] at the last update().
  virtual void massMatrix(Eigen::Ref<Eigen::MatrixXd> mass) const noexcept = 0;

  /// Nonlinear effects h(q, v) of M(q) v' + h(q, v) = tau (Coriolis, centrifugal, gravity;
  /// passive joint damping excluded) at the last update() [N, N m], size nv.
  virtual void nonlinearEffects(Eigen::Ref<Eigen::VectorXd> effects) const noexcept = 0;

  /// Inverse dynamics at the last update(): effort = M(q) a + h(q, v) [N, N m] for the
  /// generalized acceleration a (size nv), without forming M. What a whole-body feedforward
  /// needs; cheaper than massMatrix() and nonlinearEffects() together.
  virtual void inverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                               Eigen::Ref<Eigen::VectorXd> effort) const noexcept = 0;

  /// Total mass [kg].
  virtual double totalMass() const noexcept = 0;

  /// Rated torque limit of joint `joint`'s drive (0..11, the joints' order) [N m]: what the
  /// drive delivers at most when healthy. Infinite (the default) when the model has none.
  virtual double jointTorqueLimit(int joint) const noexcept {
    (void)joint;
    return std::numeric_limits<double>::infinity();
  }

  /// q_out = q (+) v dt: integrates a velocity on the configuration manifold (quaternion
  /// included). q_out may alias q.
  virtual void integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                         Eigen::Ref<Eigen::VectorXd> q_out) const noexcept = 0;
};

}  // namespace exorehab::control
