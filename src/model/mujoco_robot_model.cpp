#include "exorehab/model/mujoco_robot_model.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace exorehab::model {
namespace {

constexpr int kConfigurationSize = 7 + control::RobotModel::kJointCount;
constexpr int kVelocitySize = 6 + control::RobotModel::kJointCount;

}  // namespace

MujocoRobotModel::MujocoRobotModel(const ModelParameters& parameters)
    : MujocoRobotModel(loadMjcfString(generateMjcf(parameters, ModelUse::simulation))) {}

MujocoRobotModel::MujocoRobotModel(MjModelPtr model) : model_(std::move(model)) {
  if (!model_) throw std::invalid_argument("MujocoRobotModel: null model");
  const mjModel& m = *model_;
  if (m.nq != kConfigurationSize || m.nv != kVelocitySize || m.njnt < 1 ||
      m.jnt_type[0] != mjJNT_FREE) {
    throw std::invalid_argument(
        "MujocoRobotModel: expected a free pelvis and 12 hinges (nq 19, nv 18), got nq " +
        std::to_string(m.nq) + ", nv " + std::to_string(m.nv));
  }
  root_body_ = m.jnt_bodyid[0];
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw std::runtime_error("MujocoRobotModel: mj_makeData failed");
  total_mass_ = m.body_subtreemass[root_body_];
  com_jacobian_ = RowMajorMatrix::Zero(3, m.nv);
  mass_matrix_ = RowMajorMatrix::Zero(m.nv, m.nv);
  nonlinear_effects_ = Eigen::VectorXd::Zero(m.nv);
  inverse_dynamics_ = Eigen::VectorXd::Zero(m.nv);
  linear_jacobian_ = RowMajorMatrix::Zero(3, m.nv);
  angular_jacobian_ = RowMajorMatrix::Zero(3, m.nv);
  // A first pass at the model's default configuration, so that queries before the first
  // update() return consistent numbers.
  update(Eigen::Map<const Eigen::VectorXd>(m.qpos0, m.nq), Eigen::VectorXd::Zero(m.nv));
}

int MujocoRobotModel::configurationSize() const noexcept {
  return model_->nq;
}

int MujocoRobotModel::velocitySize() const noexcept {
  return model_->nv;
}

int MujocoRobotModel::frameId(std::string_view name) const {
  return mj_name2id(model_.get(), mjOBJ_SITE, std::string(name).c_str());
}

void MujocoRobotModel::update(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& v) noexcept {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = q;
  Eigen::Map<Eigen::VectorXd>(d->qvel, m->nv) = v;
  mj_kinematics(m, d);
  mj_comPos(m, d);
  com_ = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * root_body_);
  computeCenterOfMassJacobian();
  mj_comVel(m, d);
  velocity_stage_valid_ = true;
  // The mass matrix and h(q, v) are computed when asked: the controller's tick needs only
  // M a + h, which inverseDynamics() gets in one O(nv) Newton-Euler pass.
  mass_matrix_valid_ = false;
  nonlinear_effects_valid_ = false;
}

void MujocoRobotModel::computeCenterOfMassJacobian() const noexcept {
  // cdof_j = (angular; linear) motion of dof j at the root's subtree CoM c_0, world-aligned.
  // Dof j moves every body of the subtree of its body b_j rigidly, so its column is
  //   J_com[:, j] = m_sub(b_j) / m (linear_j + angular_j x (c_sub(b_j) - c_0)),
  // O(nv) where mj_jacSubtreeCom costs a Jacobian per body.
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  const Eigen::Map<const Eigen::Vector3d> root_com(d->subtree_com + 3 * root_body_);
  for (int j = 0; j < m->nv; ++j) {
    const int body = m->dof_bodyid[j];
    const Eigen::Map<const Eigen::Vector3d> angular(d->cdof + 6 * j);
    const Eigen::Map<const Eigen::Vector3d> linear(d->cdof + 6 * j + 3);
    const Eigen::Map<const Eigen::Vector3d> subtree_com(d->subtree_com + 3 * body);
    com_jacobian_.col(j) = (m->body_subtreemass[body] / total_mass_) *
                           (linear + angular.cross(subtree_com - root_com));
  }
  com_jacobian_valid_ = true;
}

void MujocoRobotModel::updateKinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = q;
  mj_kinematics(m, d);
  mj_comPos(m, d);
  com_ = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * root_body_);
  com_jacobian_valid_ = false;  // computed on demand: the estimator's first pass needs none
  velocity_stage_valid_ = false;
  mass_matrix_valid_ = false;
  nonlinear_effects_valid_ = false;
}

void MujocoRobotModel::ensureVelocityStage() const noexcept {
  if (velocity_stage_valid_) return;
  // After updateKinematics(): the velocity-dependent quantities are those of (q, 0).
  mju_zero(data_->qvel, model_->nv);
  mj_comVel(model_.get(), data_.get());
  velocity_stage_valid_ = true;
}

void MujocoRobotModel::nonlinearEffects(Eigen::Ref<Eigen::VectorXd> effects) const noexcept {
  ensureVelocityStage();
  if (!nonlinear_effects_valid_) {
    mj_rne(model_.get(), data_.get(), 0, nonlinear_effects_.data());
    nonlinear_effects_valid_ = true;
  }
  effects = nonlinear_effects_;
}

void MujocoRobotModel::inverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& acceleration,
                                       Eigen::Ref<Eigen::VectorXd> effort) const noexcept {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  ensureVelocityStage();
  Eigen::Map<Eigen::VectorXd>(d->qacc, m->nv) = acceleration;
  mj_rne(m, d, 1, inverse_dynamics_.data());
  // mj_rne is the rigid bodies only; the rotors' reflected inertia is MuJoCo's armature, a
  // diagonal term of M (mj_crb adds it to qM).
  effort = inverse_dynamics_ +
           Eigen::Map<const Eigen::VectorXd>(m->dof_armature, m->nv).cwiseProduct(acceleration);
}

control::FramePlacement MujocoRobotModel::framePlacement(int frame) const noexcept {
  control::FramePlacement placement;
  const mjData* d = data_.get();
  placement.position = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * frame);
  placement.rotation =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->site_xmat + 9 * frame);
  return placement;
}

void MujocoRobotModel::frameJacobian(int frame,
                                     Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept {
  mj_jacSite(model_.get(), data_.get(), linear_jacobian_.data(), angular_jacobian_.data(), frame);
  jacobian.topRows<3>() = linear_jacobian_;
  jacobian.bottomRows<3>() = angular_jacobian_;
}

Eigen::Vector3d MujocoRobotModel::centerOfMass() const noexcept {
  return com_;
}

void MujocoRobotModel::centerOfMassJacobian(Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept {
  if (!com_jacobian_valid_) computeCenterOfMassJacobian();  // after updateKinematics()
  jacobian = com_jacobian_;
}

void MujocoRobotModel::massMatrix(Eigen::Ref<Eigen::MatrixXd> mass) const noexcept {
  if (!mass_matrix_valid_) {
    mj_crb(model_.get(), data_.get());
    mj_fullM(model_.get(), mass_matrix_.data(), data_->qM);
    mass_matrix_valid_ = true;
  }
  mass = mass_matrix_;
}

double MujocoRobotModel::jointTorqueLimit(int joint) const noexcept {
  const mjModel* m = model_.get();
  if (joint < 0 || joint >= m->nu || !m->actuator_ctrllimited[joint]) {
    return std::numeric_limits<double>::infinity();
  }
  return m->actuator_ctrlrange[2 * joint + 1];
}

double MujocoRobotModel::totalMass() const noexcept {
  return total_mass_;
}

void MujocoRobotModel::integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                                 Eigen::Ref<Eigen::VectorXd> q_out) const noexcept {
  if (q_out.data() != q.data()) q_out = q;
  mj_integratePos(model_.get(), q_out.data(), v.data(), dt);
}

}  // namespace exorehab::model
