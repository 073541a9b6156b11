#include "exorehab/planning/online_planner.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "exorehab/planning/feasible_times.hpp"

namespace exorehab::planning {

const char* toString(PlanStatus status) noexcept {
  switch (status) {
    case PlanStatus::granted:
      return "granted";
    case PlanStatus::overridden:
      return "overridden";
    case PlanStatus::infeasible:
      return "infeasible";
    case PlanStatus::invalid:
      return "invalid";
  }
  return "invalid";
}

namespace {

template <typename... Args>
void setMessage(PlanResult& result, const char* format, Args... args) noexcept {
  std::snprintf(result.message.data(), result.message.size(), format, args...);
}

/// Names the first non-finite or out-of-range input, or returns false when all is valid.
bool findInvalidInput(const PlannerModel& model, const PlanRequest& r,
                      PlanResult& result) noexcept {
  if (!std::isfinite(model.omega) || !(model.omega > 0.0)) {
    setMessage(result, "omega must be finite and > 0 [rad/s], got %g", model.omega);
    return true;
  }
  if (!std::isfinite(model.horizon) || !(model.horizon > kMinimumDuration)) {
    setMessage(result, "horizon must be finite and > %g [s], got %g", kMinimumDuration,
               model.horizon);
    return true;
  }
  if (model.omega * model.horizon > kMaxOmegaHorizon) {
    setMessage(result, "omega * horizon = %g exceeds %g: e^{omega T} would overflow",
               model.omega * model.horizon, kMaxOmegaHorizon);
    return true;
  }
  const double x0[4] = {r.start.x.position, r.start.y.position, r.start.x.velocity,
                        r.start.y.velocity};
  const double xf[4] = {r.goal.x.position, r.goal.y.position, r.goal.x.velocity, r.goal.y.velocity};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(x0[i]) || std::abs(x0[i]) > kMaxMagnitude) {
      setMessage(result, "x0[%d] must be finite and within +-%g, got %g", i, kMaxMagnitude, x0[i]);
      return true;
    }
    if (!std::isfinite(xf[i]) || std::abs(xf[i]) > kMaxMagnitude) {
      setMessage(result, "xf[%d] must be finite and within +-%g, got %g", i, kMaxMagnitude, xf[i]);
      return true;
    }
  }
  const double polygon[4] = {r.polygon.x_min, r.polygon.x_max, r.polygon.y_min, r.polygon.y_max};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(polygon[i]) || std::abs(polygon[i]) > kMaxMagnitude) {
      setMessage(result, "polygon[%d] must be finite and within +-%g m, got %g", i, kMaxMagnitude,
                 polygon[i]);
      return true;
    }
  }
  if (!(r.polygon.x_min < r.polygon.x_max)) {
    setMessage(result, "polygon is empty or inverted in x: x_min %g >= x_max %g [m]",
               r.polygon.x_min, r.polygon.x_max);
    return true;
  }
  if (!(r.polygon.y_min < r.polygon.y_max)) {
    setMessage(result, "polygon is empty or inverted in y: y_min %g >= y_max %g [m]",
               r.polygon.y_min, r.polygon.y_max);
    return true;
  }
  if (!std::isfinite(r.target_time) || !(r.target_time > 0.0)) {
    setMessage(result, "target_time must be finite and > 0 [s], got %g", r.target_time);
    return true;
  }
  if (!std::isfinite(r.remaining_path)) {
    setMessage(result, "remaining_path is not finite (%g)", r.remaining_path);
    return true;
  }
  return false;
}

void fillBand(const TimeIntervals& feasible, double remaining, VelocityBand& band) noexcept {
  band.count = 0;
  if (!(remaining > 0.0)) return;
  for (int i = feasible.count - 1; i >= 0 && band.count < VelocityBand::kCapacity; --i) {
    const double lower = feasible.interval[i].lower;
    const double upper = feasible.interval[i].upper;
    band.range[band.count++] = {remaining / upper, lower > kMinimumDuration
                                                       ? remaining / lower
                                                       : std::numeric_limits<double>::infinity()};
  }
}

/// A duration within kBoundarySnap of a true boundary of TT (not the ends of the search range,
/// where the control is an ordinary one) is moved onto it: there the
/// minimum-energy control is the unique bang-bang one, while just inside it is a nearly
/// bang-bang control whose multipliers blow up (Newton then needs many iterations).
double snapToBoundary(const TimeIntervals& feasible, double horizon, double t) noexcept {
  for (int i = 0; i < feasible.count; ++i) {
    const TimeInterval& iv = feasible.interval[i];
    if (iv.lower > kMinimumDuration && std::abs(t - iv.lower) <= kBoundarySnap) return iv.lower;
    if (iv.upper < horizon && std::abs(t - iv.upper) <= kBoundarySnap) return iv.upper;
  }
  return t;
}

/// The minimum-energy solve found `duration`, taken from TT, outside TT after all (the two
/// feasibility tests disagree by rounding): no plan is reported. The axis plan is overwritten,
/// so the stored plan is dropped too (the controller holds the measured state, as before its
/// first plan), never an empty plan passed off as one.
PlanStatus reportUnreachableDuration(char axis, double duration, PlannerData& data) noexcept {
  PlanResult& result = data.result;
  setMessage(result, "duration %.17g s of TT is unreachable on axis %c at rounding; no plan",
             duration, axis);
  result.feasible.count = 0;
  result.band.count = 0;
  data.has_plan = false;
  result.status = PlanStatus::infeasible;
  return result.status;
}

AxisProblem axisProblem(double omega, lip::AxisState start, lip::AxisState goal, double u_min,
                        double u_max) noexcept {
  return {omega, start, goal, u_min, u_max};
}

}  // namespace

PlanStatus solve(const PlannerModel& model, const PlanRequest& request,
                 PlannerData& data) noexcept {
  PlanResult& result = data.result;
  result.message[0] = '\0';
  result.time = 0.0;
  result.cost = 0.0;
  result.terminal_error = 0.0;
  result.newton_iterations = 0;
  result.feasible.count = 0;
  result.band.count = 0;
  if (findInvalidInput(model, request, result)) {
    result.status = PlanStatus::invalid;
    return result.status;
  }
  const double w = model.omega;
  const AxisProblem px =
      axisProblem(w, request.start.x, request.goal.x, request.polygon.x_min, request.polygon.x_max);
  const AxisProblem py =
      axisProblem(w, request.start.y, request.goal.y, request.polygon.y_min, request.polygon.y_max);
  feasibleTimeSet(px, model.horizon, data.feasible_x);
  feasibleTimeSet(py, model.horizon, data.feasible_y);
  intersect(data.feasible_x, data.feasible_y, result.feasible);
  fillBand(result.feasible, request.remaining_path, result.band);
  if (result.feasible.empty()) {
    setMessage(result,
               "no duration in (0, %g] s reaches x_f: TT_x has %d interval(s), TT_y has %d; "
               "keeping the previous plan",
               model.horizon, data.feasible_x.count, data.feasible_y.count);
    result.status = PlanStatus::infeasible;
    return result.status;
  }
  const bool granted = result.feasible.contains(request.target_time);
  const double T =
      snapToBoundary(result.feasible, model.horizon, result.feasible.nearest(request.target_time));

  const bool warm = data.has_plan;
  const EnergyStatus sx = minimumEnergyControl(px, T, warm ? &data.plan_x : nullptr, data.plan_x);
  const EnergyStatus sy = minimumEnergyControl(py, T, warm ? &data.plan_y : nullptr, data.plan_y);
  if (sx == EnergyStatus::infeasible || sy == EnergyStatus::infeasible) {
    return reportUnreachableDuration(sx == EnergyStatus::infeasible ? 'x' : 'y', T, data);
  }
  data.has_plan = true;
  result.time = T;
  result.cost = data.plan_x.cost + data.plan_y.cost;
  result.terminal_error = std::max(data.plan_x.terminal_error, data.plan_y.terminal_error);
  result.newton_iterations = data.plan_x.iterations + data.plan_y.iterations;
  result.status = granted ? PlanStatus::granted : PlanStatus::overridden;
  if (sx == EnergyStatus::not_converged || sy == EnergyStatus::not_converged) {
    setMessage(result, "minimum-energy control: axis %s did not converge (terminal error %.3g m)",
               sx == EnergyStatus::not_converged ? "x" : "y", result.terminal_error);
  } else if (!granted) {
    setMessage(result, "target time %.6g s is not feasible; nearest feasible duration %.6g s",
               request.target_time, T);
  }
  return result.status;
}

PlanSample samplePlan(const PlannerData& data, double t) noexcept {
  return {evaluatePlan(data.plan_x, t), evaluatePlan(data.plan_y, t)};
}

}  // namespace exorehab::planning
