// The 1 kHz controller tick: no heap allocation, NaN sensors held safely.
#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "exorehab/control/walk_controller.hpp"
#include "exorehab/gait/gait_model.hpp"
#include "exorehab/gait/nominal_gait.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulator.hpp"
#include "exorehab/sim/walk_reference_builder.hpp"

namespace {

using namespace exorehab;

struct Loop {
  model::ModelParameters parameters;
  model::MujocoRobotModel belief{parameters};
  model::MujocoRobotModel belief_targets{parameters};
  gait::NominalGait nominal =
      gait::NominalGait::build(gait::GaitParameters{}, belief,
                               model::standingConfiguration(parameters), gait::jointLimits(belief));
  control::WalkReference reference = sim::makeWalkReference(nominal);
  Eigen::VectorXd start = nominal.configurations().col(0);
  sim::Simulator simulator{parameters, sim::SimulatorConfig{}};
  control::WalkController controller;

  explicit Loop(control::Strategy strategy, bool adapting_steps = false)
      : Loop(config(strategy, adapting_steps)) {}
  explicit Loop(const control::WalkControllerConfig& c)
      : controller(c, belief, belief_targets, reference, start) {
    simulator.reset(simulator.placedOnGround(start), Eigen::VectorXd::Zero(18));
  }
  static control::WalkControllerConfig config(control::Strategy strategy, bool adapting_steps) {
    control::WalkControllerConfig c;
    c.strategy = strategy;
    // Step adaptation with no deadband: its offsets (and their leg Jacobian) act every tick.
    c.step_adaptation.enabled = adapting_steps;
    if (adapting_steps) c.step_adaptation.deadband = 0.0;
    return c;
  }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) {
      simulator.setExoskeletonTorques(controller.tick(simulator.sensors(), 1.0));
      simulator.step();
    }
  }
};

// Through the initial double support, the first take-off and single support (planner solves
// every tick), the tick allocates nothing, for both strategies.
TEST(WalkController, TickAllocatesNothing) {
  for (const auto strategy :
       {control::Strategy::online_planning, control::Strategy::time_rescaling}) {
    Loop loop(strategy);
    loop.run(200);  // warm-up inside the first double support
    long allocations = 0;
    {
      exorehab::testing::CountAllocations count;
      for (int i = 0; i < 2000; ++i) {
        const control::Vector12& torque = loop.controller.tick(loop.simulator.sensors(), 1.0);
        count.pause();
        loop.simulator.setExoskeletonTorques(torque);
        loop.simulator.step();
        count.resume();
      }
      allocations = count.news();
    }
    EXPECT_EQ(allocations, 0) << control::toString(strategy);
    // The counter does see an allocation.
    {
      exorehab::testing::CountAllocations count;
      void* volatile probe = ::operator new(16);  // an explicit call, never elided
      ::operator delete(probe);
      allocations = count.news();
    }
    EXPECT_EQ(allocations, 1);
    EXPECT_GE(loop.controller.stepsCompleted(), 1) << "the window covers a single support";
  }
}

// The same with the step adaptation acting in every single-support tick.
TEST(WalkController, TickWithStepAdaptationAllocatesNothing) {
  Loop loop(control::Strategy::online_planning, true);
  loop.run(200);
  long allocations = 0;
  bool adapted = false;
  {
    exorehab::testing::CountAllocations count;
    for (int i = 0; i < 2000; ++i) {
      const control::Vector12& torque = loop.controller.tick(loop.simulator.sensors(), 1.0);
      count.pause();
      adapted = adapted || !loop.controller.log().landing_offset.isZero(0.0);
      loop.simulator.setExoskeletonTorques(torque);
      loop.simulator.step();
      count.resume();
    }
    allocations = count.news();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(adapted) << "the window never adapted a step";
}

// A NaN in an encoder: the controller holds its last safe torques and says so, then resumes. An
// infinite IMU attitude with the IMU's coast off is held the same way; with it (the default) the
// tick runs on the IMU's last readings.
TEST(WalkController, NanSensorHoldsLastTorques) {
  Loop loop(control::Strategy::online_planning);
  loop.run(300);
  const control::Vector12 before = loop.controller.tick(loop.simulator.sensors(), 1.0);
  control::SensorReadings broken = loop.simulator.sensors();
  broken.joint_position[3] = std::nan("");
  const control::Vector12 held = loop.controller.tick(broken, 1.0);
  EXPECT_EQ(loop.controller.log().status, control::TickStatus::held_invalid_sensors);
  EXPECT_TRUE(held.allFinite());
  EXPECT_EQ(held, before);
  broken = loop.simulator.sensors();
  broken.imu_orientation.coeffs().setConstant(std::numeric_limits<double>::infinity());
  loop.controller.tick(broken, 1.0);
  EXPECT_EQ(loop.controller.log().status, control::TickStatus::ok) << "coasted";
  loop.controller.tick(loop.simulator.sensors(), 1.0);
  EXPECT_EQ(loop.controller.log().status, control::TickStatus::ok);

  control::WalkControllerConfig no_coast = Loop::config(control::Strategy::online_planning, false);
  no_coast.safety.imu_coast_time = 0.0;
  Loop uncoasted(no_coast);
  uncoasted.run(300);
  broken = uncoasted.simulator.sensors();
  broken.imu_orientation.coeffs().setConstant(std::numeric_limits<double>::infinity());
  uncoasted.controller.tick(broken, 1.0);
  EXPECT_EQ(uncoasted.controller.log().status, control::TickStatus::held_invalid_sensors);
}

// Every encoder lost for 80 ms late in the first double support (the weight leaving one sole, as
// in the fault campaign's NaN bursts that fell), the held torques acting meanwhile:
// the body moves under them, and the first tick after the burst resumes the joint PD from the
// held torques (its targets restart at the joints as read, with the PD's last errors) instead of
// pulling the joints back to where they were: a jolt of Kp (q_before - q) + Kd (v_before - v),
// 7.5 kN m on an ankle here without the resumption (0.5 kN m with it).
TEST(WalkController, ResumesFromTheHeldTorquesAfterLostReadings) {
  Loop loop(control::Strategy::online_planning);
  loop.run(2050);
  ASSERT_EQ(loop.controller.log().phase, control::PhaseKind::double_support);
  const control::SensorReadings before = loop.simulator.sensors();
  const control::Vector12 held = loop.controller.tick(before, 1.0);
  loop.simulator.setExoskeletonTorques(held);
  loop.simulator.step();
  for (int tick = 0; tick < 80; ++tick) {
    control::SensorReadings lost = loop.simulator.sensors();
    lost.joint_position.setConstant(std::nan(""));
    EXPECT_EQ(loop.controller.tick(lost, 1.0), held);
    loop.simulator.setExoskeletonTorques(held);
    loop.simulator.step();
  }
  const control::SensorReadings back = loop.simulator.sensors();
  const control::WalkControllerConfig config;
  const control::Vector12 jolt =
      config.support_stiffness.cwiseProduct(before.joint_position - back.joint_position) +
      config.support_damping.cwiseProduct(before.joint_velocity - back.joint_velocity);
  long allocations = 0;
  control::Vector12 resumed;
  {
    exorehab::testing::CountAllocations count;
    resumed = loop.controller.tick(back, 1.0);
    allocations = count.news();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(jolt.cwiseAbs().maxCoeff(), 100.0) << "the body hardly moved: no jolt to avoid";
  EXPECT_LT((resumed - held).cwiseAbs().maxCoeff(), 0.2 * jolt.cwiseAbs().maxCoeff());
}

// A sideways shove of the pelvis while standing in the first double support tips the robot onto
// one sole and the other leaves the ground (the simulator's truth is the reference: 12 cm for
// 400 N, 1.4 cm for 150 N): the controller finds it from its estimate (sole_rise, a fall
// warning), and only once the soles are max_sole_rise apart in height; the lighter shove is not
// found.
TEST(WalkController, ASoleThatLeavesTheGroundInDoubleSupportWarnsOfAFall) {
  const double limit = control::SafetyConfig{}.max_sole_rise;  // [m]
  constexpr int kShoveTicks = 100;                             // 0.1 s
  // How far the estimated height difference may lie from the truth's [m].
  constexpr double kEstimateError = 0.005;
  // A shove of `force` [N] leftward for kShoveTicks: the largest truth height between the soles
  // [m], and that height when sole_rise was first found (< 0: never).
  const auto shove = [&](double force) {
    Loop loop(control::Strategy::online_planning);
    loop.run(300);
    double highest = 0.0;             // the largest height between the soles [m]
    double height_when_found = -1.0;  // [m]; < 0: never found
    for (int tick = 0; tick < 700; ++tick) {
      if (tick < kShoveTicks) loop.simulator.setPushForce({0.0, force, 0.0});
      loop.simulator.setExoskeletonTorques(loop.controller.tick(loop.simulator.sensors(), 1.0));
      loop.simulator.step();
      const auto& soles = loop.simulator.truth().sole_position;
      const double height = std::abs(soles[0].z() - soles[1].z());
      highest = std::max(highest, height);
      if (height_when_found < 0.0 &&
          (loop.controller.log().hazards & control::bit(control::Hazard::sole_rise)) != 0) {
        height_when_found = height;
      }
    }
    return std::pair{highest, height_when_found};
  };
  const auto [heavy_rise, heavy_found] = shove(400.0);
  EXPECT_GT(heavy_rise, limit + 0.01);
  EXPECT_GT(heavy_found, limit - kEstimateError) << "found before the sole was that far up";
  const auto [light_rise, light_found] = shove(150.0);
  EXPECT_LT(light_rise, limit - 0.01);
  EXPECT_LT(light_found, 0.0) << "found while no sole left the ground that far";
}

}  // namespace
