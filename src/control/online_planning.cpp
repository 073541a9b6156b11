#include "exorehab/control/online_planning.hpp"

#include <algorithm>
#include <chrono>

#include "exorehab/planning/feasible_times.hpp"

namespace exorehab::control {

OnlinePlanningReference::OnlinePlanningReference(const WalkControllerConfig& config,
                                                 const WalkReference& nominal)
    : nominal_(nominal),
      period_(config.period),
      polygon_margin_(config.polygon_margin),
      planning_start_(config.planning_start),
      target_time_(config.target_time),
      planner_(planning::PlannerModel{nominal.omega, config.planner_horizon}) {}

void OnlinePlanningReference::startPhase(const ReferenceInput& /*input*/,
                                         ReferenceState& /*state*/) noexcept {
  plan_age_ = 0.0;
  granted_ratio_ = 1.0;
  planner_.reset();
}

planning::PlanRequest OnlinePlanningReference::request(const ReferenceInput& input,
                                                       const ReferenceState& state,
                                                       double remaining_path) const noexcept {
  const ReferenceStep& step = nominal_.steps[input.phase.step];
  planning::PlanRequest request;
  const EstimatedState& s = input.estimate;
  const Eigen::Vector3d& origin = input.support_origin;
  if (planning_start_ == PlanningStart::previous_plan && planner_.data().has_plan) {
    const planning::PlanSample next = planner_.sample(plan_age_ + period_);
    request.start.x = {next.x.com, next.x.velocity};
    request.start.y = {next.y.com, next.y.velocity};
  } else if (planning_start_ == PlanningStart::previous_plan) {
    // Before the step's first plan: the reference of the previous tick, the transfer's last
    // sample at take-off (after a tick without a plan, the measured state followPlan held).
    // The estimate at take-off carries the leaving sole's push-off, which the LIP does not model.
    request.start.x = {state.lip.com.x() - origin.x(), state.lip.com_velocity.x()};
    request.start.y = {state.lip.com.y() - origin.y(), state.lip.com_velocity.y()};
  } else {
    request.start.x = {s.com.x() - origin.x(), s.com_velocity.x()};
    request.start.y = {s.com.y() - origin.y(), s.com_velocity.y()};
  }
  request.goal = step.goal;
  request.polygon = placedSole(step.polygon, Eigen::Vector3d::Zero(), polygon_margin_);
  request.target_time = std::max(state.plan.target_time, planning::kMinimumDuration);
  request.remaining_path = remaining_path;
  return request;
}

namespace {

/// The band's hull [band_min, band_max], its number of ranges and the gap between the first two
/// (a band of two ranges is two intervals: the log keeps the gap) [rad/s].
void reportBand(const planning::VelocityBand& band, PlanReport& plan) noexcept {
  const bool any = band.count > 0;
  const bool split = band.count > 1;
  plan.band_min = any ? band.range[0].lower : 0.0;
  plan.band_max = any ? band.range[static_cast<std::size_t>(band.count - 1)].upper : 0.0;
  plan.band_count = band.count;
  plan.band_gap_min = split ? band.range[0].upper : 0.0;
  plan.band_gap_max = split ? band.range[1].lower : 0.0;
}

}  // namespace

const planning::PlanResult& OnlinePlanningReference::solveTimed(
    const planning::PlanRequest& request, PlanReport& plan) noexcept {
  const auto start = std::chrono::steady_clock::now();
  const planning::PlanResult& result = planner_.solve(request);
  const auto end = std::chrono::steady_clock::now();
  plan.solve_us = std::chrono::duration<double, std::micro>(end - start).count();
  plan.status = result.status;
  plan.planned = true;
  reportBand(result.band, plan);
  return result;
}

void OnlinePlanningReference::followPlan(const ReferenceInput& input,
                                         ReferenceState& state) noexcept {
  const ReferenceStep& step = nominal_.steps[input.phase.step];
  const Eigen::Vector3d& origin = input.support_origin;
  LipReference& lip = state.lip;
  if (!planner_.data().has_plan) {
    // No feasible plan yet in this step: grant the patient's pace and hold the CoM
    // reference on the measured state, so that the admittance does not fight the start.
    const EstimatedState& s = input.estimate;
    state.path_rate = input.target_velocity;
    granted_ratio_ = input.pace_ratio;
    lip.com = s.com.head<2>();
    lip.com_velocity = s.com_velocity.head<2>();
    lip.dcm = lip.com + lip.com_velocity / nominal_.omega;
    lip.cop = clampToPolygon(lip.dcm, placedSole(step.polygon, origin, polygon_margin_));
    return;
  }
  lip = samplePlanAtAge(origin);
}

LipReference OnlinePlanningReference::samplePlanAtAge(
    const Eigen::Vector3d& origin) const noexcept {
  const planning::PlanSample sample = planner_.sample(plan_age_);
  LipReference lip;
  lip.com = Eigen::Vector2d(sample.x.com, sample.y.com) + origin.head<2>();
  lip.com_velocity = Eigen::Vector2d(sample.x.velocity, sample.y.velocity);
  lip.cop = Eigen::Vector2d(sample.x.cop, sample.y.cop) + origin.head<2>();
  lip.dcm = Eigen::Vector2d(sample.x.dcm, sample.y.dcm) + origin.head<2>();
  return lip;
}

double OnlinePlanningReference::planTimeLeft() const noexcept {
  const planning::PlannerData& data = planner_.data();
  return data.has_plan ? std::max(data.plan_x.duration - plan_age_, 0.0) : 0.0;
}

void OnlinePlanningReference::followPlanRest(const ReferenceInput& input,
                                             ReferenceState& state) noexcept {
  if (!planner_.data().has_plan) return;
  plan_age_ += period_;
  state.lip = samplePlanAtAge(input.support_origin);
}

void OnlinePlanningReference::update(const ReferenceInput& input, ReferenceState& state) noexcept {
  const guide::ArcLengthPath& path = nominal_.steps[input.phase.step].swing_path;
  const double remaining = std::max(path.length() - state.path, 0.0);
  const planning::PlanResult& result = solveTimed(request(input, state, remaining), state.plan);
  if (hasPlan(result.status)) {
    plan_age_ = 0.0;
    state.plan.planned_time = result.time;
    if (target_time_ == TargetTime::path_speed) {
      // sigma*' = (L_max - sigma*) / T_opt.
      state.path_rate = result.time > 0.0 ? remaining / result.time : 0.0;
    } else {
      // r_g = (T - tau*) / T_opt; advance() derives sigma*' from it.
      granted_ratio_ =
          result.time > 0.0 ? std::max(path.duration() - state.step_time, 0.0) / result.time : 0.0;
    }
  } else {
    // Keep following the previous plan (T_opt counts down) at the previous rate.
    plan_age_ += period_;
    state.plan.planned_time = std::max(state.plan.planned_time - period_, 0.0);
  }
  followPlan(input, state);
  advance(path, state);
}

void OnlinePlanningReference::advance(const guide::ArcLengthPath& path,
                                      ReferenceState& state) const noexcept {
  if (target_time_ == TargetTime::path_speed) {
    state.path = std::min(state.path + state.path_rate * period_, path.length());
    state.step_time = path.timeAt(state.path);
    return;
  }
  // tau*' = r_g, sigma* = s(tau*).
  const double previous = state.path;
  state.step_time = std::min(state.step_time + granted_ratio_ * period_, path.duration());
  state.path = path.arcLength(state.step_time);
  state.path_rate = (state.path - previous) / period_;
}

}  // namespace exorehab::control
