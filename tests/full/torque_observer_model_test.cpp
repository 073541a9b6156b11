// The momentum observer on the MuJoCo model: a known torque injected on a leg's joints of the
// full-body plant (floating base, falling freely, joints held by a PD) is recovered from the
// true state and the drives' torque readings alone.
#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "exorehab/control/torque_observer.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulator.hpp"

namespace {

using namespace exorehab;
using Vector12 = Eigen::Matrix<double, 12, 1>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kLift = 1.2;           // the robot starts this high above its standing [m]
constexpr int kInjectionTick = 40;      // the patient's torque starts here [ticks of 1 ms]
constexpr int kTicks = 300;             // 0.3 s: still in the air after 1.2 m of fall
constexpr double kObserverGain = 50.0;  // [1/s]

struct FallingRun {
  std::vector<Vector6> estimate;  ///< the observer's, per tick
  std::vector<Vector6> injected;  ///< what the plant received on the right leg, per tick
  std::vector<Vector6> velocity;  ///< the right leg's joint rates, per tick [rad/s]
  long allocations = 0;           ///< heap allocations of the observer's updates
};

/// The true state of the plant as the RobotModel's (q, v).
void truthOf(const sim::Simulator& simulator, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const mjData& d = simulator.mujocoData();
  q = Eigen::Map<const Eigen::VectorXd>(d.qpos, q.size());
  v = Eigen::Map<const Eigen::VectorXd>(d.qvel, v.size());
}

/// Drops the robot from kLift above its standing posture; both legs under a joint PD toward a
/// swing-like posture, the right leg's joints also receiving `patient(t)` from kInjectionTick.
template <class Patient>
FallingRun fall(const model::ModelParameters& parameters, Patient patient) {
  sim::SimulatorConfig config;
  config.noise = sim::SensorNoise::none(1);
  sim::Simulator simulator(parameters, config);
  Eigen::VectorXd q0 = model::standingConfiguration(parameters);
  q0[2] += kLift;
  simulator.reset(q0, Eigen::VectorXd::Zero(18));
  model::MujocoRobotModel robot(parameters);
  control::TorqueObserverData data(18);
  control::TorqueObserverConfig observer;
  observer.gain = kObserverGain;
  control::startTorqueObserver(1, data);
  Eigen::VectorXd q(19), v(18);
  Vector12 target = q0.tail<12>();
  target[6] += 0.4;  // the right hip flexes and the knee bends, as in a swing
  target[9] += 0.6;
  FallingRun run;
  for (int k = 0; k < kTicks; ++k) {
    const control::SensorReadings& sensors = simulator.sensors();
    truthOf(simulator, q, v);
    robot.update(q, v);
    {
      exorehab::testing::CountAllocations count;
      control::updateTorqueObserver(observer, robot, v, sensors.joint_torque, 0.001, data);
      run.allocations += count.news();
      count.pause();
    }
    run.estimate.push_back(data.estimate);
    run.velocity.push_back(v.tail<6>());
    const Vector12 drive = 150.0 * (target - sensors.joint_position) - 8.0 * sensors.joint_velocity;
    Vector12 applied = Vector12::Zero();
    if (k >= kInjectionTick) applied.tail<6>() = patient(k * 0.001);
    run.injected.push_back(applied.tail<6>());
    simulator.setExoskeletonTorques(drive);
    simulator.setPatientTorques(applied);
    simulator.step();
  }
  return run;
}

/// A patient pushing the swing forward: hip flexion, knee extension, a little abduction.
Vector6 stepTorque(double) {
  Vector6 torque;
  torque << 20.0, 6.0, -4.0, -15.0, 5.0, 2.0;  // [N m]
  return torque;
}

/// The joints without friction or damping: what the observer sees is the injected torque only.
model::ModelParameters frictionless() {
  model::ModelParameters parameters;
  for (model::JointParameters* joint :
       {&parameters.joints.hip_flexion, &parameters.joints.hip_abduction,
        &parameters.joints.hip_rotation, &parameters.joints.knee, &parameters.joints.ankle_flexion,
        &parameters.joints.ankle_inversion}) {
    joint->friction = 0.0;
    joint->damping = 0.0;
  }
  return parameters;
}

TEST(TorqueObserverModel, RecoversATorqueStepOnTheFallingRobotsLeg) {
  const FallingRun run = fall(frictionless(), stepTorque);
  const Vector6 torque = stepTorque(0.0);
  // Before the torque: nothing (the leg's swing toward its PD target is the drives' own work).
  for (int k = 1; k < kInjectionTick; ++k) {
    EXPECT_LT(run.estimate[k].cwiseAbs().maxCoeff(), 0.2) << "tick " << k;
  }
  // One time constant after: 1 - exp(-1) of the step; five after, the step itself.
  const int one = kInjectionTick + static_cast<int>(1000.0 / kObserverGain);
  const int five = kInjectionTick + static_cast<int>(5000.0 / kObserverGain);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(run.estimate[one][i], (1.0 - std::exp(-1.0)) * torque[i], 0.05 * 20.0)
        << "joint " << i;
    for (int k = five; k < kTicks; ++k) {
      EXPECT_NEAR(run.estimate[k][i], torque[i], 0.3) << "joint " << i << ", tick " << k;
    }
  }
  EXPECT_EQ(run.allocations, 0);
}

TEST(TorqueObserverModel, FollowsAVaryingTorqueWithinItsLag) {
  // 3 Hz, well inside the 8 Hz bandwidth of K = 50 1/s: a phase lag of atan(2 pi 3 / 50).
  const auto wave = [](double t) {
    Vector6 torque = Vector6::Zero();
    torque[0] = 25.0 * std::sin(2.0 * M_PI * 3.0 * t);
    torque[3] = -12.0 * std::cos(2.0 * M_PI * 3.0 * t);
    return torque;
  };
  const FallingRun run = fall(frictionless(), wave);
  // The first-order lag applied to the injected torque, integrated here: the reference.
  Vector6 lagged = Vector6::Zero();
  double worst = 0.0;
  for (int k = 0; k < kTicks; ++k) {
    if (k > 0) lagged += kObserverGain * 0.001 * (run.injected[k - 1] - lagged);
    if (k >= kInjectionTick + 100) {
      worst = std::max(worst, (run.estimate[k] - lagged).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 0.3);
}

TEST(TorqueObserverModel, JointFrictionIsAllItSeesBesideThePatient) {
  // The default joints: dry friction F_j (0.8-1 N m) and viscous damping D_j (0.5 N m s/rad),
  // which no model of the controller holds, show up in the estimate, and nothing else does.
  // Their torque e_j is bounded by F_j + D_j |v_j|, and a first-order lag is a positive
  // operator: |r_j - tau_j| <= lag(F_j + D_j |v_j|) (+ the step's own lag, 0.7 % of it).
  const model::ModelParameters parameters;
  const FallingRun run = fall(parameters, stepTorque);
  const Vector6 torque = stepTorque(0.0);
  const model::JointSetParameters& j = parameters.joints;
  const std::array<const model::JointParameters*, 6> joints{&j.hip_flexion,   &j.hip_abduction,
                                                            &j.hip_rotation,  &j.knee,
                                                            &j.ankle_flexion, &j.ankle_inversion};
  const int five = kInjectionTick + static_cast<int>(5000.0 / kObserverGain);
  Vector6 bound = Vector6::Zero();
  double largest_friction = 0.0;
  for (int k = 1; k < kTicks; ++k) {
    for (int i = 0; i < 6; ++i) {
      const double friction =
          joints[i]->friction + joints[i]->damping * std::abs(run.velocity[k - 1][i]);
      bound[i] += kObserverGain * 0.001 * (friction - bound[i]);
      if (k < five) continue;
      const double error = std::abs(run.estimate[k][i] - torque[i]);
      EXPECT_LT(error, bound[i] + 0.2) << "joint " << i << ", tick " << k;
      largest_friction = std::max(largest_friction, error);
    }
  }
  EXPECT_GT(largest_friction, 0.5);  // the friction is there to be seen
}

}  // namespace
