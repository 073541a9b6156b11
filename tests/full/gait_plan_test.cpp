// Footsteps, swing-foot trajectories and the LIP CoM plan of the nominal gait (no robot model).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "exorehab/gait/com_plan.hpp"
#include "exorehab/gait/footstep_plan.hpp"
#include "exorehab/gait/swing_foot.hpp"
#include "exorehab/lip/support_polygon.hpp"

namespace exorehab::gait {
namespace {

constexpr double kSpacing = 0.20;    // lateral spacing of the soles [m]
constexpr double kComHeight = 0.86;  // [m]

bool insideRectangle(const Eigen::Vector2d& p, const lip::SupportPolygon& r, double slack) {
  return p.x() >= r.x_min - slack && p.x() <= r.x_max + slack && p.y() >= r.y_min - slack &&
         p.y() <= r.y_max + slack;
}

// Convex hull test of p against the corners of two soles (double-support polygon).
bool insideHull(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& corners,
                double slack) {
  // Andrew's monotone chain, then p against every edge.
  std::vector<Eigen::Vector2d> pts = corners;
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t start = hull.size();
    for (const auto& q : pts) {
      while (hull.size() >= start + 2 && cross(hull[hull.size() - 2], hull.back(), q) <= 0) {
        hull.pop_back();
      }
      hull.push_back(q);
    }
    hull.pop_back();
    std::reverse(pts.begin(), pts.end());
  }
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    if (cross(a, b, p) < -slack * (b - a).norm()) return false;
  }
  return true;
}

std::vector<Eigen::Vector2d> soleCorners(const Eigen::Vector3d& sole,
                                         const lip::SupportPolygon& r) {
  const Eigen::Vector2d o = sole.head<2>();
  return {o + Eigen::Vector2d{r.x_min, r.y_min}, o + Eigen::Vector2d{r.x_max, r.y_min},
          o + Eigen::Vector2d{r.x_max, r.y_max}, o + Eigen::Vector2d{r.x_min, r.y_max}};
}

class GaitPlanTest : public ::testing::Test {
 protected:
  GaitParameters parameters;
  FootstepPlan footsteps = planFootsteps(parameters, kSpacing);
  ComPlan com = ComPlan::build(parameters, footsteps, kComHeight);
};

TEST_F(GaitPlanTest, FootstepsWalkStraightAndEndFeetTogether) {
  const auto& p = parameters.footsteps;
  ASSERT_EQ(static_cast<int>(footsteps.steps.size()), p.steps);
  EXPECT_EQ(footsteps.steps.front().swing, SupportSide::right);
  EXPECT_EQ(footsteps.initial_left.x(), footsteps.initial_right.x());
  EXPECT_NEAR(footsteps.initial_left.y() - footsteps.initial_right.y(), kSpacing, 1e-15);
  for (const Step& step : footsteps.steps) {
    EXPECT_NE(step.support, step.swing);
    if (step.index > 0) {
      EXPECT_EQ(step.swing, footsteps.steps[step.index - 1].support);
    }
    EXPECT_EQ(step.swing_start.y(), step.swing_end.y());  // straight lines
    const double expected_x =
        step.index + 1 < p.steps ? (step.index + 1) * p.step_length : (p.steps - 1) * p.step_length;
    EXPECT_NEAR(step.swing_end.x(), expected_x, 1e-12) << "step " << step.index;
    EXPECT_NEAR(step.touch_down - step.take_off, parameters.timing.single_support, 1e-12);
  }
  // Ending standing, feet side by side, (N - 1) step lengths ahead.
  EXPECT_NEAR(footsteps.final_left.x(), footsteps.final_right.x(), 1e-12);
  EXPECT_NEAR(footsteps.final_left.x(), (p.steps - 1) * p.step_length, 1e-12);
  const auto& t = parameters.timing;
  EXPECT_NEAR(footsteps.duration,
              t.initial_transfer + p.steps * t.single_support + (p.steps - 1) * t.double_support +
                  t.final_transfer,
              1e-12);
}

TEST_F(GaitPlanTest, PhasesAreContiguousAndAlternate) {
  ASSERT_EQ(footsteps.phases.size(), 2 * footsteps.steps.size() + 1);
  EXPECT_EQ(footsteps.phases.front().start, 0.0);
  for (std::size_t i = 1; i < footsteps.phases.size(); ++i) {
    EXPECT_EQ(footsteps.phases[i].start, footsteps.phases[i - 1].end);
    EXPECT_NE(footsteps.phases[i].kind, footsteps.phases[i - 1].kind);
  }
  EXPECT_EQ(footsteps.phases.back().end, footsteps.duration);
  EXPECT_EQ(footsteps.phaseAt(1.5).kind, PhaseKind::single_support);
  EXPECT_EQ(footsteps.phaseAt(1.95).kind, PhaseKind::double_support);
  EXPECT_EQ(footsteps.phaseAt(-1.0).kind, PhaseKind::double_support);
}

TEST_F(GaitPlanTest, SwingFootLiftsByTheClearanceAndRestsAtBothEnds) {
  const Eigen::Vector3d from{0.0, -0.1, 0.0};
  const Eigen::Vector3d to{0.4, -0.1, 0.0};
  const auto& s = parameters.swing;
  const double duration = parameters.timing.single_support;
  double highest = 0.0;
  double lowest = 1.0;
  for (int i = 0; i <= 9000; ++i) {
    const double t = duration * i / 9000.0;
    const FootState foot = swingFoot(from, to, s.clearance, s.lift_peak, duration, t);
    highest = std::max(highest, foot.position.z());
    lowest = std::min(lowest, foot.position.z());
    // Velocity is the derivative of the position.
    const double d = 1e-6;
    if (t > d && t < duration - d) {
      const Eigen::Vector3d rate =
          (swingFoot(from, to, s.clearance, s.lift_peak, duration, t + d).position -
           swingFoot(from, to, s.clearance, s.lift_peak, duration, t - d).position) /
          (2 * d);
      EXPECT_LT((rate - foot.velocity).norm(), 1e-6) << "t=" << t;
    }
  }
  EXPECT_NEAR(highest, s.clearance, 1e-6);
  EXPECT_GE(lowest, 0.0);
  const FootState start = swingFoot(from, to, s.clearance, s.lift_peak, duration, 0.0);
  const FootState end = swingFoot(from, to, s.clearance, s.lift_peak, duration, duration);
  EXPECT_EQ(start.position, from);
  EXPECT_LT((end.position - to).norm(), 1e-15);
  EXPECT_LT(start.velocity.norm(), 1e-15);
  EXPECT_LT(end.velocity.norm(), 1e-15);
  EXPECT_NEAR(
      swingFoot(from, to, s.clearance, s.lift_peak, duration, s.lift_peak * duration).position.z(),
      s.clearance, 1e-12);
}

TEST_F(GaitPlanTest, SupportFootStaysAndSwingFootMoves) {
  for (const Step& step : footsteps.steps) {
    for (double f : {0.0, 0.3, 0.7, 1.0}) {
      const double t = step.take_off + f * (step.touch_down - step.take_off);
      const FeetState feet = feetAt(footsteps, parameters.swing, t);
      EXPECT_EQ(feet[step.support].position, step.support_sole);
      EXPECT_EQ(feet[step.support].velocity, Eigen::Vector3d::Zero());
    }
    const double mid = 0.5 * (step.take_off + step.touch_down);
    EXPECT_GT(feetAt(footsteps, parameters.swing, mid)[step.swing].position.z(), 0.01);
  }
}

TEST_F(GaitPlanTest, ComFollowsTheLipExactly) {
  // c'' = omega^2 (c - u), eq. (3), by central differences of the position; and c' likewise.
  const double w2 = com.omega() * com.omega();
  const double d = 1e-4;
  for (double t = d; t < com.duration() - d; t += 1e-3) {
    const ComSample s = com.sample(t);
    const Eigen::Vector2d before = com.sample(t - d).position;
    const Eigen::Vector2d after = com.sample(t + d).position;
    const Eigen::Vector2d acceleration = (after - 2 * s.position + before) / (d * d);
    const Eigen::Vector2d velocity = (after - before) / (2 * d);
    ASSERT_LT((acceleration - w2 * (s.position - s.cop)).norm(), 1e-3) << "t=" << t;
    ASSERT_LT((velocity - s.velocity).norm(), 1e-6) << "t=" << t;
    ASSERT_LT((s.dcm - (s.position + s.velocity / com.omega())).norm(), 1e-12);
  }
  EXPECT_NEAR(com.omega(), std::sqrt(parameters.com.gravity / kComHeight), 1e-12);
}

TEST_F(GaitPlanTest, ComStartsAndEndsAtRest) {
  for (double t : {0.0, com.duration()}) {
    const ComSample s = com.sample(t);
    EXPECT_LT(s.velocity.norm(), 1e-9) << "t=" << t;
    EXPECT_LT(s.acceleration.norm(), 1e-8) << "t=" << t;
    EXPECT_LT((s.position - s.cop).norm(), 1e-9) << "t=" << t;
  }
  const Eigen::Vector2d standing{parameters.com.standing_x, 0.0};
  EXPECT_LT((com.sample(0.0).position - standing).norm(), 1e-9);
  const Eigen::Vector2d end =
      0.5 * (footsteps.final_left + footsteps.final_right).head<2>() + standing;
  EXPECT_LT((com.sample(com.duration()).position - end).norm(), 1e-9);
}

TEST_F(GaitPlanTest, CopStaysInTheSupportPolygon) {
  const auto& sole = parameters.sole;
  int single = 0;
  for (double t = 0.0; t <= com.duration(); t += 1e-3) {
    const Eigen::Vector2d cop = com.sample(t).cop;
    const GaitPhase& phase = footsteps.phaseAt(t);
    const FeetState feet = feetAt(footsteps, parameters.swing, t);
    if (phase.kind == PhaseKind::single_support) {
      const Step& step = footsteps.steps[static_cast<std::size_t>(phase.step)];
      // Interior of the sole, in the support-sole frame.
      ASSERT_TRUE(insideRectangle(cop - step.support_sole.head<2>(), sole, 0.0))
          << "t=" << t << " cop=" << cop.transpose();
      ++single;
    } else {
      std::vector<Eigen::Vector2d> corners = soleCorners(feet.left.position, sole);
      const auto right = soleCorners(feet.right.position, sole);
      corners.insert(corners.end(), right.begin(), right.end());
      ASSERT_TRUE(insideHull(cop, corners, 1e-12)) << "t=" << t << " cop=" << cop.transpose();
    }
  }
  EXPECT_GT(single, 8000);
}

TEST_F(GaitPlanTest, LipStateAtTheEndOfEachStepIsPeriodicInTheMiddle) {
  // In the steady middle of the walk, x_f in the support-sole frame repeats (mirrored in y).
  const auto local = [&](const Step& step, double t) {
    const ComSample s = com.sample(t);
    return Eigen::Vector4d{s.position.x() - step.support_sole.x(),
                           s.position.y() - step.support_sole.y(), s.velocity.x(), s.velocity.y()};
  };
  const Eigen::Vector4d a = local(footsteps.steps[4], footsteps.steps[4].touch_down);
  const Eigen::Vector4d b = local(footsteps.steps[5], footsteps.steps[5].touch_down);
  EXPECT_NEAR(a(0), b(0), 1e-5);
  EXPECT_NEAR(a(1), -b(1), 1e-5);
  EXPECT_NEAR(a(2), b(2), 1e-5);
  EXPECT_NEAR(a(3), -b(3), 1e-5);
  EXPECT_GT(a(2), 0.0);  // moving forward at touch-down
}

// Regression (found by AddressSanitizer): the final transfer's knots were built from a reference
// into the knot vector they grow. Every step count moves the vector's reallocation to another
// knot; the final transfer must start from the last toe point and stay between the two soles.
TEST(GaitPlanFinalTransfer, StartsFromTheLastToePointForEveryStepCount) {
  for (int steps = 1; steps <= 24; ++steps) {
    GaitParameters parameters;
    parameters.footsteps.steps = steps;
    const FootstepPlan footsteps = planFootsteps(parameters, kSpacing);
    const ComPlan com = ComPlan::build(parameters, footsteps, kComHeight);
    const Step& last = footsteps.steps.back();
    std::vector<Eigen::Vector2d> corners = soleCorners(footsteps.final_left, parameters.sole);
    const auto right = soleCorners(footsteps.final_right, parameters.sole);
    corners.insert(corners.end(), right.begin(), right.end());
    const double transfer = com.duration() - last.touch_down;
    for (int i = 0; i <= 100; ++i) {
      const double t = last.touch_down + transfer * i / 100.0;
      const Eigen::Vector2d cop = com.sample(t).cop;
      ASSERT_TRUE(insideHull(cop, corners, 1e-12))
          << "steps=" << steps << " t=" << t << " cop=" << cop.transpose();
    }
    // The CoP is continuous at touch-down: the transfer starts where single support ended.
    const double before = last.touch_down - 1e-9;
    EXPECT_LT((com.sample(before).cop - com.sample(last.touch_down + 1e-9).cop).norm(), 1e-6)
        << "steps=" << steps;
  }
}

TEST_F(GaitPlanTest, RejectsANonPositiveHeightOrSpacing) {
  EXPECT_THROW(ComPlan::build(parameters, footsteps, 0.0), std::invalid_argument);
  EXPECT_THROW(planFootsteps(parameters, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace exorehab::gait
