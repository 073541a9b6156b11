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
      : controller(config(strategy, adapting_steps), belief, belief_targets, reference, start) {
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

// A NaN in the readings: the controller holds its last safe torques and says so, then resumes.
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
  EXPECT_EQ(loop.controller.log().status, control::TickStatus::held_invalid_sensors);
  loop.controller.tick(loop.simulator.sensors(), 1.0);
  EXPECT_EQ(loop.controller.log().status, control::TickStatus::ok);
}

}  // namespace
