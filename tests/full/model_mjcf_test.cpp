// The generated MJCF: compiles in MuJoCo 2.2.2, has the masses, symmetry, frames, sensors and
// contacts of docs/design.md, "The plant", and stands for 5 s under a joint PD.
#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/model_layout.hpp"
#include "exorehab/model/model_summary.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"
#include "exorehab/model/standing_posture.hpp"

namespace {

using exorehab::model::MjDataPtr;
using exorehab::model::MjModelPtr;
using exorehab::model::ModelParameters;

ModelParameters patient(double mass, double height) {
  ModelParameters p;
  p.patient.mass = mass;
  p.patient.height = height;
  return p;
}

MjModelPtr compile(const ModelParameters& p) {
  return exorehab::model::loadMjcfString(exorehab::model::generateMjcf(p));
}

double bodyMassSum(const mjModel& m) {
  double total = 0.0;
  for (int b = 0; b < m.nbody; ++b) total += m.body_mass[b];
  return total;
}

int id(const mjModel& m, mjtObj type, const std::string& name) {
  const int i = mj_name2id(&m, type, name.c_str());
  EXPECT_GE(i, 0) << "missing " << name;
  return i;
}

const std::vector<std::string>& jointNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const char* side : {"left_", "right_"}) {
      for (auto joint : exorehab::control::kLegJointNames) n.push_back(side + std::string(joint));
    }
    return n;
  }();
  return names;
}

// Puts q into d and runs position-dependent computations.
void placeAt(const mjModel& m, mjData& d, const Eigen::VectorXd& q) {
  Eigen::Map<Eigen::VectorXd>(d.qpos, m.nq) = q;
  mju_zero(d.qvel, m.nv);
  mj_forward(&m, &d);
}

TEST(ModelMjcf, TotalMassMatchesExoskeletonPlusPatient) {
  for (const auto& [mass, height] :
       {std::pair{75.0, 1.75}, {50.0, 1.55}, {90.0, 1.90}, {120.0, 2.05}, {40.0, 1.40}}) {
    const ModelParameters p = patient(mass, height);
    const MjModelPtr m = compile(p);
    const double expected = 74.8 + mass;
    EXPECT_NEAR(bodyMassSum(*m), expected, 1e-3 * expected) << mass << " kg, " << height << " m";
    EXPECT_NEAR(exorehab::model::summarizeModel(p).exoskeleton_mass, 74.8, 1e-9);
  }
}

TEST(ModelMjcf, ExoskeletonMassChangesWithItsParameters) {
  ModelParameters p;
  p.exo.thigh.mass += 1.0;
  const auto summary = exorehab::model::summarizeModel(p);
  EXPECT_NEAR(summary.exoskeleton_mass, 76.8, 1e-9);  // one extra kg per thigh
  EXPECT_NEAR(summary.total_mass, 76.8 + 75.0, 1e-9);
}

TEST(ModelMjcf, StandingCenterOfMassIsPlausible) {
  const auto summary = exorehab::model::summarizeModel(ModelParameters{});
  EXPECT_NEAR(summary.exoskeleton_com.z(), 0.72, 0.02);  // published figure: about 0.72 m
  // A standing adult's CoM is near 0.55 of the height; the exoskeleton's heavy legs lower it.
  EXPECT_GT(summary.com.z(), 0.75);
  EXPECT_LT(summary.com.z(), 1.0);
  // Above the sole, with margin: soles span [-0.057, 0.293] m around the ankle (x = 0).
  EXPECT_GT(summary.com.x(), -0.057 + 0.04);
  EXPECT_LT(summary.com.x(), 0.293 - 0.04);
  EXPECT_NEAR(summary.com.y(), 0.0, 1e-12);
  // Thigh and shank are adjusted to the patient: 0.432 m / 0.426 m at 1.75 m.
  EXPECT_NEAR(summary.thigh_length, 0.432, 1e-12);
  EXPECT_NEAR(summary.shank_length, 0.426, 1e-12);
  const auto tall = exorehab::model::summarizeModel(patient(75.0, 1.90));
  EXPECT_NEAR(tall.thigh_length, 0.432 * 1.90 / 1.75, 1e-12);
  EXPECT_GT(tall.com.z(), summary.com.z());
}

TEST(ModelMjcf, MirroredBodiesHaveEqualMassesAndMirroredPlacements) {
  const ModelParameters p = patient(82.0, 1.81);
  const MjModelPtr model = compile(p);
  const mjModel& m = *model;
  const MjDataPtr data(mj_makeData(&m));
  placeAt(m, *data, exorehab::model::standingConfiguration(p));
  int pairs = 0;
  for (int b = 0; b < m.nbody; ++b) {
    const std::string name = mj_id2name(&m, mjOBJ_BODY, b);
    if (name.rfind("left_", 0) != 0) continue;
    const int r = id(m, mjOBJ_BODY, "right_" + name.substr(5));
    ++pairs;
    EXPECT_DOUBLE_EQ(m.body_mass[b], m.body_mass[r]) << name;
    for (int k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(m.body_inertia[3 * b + k], m.body_inertia[3 * r + k]);
    const double* xl = data->xipos + 3 * b;
    const double* xr = data->xipos + 3 * r;
    EXPECT_NEAR(xl[0], xr[0], 1e-12) << name;
    EXPECT_NEAR(xl[1], -xr[1], 1e-12) << name;
    EXPECT_NEAR(xl[2], xr[2], 1e-12) << name;
    EXPECT_GT(xl[1], 0.0) << name << " should be on the left (+y)";
  }
  EXPECT_EQ(pairs, 7);  // 2 hip links, thigh, shank, ankle link, foot, sole
  EXPECT_NEAR(data->subtree_com[3 * 1 + 1], 0.0, 1e-12);
}

// Same joint angles on both legs = a mirror-symmetric posture: the CoM stays at y = 0 for any
// angles, which holds only if every right-leg axis mirrors its left-leg twin.
TEST(ModelMjcf, EqualAnglesOnBothLegsKeepTheCenterOfMassOnTheMidplane) {
  const ModelParameters p;
  const MjModelPtr model = compile(p);
  const MjDataPtr data(mj_makeData(model.get()));
  Eigen::VectorXd q = exorehab::model::standingConfiguration(p);
  std::srand(3);
  for (int trial = 0; trial < 50; ++trial) {
    for (int j = 0; j < 6; ++j) {
      const double angle = 0.6 * (2.0 * std::rand() / RAND_MAX - 1.0);
      q(7 + j) = angle;
      q(13 + j) = angle;
    }
    placeAt(*model, *data, q);
    EXPECT_NEAR(data->subtree_com[3 * 1 + 1], 0.0, 1e-12);
  }
}

TEST(ModelMjcf, JointSignsAreAnatomical) {
  const ModelParameters p;
  const MjModelPtr model = compile(p);
  const mjModel& m = *model;
  const MjDataPtr data(mj_makeData(&m));
  const Eigen::VectorXd q0 = exorehab::model::standingConfiguration(p);
  placeAt(m, *data, q0);
  auto sitePos = [&](const char* s) {
    return Eigen::Vector3d(
        Eigen::Map<const Eigen::Vector3d>(data->site_xpos + 3 * id(m, mjOBJ_SITE, s)));
  };
  auto siteAxis = [&](const char* s, int column) {
    const int i = id(m, mjOBJ_SITE, s);
    return Eigen::Vector3d(data->site_xmat[9 * i + column], data->site_xmat[9 * i + 3 + column],
                           data->site_xmat[9 * i + 6 + column]);
  };
  const Eigen::Vector3d left_ankle0 = sitePos("left_ankle");
  const Eigen::Vector3d right_ankle0 = sitePos("right_ankle");
  const double delta = 0.2;  // [rad]
  auto moved = [&](int joint) {
    Eigen::VectorXd q = q0;
    q(7 + joint) += delta;
    placeAt(m, *data, q);
  };
  moved(0);  // left hip flexion: foot forward
  EXPECT_GT(sitePos("left_ankle").x(), left_ankle0.x() + 0.1);
  moved(1);  // left hip abduction: foot outward (+y)
  EXPECT_GT(sitePos("left_ankle").y(), left_ankle0.y() + 0.1);
  moved(7);  // right hip abduction: foot outward (-y)
  EXPECT_LT(sitePos("right_ankle").y(), right_ankle0.y() - 0.1);
  moved(2);  // left hip internal rotation: toes toward the midline (-y)
  EXPECT_LT(siteAxis("left_sole", 0).y(), -0.1);
  moved(8);  // right hip internal rotation: toes toward the midline (+y)
  EXPECT_GT(siteAxis("right_sole", 0).y(), 0.1);
  moved(3);  // left knee flexion: ankle backward
  EXPECT_LT(sitePos("left_ankle").x(), left_ankle0.x() - 0.05);
  moved(4);  // left dorsiflexion: toes up
  EXPECT_GT(siteAxis("left_sole", 0).z(), 0.1);
  moved(5);                                      // left inversion: sole faces the midline (-y)
  EXPECT_GT(siteAxis("left_sole", 2).y(), 0.1);  // z axis up tilts outward = sole faces inward
  moved(11);                                     // right inversion: sole faces the midline (+y)
  EXPECT_LT(siteAxis("right_sole", 2).y(), -0.1);
}

TEST(ModelMjcf, StandingPostureHasFlatSolesOnTheGround) {
  for (const auto& [mass, height] : {std::pair{75.0, 1.75}, {60.0, 1.45}, {95.0, 2.05}}) {
    ModelParameters p = patient(mass, height);
    p.standing.knee_flexion_deg = 8.0;
    const MjModelPtr model = compile(p);
    const mjModel& m = *model;
    const MjDataPtr data(mj_makeData(&m));
    placeAt(m, *data, exorehab::model::standingConfiguration(p));
    for (const char* side : {"left", "right"}) {
      const std::string sole = std::string(side) + "_sole";
      const int s = id(m, mjOBJ_SITE, sole);
      EXPECT_NEAR(data->site_xpos[3 * s + 2], 0.0, 1e-12) << sole;
      EXPECT_NEAR(data->site_xpos[3 * s + 0], 0.0, 1e-12) << sole;
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(data->site_xmat +
                                                                             9 * s);
      EXPECT_LT((r - Eigen::Matrix3d::Identity()).norm(), 1e-12) << sole;
      // The sole site is directly below the ankle axes.
      const int a = id(m, mjOBJ_SITE, std::string(side) + "_ankle");
      EXPECT_NEAR(data->site_xpos[3 * a + 0], 0.0, 1e-12);
      EXPECT_NEAR(data->site_xpos[3 * a + 2], p.exo.ankle_height, 1e-12);
    }
    // The keyframe holds the same posture.
    ASSERT_EQ(m.nkey, 1);
    const Eigen::VectorXd q = exorehab::model::standingConfiguration(p);
    for (int i = 0; i < m.nq; ++i) EXPECT_NEAR(m.key_qpos[i], q(i), 1e-9);
  }
}

TEST(ModelMjcf, HasJointsActuatorsFramesAndSensorsOfTheExoskeleton) {
  const ModelParameters p;
  const MjModelPtr model = compile(p);
  const mjModel& m = *model;
  ASSERT_EQ(m.nq, 19);
  ASSERT_EQ(m.nv, 18);
  ASSERT_EQ(m.nu, 12);
  EXPECT_EQ(m.jnt_type[0], mjJNT_FREE);
  EXPECT_DOUBLE_EQ(m.opt.timestep, 0.001);
  EXPECT_EQ(m.njmax, 200);
  EXPECT_EQ(m.nconmax, 50);
  const double limits[6] = {200, 200, 100, 200, 150, 100};
  for (int i = 0; i < 12; ++i) {
    const std::string& name = jointNames()[static_cast<std::size_t>(i)];
    const int j = id(m, mjOBJ_JOINT, name);
    EXPECT_EQ(j, i + 1) << "joint order";
    EXPECT_EQ(m.jnt_type[j], mjJNT_HINGE);
    EXPECT_TRUE(m.jnt_limited[j]) << name;
    EXPECT_LT(m.jnt_range[2 * j], m.jnt_range[2 * j + 1]);
    EXPECT_GT(m.dof_armature[m.jnt_dofadr[j]], 0.0);
    EXPECT_GT(m.dof_frictionloss[m.jnt_dofadr[j]], 0.0);
    EXPECT_GT(m.dof_damping[m.jnt_dofadr[j]], 0.0);
    const int a = id(m, mjOBJ_ACTUATOR, name);
    EXPECT_EQ(m.actuator_trnid[2 * a], j);
    EXPECT_TRUE(m.actuator_ctrllimited[a]);
    EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[2 * a + 1], limits[i % 6]);
    EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[2 * a], -limits[i % 6]);
    EXPECT_EQ(m.sensor_type[id(m, mjOBJ_SENSOR, name + "_pos")], mjSENS_JOINTPOS);
    EXPECT_EQ(m.sensor_type[id(m, mjOBJ_SENSOR, name + "_vel")], mjSENS_JOINTVEL);
  }
  // Knee range in radians.
  const int knee = id(m, mjOBJ_JOINT, "left_knee");
  EXPECT_NEAR(m.jnt_range[2 * knee + 1], 110.0 * std::numbers::pi / 180.0, 1e-12);
  for (const char* site : {"pelvis", "imu", "left_sole", "right_sole", "left_ankle", "right_ankle",
                           "left_ft", "right_ft"}) {
    (void)id(m, mjOBJ_SITE, site);
  }
  EXPECT_EQ(m.site_bodyid[id(m, mjOBJ_SITE, "pelvis")], id(m, mjOBJ_BODY, "pelvis"));
  EXPECT_EQ(m.site_bodyid[id(m, mjOBJ_SITE, "imu")], id(m, mjOBJ_BODY, "pelvis"));
  EXPECT_EQ(m.sensor_type[id(m, mjOBJ_SENSOR, "imu_quat")], mjSENS_FRAMEQUAT);
  EXPECT_EQ(m.sensor_type[id(m, mjOBJ_SENSOR, "imu_gyro")], mjSENS_GYRO);
  EXPECT_EQ(m.sensor_type[id(m, mjOBJ_SENSOR, "imu_accel")], mjSENS_ACCELEROMETER);
  for (const char* side : {"left", "right"}) {
    const std::string s = side;
    const int force = id(m, mjOBJ_SENSOR, s + "_ft_force");
    const int torque = id(m, mjOBJ_SENSOR, s + "_ft_torque");
    EXPECT_EQ(m.sensor_type[force], mjSENS_FORCE);
    EXPECT_EQ(m.sensor_type[torque], mjSENS_TORQUE);
    // The F/T site sits on the sole plate, a child of the foot.
    const int plate = m.site_bodyid[id(m, mjOBJ_SITE, s + "_ft")];
    EXPECT_EQ(plate, id(m, mjOBJ_BODY, s + "_sole_plate"));
    EXPECT_EQ(m.body_parentid[plate], id(m, mjOBJ_BODY, s + "_foot"));
    EXPECT_EQ(m.site_bodyid[id(m, mjOBJ_SITE, s + "_sole")], plate);
  }
  for (int s = 0; s < m.nsensor; ++s) EXPECT_EQ(m.sensor_noise[s], 0.0);
  // Sole box: 0.35 x 0.122 m, 0.057 m behind and 0.293 m ahead of the ankle axis.
  const int sole = id(m, mjOBJ_GEOM, "left_sole_plate");
  EXPECT_NEAR(2.0 * m.geom_size[3 * sole], 0.35, 1e-12);
  EXPECT_NEAR(2.0 * m.geom_size[3 * sole + 1], 0.122, 1e-12);
  EXPECT_NEAR(m.geom_pos[3 * sole] - m.geom_size[3 * sole], -0.057, 1e-12);
  EXPECT_NEAR(m.geom_pos[3 * sole] + m.geom_size[3 * sole], 0.293, 1e-12);
  EXPECT_NEAR(m.geom_friction[3 * id(m, mjOBJ_GEOM, "floor")], 1.0, 1e-12);
}

// Collision filter: standing, only sole-floor contacts; lying down, the body touches the floor;
// never two robot geoms against each other.
TEST(ModelMjcf, OnlySolesTouchTheFloorWhenStandingButAFallIsVisible) {
  const ModelParameters p;
  const MjModelPtr model = compile(p);
  const mjModel& m = *model;
  const MjDataPtr data(mj_makeData(&m));
  const int floor = id(m, mjOBJ_GEOM, "floor");
  const int left = id(m, mjOBJ_GEOM, "left_sole_plate");
  const int right = id(m, mjOBJ_GEOM, "right_sole_plate");

  Eigen::VectorXd q = exorehab::model::standingConfiguration(p);
  q(2) -= 0.001;  // 1 mm into the floor
  placeAt(m, *data, q);
  EXPECT_EQ(data->ncon, 8);  // four corners per sole
  for (int c = 0; c < data->ncon; ++c) {
    const auto& contact = data->contact[c];
    const int other = contact.geom1 == floor ? contact.geom2 : contact.geom1;
    EXPECT_TRUE(contact.geom1 == floor || contact.geom2 == floor);
    EXPECT_TRUE(other == left || other == right) << mj_id2name(&m, mjOBJ_GEOM, other);
  }

  // Lying on its back: pelvis pitched by -90 deg, 0.12 m above the floor.
  q = exorehab::model::standingConfiguration(p);
  q(2) = 0.12;
  q(3) = std::sqrt(0.5);
  q(5) = -std::sqrt(0.5);
  placeAt(m, *data, q);
  int non_sole = 0;
  for (int c = 0; c < data->ncon; ++c) {
    const auto& contact = data->contact[c];
    EXPECT_TRUE(contact.geom1 == floor || contact.geom2 == floor);
    const int other = contact.geom1 == floor ? contact.geom2 : contact.geom1;
    if (other != left && other != right) ++non_sole;
  }
  EXPECT_GT(non_sole, 0);
}

TEST(ModelMjcf, WritesTheFileAtomicallyAndItLoads) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("exorehab_model_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "atalante.xml").string();
  ModelParameters p = patient(75.0, 1.75);
  exorehab::model::writeMjcfFile(p, path);
  p.patient.mass = 80.0;
  exorehab::model::writeMjcfFile(p, path);  // overwrite in place
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), exorehab::model::generateMjcf(p));
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1) << "temporary file left behind";
  const MjModelPtr m = exorehab::model::loadMjcfFile(path);
  EXPECT_NEAR(bodyMassSum(*m), 74.8 + 80.0, 1e-9);
  EXPECT_THROW(exorehab::model::writeMjcfFile(p, (dir / "missing" / "x.xml").string()),
               std::runtime_error);
  p.patient.height = 3.0;
  EXPECT_THROW(exorehab::model::writeMjcfFile(p, path), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(ModelMjcf, LoadReportsMujocoErrors) {
  EXPECT_THROW(exorehab::model::loadMjcfString("<mujoco><worldbody><body></mujoco>"),
               std::runtime_error);
  EXPECT_THROW(exorehab::model::loadMjcfFile("/nonexistent.xml"), std::runtime_error);
}

// Static torques holding q under gravity with both soles on the ground: the base's gravity
// wrench is carried by a minimum-norm pair of sole wrenches f; tau = g_joints - J_joints^T f.
Eigen::VectorXd gravityCompensation(const ModelParameters& p, const Eigen::VectorXd& q) {
  exorehab::model::MujocoRobotModel robot(p);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(18);
  robot.update(q, v);
  const MjModelPtr model = compile(p);
  const MjDataPtr data(mj_makeData(model.get()));
  placeAt(*model, *data, q);
  const Eigen::VectorXd g = Eigen::Map<const Eigen::VectorXd>(data->qfrc_bias, 18);
  Eigen::MatrixXd jc(12, 18);
  Eigen::MatrixXd j(6, 18);
  robot.frameJacobian(robot.frameId("left_sole"), j);
  jc.topRows(6) = j;
  robot.frameJacobian(robot.frameId("right_sole"), j);
  jc.bottomRows(6) = j;
  const Eigen::MatrixXd base_t = jc.leftCols(6).transpose();  // 6 x 12
  const Eigen::VectorXd f =
      base_t.transpose() * (base_t * base_t.transpose()).ldlt().solve(g.head(6));
  return g.tail(12) - jc.rightCols(12).transpose() * f;
}

struct StandResult {
  double max_pelvis_drift = 0.0;      // [m]
  double max_pelvis_tilt = 0.0;       // [rad]
  double final_vertical_force = 0.0;  // sum of F/T z forces [N]
  double final_accel_z = 0.0;         // IMU [m/s^2]
  int non_sole_contacts = 0;
};

StandResult standUnderJointPd(const ModelParameters& p, double duration, bool compensate) {
  const MjModelPtr model = compile(p);
  const mjModel& m = *model;
  const MjDataPtr data(mj_makeData(&m));
  mjData& d = *data;
  const Eigen::VectorXd q_ref = exorehab::model::standingConfiguration(p);
  const Eigen::VectorXd tau_ff =
      compensate ? gravityCompensation(p, q_ref) : Eigen::VectorXd::Zero(12);
  placeAt(m, d, q_ref);
  const Eigen::Vector3d pelvis0 = q_ref.head<3>();
  constexpr double kp = 2000.0;  // [N m/rad]
  constexpr double kd = 40.0;    // [N m s/rad]
  const int floor = mj_name2id(&m, mjOBJ_GEOM, "floor");
  const int left = mj_name2id(&m, mjOBJ_GEOM, "left_sole_plate");
  const int right = mj_name2id(&m, mjOBJ_GEOM, "right_sole_plate");
  StandResult result;
  const int steps = static_cast<int>(std::lround(duration / m.opt.timestep));
  for (int step = 0; step < steps; ++step) {
    mj_step1(&m, &d);
    for (int i = 0; i < 12; ++i) {
      d.ctrl[i] = tau_ff(i) + kp * (q_ref(7 + i) - d.qpos[7 + i]) - kd * d.qvel[6 + i];
    }
    mj_step2(&m, &d);
    const Eigen::Vector3d pelvis(d.qpos[0], d.qpos[1], d.qpos[2]);
    result.max_pelvis_drift = std::max(result.max_pelvis_drift, (pelvis - pelvis0).norm());
    const Eigen::Quaterniond rotation(d.qpos[3], d.qpos[4], d.qpos[5], d.qpos[6]);
    result.max_pelvis_tilt =
        std::max(result.max_pelvis_tilt, Eigen::AngleAxisd(rotation.normalized()).angle());
    for (int c = 0; c < d.ncon; ++c) {
      const int other = d.contact[c].geom1 == floor ? d.contact[c].geom2 : d.contact[c].geom1;
      if (other != left && other != right) ++result.non_sole_contacts;
    }
  }
  mj_forward(&m, &d);
  for (const char* name : {"left_ft_force", "right_ft_force"}) {
    const int s = mj_name2id(&m, mjOBJ_SENSOR, name);
    result.final_vertical_force += std::abs(d.sensordata[m.sensor_adr[s] + 2]);
  }
  result.final_accel_z = d.sensordata[m.sensor_adr[mj_name2id(&m, mjOBJ_SENSOR, "imu_accel")] + 2];
  return result;
}

TEST(ModelMjcf, StandsFiveSecondsUnderJointPd) {
  for (const auto& [mass, height] : {std::pair{75.0, 1.75}, {90.0, 1.90}, {55.0, 1.55}}) {
    const ModelParameters p = patient(mass, height);
    const StandResult r = standUnderJointPd(p, 5.0, /*compensate=*/true);
    std::cout << "  " << mass << " kg, " << height << " m: pelvis drift "
              << 1000 * r.max_pelvis_drift << " mm, tilt " << r.max_pelvis_tilt << " rad, F/T z "
              << r.final_vertical_force << " N\n";
    EXPECT_LT(r.max_pelvis_drift, 0.01) << mass << " kg, " << height << " m";
    EXPECT_LT(r.max_pelvis_tilt, 0.01);
    EXPECT_EQ(r.non_sole_contacts, 0);
    // The two F/T sensors carry the weight above the sole plates.
    const double above_plates = 74.8 + mass - 2.0 * p.exo.sole.mass;
    EXPECT_NEAR(r.final_vertical_force, above_plates * 9.81, 0.01 * above_plates * 9.81);
    // A resting accelerometer reads +g.
    EXPECT_NEAR(r.final_accel_z, 9.81, 0.05);
  }
}

// The same loop falls when the joints are left unactuated: the test can fail.
TEST(ModelMjcf, CollapsesWithoutJointTorques) {
  ModelParameters p;
  for (auto* j : {&p.joints.hip_flexion, &p.joints.knee, &p.joints.ankle_flexion}) {
    j->friction = 0.0;
  }
  const MjModelPtr model = compile(p);
  const MjDataPtr data(mj_makeData(model.get()));
  placeAt(*model, *data, exorehab::model::standingConfiguration(p));
  for (int step = 0; step < 2000; ++step) mj_step(model.get(), data.get());
  EXPECT_LT(data->qpos[2], exorehab::model::standingConfiguration(p)(2) - 0.1);
}

// The composite inertial that stands for an exoskeleton segment and the patient's segment
// strapped to it: a chain whose hinged body carries a welded child (MuJoCo adds the two itself)
// has the mass matrix and bias forces of the same chain with one body and combineInertias'
// inertia in its principal frame (principalInertia), at a random state. Offsets along every axis,
// so the products of inertia count.
TEST(ModelMjcf, CompositeInertialHasTheDynamicsOfAWeldedPair) {
  using exorehab::model::InertialElement;
  const InertialElement exo{3.2, Eigen::Vector3d(0.02, 0.06, -0.18),
                            Eigen::Vector3d(0.05, 0.04, 0.01)};
  const InertialElement limb{7.5, Eigen::Vector3d(-0.01, 0.0, -0.21),
                             Eigen::Vector3d(0.11, 0.12, 0.02)};
  const auto element = [](const InertialElement& e) {
    std::ostringstream out;
    out << "<inertial pos=\"" << e.com.transpose() << "\" mass=\"" << e.mass << "\" diaginertia=\""
        << e.principal_inertia.transpose() << "\"/>";
    return out.str();
  };
  const std::string head =
      "<mujoco><option gravity=\"0 0 -9.81\"/><worldbody><body pos=\"0 0 1\"><freejoint/>"
      "<inertial pos=\"0 0 0\" mass=\"10\" diaginertia=\"0.3 0.2 0.1\"/>"
      "<body pos=\"0 0.1 0\"><joint type=\"hinge\" axis=\"0.3 -1 0.2\"/>";
  const std::string tail = "</body></body></worldbody></mujoco>";
  const std::string welded = head + element(exo) + "<body>" + element(limb) + "</body>" + tail;
  const exorehab::model::CompositeInertia c = exorehab::model::combineInertias({exo, limb});
  const exorehab::model::PrincipalInertia principal = exorehab::model::principalInertia(c.inertia);
  const Eigen::Quaterniond& r = principal.rotation;
  std::ostringstream merged_inertial;
  merged_inertial << std::setprecision(17) << "<inertial pos=\"" << c.com.transpose()
                  << "\" mass=\"" << c.mass << "\" quat=\"" << r.w() << " " << r.x() << " " << r.y()
                  << " " << r.z() << "\" diaginertia=\"" << principal.moments.transpose() << "\"/>";
  const std::string merged = head + merged_inertial.str() + tail;
  const MjModelPtr a = exorehab::model::loadMjcfString(welded);
  const MjModelPtr b = exorehab::model::loadMjcfString(merged);
  ASSERT_EQ(a->nbody, 4);
  ASSERT_EQ(b->nbody, 3);
  const MjDataPtr da(mj_makeData(a.get()));
  const MjDataPtr db(mj_makeData(b.get()));
  const double q[8] = {0.1, -0.2, 1.1, 0.9, 0.1, -0.3, 0.2, 0.7};
  const double v[7] = {0.3, -0.1, 0.2, 1.2, -0.8, 0.5, 2.0};
  for (mjData* d : {da.get(), db.get()}) {
    std::copy(q, q + 8, d->qpos);
    std::copy(v, v + 7, d->qvel);
  }
  mj_forward(a.get(), da.get());
  mj_forward(b.get(), db.get());
  ASSERT_EQ(a->nM, b->nM);
  for (int i = 0; i < a->nM; ++i) EXPECT_NEAR(da->qM[i], db->qM[i], 1e-12) << "M entry " << i;
  for (int i = 0; i < a->nv; ++i) EXPECT_NEAR(da->qfrc_bias[i], db->qfrc_bias[i], 1e-11) << i;
}

// The model for simulation leaves out only draw-only geoms: the same bodies and masses, and a
// falling walk-free robot moves bit for bit the same in both for 1.5 s (contacts included).
TEST(ModelMjcf, SimulationModelDropsOnlyDrawnGeomsAndMovesTheSame) {
  const ModelParameters p = patient(82.0, 1.81);
  const MjModelPtr display = compile(p);
  const MjModelPtr simulation = exorehab::model::loadMjcfString(
      exorehab::model::generateMjcf(p, exorehab::model::ModelUse::simulation));
  EXPECT_EQ(display->nbody, simulation->nbody);
  EXPECT_LT(simulation->ngeom, display->ngeom);
  for (int g = 0; g < simulation->ngeom; ++g) {
    EXPECT_TRUE(simulation->geom_contype[g] != 0 || simulation->geom_conaffinity[g] != 0)
        << "geom " << g << " collides with nothing";
  }
  const MjDataPtr a(mj_makeData(display.get()));
  const MjDataPtr b(mj_makeData(simulation.get()));
  placeAt(*display, *a, exorehab::model::standingConfiguration(p));
  placeAt(*simulation, *b, exorehab::model::standingConfiguration(p));
  for (int step = 0; step < 1500; ++step) {
    mj_step(display.get(), a.get());
    mj_step(simulation.get(), b.get());
  }
  EXPECT_LT(a->qpos[2], exorehab::model::standingConfiguration(p)(2) - 0.1);  // it fell
  EXPECT_GT(a->ncon, 0);
  for (int i = 0; i < display->nq; ++i) EXPECT_EQ(a->qpos[i], b->qpos[i]) << "qpos " << i;
}

}  // namespace
