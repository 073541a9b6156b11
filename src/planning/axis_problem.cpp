#include "exorehab/planning/axis_problem.hpp"

#include <cmath>

namespace exorehab::planning {

RequiredMoments requiredMoments(const AxisProblem& problem, double duration) noexcept {
  const double w = problem.omega;
  const double E = std::exp(-w * duration);
  return {
      lip::divergentComponent(problem.start, w) - E * lip::divergentComponent(problem.goal, w),
      lip::convergentComponent(problem.goal, w) - E * lip::convergentComponent(problem.start, w)};
}

}  // namespace exorehab::planning
