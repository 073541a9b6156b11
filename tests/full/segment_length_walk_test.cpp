// A thigh set too long, on the MuJoCo plant (docs/safety.md, "Segment lengths set wrong"): the
// controller's kinematics then give every step's leg odometry the same vertical error, the
// estimated ground sinks step after step, and with the CoM height held above the ground at the
// start the legs stretch by that much: the swing sole ends each single support higher than the
// one before. With the height target above the support sole's estimated height (low-passed,
// `com_height_from_support`, `com_height_level_time`) the drift moves the whole target and the
// sole lands on time. Physics is the reference: the simulator's sole heights.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "exorehab/sim/walk_runner.hpp"
#include "six_step_walk.hpp"

namespace {

using namespace exorehab;

/// The plant's thigh against the controller's belief [-]: 5 %, the fault campaign's largest.
constexpr double kThighTooLong = 1.05;

/// A 6-step OP walk at the nominal pace with the plant's thigh kThighTooLong times the
/// controller's, the CoM height level on or off; `hover` gets the swing sole's height [m] at
/// the last tick of each single support.
sim::WalkResult longThighWalk(bool height_from_support, std::vector<double>& hover) {
  sim::WalkSetup setup = exorehab::testing::sixStepWalk();
  setup.plant_model.exo.thigh_length *= kThighTooLong;
  setup.controller.com_height_from_support = height_from_support;
  setup.controller.com_height_level_time = 2.0;
  auto previous = std::make_shared<sim::TickRow>();
  setup.on_tick = [&hover, previous](const sim::TickRow& row, sim::WalkInput&) {
    const bool was_single = previous->log.phase == control::PhaseKind::single_support;
    if (was_single && row.log.phase != control::PhaseKind::single_support) {
      const int swing = previous->log.support == control::Side::left ? 1 : 0;
      hover.push_back(previous->sole_truth[static_cast<std::size_t>(swing)].z());
    }
    *previous = row;
    return true;
  };
  return sim::runWalk(setup);
}

TEST(SegmentLengths, ALongThighLiftsEachLandingMoreWithTheHeightAboveTheStartsGround) {
  std::vector<double> hover;
  longThighWalk(false, hover);
  ASSERT_GE(hover.size(), 5u);
  // The drift adds up: the fifth landing is at least 7 mm up (about 2.5 mm more per step; a
  // fault-free walk: about 4 mm), 5 mm higher than the first.
  EXPECT_GT(hover[4], 0.007);
  EXPECT_GT(hover[4], hover[0] + 0.005);
}

TEST(SegmentLengths, ALongThighLandsEveryStepOnTimeWithTheHeightAboveTheSupport) {
  std::vector<double> hover;
  const sim::WalkResult r = longThighWalk(true, hover);
  EXPECT_EQ(r.fall, sim::FallReason::none) << "fell at " << r.fall_time;
  EXPECT_EQ(r.steps_completed, 6);
  ASSERT_EQ(hover.size(), 6u);
  // Every sole within 5 mm of the ground when its single support ends, as in a fault-free walk:
  // the low-pass lags a drift of about 2 mm/s by T x 2 mm/s = 4 mm, and no more.
  EXPECT_LT(*std::max_element(hover.begin(), hover.end()), 0.005);
  // It stops growing: the last landing no higher than the fourth (+1 mm of noise).
  EXPECT_LT(hover[5], hover[3] + 0.001);
}

}  // namespace

// A shank set long with the thigh short (the segment grid's failing corner, docs/design.md
// "Landing"): the sole is down before the swing path says so, and the swing leg's joint targets
// P(sigma*) lie below the ground. At the double support the support PD then presses that sole
// in (a spike of two body weights, then a bounce); with `landed_leg_from_encoders` the landed
// leg's targets start at its encoders and the landing stays near the weight it carries. Physics
// is the reference: the simulator's sole force readings in each double support's first 20 ms.
struct LandingForces {
  double largest = 0.0;  ///< the landed sole's largest reading in those 20 ms, every landing [N]
  double weight = 0.0;   ///< both soles' mean reading standing before the first step [N]
};
LandingForces landingForces(bool from_encoders) {
  sim::WalkSetup setup = exorehab::testing::sixStepWalk();
  setup.gait.footsteps.steps = 4;
  setup.plant_model.exo.thigh_length *= 0.95;
  setup.plant_model.exo.shank_length *= 1.025;
  setup.simulator.noise.seed = 2;
  setup.controller.landed_leg_from_encoders = from_encoders;
  constexpr int kLandingTicks = 20;  // 20 ms at the 1 kHz control period
  struct Watch {
    sim::TickRow previous;
    int since_landing = kLandingTicks;  // ticks into the current landing's window
    std::size_t landed = 0;             // the landed sole, by Side
    int standing_ticks = 0;
    LandingForces forces;
  };
  auto watch = std::make_shared<Watch>();
  setup.on_tick = [watch](const sim::TickRow& row, sim::WalkInput&) {
    constexpr double kSettled = 0.5, kFirstTakeOff = 1.0;  // standing, settled [s]
    Watch& w = *watch;
    if (row.log.time >= kSettled && row.log.time < kFirstTakeOff) {
      w.forces.weight += row.log.sole_force[0] + row.log.sole_force[1];
      ++w.standing_ticks;
    }
    const bool was_single = w.previous.log.phase == control::PhaseKind::single_support;
    if (was_single && row.log.phase == control::PhaseKind::double_support) {
      w.since_landing = 0;
      w.landed = w.previous.log.support == control::Side::left ? 1 : 0;
    }
    if (w.since_landing < kLandingTicks) {
      ++w.since_landing;
      w.forces.largest = std::max(w.forces.largest, row.log.sole_force[w.landed]);
    }
    w.previous = row;
    return true;
  };
  sim::runWalk(setup);
  watch->forces.weight /= std::max(watch->standing_ticks, 1);
  return watch->forces;
}

TEST(SegmentLengths, ALandedLegsTargetsFromItsEncodersDoNotPressTheSoleIn) {
  const LandingForces pressed = landingForces(false);
  const LandingForces adopted = landingForces(true);
  ASSERT_GT(pressed.weight, 500.0);
  EXPECT_GT(pressed.largest, 1.5 * pressed.weight)
      << "the swing path's targets press the landed sole in";
  EXPECT_LT(adopted.largest, adopted.weight) << "from the encoders: at most the weight it carries";
}
