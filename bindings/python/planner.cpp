// The planner in Python: exorehab.plan() solves Problem 1 for one request with a fresh planner
// (as each line of `exorehab plan`), exorehab.Plan samples it and gives the feasible durations
// and the feasible-velocity band.
#include <pybind11/stl.h>

#include <array>
#include <cstring>
#include <stdexcept>

#include "bindings.hpp"
#include "exorehab/io/plan_json.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::python {
namespace {

// A solved problem: the planner's data (the stored plan) and what was asked.
struct Plan {
  io::PlanProblem problem;
  planning::PlannerData data;

  bool hasPlan() const {
    return data.result.status == planning::PlanStatus::granted ||
           data.result.status == planning::PlanStatus::overridden;
  }
};

std::array<double, 4> fourNumbers(const py::handle& value, const char* name) {
  std::vector<double> numbers;
  try {
    numbers = value.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw std::invalid_argument(std::string(name) + ": expected 4 numbers, got " +
                                std::string(py::repr(value)));
  }
  if (numbers.size() != 4) {
    throw std::invalid_argument(std::string(name) + ": expected 4 numbers, got " +
                                std::to_string(numbers.size()));
  }
  return {numbers[0], numbers[1], numbers[2], numbers[3]};
}

lip::PlanarState planarState(const std::array<double, 4>& a) {  // [cx, cy, vx, vy]
  lip::PlanarState state;
  state.x = {a[0], a[2]};
  state.y = {a[1], a[3]};
  return state;
}

Plan solvePlan(const py::handle& x0, const py::handle& xf, const py::handle& polygon,
               double target_time, double omega, double horizon,
               std::optional<double> remaining_path) {
  Plan plan;
  plan.problem.model.omega = omega;
  plan.problem.model.horizon = horizon;
  planning::PlanRequest& request = plan.problem.request;
  request.start = planarState(fourNumbers(x0, "x0"));
  request.goal = planarState(fourNumbers(xf, "xf"));
  const std::array<double, 4> u = fourNumbers(polygon, "polygon");
  request.polygon = {u[0], u[1], u[2], u[3]};
  request.target_time = target_time;
  if (remaining_path) {
    request.remaining_path = *remaining_path;
    plan.problem.has_remaining_path = true;
  }
  // The problem as `exorehab plan` would read it: the same checks, the same messages.
  const io::PlanProblemParse parse = io::parsePlanProblem(io::planProblemToJson(plan.problem));
  if (!parse.ok) throw std::invalid_argument("plan: " + parse.error);
  planning::solve(plan.problem.model, request, plan.data);
  return plan;
}

// n x 2 array of (lower, upper) pairs.
template <typename Range, std::size_t N>
py::array_t<double> pairs(const std::array<Range, N>& ranges, int count) {
  const auto n = static_cast<py::ssize_t>(std::clamp(count, 0, static_cast<int>(N)));
  py::array_t<double> array({n, py::ssize_t{2}});
  auto view = array.template mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    view(i, 0) = ranges[static_cast<std::size_t>(i)].lower;
    view(i, 1) = ranges[static_cast<std::size_t>(i)].upper;
  }
  return array;
}

// The stored plan at the times `t` [s]: t, com, com_velocity, cop, dcm (n x 2 each).
py::dict samplePlanAt(const Plan& plan, const py::array_t<double, py::array::forcecast>& t) {
  if (!plan.hasPlan())
    throw std::invalid_argument("Plan.sample: no plan (status " +
                                std::string(planning::toString(plan.data.result.status)) + ")");
  const py::ssize_t n = t.size();
  std::array<py::array_t<double>, 4> columns;
  for (auto& column : columns) column = py::array_t<double>({n, py::ssize_t{2}});
  std::vector<double> flat(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    const double at = t.data()[i];  // a 0-d array (one number) holds one element too
    flat[static_cast<std::size_t>(i)] = at;
    if (!(at >= 0.0 && at <= plan.data.result.time)) {
      throw std::invalid_argument(
          "Plan.sample: t must be in [0, T_opt = " + std::to_string(plan.data.result.time) + "] s");
    }
    const planning::PlanSample s = planning::samplePlan(plan.data, at);
    const std::array<std::array<double, 2>, 4> values{
        {{s.x.com, s.y.com}, {s.x.velocity, s.y.velocity}, {s.x.cop, s.y.cop}, {s.x.dcm, s.y.dcm}}};
    for (std::size_t c = 0; c < columns.size(); ++c) {
      columns[c].mutable_at(i, 0) = values[c][0];
      columns[c].mutable_at(i, 1) = values[c][1];
    }
  }
  py::dict out;
  out["t"] = toArray(flat);
  out["com"] = columns[0];
  out["com_velocity"] = columns[1];
  out["cop"] = columns[2];
  out["dcm"] = columns[3];
  return out;
}

py::array_t<double> pointArray(const std::vector<std::array<double, 2>>& points) {
  const auto n = static_cast<py::ssize_t>(points.size());
  py::array_t<double> array({n, py::ssize_t{2}});
  for (py::ssize_t i = 0; i < n; ++i) {
    array.mutable_at(i, 0) = points[static_cast<std::size_t>(i)][0];
    array.mutable_at(i, 1) = points[static_cast<std::size_t>(i)][1];
  }
  return array;
}

// `count` evenly spaced samples over [0, T_opt] (the "samples" of `exorehab plan`).
py::dict sampleEvenly(const Plan& plan, int count) {
  if (count < 2 || count > io::kMaxPlanSamples) {
    throw std::invalid_argument("Plan.sample_evenly: count must be in [2, " +
                                std::to_string(io::kMaxPlanSamples) + "]");
  }
  io::PlanSamples samples;
  if (plan.hasPlan()) samples = io::samplePlanEvenly(plan.data, plan.data.result.time, count);
  py::dict out;
  out["t"] = toArray(samples.t);
  out["u"] = pointArray(samples.u);
  out["c"] = pointArray(samples.c);
  return out;
}

constexpr const char* kPlanDoc =
    R"(Solves Problem 1 (docs/design.md, "Online planning") for one request, with
a fresh planner (the same as one line of `exorehab plan`).

Support-sole frame, SI units:
  x0, xf       current and end-of-step CoM state [cx, cy, vx, vy] [m, m, m/s, m/s]
  polygon      support polygon U [xmin, xmax, ymin, ymax] [m]
  target_time  the duration the patient asks for, T_t [s] (> 0)
  omega        LIP natural frequency sqrt(g / c_z) [rad/s] (default 3.4)
  horizon      longest duration searched, T_max [s] (default 5)
  remaining_path  L_max - sigma [rad]: adds the feasible-velocity band (Plan.band)
Returns a Plan. A malformed request (NaN, wrong length, horizon <= 0) raises ValueError
naming the field; a request the planner refuses (omega <= 0, inverted polygon, T_t <= 0) gives
status "invalid" and a message, as `exorehab plan` does. Cost: a few microseconds.)";

}  // namespace

void definePlanner(py::module_& m) {
  py::class_<Plan>(m, "Plan", "The answer of exorehab.plan(): the decision and the stored plan.")
      .def_property_readonly(
          "status", [](const Plan& p) { return planning::toString(p.data.result.status); },
          "'granted' (T_opt = T_t), 'overridden' (T_opt the feasible duration nearest to T_t), "
          "'infeasible' (no duration on the horizon reaches xf) or 'invalid'")
      .def_property_readonly(
          "time", [](const Plan& p) { return p.data.result.time; }, "T_opt [s] (0 without plan)")
      .def_property_readonly(
          "cost", [](const Plan& p) { return p.data.result.cost; },
          "integral of ux^2 + uy^2 over the plan [m^2 s]")
      .def_property_readonly(
          "terminal_error", [](const Plan& p) { return p.data.result.terminal_error; },
          "largest |x(T_opt) - xf| over both axes [m]")
      .def_property_readonly(
          "message",
          [](const Plan& p) {
            const auto& text = p.data.result.message;
            return std::string(text.data(), strnlen(text.data(), text.size()));
          },
          "empty when granted; says why otherwise")
      .def_property_readonly(
          "intervals",
          [](const Plan& p) {
            return pairs(p.data.result.feasible.interval, p.data.result.feasible.count);
          },
          "feasible durations TT as an (n, 2) array of [lower, upper] [s]")
      .def_property_readonly(
          "band",
          [](const Plan& p) { return pairs(p.data.result.band.range, p.data.result.band.count); },
          "feasible-velocity band v = (L_max - sigma) / T over TT, (n, 2) [rad/s] (empty "
          "without remaining_path)")
      .def("sample", &samplePlanAt, py::arg("t"),
           "The plan at times t in [0, T_opt] [s] (a number or an array): a dict of t [s] and "
           "(n, 2) arrays com [m], com_velocity [m/s], cop (u*) [m], dcm (xi*) [m]. O(1) per "
           "time. ValueError without a plan.")
      .def("sample_evenly", &sampleEvenly, py::arg("count"),
           "`count` evenly spaced samples over [0, T_opt], endpoints included (the 'samples' of "
           "`exorehab plan`): a dict of t [s], u (CoP) and c (CoM) as (count, 2) arrays [m]; "
           "empty arrays without a plan.")
      .def(
          "as_dict",
          [](const Plan& p, int samples) {
            io::PlanSamples sampled;
            if (samples >= 2 && p.hasPlan()) {
              sampled = io::samplePlanEvenly(p.data, p.data.result.time, samples);
            }
            return toPython(io::planResultToJson(p.data.result, samples >= 2 ? &sampled : nullptr,
                                                 p.problem.has_remaining_path));
          },
          py::arg("samples") = 0,
          "The answer `exorehab plan` writes for this problem, as a dict (status, time, "
          "intervals, cost, message; t, u, c with samples >= 2; band with remaining_path).");

  m.def("plan", &solvePlan, kPlanDoc, py::arg("x0"), py::arg("xf"), py::arg("polygon"),
        py::arg("target_time"), py::kw_only(), py::arg("omega") = planning::PlannerModel{}.omega,
        py::arg("horizon") = planning::PlannerModel{}.horizon,
        py::arg("remaining_path") = py::none());
  m.def(
      "answer_plan_line", [](const std::string& line) { return io::answerPlanLine(line); },
      py::arg("line"),
      "One JSON line of `exorehab plan` in, its answer line out (no newline): exactly what the "
      "command writes for it.");
}

}  // namespace exorehab::python
