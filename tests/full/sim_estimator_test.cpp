// The simulated plant and the state estimator against the simulator's ground truth.
#include <gtest/gtest.h>

#include <cmath>

#include "exorehab/control/state_estimator.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulator.hpp"

namespace {

using namespace exorehab;
using Vector12 = Eigen::Matrix<double, 12, 1>;

/// Joint PD holding q_ref, with a feedforward of gravity from the model (static torques).
Vector12 holdPosture(const control::SensorReadings& s, const Eigen::VectorXd& q_ref) {
  const Vector12 kp = Vector12::Constant(3000.0);
  const Vector12 kd = Vector12::Constant(60.0);
  return kp.cwiseProduct(q_ref.tail<12>() - s.joint_position) - kd.cwiseProduct(s.joint_velocity);
}

/// The standing posture leaned forward by `lean` [rad] about the ankles, soles flat: hip
/// extension and ankle dorsiflexion together, both legs.
Eigen::VectorXd leaning(const Eigen::VectorXd& q0, double lean) {
  Eigen::VectorXd q_ref = q0;
  for (int leg = 0; leg < 2; ++leg) {
    q_ref[7 + 6 * leg + 0] -= lean;  // hip flexion
    q_ref[7 + 6 * leg + 4] += lean;  // ankle flexion
  }
  return q_ref;
}

/// The true CoP: MuJoCo's contact forces with the floor, averaged by normal force, from a full
/// forward pass on a copy of the simulator's state.
Eigen::Vector2d contactCop(const sim::Simulator& simulator) {
  const mjModel* m = &simulator.mujocoModel();
  mjData* d = mj_copyData(nullptr, m, &simulator.mujocoData());
  mj_forward(m, d);
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  double total = 0.0;
  for (int c = 0; c < d->ncon; ++c) {
    mjtNum wrench[6];
    mj_contactForce(m, d, c, wrench);
    // Contact frame: first row of frame is the normal; world normal force is along z.
    const double normal_world = wrench[0] * d->contact[c].frame[2];
    weighted +=
        std::abs(normal_world) * Eigen::Vector2d(d->contact[c].pos[0], d->contact[c].pos[1]);
    total += std::abs(normal_world);
  }
  mj_deleteData(d);
  return weighted / total;
}

// Noiseless sensors: the estimator is compared with the truth itself, not with noise.
sim::SimulatorConfig noiseless() {
  sim::SimulatorConfig config;
  config.noise = sim::SensorNoise::none(1);
  return config;
}

struct Standing : ::testing::Test {
  model::ModelParameters parameters;
  Eigen::VectorXd q0 = model::standingConfiguration(parameters);
  sim::Simulator simulator{parameters, noiseless()};
};

// The plant stands under a joint PD; the soles carry the weight and the fall detector is quiet.
TEST_F(Standing, SolesCarryTheWeightAndNothingFalls) {
  simulator.reset(q0, Eigen::VectorXd::Zero(18));
  for (int i = 0; i < 2000; ++i) {
    simulator.setExoskeletonTorques(holdPosture(simulator.sensors(), q0));
    simulator.step();
    ASSERT_EQ(simulator.fallReason(), sim::FallReason::none) << "t=" << simulator.time();
  }
  const auto& s = simulator.sensors();
  double mass = 0.0;
  const mjModel& m = simulator.mujocoModel();
  for (int b = 0; b < m.nbody; ++b) mass += m.body_mass[b];
  const double sole_mass = 2 * parameters.exo.sole.mass;  // below the sensors
  const double expected = (mass - sole_mass) * parameters.simulation.gravity;
  EXPECT_NEAR(s.sole[0].force.z() + s.sole[1].force.z(), expected, 0.01 * expected);
  EXPECT_NEAR(s.sole[0].force.z(), s.sole[1].force.z(), 0.05 * expected);
  EXPECT_TRUE(simulator.truth().sole_contact[0]);
  EXPECT_TRUE(simulator.truth().sole_contact[1]);
}

// With no torque the robot collapses and the detector says so.
TEST_F(Standing, LimpRobotIsDetectedAsFallen) {
  simulator.reset(q0, Eigen::VectorXd::Zero(18));
  sim::FallReason reason = sim::FallReason::none;
  for (int i = 0; i < 5000 && reason == sim::FallReason::none; ++i) {
    simulator.setExoskeletonTorques(Vector12::Zero());
    simulator.step();
    reason = simulator.fallReason();
  }
  EXPECT_NE(reason, sim::FallReason::none);
}

// Leg odometry, CoM and CoP of the estimator against the simulator's truth, while the robot
// sways its pelvis forward and back on both feet (the rigid legs lean about the ankles: hip
// extension and ankle dorsiflexion together keep the soles flat), anchored on the left sole.
TEST_F(Standing, EstimatorMatchesTruth) {
  simulator.reset(q0, Eigen::VectorXd::Zero(18));
  model::MujocoRobotModel robot(parameters);
  const control::EstimatorModel em = control::makeEstimatorModel(robot, q0);
  robot.update(q0, Eigen::VectorXd::Zero(18));
  control::EstimatorData ed = control::makeEstimatorData(
      robot, control::Side::left, robot.framePlacement(em.sole_frame[0]).position);
  double worst_base = 0, worst_com = 0, worst_velocity = 0, worst_cop = 0;
  for (int i = 0; i < 3000; ++i) {
    const double lean = 0.02 * (1.0 - std::cos(2.0 * M_PI * 0.5 * i * 1e-3));  // [rad], forward
    const Eigen::VectorXd q_ref = leaning(q0, lean);
    simulator.setExoskeletonTorques(holdPosture(simulator.sensors(), q_ref));
    simulator.step();
    ASSERT_TRUE(control::estimate(em, robot, simulator.sensors(), ed));
    const auto& truth = simulator.truth();
    if (i < 200) continue;  // settle
    worst_base = std::max(worst_base, (ed.state.q.head<3>() - truth.q.head<3>()).norm());
    worst_com = std::max(worst_com, (ed.state.com - truth.com).norm());
    worst_velocity = std::max(worst_velocity, (ed.state.com_velocity - truth.com_velocity).norm());
    if (i % 10 == 0) {
      worst_cop = std::max(worst_cop, (ed.state.cop - contactCop(simulator)).norm());
    }
  }
  EXPECT_LT(worst_base, 2e-3) << "leg odometry error [m]";
  EXPECT_LT(worst_com, 2e-3) << "CoM error [m]";
  EXPECT_LT(worst_velocity, 2e-2) << "CoM velocity error [m/s]";
  // The sole plates (below the sensors) add their weight to the true CoP: a few mm.
  EXPECT_LT(worst_cop, 5e-3) << "CoP error against MuJoCo's contact forces [m]";
}

}  // namespace

namespace {

// The CoM-velocity low-pass: with T > 0 the estimate follows c'_f += a (J_com v - c'_f),
// a = dt / (T + dt), tick by tick (checked against that recursion on the raw J_com v), and on
// noisy sensors it is closer to the simulator's true CoM velocity than the raw one.
TEST(EstimatorFilter, LowPassFollowsItsRecursionAndReducesNoise) {
  model::ModelParameters parameters;
  const Eigen::VectorXd q0 = model::standingConfiguration(parameters);
  sim::SimulatorConfig noisy;  // the default, realistic sensor noise
  noisy.noise.joint_velocity = 0.05;
  sim::Simulator simulator(parameters, noisy);
  simulator.reset(q0, Eigen::VectorXd::Zero(18));
  model::MujocoRobotModel robot(parameters);
  control::EstimatorModel em = control::makeEstimatorModel(robot, q0);
  em.com_velocity_filter_time = 0.01;
  const double dt = 1e-3;
  const double blend = dt / (em.com_velocity_filter_time + dt);
  robot.update(q0, Eigen::VectorXd::Zero(18));
  control::EstimatorData ed = control::makeEstimatorData(
      robot, control::Side::left, robot.framePlacement(em.sole_frame[0]).position);
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  double raw_error = 0.0, filtered_error = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double lean = 0.02 * (1.0 - std::cos(2.0 * M_PI * 0.5 * i * 1e-3));  // [rad]
    const Eigen::VectorXd q_ref = leaning(q0, lean);
    simulator.setExoskeletonTorques(holdPosture(simulator.sensors(), q_ref));
    simulator.step();
    ASSERT_TRUE(control::estimate(em, robot, simulator.sensors(), ed));
    expected = i == 0 ? ed.raw_com_velocity
                      : Eigen::Vector3d(expected + blend * (ed.raw_com_velocity - expected));
    EXPECT_LT((ed.state.com_velocity - expected).norm(), 1e-12) << "tick " << i;
    if (i >= 200) {
      raw_error += (ed.raw_com_velocity - simulator.truth().com_velocity).squaredNorm();
      filtered_error += (ed.state.com_velocity - simulator.truth().com_velocity).squaredNorm();
    }
  }
  EXPECT_LT(filtered_error, 0.5 * raw_error) << "the filter should remove most of the noise";
}

}  // namespace

namespace {

// The complementary attitude filter: on a swaying robot with a noisy IMU attitude, the filtered
// attitude is closer to the simulator's true pelvis attitude than the raw one, and it carries
// no lag of its own beyond the noise it removes (its error stays small while the pelvis turns).
TEST(EstimatorFilter, AttitudeFilterRemovesIMUNoiseWithoutLag) {
  model::ModelParameters parameters;
  const Eigen::VectorXd q0 = model::standingConfiguration(parameters);
  sim::SimulatorConfig noisy;
  noisy.noise.imu_orientation = 0.005;  // [rad], 5x the default
  sim::Simulator simulator(parameters, noisy);
  simulator.reset(q0, Eigen::VectorXd::Zero(18));
  model::MujocoRobotModel robot(parameters);
  control::EstimatorModel em = control::makeEstimatorModel(robot, q0);
  em.imu_orientation_filter_time = 0.02;
  robot.update(q0, Eigen::VectorXd::Zero(18));
  control::EstimatorData ed = control::makeEstimatorData(
      robot, control::Side::left, robot.framePlacement(em.sole_frame[0]).position);
  double raw_error = 0.0, filtered_error = 0.0, worst_filtered = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double lean = 0.05 * std::sin(2.0 * M_PI * 1.0 * i * 1e-3);  // [rad], pelvis pitch
    const Eigen::VectorXd q_ref = leaning(q0, lean);
    simulator.setExoskeletonTorques(holdPosture(simulator.sensors(), q_ref));
    simulator.step();
    ASSERT_TRUE(control::estimate(em, robot, simulator.sensors(), ed));
    const Eigen::VectorXd& q = simulator.truth().q;
    const Eigen::Quaterniond truth(q[3], q[4], q[5], q[6]);
    if (i < 200) continue;
    const double raw = truth.angularDistance(simulator.sensors().imu_orientation.normalized());
    const double filtered = truth.angularDistance(ed.orientation);
    raw_error += raw * raw;
    filtered_error += filtered * filtered;
    worst_filtered = std::max(worst_filtered, filtered);
  }
  EXPECT_LT(filtered_error, 0.2 * raw_error);
  EXPECT_LT(worst_filtered, 0.005) << "[rad]: below the raw noise's standard deviation";
}

}  // namespace

namespace {

// The IMU tilt offset learned from the flat support soles: a standing robot whose IMU attitude
// drifts at r = 0.02 rad/s about x. Without the offset the estimated attitude is off by r t
// (0.1 rad after 5 s); with it the error settles at the first-order lag r T (T = 0.3 s: 6 mrad),
// the drift being below the offset's turn-rate limit.
double attitudeErrorAfterDrift(double correction_time) {
  constexpr double kDriftRate = 0.02;  // [rad/s]
  constexpr int kTicks = 5000;         // 5 s at 1 kHz
  model::ModelParameters parameters;
  const Eigen::VectorXd q0 = model::standingConfiguration(parameters);
  sim::SimulatorConfig config;
  config.faults.sensors.imu_drift = {kDriftRate, sim::FaultAxis::x, 0.0};
  sim::Simulator simulator(parameters, config);
  simulator.reset(q0, Eigen::VectorXd::Zero(18));
  model::MujocoRobotModel robot(parameters);
  control::EstimatorModel em = control::makeEstimatorModel(robot, q0);
  em.imu_orientation_filter_time = 0.02;
  em.imu_tilt_correction_time = correction_time;
  const model::SoleParameters& sole = parameters.exo.sole;
  em.sole = {.x_min = -sole.back,
             .x_max = sole.length - sole.back,
             .y_min = -0.5 * sole.width,
             .y_max = 0.5 * sole.width};
  robot.update(q0, Eigen::VectorXd::Zero(18));
  control::EstimatorData ed = control::makeEstimatorData(
      robot, control::Side::left, robot.framePlacement(em.sole_frame[0]).position);
  for (int i = 0; i < kTicks; ++i) {
    simulator.setExoskeletonTorques(holdPosture(simulator.sensors(), q0));
    simulator.step();
    EXPECT_TRUE(control::estimate(em, robot, simulator.sensors(), ed));
  }
  const Eigen::VectorXd& q = simulator.truth().q;
  return Eigen::Quaterniond(q[3], q[4], q[5], q[6]).angularDistance(ed.orientation);
}

TEST(EstimatorFilter, ImuTiltOffsetFollowsADriftWithinItsLag) {
  const double uncorrected = attitudeErrorAfterDrift(0.0);
  const double corrected = attitudeErrorAfterDrift(0.3);
  EXPECT_NEAR(uncorrected, 0.02 * 5.0, 0.01) << "[rad]: the drift r t, unseen";
  EXPECT_LT(corrected, 2.0 * 0.02 * 0.3) << "[rad]: within twice the lag r T";
}

}  // namespace
