// Solves one balance-planning problem with exorehab::core and prints what the planner decided.
#include <cstdio>

#include "exorehab/planning/online_planner.hpp"

int main() {
  namespace planning = exorehab::planning;

  planning::OnlinePlanner planner(planning::PlannerModel{3.4, 5.0});

  // One single-support step in the support-sole frame: the CoM passes over the ankle at
  // 0.37 m/s (a nominal LIP step of 0.9 s), and the patient asks for a slower 1.2 s.
  planning::PlanRequest request;
  request.start = {{-0.1, 0.37345}, {0.0, 0.0}};
  request.goal = {{0.1, 0.37345}, {0.0, 0.0}};
  request.polygon = {-0.057, 0.293, -0.061, 0.061};
  request.target_time = 1.2;
  request.remaining_path = 0.6;

  const planning::PlanResult& result = planner.solve(request);
  std::printf("status: %s\n", planning::toString(result.status));
  std::printf("time: %.6f s\n", result.time);
  std::printf("cost: %.6g m^2 s\n", result.cost);
  if (result.status == planning::PlanStatus::granted ||
      result.status == planning::PlanStatus::overridden) {
    const planning::PlanSample end = planner.sample(result.time);
    std::printf("end CoM: %.6f %.6f m\n", end.x.com, end.y.com);
  }
  return result.status == planning::PlanStatus::invalid ? 1 : 0;
}
