// Whole-body inverse kinematics of the nominal gait (docs/design.md, "Gait") on the RobotModel
// interface: CoM position, both sole placements and the pelvis orientation -> configuration q.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/gait/gait_parameters.hpp"

namespace exorehab::gait {

/// What the configuration must realise. Soles are flat and world-aligned (x forward).
struct IkTargets {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();         ///< whole-body CoM [m]
  Eigen::Vector3d left_sole = Eigen::Vector3d::Zero();   ///< site left_sole [m]
  Eigen::Vector3d right_sole = Eigen::Vector3d::Zero();  ///< site right_sole [m]
  Eigen::Matrix3d sole_rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d pelvis_rotation = Eigen::Matrix3d::Identity();  ///< level pelvis
};

/// Their time derivatives, for the joint velocities.
struct IkTargetVelocities {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();         ///< [m/s]
  Eigen::Vector3d left_sole = Eigen::Vector3d::Zero();   ///< [m/s] (soles do not rotate)
  Eigen::Vector3d right_sole = Eigen::Vector3d::Zero();  ///< [m/s]
};

/// Outcome of one solve.
struct IkResult {
  bool converged = false;
  int iterations = 0;
  double error = 0.0;  ///< largest task error component at the returned q [m, rad]
};

/// The 18 task equations e(q) = 0 in the 18 velocity coordinates (floating base included):
/// rows 0-2 CoM, 3-8 left sole (position; rotation), 9-14 right sole, 15-17 pelvis rotation;
/// a square system, solved by damped Gauss-Newton (Levenberg-Marquardt),
///   dv = (J^T J + lambda I)^-1 J^T e,   q <- q (+) dv,
/// with rotation errors log(R_target R^T) in the world frame (the Jacobians' angular rows).
/// Warm-started from the q given, which is what makes sample-to-sample solves take 1-3
/// iterations. Buffers are sized at construction; solve() does not allocate.
class WholeBodyIk {
 public:
  static constexpr int kTaskSize = 18;

  /// Binds to `model` (kept by reference; it must outlive this object). Throws
  /// std::invalid_argument if the model lacks the frames pelvis, left_sole or right_sole, or
  /// its velocity size is not 18.
  WholeBodyIk(control::RobotModel& model, const IkParameters& parameters);

  /// Moves q (19 entries, in/out: the warm start) to realise `targets`. At most
  /// parameters.max_iterations iterations, each one model update and an 18 x 18 solve.
  IkResult solve(const IkTargets& targets, Eigen::Ref<Eigen::VectorXd> q) noexcept;

  /// Generalised velocity v (18) realising the target velocities at q (pelvis rotation rate
  /// zero): J v = e_dot. One model update and one 18 x 18 solve.
  void velocity(const Eigen::Ref<const Eigen::VectorXd>& q, const IkTargetVelocities& rates,
                Eigen::Ref<Eigen::VectorXd> v) noexcept;

  /// velocity() at the configuration the last solve() returned, on the Jacobian that solve()
  /// computed there (the same numbers without a second model update): one 18 x 18 solve.
  /// Call it right after solve(), before anything else updates the model.
  void velocityAtSolution(const IkTargetVelocities& rates, Eigen::Ref<Eigen::VectorXd> v) noexcept;

  /// Largest task error component [m, rad] and its task vector at q (one model update).
  double taskError(const IkTargets& targets, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

 private:
  void computeTask(const IkTargets& targets) noexcept;  // error_ and jacobian_ at the last update
  void computeJacobian() noexcept;

  control::RobotModel& model_;
  IkParameters parameters_;
  int pelvis_ = -1;
  int left_sole_ = -1;
  int right_sole_ = -1;
  Eigen::VectorXd step_;
  Eigen::VectorXd error_;
  Eigen::MatrixXd jacobian_;
  Eigen::MatrixXd frame_jacobian_;
  Eigen::MatrixXd normal_matrix_;
  Eigen::LLT<Eigen::MatrixXd> cholesky_{kTaskSize};
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_{kTaskSize};
};

}  // namespace exorehab::gait
