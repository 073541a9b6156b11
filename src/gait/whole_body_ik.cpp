// Whole-body inverse kinematics by damped Gauss-Newton.
#include "exorehab/gait/whole_body_ik.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace exorehab::gait {
namespace {

// Rotation vector of R_target R^T (world frame) [rad].
Eigen::Vector3d rotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd delta(target * current.transpose());
  return delta.angle() * delta.axis();
}

int requireFrame(const control::RobotModel& model, const char* name) {
  const int id = model.frameId(name);
  if (id < 0) {
    throw std::invalid_argument(std::string("gait IK: the model has no frame '") + name + "'");
  }
  return id;
}

}  // namespace

WholeBodyIk::WholeBodyIk(control::RobotModel& model, const IkParameters& parameters)
    : model_(model), parameters_(parameters) {
  if (model.velocitySize() != kTaskSize || model.configurationSize() != kTaskSize + 1) {
    throw std::invalid_argument("gait IK: expected a model with nq 19 and nv 18, got nq " +
                                std::to_string(model.configurationSize()) + ", nv " +
                                std::to_string(model.velocitySize()));
  }
  pelvis_ = requireFrame(model, "pelvis");
  left_sole_ = requireFrame(model, "left_sole");
  right_sole_ = requireFrame(model, "right_sole");
  step_ = Eigen::VectorXd::Zero(kTaskSize);
  error_ = Eigen::VectorXd::Zero(kTaskSize);
  jacobian_ = Eigen::MatrixXd::Zero(kTaskSize, kTaskSize);
  frame_jacobian_ = Eigen::MatrixXd::Zero(6, kTaskSize);
  normal_matrix_ = Eigen::MatrixXd::Zero(kTaskSize, kTaskSize);
}

void WholeBodyIk::computeJacobian() noexcept {
  model_.centerOfMassJacobian(jacobian_.middleRows(0, 3));
  model_.frameJacobian(left_sole_, frame_jacobian_);
  jacobian_.middleRows(3, 6) = frame_jacobian_;
  model_.frameJacobian(right_sole_, frame_jacobian_);
  jacobian_.middleRows(9, 6) = frame_jacobian_;
  model_.frameJacobian(pelvis_, frame_jacobian_);
  jacobian_.middleRows(15, 3) = frame_jacobian_.bottomRows(3);
}

void WholeBodyIk::computeTask(const IkTargets& targets) noexcept {
  const control::FramePlacement left = model_.framePlacement(left_sole_);
  const control::FramePlacement right = model_.framePlacement(right_sole_);
  const control::FramePlacement pelvis = model_.framePlacement(pelvis_);
  error_.segment<3>(0) = targets.com - model_.centerOfMass();
  error_.segment<3>(3) = targets.left_sole - left.position;
  error_.segment<3>(6) = rotationError(targets.sole_rotation, left.rotation);
  error_.segment<3>(9) = targets.right_sole - right.position;
  error_.segment<3>(12) = rotationError(targets.sole_rotation, right.rotation);
  error_.segment<3>(15) = rotationError(targets.pelvis_rotation, pelvis.rotation);
  computeJacobian();
}

IkResult WholeBodyIk::solve(const IkTargets& targets, Eigen::Ref<Eigen::VectorXd> q) noexcept {
  IkResult result;
  for (int iteration = 0;; ++iteration) {
    model_.updateKinematics(q);  // positions only: the IK needs no velocity stage
    computeTask(targets);
    result.error = error_.cwiseAbs().maxCoeff();
    result.iterations = iteration;
    if (!(result.error > parameters_.tolerance)) {
      result.converged = result.error == result.error;  // false on NaN
      return result;
    }
    if (iteration == parameters_.max_iterations) return result;
    normal_matrix_.noalias() = jacobian_.transpose() * jacobian_;
    normal_matrix_.diagonal().array() += parameters_.damping;
    step_.noalias() = jacobian_.transpose() * error_;
    cholesky_.compute(normal_matrix_);
    cholesky_.solveInPlace(step_);
    model_.integrate(q, step_, 1.0, q);
  }
}

void WholeBodyIk::velocity(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const IkTargetVelocities& rates,
                           Eigen::Ref<Eigen::VectorXd> v) noexcept {
  model_.updateKinematics(q);  // positions only: the IK needs no velocity stage
  computeJacobian();
  velocityAtSolution(rates, v);
}

void WholeBodyIk::velocityAtSolution(const IkTargetVelocities& rates,
                                     Eigen::Ref<Eigen::VectorXd> v) noexcept {
  error_.setZero();
  error_.segment<3>(0) = rates.com;
  error_.segment<3>(3) = rates.left_sole;
  error_.segment<3>(9) = rates.right_sole;
  lu_.compute(jacobian_);
  step_ = lu_.solve(error_);
  v = step_;
}

double WholeBodyIk::taskError(const IkTargets& targets,
                              const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  model_.updateKinematics(q);  // positions only: the IK needs no velocity stage
  computeTask(targets);
  return error_.cwiseAbs().maxCoeff();
}

}  // namespace exorehab::gait
