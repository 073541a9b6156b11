// MujocoRobotModel: Jacobians against finite differences of its own positions, mass matrix
// symmetric positive definite and equal to MuJoCo's, no heap allocation per call.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <random>

#include "exorehab/control/drive_capacity.hpp"
#include "exorehab/control/state_estimator.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"
#include "exorehab/model/standing_posture.hpp"

#include "allocation_counter.hpp"

namespace {

using exorehab::model::ModelParameters;
using exorehab::model::MujocoRobotModel;

constexpr double kStep = 1e-6;  // finite-difference step [rad or m]

// A random configuration around the standing posture: pelvis moved and rotated, joints
// perturbed by up to +-0.4 rad (within the limits of the default model).
Eigen::VectorXd randomConfiguration(const ModelParameters& p, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q = exorehab::model::standingConfiguration(p);
  for (int i = 0; i < 3; ++i) q(i) += 0.3 * u(rng);
  Eigen::Quaterniond r(
      Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
  q.segment<4>(3) << r.w(), r.x(), r.y(), r.z();
  for (int i = 7; i < 19; ++i) q(i) += 0.4 * u(rng);
  return q;
}

Eigen::Vector3d rotationLog(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

class RobotModelTest : public ::testing::Test {
 protected:
  ModelParameters parameters_;
  MujocoRobotModel robot_{parameters_};
  Eigen::VectorXd zero_velocity_ = Eigen::VectorXd::Zero(18);
};

TEST_F(RobotModelTest, SizesAndFrames) {
  EXPECT_EQ(robot_.configurationSize(), 19);
  EXPECT_EQ(robot_.velocitySize(), 18);
  for (const char* frame :
       {"pelvis", "left_sole", "right_sole", "left_ankle", "right_ankle", "imu"}) {
    EXPECT_GE(robot_.frameId(frame), 0) << frame;
  }
  EXPECT_EQ(robot_.frameId("elbow"), -1);
  EXPECT_NEAR(robot_.totalMass(), 74.8 + 75.0, 1e-9);
}

TEST_F(RobotModelTest, PelvisFrameIsTheFloatingBase) {
  std::mt19937 rng(1);
  const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
  robot_.update(q, zero_velocity_);
  const auto pelvis = robot_.framePlacement(robot_.frameId("pelvis"));
  EXPECT_LT((pelvis.position - q.head<3>()).norm(), 1e-12);
  const Eigen::Quaterniond r(q(3), q(4), q(5), q(6));
  EXPECT_LT((pelvis.rotation - r.toRotationMatrix()).norm(), 1e-12);
}

TEST_F(RobotModelTest, FrameJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(2);
  Eigen::MatrixXd jacobian(6, 18);
  Eigen::VectorXd q_plus(19), q_minus(19);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
    for (const char* name : {"pelvis", "left_sole", "right_sole", "left_ankle", "imu"}) {
      const int frame = robot_.frameId(name);
      robot_.update(q, zero_velocity_);
      robot_.frameJacobian(frame, jacobian);
      for (int k = 0; k < 18; ++k) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(18, k);
        robot_.integrate(q, e, kStep, q_plus);
        robot_.integrate(q, e, -kStep, q_minus);
        robot_.update(q_plus, zero_velocity_);
        const auto plus = robot_.framePlacement(frame);
        robot_.update(q_minus, zero_velocity_);
        const auto minus = robot_.framePlacement(frame);
        const Eigen::Vector3d linear = (plus.position - minus.position) / (2 * kStep);
        const Eigen::Vector3d angular =
            rotationLog(plus.rotation * minus.rotation.transpose()) / (2 * kStep);
        EXPECT_LT((jacobian.col(k).head<3>() - linear).norm(), 1e-6) << name << " column " << k;
        EXPECT_LT((jacobian.col(k).tail<3>() - angular).norm(), 1e-6) << name << " column " << k;
      }
    }
  }
}

TEST_F(RobotModelTest, CenterOfMassJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  Eigen::MatrixXd jacobian(3, 18);
  Eigen::VectorXd q_plus(19), q_minus(19);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
    robot_.update(q, zero_velocity_);
    robot_.centerOfMassJacobian(jacobian);
    for (int k = 0; k < 18; ++k) {
      const Eigen::VectorXd e = Eigen::VectorXd::Unit(18, k);
      robot_.integrate(q, e, kStep, q_plus);
      robot_.integrate(q, e, -kStep, q_minus);
      robot_.update(q_plus, zero_velocity_);
      const Eigen::Vector3d plus = robot_.centerOfMass();
      robot_.update(q_minus, zero_velocity_);
      const Eigen::Vector3d minus = robot_.centerOfMass();
      EXPECT_LT((jacobian.col(k) - (plus - minus) / (2 * kStep)).norm(), 1e-6) << "column " << k;
    }
    // The free joint's translation moves the CoM one to one.
    EXPECT_LT((jacobian.leftCols(3) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST_F(RobotModelTest, CenterOfMassIsTheMassWeightedMeanOfBodies) {
  std::mt19937 rng(4);
  const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
  robot_.update(q, zero_velocity_);
  const mjModel& m = robot_.mujocoModel();
  const exorehab::model::MjDataPtr d(mj_makeData(&m));
  Eigen::Map<Eigen::VectorXd>(d->qpos, 19) = q;
  mj_kinematics(&m, d.get());
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (int b = 1; b < m.nbody; ++b) {
    moment += m.body_mass[b] * Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * b);
    mass += m.body_mass[b];
  }
  EXPECT_LT((robot_.centerOfMass() - moment / mass).norm(), 1e-12);
}

// staticSupportTorques() against the statics of each joint's subtree, written here from
// MuJoCo's kinematics: the ground wrench on the left sole carries the whole weight (force
// -m g, torque (c - p_sole) x (-m g) about the sole), and a hinge j of anchor p_j, axis a_j and
// subtree S_j (the side away from the pelvis) holds S_j still when
//   tau_j = -a_j . [m_S (c_S - p_j) x g + (p_sole - p_j) x f + t],
// the ground wrench (f, t) counted only for the support leg's joints, whose subtrees hold the
// sole. Standing and in random configurations (any q is static under the right wrench).
TEST_F(RobotModelTest, StaticSupportTorquesHoldEveryJointsSubtree) {
  const mjModel& m = robot_.mujocoModel();
  const exorehab::model::MjDataPtr d(mj_makeData(&m));
  const int sole = robot_.frameId("left_sole");
  const Eigen::Vector3d gravity(m.opt.gravity[0], m.opt.gravity[1], m.opt.gravity[2]);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? exorehab::model::standingConfiguration(parameters_)
                                         : randomConfiguration(parameters_, rng);
    const Eigen::Matrix<double, 12, 1> torques =
        exorehab::control::staticSupportTorques(robot_, q, sole);
    Eigen::Map<Eigen::VectorXd>(d->qpos, 19) = q;
    mj_kinematics(&m, d.get());
    mj_comPos(&m, d.get());
    const Eigen::Vector3d com = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3);
    const double mass = m.body_subtreemass[1];
    const Eigen::Vector3d sole_position = robot_.framePlacement(sole).position;
    const Eigen::Vector3d force = -mass * gravity;
    const Eigen::Vector3d torque = (com - sole_position).cross(force);
    for (int j = 0; j < 12; ++j) {
      const int joint = 1 + j;  // after the free joint
      const int body = m.jnt_bodyid[joint];
      const Eigen::Vector3d anchor = Eigen::Map<const Eigen::Vector3d>(d->xanchor + 3 * joint);
      const Eigen::Vector3d axis = Eigen::Map<const Eigen::Vector3d>(d->xaxis + 3 * joint);
      const Eigen::Vector3d subtree_com =
          Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * body);
      Eigen::Vector3d moment = m.body_subtreemass[body] * (subtree_com - anchor).cross(gravity);
      if (j < 6) moment += (sole_position - anchor).cross(force) + torque;
      EXPECT_NEAR(torques[j], -axis.dot(moment), 1e-8 * (1.0 + std::abs(torques[j])))
          << "trial " << trial << ", joint " << j;
    }
  }
}

// levelSupportJoint() against the posture it came from: standing with the left sole flat
// (the generated model's standing posture, pelvis upright), a joint of the left leg read
// 0.05 rad off (either way) is solved back to its standing angle from the sole's tilt, for
// every joint that tilts the sole; the hip rotation, whose axis is within 1 degree of the
// sole's normal standing (|a x n| = 0.015), would turn 1 mrad of IMU noise into 0.07 rad and is
// left as given. The other joints are untouched.
TEST_F(RobotModelTest, LevelingASupportJointRecoversItFromTheFlatSole) {
  const int sole = robot_.frameId("left_sole");
  const Eigen::VectorXd standing = exorehab::model::standingConfiguration(parameters_);
  robot_.updateKinematics(standing);
  ASSERT_GT(robot_.framePlacement(sole).rotation(2, 2), 1.0 - 1e-12) << "standing flat";
  Eigen::MatrixXd jacobian(6, 18);
  constexpr int kHipRotation = 2;
  for (int joint = 0; joint < 6; ++joint) {
    for (const double offset : {-0.05, 0.05}) {
      Eigen::VectorXd q = standing;
      q[7 + joint] += offset;
      exorehab::testing::CountAllocations count;
      exorehab::control::levelSupportJoint(robot_, sole, joint, q, jacobian);
      EXPECT_EQ(count.news() + count.mallocs(), 0) << "joint " << joint;
      const double expected = standing[7 + joint] + (joint == kHipRotation ? offset : 0.0);
      EXPECT_NEAR(q[7 + joint], expected, 1e-7) << "joint " << joint << ", offset " << offset;
      Eigen::VectorXd others = q;
      others[7 + joint] = standing[7 + joint];
      EXPECT_EQ(others, standing) << "joint " << joint;
    }
  }
}

TEST_F(RobotModelTest, MassMatrixIsSymmetricPositiveDefiniteAndMatchesMujoco) {
  std::mt19937 rng(5);
  Eigen::MatrixXd mass(18, 18);
  Eigen::MatrixXd com_jacobian(3, 18);
  const mjModel& m = robot_.mujocoModel();
  const exorehab::model::MjDataPtr d(mj_makeData(&m));
  Eigen::Matrix<double, 18, 18, Eigen::RowMajor> reference;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
    robot_.update(q, zero_velocity_);
    robot_.massMatrix(mass);
    robot_.centerOfMassJacobian(com_jacobian);
    EXPECT_LT((mass - mass.transpose()).norm(), 1e-12 * mass.norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(mass);
    EXPECT_GT(eigen.eigenvalues().minCoeff(), 1e-4);
    // MuJoCo's own forward dynamics pipeline on a separate mjData.
    Eigen::Map<Eigen::VectorXd>(d->qpos, 19) = q;
    mju_zero(d->qvel, 18);
    mj_forward(&m, d.get());
    mj_fullM(&m, reference.data(), d->qM);
    EXPECT_LT((mass - reference).norm(), 1e-10 * mass.norm());
    // Physics cross-check: the linear-momentum rows of M are m_total * J_com.
    EXPECT_LT((mass.topRows(3) - robot_.totalMass() * com_jacobian).norm(), 1e-9);
    // Reflected rotor inertia on the joint diagonal: M_jj >= armature.
    for (int j = 0; j < 12; ++j) EXPECT_GE(mass(6 + j, 6 + j), m.dof_armature[6 + j]);
  }
}

// Newton-Euler inverse dynamics against the explicit M(q) a + h(q, v) of the same model, and
// the O(nv) CoM Jacobian against MuJoCo's body-by-body mj_jacSubtreeCom.
TEST_F(RobotModelTest, InverseDynamicsIsMassTimesAccelerationPlusBias) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd mass(18, 18), com_jacobian(3, 18);
  Eigen::VectorXd bias(18), effort(18), v(18), a(18);
  const mjModel& m = robot_.mujocoModel();
  const exorehab::model::MjDataPtr d(mj_makeData(&m));
  Eigen::Matrix<double, 3, 18, Eigen::RowMajor> reference_jacobian;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
    for (int i = 0; i < 18; ++i) v(i) = 2.0 * unit(rng);
    for (int i = 0; i < 18; ++i) a(i) = 5.0 * unit(rng);
    robot_.update(q, v);
    robot_.inverseDynamics(a, effort);  // before the explicit pieces: must not depend on them
    robot_.massMatrix(mass);
    robot_.nonlinearEffects(bias);
    const Eigen::VectorXd expected = mass * a + bias;
    EXPECT_LT((effort - expected).norm(), 1e-9 * expected.norm()) << "trial " << trial;
    // Gravity alone at rest: the base's vertical force row carries the whole weight.
    robot_.update(q, Eigen::VectorXd::Zero(18));
    robot_.inverseDynamics(Eigen::VectorXd::Zero(18), effort);
    EXPECT_NEAR(effort(2), robot_.totalMass() * -m.opt.gravity[2], 1e-9);
    robot_.centerOfMassJacobian(com_jacobian);
    Eigen::Map<Eigen::VectorXd>(d->qpos, 19) = q;
    mj_kinematics(&m, d.get());
    mj_comPos(&m, d.get());
    mj_jacSubtreeCom(&m, d.get(), reference_jacobian.data(), m.jnt_bodyid[0]);
    EXPECT_LT((com_jacobian - reference_jacobian).norm(), 1e-12);
  }
}

// After updateKinematics(q), velocity-dependent queries are those of update(q, 0).
TEST_F(RobotModelTest, KinematicsOnlyUpdateHasZeroVelocityDynamics) {
  std::mt19937 rng(12);
  const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
  Eigen::VectorXd a = Eigen::VectorXd::LinSpaced(18, -1.0, 1.0);
  Eigen::VectorXd from_kinematics(18), from_update(18), bias_kinematics(18), bias_update(18);
  robot_.update(q, Eigen::VectorXd::Ones(18));  // leave a non-zero velocity behind
  robot_.updateKinematics(q);
  robot_.inverseDynamics(a, from_kinematics);
  robot_.nonlinearEffects(bias_kinematics);
  robot_.update(q, Eigen::VectorXd::Zero(18));
  robot_.inverseDynamics(a, from_update);
  robot_.nonlinearEffects(bias_update);
  EXPECT_LT((from_kinematics - from_update).norm(), 1e-12 * from_update.norm());
  EXPECT_LT((bias_kinematics - bias_update).norm(), 1e-12 * bias_update.norm());
}

TEST_F(RobotModelTest, IntegrateMatchesMujocoAndMayAlias) {
  std::mt19937 rng(6);
  const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
  Eigen::VectorXd v(18);
  for (int i = 0; i < 18; ++i) v(i) = std::uniform_real_distribution<double>(-1, 1)(rng);
  Eigen::VectorXd q_out(19);
  robot_.integrate(q, v, 0.01, q_out);
  Eigen::VectorXd q_alias = q;
  robot_.integrate(q_alias, v, 0.01, q_alias);
  EXPECT_LT((q_out - q_alias).norm(), 1e-15);
  EXPECT_NEAR(q_out.segment<4>(3).norm(), 1.0, 1e-12);
  EXPECT_LT((q_out.head<3>() - (q.head<3>() + 0.01 * v.head<3>())).norm(), 1e-15);
  EXPECT_LT((q_out.tail<12>() - (q.tail<12>() + 0.01 * v.tail<12>())).norm(), 1e-15);
}

TEST_F(RobotModelTest, NoHeapAllocationPerCall) {
  std::mt19937 rng(7);
  const Eigen::VectorXd q = randomConfiguration(parameters_, rng);
  const Eigen::VectorXd v = Eigen::VectorXd::Ones(18);
  Eigen::MatrixXd jacobian(6, 18), com_jacobian(3, 18), mass(18, 18);
  Eigen::VectorXd q_out(19), effort(18), bias(18);
  const int left = robot_.frameId("left_sole");
  const int right = robot_.frameId("right_sole");
  const int pelvis = robot_.frameId("pelvis");
  double sink = 0.0;
  exorehab::testing::CountAllocations count;
  for (int i = 0; i < 100; ++i) {
    robot_.update(q, v);
    for (int frame : {left, right, pelvis}) {
      sink += robot_.framePlacement(frame).position.z();
      robot_.frameJacobian(frame, jacobian);
    }
    sink += robot_.centerOfMass().z() + robot_.totalMass();
    robot_.centerOfMassJacobian(com_jacobian);
    robot_.massMatrix(mass);
    robot_.nonlinearEffects(bias);
    robot_.inverseDynamics(v, effort);
    robot_.updateKinematics(q);
    robot_.centerOfMassJacobian(com_jacobian);
    robot_.inverseDynamics(v, effort);
    robot_.integrate(q, v, 0.001, q_out);
    sink += jacobian(0, 0) + com_jacobian(0, 0) + mass(0, 0) + q_out(0) + effort(0) + bias(0);
  }
  const long allocations = count.news();
  count.pause();
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

// The counter itself works: a test that allocates is caught.
TEST(ModelAllocationCounter, CountsAllocations) {
  long allocations = 0;
  {
    exorehab::testing::CountAllocations count;
    auto* p = new Eigen::VectorXd(100);
    allocations = count.news();
    count.pause();
    delete p;
  }
  EXPECT_GE(allocations, 1);
}

// The reflected rotor inertia (MJCF armature) is part of the controller's mass matrix.
TEST(RobotModelInstances, MassMatrixIncludesArmature) {
  ModelParameters base;
  ModelParameters geared = base;
  geared.joints.knee.armature += 0.1;  // [kg m^2]
  MujocoRobotModel a(base);
  MujocoRobotModel b(geared);
  const Eigen::VectorXd q = exorehab::model::standingConfiguration(base);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(18);
  a.update(q, v);
  b.update(q, v);
  Eigen::MatrixXd ma(18, 18), mb(18, 18);
  a.massMatrix(ma);
  b.massMatrix(mb);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(18, 18);
  expected(6 + 3, 6 + 3) = 0.1;    // left knee
  expected(12 + 3, 12 + 3) = 0.1;  // right knee
  EXPECT_LT((mb - ma - expected).norm(), 1e-12);
}

// The controller's model and the plant are separate objects built from their own parameters.
TEST(RobotModelInstances, ControllerAndPlantMayDiffer) {
  ModelParameters believed;
  ModelParameters plant = believed;
  plant.patient.mass = 95.0;
  MujocoRobotModel controller_model(believed);
  MujocoRobotModel plant_model(plant);
  EXPECT_NEAR(plant_model.totalMass() - controller_model.totalMass(), 20.0, 1e-9);
  const Eigen::VectorXd q = exorehab::model::standingConfiguration(believed);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(18);
  controller_model.update(q, v);
  plant_model.update(q, v);
  // Updating one does not touch the other.
  Eigen::VectorXd q2 = q;
  q2(0) += 1.0;
  plant_model.update(q2, v);
  EXPECT_NEAR(plant_model.centerOfMass().x() - controller_model.centerOfMass().x(), 1.0, 0.05);
}

TEST(RobotModelInstances, LoadsAGeneratedFile) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "exorehab_robot_model_test.xml").string();
  exorehab::model::writeMjcfFile(ModelParameters{}, path);
  MujocoRobotModel robot(exorehab::model::loadMjcfFile(path));
  EXPECT_NEAR(robot.totalMass(), 149.8, 1e-9);
  std::filesystem::remove(path);
  EXPECT_THROW(MujocoRobotModel(exorehab::model::loadMjcfString(
                   "<mujoco><worldbody><body><joint type=\"hinge\"/><geom size=\".1\"/></body>"
                   "</worldbody></mujoco>")),
               std::invalid_argument);
}

}  // namespace
