// The Ipopt transcription of Problem 1 (the baseline of `exorehab bench plan`) and the
// closed-form planner agree: same T_opt to within the transcription's discretisation, terminal
// constraints met, energy no lower than the continuous optimum.
#include <gtest/gtest.h>

// The baseline lives in bench/ (target exorehab_baseline, linked with Ipopt); this test needs
//   target_link_libraries(ipopt_baseline_test PRIVATE exorehab_baseline)
// in tests/CMakeLists.txt. Without it the header is not on the include path and the test
// reports itself skipped instead of breaking the build.
#if __has_include("baseline/ipopt_transcription.hpp")
#include "baseline/ipopt_transcription.hpp"

#include <cmath>
#include <random>
#include <vector>

#include "exorehab/gait/lip_walk.hpp"

namespace exorehab::baseline {
namespace {

constexpr int kCells = 50;

/// Discretisation error of T_opt on a boundary of TT with N cells of h = T/N: the transcription's
/// T converges as h^2 (measured: 7e-5 s at h = 9 ms); plus the shift of the W-penalty.
double boundaryTolerance(double duration) {
  const double h = duration / kCells;
  return 5.0 * h * h + 1e-5;
}

/// Exact propagation of one axis under piecewise-constant CoP pieces of equal length.
lip::AxisState propagate(lip::AxisState s, const std::vector<double>& cop, double duration,
                         double omega) {
  const double h = duration / static_cast<double>(cop.size());
  double xi = lip::divergentComponent(s, omega);
  double zeta = lip::convergentComponent(s, omega);
  for (double u : cop) {
    xi = u + std::exp(omega * h) * (xi - u);
    zeta = u + std::exp(-omega * h) * (zeta - u);
  }
  return lip::stateFromComponents(xi, zeta, omega);
}

class IpoptBaseline : public ::testing::Test {
 protected:
  IpoptBaseline()
      : walk_(gait::makeLipWalk()),
        ipopt_(walk_.omega, options()),
        planner_(planning::PlannerModel{walk_.omega, 5.0}) {}

  static TranscriptionOptions options() {
    TranscriptionOptions o;
    o.cells = kCells;
    return o;
  }

  planning::PlanRequest walkRequest(double target_time) const {
    planning::PlanRequest r;
    r.start = walk_.steps[0].start;
    r.goal = walk_.steps[0].goal;
    r.polygon = walk_.parameters.sole;
    r.target_time = target_time;
    return r;
  }

  const planning::PlanResult& solveOp(const planning::PlanRequest& request) {
    planner_.reset();
    return planner_.solve(request);
  }

  static void expectInsidePolygon(const TranscriptionResult& r, const planning::SupportPolygon& p) {
    for (double u : r.cop_x) {
      EXPECT_GE(u, p.x_min - 1e-6);
      EXPECT_LE(u, p.x_max + 1e-6);
    }
    for (double u : r.cop_y) {
      EXPECT_GE(u, p.y_min - 1e-6);
      EXPECT_LE(u, p.y_max + 1e-6);
    }
  }

  gait::LipWalk walk_;
  IpoptTranscription ipopt_;
  planning::OnlinePlanner planner_;
};

TEST_F(IpoptBaseline, GrantsAFeasibleTargetTimeWithNearlyTheContinuousEnergy) {
  for (double target : {0.9, 0.6, 1.5, 3.0}) {
    const planning::PlanRequest request = walkRequest(target);
    const planning::PlanResult& op = solveOp(request);
    ASSERT_EQ(op.status, planning::PlanStatus::granted) << "T_t=" << target;
    const TranscriptionResult r = ipopt_.solve(request);
    ASSERT_TRUE(r.converged) << "T_t=" << target << " Ipopt status " << r.ipopt_status;
    EXPECT_NEAR(r.time, op.time, 1e-6) << "T_t=" << target;
    EXPECT_LT(r.terminal_error, 1e-7) << "T_t=" << target;
    // Piecewise-constant controls are a subset of all controls: never below the optimum, and
    // close to it on 50 cells.
    EXPECT_GE(r.cost, op.cost * (1.0 - 1e-9)) << "T_t=" << target;
    EXPECT_LE(r.cost, op.cost * 1.05) << "T_t=" << target;
    EXPECT_NEAR(r.objective, r.cost + 1e5 * (r.time - target) * (r.time - target), 1e-12);
    expectInsidePolygon(r, request.polygon);
  }
}

TEST_F(IpoptBaseline, OverridesATooShortTargetToTheSameBoundary) {
  for (double target : {0.1, 0.3, 0.45}) {
    const planning::PlanRequest request = walkRequest(target);
    const planning::PlanResult& op = solveOp(request);
    ASSERT_EQ(op.status, planning::PlanStatus::overridden) << "T_t=" << target;
    const TranscriptionResult r = ipopt_.solve(request);
    ASSERT_TRUE(r.converged) << "T_t=" << target << " Ipopt status " << r.ipopt_status;
    // The discretised feasible set is inside the continuous one: T at or just above T_min.
    EXPECT_GE(r.time, op.time - 1e-6) << "T_t=" << target;
    EXPECT_LE(r.time, op.time + boundaryTolerance(op.time)) << "T_t=" << target;
    EXPECT_LT(r.terminal_error, 1e-7) << "T_t=" << target;
    expectInsidePolygon(r, request.polygon);
  }
}

TEST_F(IpoptBaseline, AgreesAlongAFastWalksQueryStream) {
  gait::LipWalkParameters p;
  p.steps = 1;
  const gait::LipWalk walk = gait::makeLipWalk(p);
  const std::vector<double> pace{1.5};
  const gait::QueryStream stream = gait::makeQueryStream(walk, pace);
  int compared = 0;
  for (std::size_t i = 0; i < stream.requests.size(); i += 97) {
    const gait::QueryAnswer& op = stream.answers[i];
    if (op.status != planning::PlanStatus::granted &&
        op.status != planning::PlanStatus::overridden) {
      continue;
    }
    const TranscriptionResult r = ipopt_.solve(stream.requests[i]);
    if (!r.converged) continue;
    ++compared;
    const double tolerance =
        op.status == planning::PlanStatus::granted ? 1e-6 : boundaryTolerance(op.time);
    EXPECT_NEAR(r.time, op.time, tolerance) << "query " << i;
    EXPECT_LT(r.terminal_error, 1e-7) << "query " << i;
  }
  EXPECT_GE(compared, 4);
}

TEST_F(IpoptBaseline, MatchesThePlannerOnRandomFeasibleProblems) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const planning::SupportPolygon polygon = walk_.parameters.sole;
  const double w = walk_.omega;
  for (int trial = 0; trial < 12; ++trial) {
    // A goal reached by a random CoP in the polygon over T*: T* is feasible by construction.
    const double duration = 0.2 + 1.3 * unit(rng);
    std::vector<double> ux(4), uy(4);
    for (double& u : ux) u = polygon.x_min + (polygon.x_max - polygon.x_min) * unit(rng);
    for (double& u : uy) u = polygon.y_min + (polygon.y_max - polygon.y_min) * unit(rng);
    planning::PlanRequest request;
    request.polygon = polygon;
    request.start.x = {0.12 + 0.1 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5)};
    request.start.y = {0.1 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5)};
    request.goal.x = propagate(request.start.x, ux, duration, w);
    request.goal.y = propagate(request.start.y, uy, duration, w);
    request.target_time = duration;
    const planning::PlanResult& op = solveOp(request);
    ASSERT_EQ(op.status, planning::PlanStatus::granted) << "trial " << trial;
    const TranscriptionResult r = ipopt_.solve(request);
    ASSERT_TRUE(r.converged) << "trial " << trial << " Ipopt status " << r.ipopt_status;
    EXPECT_NEAR(r.time, duration, 1e-6) << "trial " << trial;
    EXPECT_LT(r.terminal_error, 1e-7) << "trial " << trial;
    EXPECT_GE(r.cost, op.cost * (1.0 - 1e-9)) << "trial " << trial;
    expectInsidePolygon(r, polygon);
  }
}

TEST(IpoptTranscription, RejectsBadOptions) {
  TranscriptionOptions o;
  o.cells = 0;
  EXPECT_THROW(IpoptTranscription(3.4, o), std::invalid_argument);
  EXPECT_THROW(IpoptTranscription(-1.0), std::invalid_argument);
}

}  // namespace
}  // namespace exorehab::baseline
#else
TEST(IpoptBaseline, NeedsTheBaselineLibrary) {
  GTEST_SKIP() << "ipopt_baseline_test is not linked with exorehab_baseline (tests/CMakeLists.txt)";
}
#endif
