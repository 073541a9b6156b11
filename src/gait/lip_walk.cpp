#include "exorehab/gait/lip_walk.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exorehab::gait {
namespace {

/// A phase of the nominal CoP, linear in time from u_begin to u_end over `duration`.
struct LinearCopSegment {
  double u_begin = 0.0;   ///< [m]
  double u_end = 0.0;     ///< [m]
  double duration = 0.0;  ///< [s]
};

/// Phases of one two-step cycle: single support 0, double support 0, single 1, double 1.
using CycleSegments = std::array<LinearCopSegment, 4>;

/// zeta at the end of a segment from zeta at its start: zeta' = -w (zeta - u), u = u_a + r t:
///   zeta(tau) = u_b - r/w + e^{-w tau} (zeta_a - u_a + r/w).
double convergentForward(double zeta_begin, const LinearCopSegment& s, double omega) {
  const double r = (s.u_end - s.u_begin) / s.duration;
  return s.u_end - r / omega + std::exp(-omega * s.duration) * (zeta_begin - s.u_begin + r / omega);
}

/// xi at the start of a segment from xi at its end: xi' = w (xi - u), u = u_a + r t:
///   xi_a = u_a + r/w + e^{-w tau} (xi_b - u_b - r/w).
double divergentBackward(double xi_end, const LinearCopSegment& s, double omega) {
  const double r = (s.u_end - s.u_begin) / s.duration;
  return s.u_begin + r / omega + std::exp(-omega * s.duration) * (xi_end - s.u_end - r / omega);
}

/// Components of the periodic steady state at the segment boundaries 0..4 of one axis, where
/// the CoP of the next cycle is that of this one shifted by `shift` [m]: u(t + P) = u(t) + shift.
struct PeriodicAxis {
  std::array<double, 5> xi{};
  std::array<double, 5> zeta{};
};

PeriodicAxis periodicAxis(const CycleSegments& segments, double shift, double omega) {
  // Both maps over the cycle are affine with slope e^{-w P}: xi(0) = A xi(P) + B and
  // zeta(P) = A zeta(0) + C; periodicity (xi(P) = xi(0) + shift, same for zeta) fixes them.
  double slope = 1.0;
  for (const auto& s : segments) slope *= std::exp(-omega * s.duration);
  double xi_offset = 0.0;
  for (auto s = segments.rbegin(); s != segments.rend(); ++s) {
    xi_offset = divergentBackward(xi_offset, *s, omega);
  }
  double zeta_offset = 0.0;
  for (const auto& s : segments) zeta_offset = convergentForward(zeta_offset, s, omega);

  PeriodicAxis axis;
  const double xi0 = (slope * shift + xi_offset) / (1.0 - slope);
  axis.xi[4] = xi0 + shift;
  for (int i = 3; i >= 0; --i) {
    axis.xi[static_cast<std::size_t>(i)] = divergentBackward(
        axis.xi[static_cast<std::size_t>(i) + 1], segments[static_cast<std::size_t>(i)], omega);
  }
  axis.zeta[0] = (zeta_offset - shift) / (1.0 - slope);
  for (std::size_t i = 0; i < 4; ++i) {
    axis.zeta[i + 1] = convergentForward(axis.zeta[i], segments[i], omega);
  }
  return axis;
}

void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("LIP walk: ") + name +
                                " must be positive and finite, got " + std::to_string(value));
  }
}

void requireInside(double value, double lower, double upper, const char* name) {
  if (!(value >= lower && value <= upper)) {
    throw std::invalid_argument(std::string("LIP walk: ") + name + " = " + std::to_string(value) +
                                " m lies outside the sole [" + std::to_string(lower) + ", " +
                                std::to_string(upper) + "] m");
  }
}

void validate(const LipWalkParameters& p) {
  if (p.steps < 1) throw std::invalid_argument("LIP walk: steps must be at least 1");
  requirePositive(p.step_length, "step_length");
  requirePositive(p.lateral_spacing, "lateral_spacing");
  requirePositive(p.single_support, "single_support");
  requirePositive(p.double_support, "double_support");
  requirePositive(p.com_height, "com_height");
  requirePositive(p.gravity, "gravity");
  if (!(p.sole.x_min < p.sole.x_max) || !(p.sole.y_min < p.sole.y_max)) {
    throw std::invalid_argument("LIP walk: the sole polygon is empty or inverted");
  }
  requireInside(p.cop_heel_x, p.sole.x_min, p.sole.x_max, "cop_heel_x");
  requireInside(p.cop_toe_x, p.sole.x_min, p.sole.x_max, "cop_toe_x");
  requireInside(p.cop_inward_y, p.sole.y_min, p.sole.y_max, "cop_inward_y");
  requireInside(-p.cop_inward_y, p.sole.y_min, p.sole.y_max, "-cop_inward_y");
}

/// Remaining plan time below which a step ends within the current tick [s].
constexpr double kEndTolerance = 1e-7;

/// A step must end within this many planner horizons (a guard, never reached in practice).
constexpr double kMaxHorizonsPerStep = 10.0;

}  // namespace

LipWalk makeLipWalk(const LipWalkParameters& parameters) {
  validate(parameters);
  const auto& p = parameters;
  LipWalk walk;
  walk.parameters = p;
  walk.omega = std::sqrt(p.gravity / p.com_height);
  const double w = walk.omega;

  // Cycle of two steps in the world frame; the first sole at x = 0, y = +-spacing/2.
  const double side0 = p.first_support_left ? 1.0 : -1.0;
  const double y0 = side0 * 0.5 * p.lateral_spacing;
  const double cop_y0 = y0 - side0 * p.cop_inward_y;
  const double cop_y1 = -y0 + side0 * p.cop_inward_y;
  const double L = p.step_length;
  const CycleSegments sx{{{p.cop_heel_x, p.cop_toe_x, p.single_support},
                          {p.cop_toe_x, L + p.cop_heel_x, p.double_support},
                          {L + p.cop_heel_x, L + p.cop_toe_x, p.single_support},
                          {L + p.cop_toe_x, 2.0 * L + p.cop_heel_x, p.double_support}}};
  const CycleSegments sy{{{cop_y0, cop_y0, p.single_support},
                          {cop_y0, cop_y1, p.double_support},
                          {cop_y1, cop_y1, p.single_support},
                          {cop_y1, cop_y0, p.double_support}}};
  const PeriodicAxis ax = periodicAxis(sx, 2.0 * L, w);
  const PeriodicAxis ay = periodicAxis(sy, 0.0, w);

  walk.steps.reserve(static_cast<std::size_t>(p.steps));
  for (int k = 0; k < p.steps; ++k) {
    const std::size_t j = static_cast<std::size_t>(k % 2);  // phase of the cycle
    LipWalkStep step;
    const bool left = (j == 0) == p.first_support_left;
    step.side = left ? SupportSide::left : SupportSide::right;
    step.sole_x = k * L;
    step.sole_y = j == 0 ? y0 : -y0;
    // Sole frame: the cycle's world values minus the sole of phase j (x: j L, y: +-y0).
    const double ox = static_cast<double>(j) * L;
    const double oy = step.sole_y;
    const auto state = [&](std::size_t b) {
      lip::PlanarState s;
      s.x = lip::stateFromComponents(ax.xi[b] - ox, ax.zeta[b] - ox, w);
      s.y = lip::stateFromComponents(ay.xi[b] - oy, ay.zeta[b] - oy, w);
      return s;
    };
    step.start = state(2 * j);
    step.goal = state(2 * j + 1);
    step.cop_start_x = p.cop_heel_x;
    step.cop_end_x = p.cop_toe_x;
    step.cop_y = (j == 0 ? cop_y0 : cop_y1) - oy;
    walk.steps.push_back(step);
  }
  return walk;
}

lip::PlanarState nominalState(const LipWalk& walk, const LipWalkStep& step, double t) {
  const double w = walk.omega;
  const double tau = walk.parameters.single_support;
  const auto propagate = [w, t](lip::AxisState s, double u0, double u1, double duration) {
    const double r = (u1 - u0) / duration;
    const double u = u0 + r * t;
    const double xi = u + r / w + std::exp(w * t) * (lip::divergentComponent(s, w) - u0 - r / w);
    const double zeta =
        u - r / w + std::exp(-w * t) * (lip::convergentComponent(s, w) - u0 + r / w);
    return lip::stateFromComponents(xi, zeta, w);
  };
  lip::PlanarState s;
  s.x = propagate(step.start.x, step.cop_start_x, step.cop_end_x, tau);
  s.y = propagate(step.start.y, step.cop_y, step.cop_y, tau);
  return s;
}

QueryStream makeQueryStream(const LipWalk& walk, std::span<const double> paces,
                            const QueryStreamOptions& options) {
  if (paces.empty()) throw std::invalid_argument("query stream: the pace list is empty");
  for (double pace : paces) requirePositive(pace, "pace");
  requirePositive(options.tick, "tick");
  requirePositive(options.path_length, "path_length");
  requirePositive(options.min_target_time, "min_target_time");
  requirePositive(options.horizon, "horizon");

  const double tick = options.tick;
  const double nominal = walk.parameters.single_support;
  planning::OnlinePlanner planner(planning::PlannerModel{walk.omega, options.horizon});
  const auto max_ticks = static_cast<int>(std::ceil(kMaxHorizonsPerStep * options.horizon / tick));

  QueryStream stream;
  std::size_t expected = 0;
  for (std::size_t k = 0; k < walk.steps.size(); ++k) {
    expected += static_cast<std::size_t>(nominal / paces[k % paces.size()] / tick) + 2;
  }
  stream.requests.reserve(expected);
  stream.answers.reserve(expected);
  stream.steps.reserve(walk.steps.size());

  for (std::size_t k = 0; k < walk.steps.size(); ++k) {
    const LipWalkStep& step = walk.steps[k];
    QueryStreamStep summary;
    summary.step = static_cast<int>(k);
    summary.pace = paces[k % paces.size()];
    summary.first_query = static_cast<int>(stream.requests.size());
    summary.requested_duration = nominal / summary.pace;

    lip::PlanarState x = step.start;
    double remaining_fraction = 1.0;  // r = (L_max - sigma) / L_max
    double plan_time = 0.0;           // T_opt of the plan being followed [s]
    int plan_age = 0;                 // ticks since that plan was computed
    bool has_plan = false;            // a plan of this step exists
    for (int i = 0;; ++i) {
      if (i >= max_ticks) {
        throw std::runtime_error("query stream: step " + std::to_string(k) + " at pace " +
                                 std::to_string(summary.pace) + " did not end within " +
                                 std::to_string(i) + " ticks");
      }
      planning::PlanRequest request;
      request.start = x;
      request.goal = step.goal;
      request.polygon = walk.parameters.sole;
      request.target_time =
          std::max(remaining_fraction * nominal / summary.pace, options.min_target_time);
      request.remaining_path = remaining_fraction * options.path_length;
      stream.requests.push_back(request);

      const planning::PlanResult& result = planner.solve(request);
      stream.answers.push_back({result.status, result.time});
      if (i == 0) {
        summary.planned_duration = result.time;
        summary.feasible_at_start = result.feasible;
        summary.band_at_start = result.band;
      }
      switch (result.status) {
        case planning::PlanStatus::granted:
        case planning::PlanStatus::overridden:
          if (result.status == planning::PlanStatus::granted) {
            ++summary.granted;
          } else {
            ++summary.overridden;
          }
          plan_time = result.time;
          plan_age = 0;
          has_plan = true;
          break;
        case planning::PlanStatus::infeasible:
          ++summary.kept;
          if (!has_plan) {
            throw std::runtime_error(
                "query stream: step " + std::to_string(k) +
                " has no feasible duration at touch-down: " + std::string(result.message.data()));
          }
          break;
        case planning::PlanStatus::invalid:
          throw std::runtime_error("query stream: invalid query at step " + std::to_string(k) +
                                   ", tick " + std::to_string(i) + ": " +
                                   std::string(result.message.data()));
      }

      // Advance one tick along the plan being followed, as the controller does.
      const double remaining_time = plan_time - plan_age * tick;
      if (remaining_time <= tick + kEndTolerance) {
        summary.query_count = i + 1;
        summary.realised_duration = i * tick + remaining_time;
        const planning::PlanSample end = planner.sample(plan_time);
        summary.end_state.x = {end.x.com, end.x.velocity};
        summary.end_state.y = {end.y.com, end.y.velocity};
        break;
      }
      ++plan_age;
      const planning::PlanSample next = planner.sample(plan_age * tick);
      x.x = {next.x.com, next.x.velocity};
      x.y = {next.y.com, next.y.velocity};
      remaining_fraction *= 1.0 - tick / remaining_time;
    }
    stream.steps.push_back(summary);
  }
  return stream;
}

}  // namespace exorehab::gait
