// RobotModel of SYSTEM.md section 2 computed by MuJoCo, on its own mjModel/mjData: the
// controller's belief about the robot, independent of any simulator instance (the simulated
// plant may be built from other parameters, e.g. a heavier patient).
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

  /// Forward kinematics (mj_kinematics, mj_comPos), composite rigid bodies and the dense mass
  /// matrix (mj_crb, mj_fullM, rotor armature included), whole-body CoM and its Jacobian
  /// (mj_jacSubtreeCom). q has 19 entries, v 18 (v is stored; kinematics depend on q only).
  /// Cost: about 10 us (O(nbody nv) for the CoM Jacobian, O(nv^2) for the mass matrix).
  void update(const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& v) noexcept override;

  /// mj_kinematics, mj_comPos and the CoM Jacobian only (no mass matrix, no bias forces).
  void updateKinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept override;

  /// Site placement at the last update(). O(1).
  control::FramePlacement framePlacement(int frame) const noexcept override;

  /// 6 x 18 site Jacobian (linear; angular, world-aligned) at the last update() (mj_jacSite,
  /// O(nv depth)). `jacobian` must be 6 x 18.
  void frameJacobian(int frame, Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept override;

  /// Whole-body CoM [m] at the last update(). O(1).
  Eigen::Vector3d centerOfMass() const noexcept override;

  /// 3 x 18 CoM Jacobian at the last update() (a copy of the one update() computed).
  void centerOfMassJacobian(Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept override;

  /// 18 x 18 mass matrix at the last update() (a copy). Includes the joints' armature.
  void massMatrix(Eigen::Ref<Eigen::MatrixXd> mass) const noexcept override;

  /// Coriolis, centrifugal and gravity forces at the last update() (mj_comVel + mj_rne with
  /// zero acceleration, computed in update()). A copy, O(nv).
  void nonlinearEffects(Eigen::Ref<Eigen::VectorXd> effects) const noexcept override;

  /// Sum of MuJoCo's body masses [kg].
  double totalMass() const noexcept override;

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
  Eigen::VectorXd velocity_;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
  mutable RowMajorMatrix com_jacobian_;  ///< 3 x nv, computed on demand after updateKinematics
  mutable bool com_jacobian_valid_ = false;
  RowMajorMatrix mass_matrix_;               ///< nv x nv
  Eigen::VectorXd nonlinear_effects_;        ///< nv: Coriolis, centrifugal, gravity
  mutable RowMajorMatrix linear_jacobian_;   ///< 3 x nv scratch of frameJacobian
  mutable RowMajorMatrix angular_jacobian_;  ///< 3 x nv scratch of frameJacobian
};

}  // namespace exorehab::model
