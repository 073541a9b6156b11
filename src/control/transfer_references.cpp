#include "exorehab/control/transfer_references.hpp"

#include <algorithm>
#include <cmath>

namespace exorehab::control {
namespace {

/// Shortest planned phase divided by [s]: guards the division by a phase's duration.
constexpr double kMinimumPhaseDuration = 1e-6;
/// Sole centres closer than this [m] give the corridor no direction: it is laid along x.
constexpr double kMinimumCorridorLength = 1e-6;
/// Halvings of [0, half-length] that place the corridor's ends (to below a nanometre).
constexpr int kCorridorBisections = 30;
/// A DCM's way shorter than this [m] has no direction: only the corridor is tried.
constexpr double kMinimumWay = 1e-3;
/// Room for the CoP past both ends of the DCM's way [m], tried in turn: the longer the
/// rectangle, the narrower the hull lets it be.
constexpr std::array<double, 3> kRectangleRooms = {0.05, 0.03, 0.015};
/// A rectangle narrower than this half-width [m] leaves the CoP no room across the way.
constexpr double kMinimumRectangleHalfWidth = 0.01;

}  // namespace

Eigen::Vector2d landingError(const WalkReference& nominal,
                             const std::array<FramePlacement, 2>& feet, int step) noexcept {
  const ReferenceStep& planned = nominal.steps[static_cast<std::size_t>(step)];
  return (feet[static_cast<int>(planned.support)].position - planned.support_sole).head<2>();
}

Eigen::Vector2d finalFeetShift(const WalkReference& nominal,
                               const std::array<FramePlacement, 2>& feet) noexcept {
  const Eigen::Vector2d nominal_mid =
      0.5 * (nominal.final_soles[0] + nominal.final_soles[1]).head<2>();
  const Eigen::Vector2d actual_mid = 0.5 * (feet[0].position + feet[1].position).head<2>();
  return actual_mid - nominal_mid;
}

Eigen::Vector2d restCom(const WalkReference& nominal, const ReferenceInput& input) noexcept {
  const WalkReference::SamplePoint end = nominal.samplePoint(nominal.duration());
  const Eigen::Vector2d over_both =
      nominal.interpolate(nominal.com, end) + finalFeetShift(nominal, input.soles);
  // On one sole, feet_hull is that sole alone: the nearest point of it, the least way to go.
  return input.rest_sole >= 0 ? projectOntoHull(input.feet_hull, over_both) : over_both;
}

void MovedNominalTransfer::startPhase(const ReferenceInput& /*input*/,
                                      ReferenceState& /*state*/) noexcept {
  // Nothing to plan: the controller's reset of the plan report leaves the log's "none".
}

void MovedNominalTransfer::update(const ReferenceInput& input, ReferenceState& state) noexcept {
  const ReferencePhase& phase = input.phase;
  const double omega = nominal_.omega;
  const double phase_duration = state.phase_duration;
  const bool finished = input.finished;
  LipReference& lip = state.lip;
  // Nominal double support replayed (TR, or OP without a plan), or standing at the end.
  const WalkReference::SamplePoint at = nominal_.samplePoint(input.nominal_time);
  const double scale =
      finished ? 0.0 : (phase.end - phase.start) / std::max(phase_duration, kMinimumPhaseDuration);
  lip.com = nominal_.interpolate(nominal_.com, at);
  lip.com_velocity = scale * nominal_.interpolate(nominal_.com_velocity, at);
  lip.cop = nominal_.interpolate(nominal_.cop, at);
  if (finished) {
    // Standing, at rest where the stop rests (restCom: relative to where the feet are).
    lip.com = lip.cop = restCom(nominal_, input);
  } else if (phase.step >= static_cast<int>(nominal_.steps.size())) {
    // Final transfer: relative to where the feet actually are, not where the nominal
    // footsteps put them (a few cm of landing error would leave the CoM off-centre).
    const Eigen::Vector2d shift = finalFeetShift(nominal_, input.soles);
    lip.com += shift;
    lip.cop += shift;
  } else if (phase.step > 0) {
    // Between two steps: the single supports are planned relative to the actual support
    // soles, so the transfer is too. The landing error of the sole giving the weight is blended
    // into that of the sole taking it, linearly over the phase: with s(t) = (1 - w) d_from +
    // w d_to, c* + s, c*' + s', u* + s is again a LIP trajectory (s'' = 0).
    const double w =
        std::clamp(input.elapsed / std::max(phase_duration, kMinimumPhaseDuration), 0.0, 1.0);
    const Eigen::Vector2d from = landingError(nominal_, input.soles, phase.step - 1);
    const Eigen::Vector2d to = landingError(nominal_, input.soles, phase.step);
    lip.com += (1.0 - w) * from + w * to;
    lip.cop += (1.0 - w) * from + w * to;
    if (w < 1.0) lip.com_velocity += (to - from) / std::max(phase_duration, kMinimumPhaseDuration);
  }
  lip.dcm = lip.com + lip.com_velocity / omega;
}

PlannedTransfer::PlannedTransfer(const WalkControllerConfig& config, const WalkReference& nominal,
                                 Goal goal)
    : nominal_(nominal),
      goal_(goal),
      stop_time_(config.safety.stop_transfer_time),
      planner_model_{nominal.omega, config.planner_horizon},
      polygon_margin_(config.polygon_margin),
      corridor_half_width_(config.planned_transfer.corridor_half_width),
      pace_min_(config.planned_transfer.pace_min),
      pace_max_(config.planned_transfer.pace_max),
      fallback_(nominal) {}

void PlannedTransfer::placeCorridor(const ReferenceInput& input) noexcept {
  const planning::SupportPolygon& sole = nominal_.sole_polygon;
  const Eigen::Vector2d centre_offset(0.5 * (sole.x_min + sole.x_max),
                                      0.5 * (sole.y_min + sole.y_max));
  const double half_length = 0.5 * (sole.x_max - sole.x_min) - polygon_margin_.forward;
  const double half_width = 0.5 * (sole.y_max - sole.y_min) - polygon_margin_.lateral;
  const int to = static_cast<int>(input.phase.support);
  const int from = static_cast<int>(opposite(input.phase.support));
  const Eigen::Vector2d a = input.soles[from].position.head<2>() + centre_offset;
  const Eigen::Vector2d b = input.soles[to].position.head<2>() + centre_offset;
  Eigen::Vector2d axis = b - a;
  const double distance = axis.norm();
  axis = distance > kMinimumCorridorLength ? Eigen::Vector2d(axis / distance)
                                           : Eigen::Vector2d::UnitX();
  corridor_rotation_.col(0) = axis;
  corridor_rotation_.col(1) = Eigen::Vector2d(-axis.y(), axis.x());
  corridor_origin_ = 0.5 * (a + b);
  // Half-width r of the corridor between the sole centres, and how far e it reaches past each
  // centre while its corners (+-e along the axis, +-r across) stay inside that sole.
  const double r = corridor_half_width_ * half_width;
  const auto inside = [&](double e) {
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector2d corner = e * axis + side * r * corridor_rotation_.col(1);
      if (std::abs(corner.x()) > half_length || std::abs(corner.y()) > half_width) return false;
    }
    return true;
  };
  double e_in = 0.0, e_out = half_length;
  for (int i = 0; i < kCorridorBisections; ++i) {
    const double mid = 0.5 * (e_in + e_out);
    (inside(mid) ? e_in : e_out) = mid;
  }
  corridor_polygon_ = {-0.5 * distance - e_in, 0.5 * distance + e_in, -r, r};
}

PlannedTransfer::Transfer PlannedTransfer::transferOf(const ReferenceInput& input) const noexcept {
  const ReferencePhase& phase = input.phase;
  const EstimatedState& s = input.estimate;
  Transfer transfer;
  transfer.start_com = s.com.head<2>();
  transfer.start_velocity = s.com_velocity.head<2>();
  // Goal: the next single support's nominal start state, relative to where its support foot
  // actually is; after the last step, the nominal final state relative to the actual feet.
  if (goal_ == Goal::rest) {
    const LipReference rest = restReference(input);
    transfer.goal_com = rest.com;
    transfer.goal_velocity.setZero();
    transfer.target_time = stop_time_;
    return transfer;
  }
  if (phase.step < static_cast<int>(nominal_.steps.size())) {
    const ReferenceStep& next = nominal_.steps[phase.step];
    const Eigen::Vector2d sole = input.soles[static_cast<int>(next.support)].position.head<2>();
    transfer.goal_com = Eigen::Vector2d(next.start.x.position, next.start.y.position) + sole;
    transfer.goal_velocity = Eigen::Vector2d(next.start.x.velocity, next.start.y.velocity);
  } else {
    const WalkReference::SamplePoint at = nominal_.samplePoint(phase.end);
    transfer.goal_com =
        nominal_.interpolate(nominal_.com, at) + finalFeetShift(nominal_, input.soles);
    transfer.goal_velocity = nominal_.interpolate(nominal_.com_velocity, at);
  }
  // The nominal duration scaled by the previous step's mean pace.
  transfer.target_time =
      (phase.end - phase.start) / std::clamp(input.previous_step_pace, pace_min_, pace_max_);
  return transfer;
}

planning::PlanStatus PlannedTransfer::solveIn(const Eigen::Matrix2d& rotation,
                                              const Eigen::Vector2d& origin,
                                              const planning::SupportPolygon& polygon,
                                              const Transfer& transfer) noexcept {
  const Eigen::Matrix2d to_frame = rotation.transpose();
  const Eigen::Vector2d c0 = to_frame * (transfer.start_com - origin);
  const Eigen::Vector2d v0 = to_frame * transfer.start_velocity;
  const Eigen::Vector2d cf = to_frame * (transfer.goal_com - origin);
  const Eigen::Vector2d vf = to_frame * transfer.goal_velocity;
  planning::PlanRequest request;
  request.start.x = {c0.x(), v0.x()};
  request.start.y = {c0.y(), v0.y()};
  request.goal.x = {cf.x(), vf.x()};
  request.goal.y = {cf.y(), vf.y()};
  request.polygon = polygon;
  request.target_time = transfer.target_time;
  const planning::PlanStatus result = planning::solve(planner_model_, request, plan_);
  if (hasPlan(result)) {
    plan_rotation_ = rotation;
    plan_origin_ = origin;
  }
  return result;
}

planning::PlanStatus PlannedTransfer::solve(const ReferenceInput& input,
                                            const Transfer& transfer) noexcept {
  const double omega = nominal_.omega;
  // Rectangles inside the hull of both soles, which X/Y-decoupled planning needs, tried in
  // turn (one solve each, a few microseconds, once per phase): aligned with the DCM's way
  // from now to the goal and as wide as the hull allows there, with 5, 3, then 1.5 cm of
  // room for the CoP past both ends; then the corridor between the sole centres.
  planning::PlanStatus status = planning::PlanStatus::infeasible;
  const Eigen::Vector2d dcm_start = transfer.start_com + transfer.start_velocity / omega;
  const Eigen::Vector2d dcm_goal = transfer.goal_com + transfer.goal_velocity / omega;
  const Eigen::Vector2d way = dcm_goal - dcm_start;
  if (way.norm() > kMinimumWay) {
    const Eigen::Vector2d axis = way.normalized();
    Eigen::Matrix2d rotation;
    rotation.col(0) = axis;
    rotation.col(1) = Eigen::Vector2d(-axis.y(), axis.x());
    const Eigen::Vector2d origin = 0.5 * (dcm_start + dcm_goal);
    const double half = 0.5 * way.norm();
    for (const double room : kRectangleRooms) {
      const double width =
          widestRectangleHalfWidth(input.feet_hull, origin, axis, half + room, half + room);
      if (width < kMinimumRectangleHalfWidth) continue;
      status = solveIn(rotation, origin, {-half - room, half + room, -width, width}, transfer);
      if (hasPlan(status)) break;
    }
  }
  if (!hasPlan(status)) {
    status = solveIn(corridor_rotation_, corridor_origin_, corridor_polygon_, transfer);
  }
  return status;
}

void PlannedTransfer::startPhase(const ReferenceInput& input, ReferenceState& state) noexcept {
  has_plan_ = false;
  placeCorridor(input);
  if (input.finished) return;
  // Once per phase: an infeasible start replays the nominal transfer.
  const Transfer transfer = transferOf(input);
  const planning::PlanStatus status = solve(input, transfer);
  has_plan_ = hasPlan(status);
  if (has_plan_) {
    state.phase_duration = plan_.result.time;
  } else if (goal_ == Goal::rest) {
    state.phase_duration = stop_time_;  // the rest point held while the DCM is regulated to it
  }
  state.plan.status = status;
  state.plan.planned = true;
  state.plan.target_time = transfer.target_time;
  state.plan.planned_time = has_plan_ ? plan_.result.time : 0.0;
}

LipReference PlannedTransfer::restReference(const ReferenceInput& input) const noexcept {
  LipReference rest;
  rest.com = restCom(nominal_, input);
  rest.cop = rest.com;
  rest.dcm = rest.com;
  return rest;
}

void PlannedTransfer::update(const ReferenceInput& input, ReferenceState& state) noexcept {
  if (!has_plan_ && goal_ == Goal::rest) {
    state.lip = restReference(input);
    return;
  }
  if (!has_plan_) {
    fallback_.update(input, state);
    return;
  }
  const planning::PlanSample sample = planning::samplePlan(plan_, input.elapsed);
  LipReference& lip = state.lip;
  lip.com = plan_rotation_ * Eigen::Vector2d(sample.x.com, sample.y.com) + plan_origin_;
  lip.com_velocity = plan_rotation_ * Eigen::Vector2d(sample.x.velocity, sample.y.velocity);
  lip.cop = plan_rotation_ * Eigen::Vector2d(sample.x.cop, sample.y.cop) + plan_origin_;
  lip.dcm = plan_rotation_ * Eigen::Vector2d(sample.x.dcm, sample.y.dcm) + plan_origin_;
}

}  // namespace exorehab::control
