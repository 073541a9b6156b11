// The torque observer in the closed loop: an OP walk of a simulated patient pushing at 1.2x
// the nominal pace, whose swing hip torque the simulator applies and logs (the controller never
// sees it). The observer's estimate of it, from the estimate and the drives' readings, must
// follow it: the reference is the simulator's applied torque.
#include <gtest/gtest.h>

#include <cmath>

#include "exorehab/sim/walk_runner.hpp"

namespace {

using namespace exorehab;

struct Agreement {
  double mean_error = 0.0;   ///< mean |tau_hat - tau_u| over single-support ticks [N m]
  double correlation = 0.0;  ///< Pearson's, of the same series [-]
  double mean_torque = 0.0;  ///< mean |tau_u| [N m]
  int ticks = 0;
};

/// A 4-step OP walk of the patient at 1.2x; the swing hip's estimate against the applied torque.
Agreement hipAgreement(bool noiseless, bool observer) {
  sim::WalkSetup setup;
  setup.controller.strategy = control::Strategy::online_planning;
  setup.controller.torque_observer.enabled = observer;
  setup.gait.footsteps.steps = 4;
  setup.pace.kind = sim::PaceProfile::Kind::patient;
  setup.pace.step_ratios = {1.2};
  if (noiseless) setup.simulator.noise = sim::SensorNoise::none(1);
  const sim::WalkResult result = sim::runWalk(setup);
  EXPECT_TRUE(result.completed);
  Agreement a;
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (const sim::TickRow& row : result.rows) {
    if (row.log.phase != control::PhaseKind::single_support) continue;
    const double x = row.log.observed_torque[0], y = row.patient_hip_torque;
    a.mean_error += std::abs(x - y);
    a.mean_torque += std::abs(y);
    sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    ++a.ticks;
  }
  const double n = a.ticks;
  a.mean_error /= n;
  a.mean_torque /= n;
  const double covariance = sxy / n - sx / n * sy / n;
  const double spread = std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
  a.correlation = spread > 0.0 ? covariance / spread : 0.0;
  return a;
}

TEST(TorqueObserverWalk, FollowsThePatientsHipTorqueWithoutNoise) {
  const Agreement a = hipAgreement(true, true);
  ASSERT_GT(a.ticks, 2000);
  EXPECT_GT(a.mean_torque, 5.0);  // the patient does push
  // Left over: the 40 ms lag, the joints' friction (about 1 N m), the swing sole's contacts at
  // its take-off and landing.
  // Measured (K = 25 1/s): 3.9 N m of error on a mean torque of 9.5 N m, correlation 0.934.
  EXPECT_LT(a.mean_error, 0.5 * a.mean_torque) << a.mean_torque;
  EXPECT_GT(a.correlation, 0.9);
}

TEST(TorqueObserverWalk, FollowsItThroughTheDefaultSensorNoise) {
  const Agreement a = hipAgreement(false, true);
  // The encoders' rate noise (0.01 rad/s) through the leg's inertia and the gain: measured
  // 4.6 N m of error on 9.3 N m, correlation 0.902.
  EXPECT_LT(a.mean_error, 0.6 * a.mean_torque) << a.mean_torque;
  EXPECT_GT(a.correlation, 0.85);
}

TEST(TorqueObserverWalk, OffItEstimatesNothing) {
  const Agreement a = hipAgreement(true, false);
  EXPECT_NEAR(a.mean_error, a.mean_torque, 1e-12);
  EXPECT_EQ(a.correlation, 0.0);
}

}  // namespace
