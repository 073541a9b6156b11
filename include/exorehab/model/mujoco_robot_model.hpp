// RobotModel of the plant (docs/design.md, "The plant") computed by MuJoCo, on its own
// mjModel/mjData: the controller's belief about the robot, independent of any simulator instance
// (the simulated plant may be built from other parameters, e.g. a heavier patient).
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/model_parameters.hpp"

namespace exorehab::model {

/// RobotModel on MuJoCo. Frames are the model's sites (see mjcf.hpp): frameId("left_sole") is
/// the MuJoCo site id. Construction allocates every buffer; update() and the queries then run
/// without heap allocation and without exceptions.
class MujocoRobotModel final : public control::RobotModel {
 public:
  /// Generates the MJCF of `parameters` and compiles it. Throws std::invalid_argument (bad
  /// parameter) or std::runtime_error (MuJoCo refused the model).
  explicit MujocoRobotModel(const ModelParameters& parameters);

  /// Takes over an already compiled model (e.g. from loadMjcfFile). It must have a free joint
  /// on the pelvis followed by the 12 leg hinges (nq 19, nv 18); throws std::invalid_argument
  /// otherwise.
  explicit MujocoRobotModel(MjModelPtr model);

  MujocoRobotModel(const MujocoRobotModel&) = delete;
  MujocoRobotModel& operator=(const MujocoRobotModel&) = delete;
  ~MujocoRobotModel() override = default;

  int configurationSize() const noexcept override;
  int velocitySize() const noexcept override;

  /// MuJoCo site id of `name`, or -1. Configuration time (builds a string).
  int frameId(std::string_view name) const override;

  /// Forward kinematics (mj_kinematics, mj_comPos), whole-body CoM and its Jacobian, and the
  /// velocity stage (mj_comVel). q has 19 entries, v 18. The mass matrix and the nonlinear
  /// effects are computed when first asked for. Cost: about 5 us, O(nbody + nv).
  void update(const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& v) noexcept override;

  /// mj_kinematics and mj_comPos at q; the CoM Jacobian when asked. Velocity-dependent
  /// queries then refer to (q, 0).
  void updateKinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept override;

  /// Site placement at the last update(). O(1).
  control::FramePlacement framePlacement(int frame) const noexcept override;

  /// 6 x 18 site Jacobian (linear; angular, world-aligned) at the last update() (mj_jacSite,
  /// O(nv depth)). `jacobian` must be 6 x 18.
  void frameJacobian(int frame, Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept override;

  /// Whole-body CoM [m] at the last update(). O(1).
  Eigen::Vector3d centerOfMass() const noexcept override;

  /// 3 x 18 CoM Jacobian at the last update(), from MuJoCo's motion subspaces cdof and subtree
  /// CoMs: column j = m_sub(b_j) / m (lin_j + ang_j x (c_sub(b_j) - c)). O(nv).
  void centerOfMassJacobian(Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept override;

  /// 18 x 18 mass matrix at the last update(). Includes the joints' armature. The first call
  /// after an update costs mj_crb + mj_fullM, O(nv^2); later ones a copy.
  void massMatrix(Eigen::Ref<Eigen::MatrixXd> mass) const noexcept override;

  /// Coriolis, centrifugal and gravity forces at the last update() (mj_rne with zero
  /// acceleration, on the first call after an update). O(nv).
  void nonlinearEffects(Eigen::Ref<Eigen::VectorXd> effects) const noexcept override;

  /// M(q) a + h(q, v) at the last update(), by recursive Newton-Euler (mj_rne with qacc = a)
  /// plus the joints' armature times a, without forming M. O(nv).
  void inverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                       Eigen::Ref<Eigen::VectorXd> effort) const noexcept override;

  /// Sum of MuJoCo's body masses [kg].
  double totalMass() const noexcept override;
  /// The upper bound of actuator `joint`'s ctrlrange (gear 1: the joint torque) [N m].
  double jointTorqueLimit(int joint) const noexcept override;

  /// q_out = q (+) v dt (mj_integratePos: quaternion exponential for the free joint).
  void integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                 Eigen::Ref<Eigen::VectorXd> q_out) const noexcept override;

  /// The compiled model (read-only), for tests and tools.
  const mjModel& mujocoModel() const noexcept { return *model_; }

 private:
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  MjModelPtr model_;
  MjDataPtr data_;
  int root_body_ = 1;  ///< pelvis body id: its subtree is the whole robot
  double total_mass_ = 0.0;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
  void computeCenterOfMassJacobian() const noexcept;
  void ensureVelocityStage() const noexcept;

  mutable RowMajorMatrix com_jacobian_;  ///< 3 x nv, computed on demand after updateKinematics
  mutable bool com_jacobian_valid_ = false;
  mutable bool velocity_stage_valid_ = false;  ///< mj_comVel current
  mutable RowMajorMatrix mass_matrix_;         ///< nv x nv, on demand
  mutable bool mass_matrix_valid_ = false;
  mutable Eigen::VectorXd nonlinear_effects_;  ///< nv: Coriolis, centrifugal, gravity
  mutable bool nonlinear_effects_valid_ = false;
  mutable Eigen::VectorXd inverse_dynamics_;  ///< nv scratch of inverseDynamics
  mutable RowMajorMatrix linear_jacobian_;    ///< 3 x nv scratch of frameJacobian
  mutable RowMajorMatrix angular_jacobian_;   ///< 3 x nv scratch of frameJacobian
};

}  // namespace exorehab::model
