// The real-time path allocates nothing: global operator new/delete (every form) and, on glibc,
// malloc/calloc/realloc are replaced here by counting versions, armed only around the calls
// under test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <vector>

#include "exorehab/lip/pendulum.hpp"
#include "exorehab/planning/feasible_times.hpp"
#include "exorehab/planning/minimum_energy.hpp"
#include "exorehab/planning/online_planner.hpp"
#include "exorehab/planning/time_intervals.hpp"
#include "reference.hpp"

#include "allocation_counter.hpp"

namespace {

using exorehab::planning::PlannerModel;
using exorehab::planning::PlanRequest;
namespace planning = exorehab::planning;
namespace ref = exorehab::reference;
using exorehab::testing::CountAllocations;

volatile double g_sink = 0.0;

struct Query {
  PlannerModel model;
  PlanRequest request;
};

// Feasible, infeasible and invalid queries, drawn before counting starts.
std::vector<Query> queries() {
  ref::Rng rng(61);
  std::vector<Query> out;
  for (int i = 0; i < 2'000; ++i) {
    Query q;
    q.request = ref::randomRequest(rng, q.model);
    if (i % 10 == 3) q.request.start.x.velocity = std::numeric_limits<double>::quiet_NaN();
    if (i % 10 == 7) q.request.target_time = -1.0;
    if (i % 20 == 9) q.model.omega = 0.0;
    if (i % 20 == 11) q.request.polygon.y_max = q.request.polygon.y_min - 0.1;
    out.push_back(q);
  }
  return out;
}

TEST(Allocation, CounterWorks) {
  long news = 0, mallocs = 0;
  {
    CountAllocations count;
    std::vector<double>* v = new std::vector<double>(100);
    delete v;
    void* p = std::malloc(16);
    std::free(p);
    news = count.news();
    mallocs = count.mallocs();
  }
  EXPECT_GE(news, 2);
#if EXOREHAB_COUNTS_MALLOC
  EXPECT_GE(mallocs, 1);
#else
  (void)mallocs;
#endif
}

TEST(Allocation, SolveAndSampleAllocateNothing) {
  const std::vector<Query> qs = queries();
  planning::PlannerData warm;
  std::vector<planning::PlannerData> cold(qs.size());
  planning::OnlinePlanner object;
  int statuses[4] = {0, 0, 0, 0};
  double sink = 0.0;
  long news = 0, mallocs = 0;
  {
    CountAllocations count;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const planning::PlanStatus s = planning::solve(qs[i].model, qs[i].request, warm);
      ++statuses[static_cast<int>(s)];
      planning::solve(qs[i].model, qs[i].request, cold[i]);
      // The same request again, warm from itself, then a tick later.
      planning::solve(qs[i].model, qs[i].request, warm);
      PlanRequest next = qs[i].request;
      next.target_time *= 0.999;
      planning::solve(qs[i].model, next, warm);
      for (int k = 0; k <= 10; ++k) {
        const planning::PlanSample p = planning::samplePlan(warm, warm.result.time * k / 10);
        sink += p.x.com + p.y.cop;
      }
      sink += object.solve(qs[i].request).time + object.sample(0.01).x.com;
    }
    news = count.news();
    mallocs = count.mallocs();
  }
  EXPECT_EQ(news, 0) << "operator new calls during solve()/samplePlan()";
  EXPECT_EQ(mallocs, 0) << "malloc calls during solve()/samplePlan()";
  EXPECT_GT(statuses[static_cast<int>(planning::PlanStatus::granted)], 50);
  EXPECT_GT(statuses[static_cast<int>(planning::PlanStatus::overridden)], 50);
  EXPECT_GT(statuses[static_cast<int>(planning::PlanStatus::infeasible)], 50);
  EXPECT_GT(statuses[static_cast<int>(planning::PlanStatus::invalid)], 50);
  g_sink = sink;  // keeps the samples alive
}

TEST(Allocation, BuildingBlocksAllocateNothing) {
  ref::Rng rng(62);
  std::vector<planning::AxisProblem> problems;
  for (int i = 0; i < 1'000; ++i) problems.push_back(ref::randomAxisProblem(rng));
  planning::TimeIntervals tt, other, both;
  planning::AxisPlan plan, warm_plan;
  double sink = 0.0;
  long news = 0, mallocs = 0;
  {
    CountAllocations count;
    for (const planning::AxisProblem& p : problems) {
      planning::feasibleTimeSet(p, 5.0, tt);
      sink += planning::reachabilityMargin(p, 0.7);
      sink += planning::isReachable(p, 1.1) ? 1.0 : 0.0;
      sink += planning::requiredMoments(p, 0.9).first;
      if (!tt.empty()) {
        const double T = tt.nearest(0.8);
        planning::minimumEnergyControl(p, T, nullptr, plan);
        planning::minimumEnergyControl(p, T * 1.0001, &plan, warm_plan);
        sink += planning::evaluatePlan(plan, 0.5 * T).com;
      }
      planning::intersect(tt, other, both);
      other = tt;
      sink += exorehab::lip::propagateSaturatedExponentialCop(
                  p.start, {0.1, 0.01, p.u_min, p.u_max}, p.omega, 1.0)
                  .position;
      sink += exorehab::lip::propagateConstantCop(p.start, 0.0, p.omega, 0.5).velocity;
    }
    news = count.news();
    mallocs = count.mallocs();
  }
  EXPECT_EQ(news, 0);
  EXPECT_EQ(mallocs, 0);
  g_sink = sink;
}

}  // namespace
