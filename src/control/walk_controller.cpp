#include "exorehab/control/walk_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "exorehab/planning/feasible_times.hpp"

namespace exorehab::control {

const char* toString(Strategy strategy) noexcept {
  return strategy == Strategy::time_rescaling ? "tr" : "op";
}

const char* toString(PhaseKind phase) noexcept {
  return phase == PhaseKind::single_support ? "single_support" : "double_support";
}

namespace {

constexpr int kLevelContacts = 0;
constexpr int kLevelCom = 1;
constexpr int kLevelPelvis = 2;
constexpr int kLevelPosture = 3;

/// Rotation error log(R_ref R^T) as a world-frame vector [rad] (axis-angle).
Eigen::Vector3d rotationError(const Eigen::Matrix3d& reference, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd error(reference * current.transpose());
  return error.angle() * error.axis();
}

/// A sole polygon (sole frame) placed at `origin` (world-aligned soles on flat ground).
planning::SupportPolygon placed(const planning::SupportPolygon& sole, const Eigen::Vector3d& origin,
                                double margin) noexcept {
  return {origin.x() + sole.x_min + margin, origin.x() + sole.x_max - margin,
          origin.y() + sole.y_min + margin, origin.y() + sole.y_max - margin};
}

planning::SupportPolygon boundingBox(const planning::SupportPolygon& a,
                                     const planning::SupportPolygon& b) noexcept {
  return {std::min(a.x_min, b.x_min), std::max(a.x_max, b.x_max), std::min(a.y_min, b.y_min),
          std::max(a.y_max, b.y_max)};
}

Eigen::Vector2d clampToPolygon(const Eigen::Vector2d& p, const planning::SupportPolygon& u) {
  return {std::clamp(p.x(), u.x_min, u.x_max), std::clamp(p.y(), u.y_min, u.y_max)};
}

}  // namespace

WalkController::WalkController(const WalkControllerConfig& config, RobotModel& model,
                               const WalkReference& reference, const Eigen::VectorXd& initial_q)
    : config_(config),
      model_(model),
      reference_(reference),
      estimator_model_(makeEstimatorModel(model, initial_q)),
      stack_(model.velocitySize(), {12, 3, 2, 12}),
      planner_(planning::PlannerModel{reference.omega, config.planner_horizon}) {
  if (reference.phases.empty() || reference.joints.cols() < 2) {
    throw std::invalid_argument("walk controller: the reference has no phases or samples");
  }
  if (!(config.period > 0.0)) throw std::invalid_argument("walk controller: period must be > 0");
  if (!(config.pace_min > 0.0) || !(config.pace_max > config.pace_min)) {
    throw std::invalid_argument("walk controller: need 0 < pace_min < pace_max");
  }
  validate(config.admittance_x, reference.omega);
  validate(config.admittance_y, reference.omega);
  if (!(config.com_velocity_filter_time >= 0.0)) {
    throw std::invalid_argument("walk controller: com_velocity_filter_time must be >= 0");
  }
  if (!(config.imu_orientation_filter_time >= 0.0)) {
    throw std::invalid_argument("walk controller: imu_orientation_filter_time must be >= 0");
  }
  estimator_model_.com_velocity_filter_time = config.com_velocity_filter_time;
  estimator_model_.imu_orientation_filter_time = config.imu_orientation_filter_time;
  model_.update(initial_q, Eigen::VectorXd::Zero(model.velocitySize()));
  estimator_data_ = makeEstimatorData(
      model_, Side::left, model_.framePlacement(estimator_model_.sole_frame[0]).position);
  // Until the first tick, the estimate is the initial configuration at rest.
  estimator_data_.state.q = initial_q;
  for (int side = 0; side < 2; ++side) {
    estimator_data_.state.sole[side] = model_.framePlacement(estimator_model_.sole_frame[side]);
  }
  q_target_ = initial_q;
  v_target_ = Eigen::VectorXd::Zero(model.velocitySize());
  acceleration_ = Eigen::VectorXd::Zero(model.velocitySize());
  jacobian_ = Eigen::MatrixXd::Zero(6, model.velocitySize());
  com_jacobian_ = Eigen::MatrixXd::Zero(3, model.velocitySize());
  generalized_ = Eigen::VectorXd::Zero(model.velocitySize());
  contact_jacobian_.setZero(12, model.velocitySize());
  ss_durations_.reserve(reference.steps.size());
  end_errors_.reserve(reference.steps.size());
  const Eigen::Vector3d com = model_.centerOfMass();
  com_ref_ = com.head<2>();
  cop_ref_ = com.head<2>();
  dcm_ref_ = com.head<2>();
  for (int side = 0; side < 2; ++side) {
    foot_reference_[side] = model_.framePlacement(estimator_model_.sole_frame[side]);
  }
  startPhase(0, 0.0);
}

double WalkController::nominalTime(double now) const noexcept {
  if (finished_) return reference_.duration();
  const ReferencePhase& phase = reference_.phases[phase_index_];
  if (phase.kind == PhaseKind::single_support) {
    return reference_.steps[phase.step].take_off + tau_;
  }
  const double elapsed = now - phase_start_;
  const double scale = phase_duration_ > 0.0 ? (phase.end - phase.start) / phase_duration_ : 1.0;
  return std::min(phase.start + elapsed * scale, phase.end);
}

void WalkController::startPhase(int index, double now) noexcept {
  phase_index_ = index;
  phase_start_ = now;
  const ReferencePhase& phase = reference_.phases[index];
  phase_duration_ = phase.end - phase.start;
  // Re-anchor the odometry and the target model on the support foot at take-off (a foot that
  // just landed may still bounce or slide; in double support the previous anchor stays).
  const Side anchor = phase.kind == PhaseKind::single_support || index == 0
                          ? phase.support
                          : estimator_data_.anchor_side;
  if (anchor != estimator_data_.anchor_side) reanchor(estimator_data_, anchor);
  // Only placements are needed here (fillTasks() runs the full update every tick).
  model_.updateKinematics(q_target_);
  const int anchor_frame = estimator_model_.sole_frame[static_cast<int>(anchor)];
  const Eigen::Vector3d shift =
      estimator_data_.anchor - model_.framePlacement(anchor_frame).position;
  q_target_.head<3>() += shift;
  model_.updateKinematics(q_target_);
  for (int side = 0; side < 2; ++side) {
    // Feet on the ground are held where they are (flat, at the estimated position).
    FramePlacement placement = model_.framePlacement(estimator_model_.sole_frame[side]);
    if (estimator_data_.state.valid) {
      placement.position = estimator_data_.state.sole[side].position;
      placement.position.z() = estimator_data_.anchor.z();
    }
    const double yaw = std::atan2(placement.rotation(1, 0), placement.rotation(0, 0));
    placement.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    foot_reference_[side] = placement;
  }
  if (phase.kind == PhaseKind::single_support) {
    const ReferenceStep& step = reference_.steps[phase.step];
    sigma_ = 0.0;
    sigma_ref_ = 0.0;
    path_done_at_ = -1.0;
    sigma_rate_ = 0.0;
    tau_ = 0.0;
    tau_rate_ = 1.0;  // the nominal clock's rate, as in the double support before
    tau_acceleration_ = 0.0;
    patient_clock_ = 0.0;
    sole_origin_ = estimator_data_.anchor;
    plan_age_ = 0.0;
    planner_.reset();
    phase_duration_ = step.touch_down - step.take_off;
    step.swing_path.evaluate(sigma_ref_, swing_point_);  // the new path's start, until the tick
  } else {
    ds_has_plan_ = false;
    ds_solved_ = false;
    doubleSupportFrame(phase.support);
    referenceDoubleSupport(now);
  }
}

void WalkController::updatePhase(double now) noexcept {
  if (finished_) return;
  const ReferencePhase& phase = reference_.phases[phase_index_];
  const double elapsed = now - phase_start_;
  bool done = false;
  if (phase.kind == PhaseKind::single_support) {
    const ReferenceStep& step = reference_.steps[phase.step];
    const double length = step.swing_path.length();
    const int swing = static_cast<int>(opposite(step.support));
    const bool path_done = sigma_ref_ >= length * (1.0 - 1e-9);
    const bool touched = estimator_data_.state.normal_force[swing] > config_.touch_down_force;
    const double nominal = step.touch_down - step.take_off;
    if (path_done && path_done_at_ < 0.0) path_done_at_ = now;
    done = (path_done && touched) || (path_done && now - path_done_at_ > config_.touch_down_wait) ||
           elapsed > config_.max_step_extension * nominal;
    if (done) {
      ss_durations_.push_back(elapsed);
      const Eigen::Vector2d goal(step.goal.x.position + sole_origin_.x(),
                                 step.goal.y.position + sole_origin_.y());
      end_errors_.push_back((estimator_data_.state.com.head<2>() - goal).norm());
      previous_step_mean_rate_ratio_ = elapsed > 0.0 ? nominal / elapsed : 1.0;
      ++steps_completed_;
    }
  } else {
    done = elapsed >= phase_duration_;
  }
  if (!done) return;
  if (phase_index_ + 1 >= static_cast<int>(reference_.phases.size())) {
    finished_ = true;
    return;
  }
  startPhase(phase_index_ + 1, now);
}

void WalkController::referenceSingleSupport(double now, double v_t, double patient_time) noexcept {
  const ReferencePhase& phase = reference_.phases[phase_index_];
  const ReferenceStep& step = reference_.steps[phase.step];
  const double length = step.swing_path.length();
  const double dt = config_.period;
  const double omega = reference_.omega;
  const double remaining = std::max(length - sigma_ref_, 0.0);
  log_.target_time = v_t > 0.0 ? remaining / v_t : 0.0;
  if (config_.strategy == Strategy::time_rescaling) {
    sigma_rate_ = v_t;
    // Nominal CoM replayed at the patient's pace: tau = s^-1(sigma*), u* from eq. (3). With a
    // pre-recorded pace tau is the patient's own clock (sigma* = s(tau) exactly, no division
    // by s' where the nominal swing is at rest).
    const double tau_next = std::isfinite(patient_time) ? patient_time
                            : sigma_ref_ >= length
                                ? tau_ + dt
                                : step.swing_path.timeAt(std::min(sigma_ref_ + v_t * dt, length));
    const double rate = (tau_next - tau_) / dt;
    const double blend = dt / (config_.tr_filter_time + dt);
    tau_acceleration_ += blend * ((rate - tau_rate_) / dt - tau_acceleration_);
    const double tau_acceleration = tau_acceleration_;
    tau_rate_ = rate;
    double weight = 0.0;
    const int k = reference_.sampleIndex(step.take_off + tau_, weight);
    const int k1 = std::min(k + 1, static_cast<int>(reference_.com.cols()) - 1);
    const Eigen::Vector2d c =
        (1 - weight) * reference_.com.col(k) + weight * reference_.com.col(k1);
    const Eigen::Vector2d cd =
        (1 - weight) * reference_.com_velocity.col(k) + weight * reference_.com_velocity.col(k1);
    const Eigen::Vector2d u =
        (1 - weight) * reference_.cop.col(k) + weight * reference_.cop.col(k1);
    const Eigen::Vector2d cdd = omega * omega * (c - u);
    // c*(t) = C(tau(t)): c*' = C' tau', c*'' = C'' tau'^2 + C' tau''.
    com_ref_ = c - step.support_sole.head<2>() + sole_origin_.head<2>();
    com_ref_velocity_ = cd * tau_rate_;
    const Eigen::Vector2d acceleration =
        cdd * tau_rate_ * tau_rate_ + cd * std::clamp(tau_acceleration, -1e3, 1e3);
    cop_ref_ = com_ref_ - acceleration / (omega * omega);
    dcm_ref_ = com_ref_ + com_ref_velocity_ / omega;
    log_.planned_time = log_.target_time;
    log_.planner_status = planning::PlanStatus::granted;
    log_.band_min = 0.0;
    log_.band_max = 0.0;
    log_.solve_us = 0.0;
    tau_ = tau_next;
  } else {
    planning::PlanRequest request;
    const EstimatedState& s = estimator_data_.state;
    if (config_.planning_start == PlanningStart::previous_plan && planner_.data().has_plan) {
      const planning::PlanSample next = planner_.sample(plan_age_ + dt);
      request.start.x = {next.x.com, next.x.velocity};
      request.start.y = {next.y.com, next.y.velocity};
    } else {
      request.start.x = {s.com.x() - sole_origin_.x(), s.com_velocity.x()};
      request.start.y = {s.com.y() - sole_origin_.y(), s.com_velocity.y()};
    }
    request.goal = step.goal;
    const planning::SupportPolygon& u = step.polygon;
    const double m = config_.polygon_margin;
    request.polygon = {u.x_min + m, u.x_max - m, u.y_min + m, u.y_max - m};
    request.target_time = std::max(log_.target_time, planning::kMinimumDuration);
    request.remaining_path = remaining;
    const auto start = std::chrono::steady_clock::now();
    const planning::PlanResult& result = planner_.solve(request);
    const auto end = std::chrono::steady_clock::now();
    log_.solve_us = std::chrono::duration<double, std::micro>(end - start).count();
    log_.planner_status = result.status;
    log_.band_min = result.band.count > 0 ? result.band.range[0].lower : 0.0;
    log_.band_max = result.band.count > 0 ? result.band.range[result.band.count - 1].upper : 0.0;
    if (result.status == planning::PlanStatus::granted ||
        result.status == planning::PlanStatus::overridden) {
      plan_age_ = 0.0;
      log_.planned_time = result.time;
      sigma_rate_ = result.time > 0.0 ? remaining / result.time : 0.0;
    } else {
      plan_age_ += dt;  // keep following the previous plan
      log_.planned_time = std::max(log_.planned_time - dt, 0.0);
    }
    if (!planner_.data().has_plan) {
      // No feasible plan yet in this step: grant the patient's pace and hold the CoM
      // reference on the measured state, so that the admittance does not fight the start.
      sigma_rate_ = v_t;
      com_ref_ = s.com.head<2>();
      com_ref_velocity_ = s.com_velocity.head<2>();
      dcm_ref_ = com_ref_ + com_ref_velocity_ / omega;
      cop_ref_ = clampToPolygon(dcm_ref_, placed(step.polygon, sole_origin_, m));
    } else {
      const planning::PlanSample sample = planner_.sample(plan_age_);
      com_ref_ = Eigen::Vector2d(sample.x.com, sample.y.com) + sole_origin_.head<2>();
      com_ref_velocity_ = Eigen::Vector2d(sample.x.velocity, sample.y.velocity);
      cop_ref_ = Eigen::Vector2d(sample.x.cop, sample.y.cop) + sole_origin_.head<2>();
      dcm_ref_ = Eigen::Vector2d(sample.x.dcm, sample.y.dcm) + sole_origin_.head<2>();
    }
  }
  if (config_.strategy == Strategy::time_rescaling && std::isfinite(patient_time)) {
    sigma_ref_ = step.swing_path.arcLength(std::min(tau_, step.swing_path.duration()));
  } else {
    sigma_ref_ = std::min(sigma_ref_ + sigma_rate_ * dt, length);
  }
  if (config_.strategy == Strategy::online_planning) {
    tau_ = step.swing_path.timeAt(sigma_ref_);
  }
  (void)now;
}

Eigen::Vector2d WalkController::landingError(int step) const noexcept {
  const ReferenceStep& nominal = reference_.steps[static_cast<std::size_t>(step)];
  return (foot_reference_[static_cast<int>(nominal.support)].position - nominal.support_sole)
      .head<2>();
}

Eigen::Vector2d WalkController::finalFeetShift() const noexcept {
  const Eigen::Vector2d nominal_mid =
      0.5 * (reference_.final_soles[0] + reference_.final_soles[1]).head<2>();
  const Eigen::Vector2d actual_mid =
      0.5 * (foot_reference_[0].position + foot_reference_[1].position).head<2>();
  return actual_mid - nominal_mid;
}

void WalkController::doubleSupportFrame(Side taking_weight) noexcept {
  const planning::SupportPolygon& sole = reference_.sole_polygon;
  const Eigen::Vector2d centre_offset(0.5 * (sole.x_min + sole.x_max),
                                      0.5 * (sole.y_min + sole.y_max));
  const double half_length = 0.5 * (sole.x_max - sole.x_min) - config_.polygon_margin;
  const double half_width = 0.5 * (sole.y_max - sole.y_min) - config_.polygon_margin;
  const int to = static_cast<int>(taking_weight);
  const int from = static_cast<int>(opposite(taking_weight));
  const Eigen::Vector2d a = foot_reference_[from].position.head<2>() + centre_offset;
  const Eigen::Vector2d b = foot_reference_[to].position.head<2>() + centre_offset;
  Eigen::Vector2d axis = b - a;
  const double distance = axis.norm();
  axis = distance > 1e-6 ? Eigen::Vector2d(axis / distance) : Eigen::Vector2d::UnitX();
  corridor_rotation_.col(0) = axis;
  corridor_rotation_.col(1) = Eigen::Vector2d(-axis.y(), axis.x());
  corridor_origin_ = 0.5 * (a + b);
  // Half-width r of the corridor between the sole centres, and how far e it reaches past each
  // centre while its corners (+-e along the axis, +-r across) stay inside that sole.
  const double r = 0.6 * half_width;
  const auto inside = [&](double e) {
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector2d corner = e * axis + side * r * corridor_rotation_.col(1);
      if (std::abs(corner.x()) > half_length || std::abs(corner.y()) > half_width) return false;
    }
    return true;
  };
  double e_in = 0.0, e_out = half_length;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (e_in + e_out);
    (inside(mid) ? e_in : e_out) = mid;
  }
  corridor_polygon_ = {-0.5 * distance - e_in, 0.5 * distance + e_in, -r, r};
  Eigen::Vector2d corners[8];
  for (int side = 0; side < 2; ++side) {
    const planning::SupportPolygon u =
        placed(sole, foot_reference_[side].position, config_.polygon_margin);
    corners[4 * side + 0] = {u.x_min, u.y_min};
    corners[4 * side + 1] = {u.x_max, u.y_min};
    corners[4 * side + 2] = {u.x_max, u.y_max};
    corners[4 * side + 3] = {u.x_min, u.y_max};
  }
  ds_hull_ = convexHull(corners, 8);
}

void WalkController::referenceDoubleSupport(double now) noexcept {
  const ReferencePhase& phase = reference_.phases[phase_index_];
  const double omega = reference_.omega;
  if (config_.strategy == Strategy::online_planning &&
      config_.double_support == DoubleSupportReference::planned && !ds_solved_ && !finished_) {
    ds_solved_ = true;  // once per phase: an infeasible start replays the nominal transfer
    // Once, at the phase start: from the current state to the nominal state at the phase end,
    // in a duration scaled by the previous step's mean pace.
    const EstimatedState& s = estimator_data_.state;
    // Goal: the next single support's nominal start state, relative to where its support foot
    // actually is; after the last step, the nominal final state relative to the actual feet.
    Eigen::Vector2d goal_c, goal_v;
    if (phase.step < static_cast<int>(reference_.steps.size())) {
      const ReferenceStep& next = reference_.steps[phase.step];
      const Eigen::Vector2d sole =
          foot_reference_[static_cast<int>(next.support)].position.head<2>();
      goal_c = Eigen::Vector2d(next.start.x.position, next.start.y.position) + sole;
      goal_v = Eigen::Vector2d(next.start.x.velocity, next.start.y.velocity);
    } else {
      double weight = 0.0;
      const int k = reference_.sampleIndex(phase.end, weight);
      goal_c = reference_.com.col(k) + finalFeetShift();
      goal_v = reference_.com_velocity.col(k);
    }
    const double target_time =
        (phase.end - phase.start) / std::clamp(previous_step_mean_rate_ratio_, 0.25, 4.0);
    const planning::PlannerModel model{omega, config_.planner_horizon};
    const auto solveIn = [&](const Eigen::Matrix2d& rotation, const Eigen::Vector2d& origin,
                             const planning::SupportPolygon& polygon) {
      const Eigen::Matrix2d to_frame = rotation.transpose();
      const Eigen::Vector2d c0 = to_frame * (s.com.head<2>() - origin);
      const Eigen::Vector2d v0 = to_frame * s.com_velocity.head<2>();
      const Eigen::Vector2d cf = to_frame * (goal_c - origin);
      const Eigen::Vector2d vf = to_frame * goal_v;
      planning::PlanRequest request;
      request.start.x = {c0.x(), v0.x()};
      request.start.y = {c0.y(), v0.y()};
      request.goal.x = {cf.x(), vf.x()};
      request.goal.y = {cf.y(), vf.y()};
      request.polygon = polygon;
      request.target_time = target_time;
      const planning::PlanStatus result = planning::solve(model, request, ds_plan_);
      const bool planned =
          result == planning::PlanStatus::granted || result == planning::PlanStatus::overridden;
      if (planned) {
        ds_rotation_ = rotation;
        ds_origin_ = origin;
      }
      return result;
    };
    // Rectangles inside the hull of both soles, which X/Y-decoupled planning needs, tried in
    // turn (one solve each, a few microseconds, once per phase): aligned with the DCM's way
    // from now to the goal and as wide as the hull allows there, with 5, 3, then 1.5 cm of
    // room for the CoP past both ends; then the corridor between the sole centres.
    planning::PlanStatus status = planning::PlanStatus::infeasible;
    const Eigen::Vector2d dcm_start = s.com.head<2>() + s.com_velocity.head<2>() / omega;
    const Eigen::Vector2d dcm_goal = goal_c + goal_v / omega;
    const Eigen::Vector2d way = dcm_goal - dcm_start;
    if (way.norm() > 1e-3) {
      const Eigen::Vector2d axis = way.normalized();
      Eigen::Matrix2d rotation;
      rotation.col(0) = axis;
      rotation.col(1) = Eigen::Vector2d(-axis.y(), axis.x());
      const Eigen::Vector2d origin = 0.5 * (dcm_start + dcm_goal);
      const double half = 0.5 * way.norm();
      for (const double room : {0.05, 0.03, 0.015}) {
        const double width =
            widestRectangleHalfWidth(ds_hull_, origin, axis, half + room, half + room);
        if (width < 0.01) continue;
        status = solveIn(rotation, origin, {-half - room, half + room, -width, width});
        if (status == planning::PlanStatus::granted || status == planning::PlanStatus::overridden) {
          break;
        }
      }
    }
    if (status != planning::PlanStatus::granted && status != planning::PlanStatus::overridden) {
      status = solveIn(corridor_rotation_, corridor_origin_, corridor_polygon_);
    }
    ds_has_plan_ =
        status == planning::PlanStatus::granted || status == planning::PlanStatus::overridden;
    if (ds_has_plan_) phase_duration_ = ds_plan_.result.time;
    log_.planner_status = status;
    log_.target_time = target_time;
    log_.planned_time = ds_has_plan_ ? ds_plan_.result.time : 0.0;
  }
  const double elapsed = now - phase_start_;
  if (ds_has_plan_) {
    const planning::PlanSample sample = planning::samplePlan(ds_plan_, elapsed);
    com_ref_ = ds_rotation_ * Eigen::Vector2d(sample.x.com, sample.y.com) + ds_origin_;
    com_ref_velocity_ = ds_rotation_ * Eigen::Vector2d(sample.x.velocity, sample.y.velocity);
    cop_ref_ = ds_rotation_ * Eigen::Vector2d(sample.x.cop, sample.y.cop) + ds_origin_;
    dcm_ref_ = ds_rotation_ * Eigen::Vector2d(sample.x.dcm, sample.y.dcm) + ds_origin_;
    return;
  }
  // Nominal double support replayed (TR, or OP without a plan), or standing at the end.
  double weight = 0.0;
  const double t = finished_ ? reference_.duration() : nominalTime(now);
  const int k = reference_.sampleIndex(t, weight);
  const int k1 = std::min(k + 1, static_cast<int>(reference_.com.cols()) - 1);
  const double scale =
      finished_ ? 0.0 : (phase.end - phase.start) / std::max(phase_duration_, 1e-6);
  com_ref_ = (1 - weight) * reference_.com.col(k) + weight * reference_.com.col(k1);
  com_ref_velocity_ = scale * ((1 - weight) * reference_.com_velocity.col(k) +
                               weight * reference_.com_velocity.col(k1));
  cop_ref_ =
      finished_
          ? com_ref_
          : Eigen::Vector2d((1 - weight) * reference_.cop.col(k) + weight * reference_.cop.col(k1));
  if (phase.step >= static_cast<int>(reference_.steps.size()) || finished_) {
    // Final transfer and standing: relative to where the feet actually are, not where the
    // nominal footsteps put them (a few cm of landing error would leave the CoM off-centre).
    const Eigen::Vector2d shift = finalFeetShift();
    com_ref_ += shift;
    cop_ref_ += shift;
  } else if (phase.step > 0) {
    // Between two steps: the single supports are planned relative to the actual support
    // soles, so the transfer is too. The landing error of the sole giving the weight is blended
    // into that of the sole taking it, linearly over the phase: with s(t) = (1 - w) d_from +
    // w d_to, c* + s, c*' + s', u* + s is again a LIP trajectory (s'' = 0).
    const double w = std::clamp(elapsed / std::max(phase_duration_, 1e-6), 0.0, 1.0);
    const Eigen::Vector2d from = landingError(phase.step - 1);
    const Eigen::Vector2d to = landingError(phase.step);
    com_ref_ += (1.0 - w) * from + w * to;
    cop_ref_ += (1.0 - w) * from + w * to;
    if (w < 1.0) com_ref_velocity_ += (to - from) / std::max(phase_duration_, 1e-6);
  }
  dcm_ref_ = com_ref_ + com_ref_velocity_ / omega;
}

void WalkController::fillTasks(double now) noexcept {
  const TaskGains& g = config_.tasks;
  const int nv = model_.velocitySize();
  const double omega = reference_.omega;
  model_.update(q_target_, v_target_);
  const ReferencePhase& phase = reference_.phases[phase_index_];
  const bool single = !finished_ && phase.kind == PhaseKind::single_support;
  const Side support = phase.support;

  // L0: feet on the ground held in place; in single support, the swing leg on P(sigma*).
  TaskLevel& contacts = stack_.level(kLevelContacts);
  contacts.matrix.setZero();
  contacts.target.setZero();
  int row = 0;
  contact_count_ = 0;
  for (int side = 0; side < 2; ++side) {
    if (single && side != static_cast<int>(support)) continue;
    const int frame = estimator_model_.sole_frame[side];
    model_.frameJacobian(frame, jacobian_);
    contact_jacobian_.middleRows<6>(6 * contact_count_++) = jacobian_;
    const FramePlacement current = model_.framePlacement(frame);
    Eigen::Matrix<double, 6, 1> error;
    error.head<3>() = foot_reference_[side].position - current.position;
    error.tail<3>() = rotationError(foot_reference_[side].rotation, current.rotation);
    Eigen::Matrix<double, 6, 1> velocity;
    velocity.noalias() = jacobian_ * v_target_;
    contacts.matrix.block(row, 0, 6, nv) = jacobian_;
    contacts.target.segment<6>(row) = g.foot_stiffness * error - g.foot_damping * velocity;
    row += 6;
  }
  if (single) {
    const guide::PathPoint& point = swing_point_;
    const int offset = 6 + 6 * static_cast<int>(opposite(support));
    for (int i = 0; i < 6; ++i) {
      contacts.matrix(row + i, offset + i) = 1.0;
      const double q = q_target_[offset + 1 + i];
      const double v = v_target_[offset + i];
      contacts.target[row + i] = g.swing_stiffness * (point.position[i] - q) +
                                 g.swing_damping * (point.tangent[i] * sigma_rate_ - v);
    }
  }

  // L1: CoM acceleration realising the LIP with the commanded CoP, c'' = omega^2 (c - u_d),
  // around the reference, plus the constant height.
  TaskLevel& com = stack_.level(kLevelCom);
  model_.centerOfMassJacobian(com_jacobian_);
  const Eigen::Vector3d c = model_.centerOfMass();
  Eigen::Vector3d cd;
  cd.noalias() = com_jacobian_ * v_target_;
  com.matrix = com_jacobian_;
  log_.com_target = c;
  const Eigen::Vector2d lip = omega * omega * (com_ref_ - log_.cop_cmd);
  com.target.head<2>() = lip + g.com_stiffness * (com_ref_ - c.head<2>()) +
                         g.com_damping * (com_ref_velocity_ - cd.head<2>());
  com.target[2] = g.com_stiffness * (reference_.com_height - c.z()) - g.com_damping * cd.z();

  // L2: pelvis roll and pitch level (world x, y angular accelerations).
  TaskLevel& pelvis = stack_.level(kLevelPelvis);
  model_.frameJacobian(estimator_model_.pelvis_frame, jacobian_);
  const FramePlacement pelvis_placement = model_.framePlacement(estimator_model_.pelvis_frame);
  const Eigen::Vector3d up = pelvis_placement.rotation.col(2);
  const Eigen::Vector3d tilt = up.cross(Eigen::Vector3d::UnitZ());  // rotate up onto z
  Eigen::Vector3d angular;
  angular.noalias() = jacobian_.bottomRows<3>() * v_target_;
  pelvis.matrix = jacobian_.block(3, 0, 2, nv);
  pelvis.target = g.pelvis_stiffness * tilt.head<2>() - g.pelvis_damping * angular.head<2>();

  // L3: posture toward the nominal gait at the current nominal time.
  TaskLevel& posture = stack_.level(kLevelPosture);
  posture.matrix.setZero();
  double weight = 0.0;
  const int k = reference_.sampleIndex(nominalTime(now), weight);
  const int k1 = std::min(k + 1, static_cast<int>(reference_.joints.cols()) - 1);
  posture_ = (1 - weight) * reference_.joints.col(k) + weight * reference_.joints.col(k1);
  for (int i = 0; i < 12; ++i) {
    posture.matrix(i, 6 + i) = 1.0;
    posture.target[i] = g.posture_stiffness * (posture_[i] - q_target_[7 + i]) -
                        g.posture_damping * v_target_[6 + i];
  }
}

void WalkController::computeFeedforward() noexcept {
  // tau = (M a + h)_joints - J_c,joints^T f, the contact wrenches f balancing the base rows:
  // J_c,base^T f = (M a + h)_base (one foot: exact; two: weighted least norm by load share).
  model_.inverseDynamics(acceleration_, generalized_);
  const Eigen::Matrix<double, 6, 1> base = generalized_.head<6>();
  Eigen::Matrix<double, 12, 1> wrench = Eigen::Matrix<double, 12, 1>::Zero();
  if (contact_count_ == 1) {
    const Eigen::Matrix<double, 6, 6> a = contact_jacobian_.topLeftCorner<6, 6>().transpose();
    wrench.head<6>() = a.partialPivLu().solve(base);
  } else {
    // Share of the weight on the left foot from where the commanded CoP lies between the sole
    // centres (not the sole frames, which sit under the ankles: with the feet a step apart, the
    // frames would put a CoP at the rear sole's centre about a quarter of the way across).
    const planning::SupportPolygon& sole = reference_.sole_polygon;
    const Eigen::Vector3d centre(0.5 * (sole.x_min + sole.x_max), 0.5 * (sole.y_min + sole.y_max),
                                 0.0);
    const Eigen::Vector2d left =
        (foot_reference_[0].position + foot_reference_[0].rotation * centre).head<2>();
    const Eigen::Vector2d right =
        (foot_reference_[1].position + foot_reference_[1].rotation * centre).head<2>();
    const Eigen::Vector2d across = left - right;
    const double share = std::clamp(across.squaredNorm() > 0.0
                                        ? (log_.cop_cmd - right).dot(across) / across.squaredNorm()
                                        : 0.5,
                                    0.05, 0.95);
    Eigen::Matrix<double, 6, 12> a;
    a.leftCols<6>() = contact_jacobian_.block<6, 6>(0, 0).transpose();
    a.rightCols<6>() = contact_jacobian_.block<6, 6>(6, 0).transpose();
    Eigen::Matrix<double, 12, 1> weight;
    weight.head<6>().setConstant(share);
    weight.tail<6>().setConstant(1.0 - share);
    const Eigen::Matrix<double, 6, 6> gram = a * weight.asDiagonal() * a.transpose();
    wrench = weight.asDiagonal() * a.transpose() * gram.ldlt().solve(base);
  }
  const int joints = static_cast<int>(generalized_.size()) - 6;
  feedforward_ = generalized_.tail(joints);
  feedforward_.noalias() -=
      contact_jacobian_.topRows(6 * contact_count_).rightCols(joints).transpose() *
      wrench.head(6 * contact_count_);
  if (!feedforward_.allFinite()) feedforward_.setZero();
}

void WalkController::computeTorques(const SensorReadings& sensors) noexcept {
  const ReferencePhase& phase = reference_.phases[phase_index_];
  const bool single = !finished_ && phase.kind == PhaseKind::single_support;
  const Vector12 position_error = q_target_.tail<12>() - sensors.joint_position;
  const Vector12 velocity_error = v_target_.tail<12>() - sensors.joint_velocity;
  log_.joint_error = position_error.cwiseAbs().maxCoeff();
  torque_ = config_.support_stiffness.cwiseProduct(position_error) +
            config_.support_damping.cwiseProduct(velocity_error);
  if (config_.feedforward) torque_ += feedforward_;
  if (single) {
    const guide::PathPoint& point = swing_point_;
    const int offset = 6 * static_cast<int>(opposite(phase.support));
    torque_.segment<6>(offset) = guide::virtualGuideTorque(
        config_.guide, point.position, point.tangent, sigma_rate_,
        sensors.joint_position.segment<6>(offset), sensors.joint_velocity.segment<6>(offset));
    if (config_.feedforward) torque_.segment<6>(offset) += feedforward_.segment<6>(offset);
  }
}

const Vector12& WalkController::tick(const SensorReadings& sensors, double pace_ratio) noexcept {
  const double now = sensors.time;
  const double dt = config_.period;
  log_.time = now;
  if (!control::estimate(estimator_model_, model_, sensors, estimator_data_)) {
    log_.status = TickStatus::held_invalid_sensors;
    return torque_;  // last safe torques
  }
  const EstimatedState& s = estimator_data_.state;
  updatePhase(now);
  const ReferencePhase& phase = reference_.phases[phase_index_];
  const bool single = !finished_ && phase.kind == PhaseKind::single_support;
  const double omega = reference_.omega;

  double v_t = 0.0;
  double patient_time = std::numeric_limits<double>::quiet_NaN();
  if (single) {
    const ReferenceStep& step = reference_.steps[phase.step];
    const double nominal_speed = step.swing_path.length() / (step.touch_down - step.take_off);
    if (std::isfinite(pace_ratio)) {
      // The pre-recorded pace: the patient moves at `ratio` times the nominal path speed,
      // v_t = ratio s'(tau), at the nominal time tau of the leg's progress. For TR that is the
      // patient's own clock (no override: sigma* = s(clock)). OP may grant less or more than
      // asked, so its tau is s^-1(sigma*): a patient whose clock has run past the step's end
      // still asks to finish it at their pace, rather than for the swing's final rest speed.
      const double ratio = std::max(pace_ratio, 0.0);
      // Not clamped at the step's end: while the touch-down is awaited, TR keeps replaying the
      // nominal gait (which goes on into double support) instead of freezing its reference.
      patient_clock_ += ratio * dt;
      patient_time = patient_clock_;
      const double tau = config_.strategy == Strategy::time_rescaling
                             ? std::min(patient_clock_, step.swing_path.duration())
                             : swing_point_.time;  // s^-1(sigma*)
      v_t = ratio * step.swing_path.speed(tau);
    } else {
      // swing_point_ is P(sigma*), T(sigma*) at the current sigma* (evaluated at the end of the
      // previous tick, or at the phase start).
      const guide::PathPoint& point = swing_point_;
      const int offset = 6 * static_cast<int>(opposite(step.support));
      v_t = guide::targetVelocity(config_.guide, point.position, point.tangent,
                                  sensors.joint_position.segment<6>(offset),
                                  sensors.joint_velocity.segment<6>(offset));
    }
    const double raw = v_t;
    v_t = std::clamp(v_t, config_.pace_min * nominal_speed, config_.pace_max * nominal_speed);
    sigma_ = std::isfinite(patient_time)
                 ? step.swing_path.arcLength(std::min(patient_time, step.swing_path.duration()))
                 : std::min(sigma_ + v_t * dt, step.swing_path.length());
    // TR replays the patient's clock itself; OP needs a strictly positive, saturated v_t.
    referenceSingleSupport(
        now,
        config_.strategy == Strategy::time_rescaling && std::isfinite(patient_time) ? raw : v_t,
        patient_time);
    // P(sigma*), T(sigma*) once per tick, for the swing task and the guide's torque.
    step.swing_path.evaluate(sigma_ref_, swing_point_);
    log_.polygon = placed(step.polygon, sole_origin_, 0.0);
  } else {
    referenceDoubleSupport(now);
    log_.solve_us = 0.0;
    log_.polygon = boundingBox(placed(reference_.sole_polygon, foot_reference_[0].position, 0.0),
                               placed(reference_.sole_polygon, foot_reference_[1].position, 0.0));
  }

  // Eq. (4): DCM admittance per axis, then the commanded CoP kept inside the support.
  const Eigen::Vector2d dcm = s.com.head<2>() + s.com_velocity.head<2>() / omega;
  Eigen::Vector2d cop_cmd(commandedCop(config_.admittance_x, omega, cop_ref_.x(), dcm_ref_.x(),
                                       dcm.x(), dt, admittance_x_),
                          commandedCop(config_.admittance_y, omega, cop_ref_.y(), dcm_ref_.y(),
                                       dcm.y(), dt, admittance_y_));
  if (single) {
    cop_cmd = clampToPolygon(cop_cmd, log_.polygon);
  } else {
    cop_cmd = projectOntoHull(ds_hull_, cop_cmd);
  }
  log_.cop_cmd = cop_cmd;

  // Stack of tasks -> joint accelerations, integrated into position and velocity targets.
  fillTasks(now);
  if (stack_.solve() == StackStatus::solved) {
    acceleration_ = stack_.solution();
    if (config_.feedforward) computeFeedforward();
    v_target_ += acceleration_ * dt;
    model_.integrate(q_target_, v_target_, dt, q_target_);
  }
  computeTorques(sensors);

  log_.phase = finished_ ? PhaseKind::double_support : phase.kind;
  log_.support = phase.support;
  log_.step = single ? phase.step : -1;
  log_.sigma = sigma_;
  log_.sigma_ref = sigma_ref_;
  log_.target_velocity = v_t;
  log_.granted_velocity = single ? sigma_rate_ : 0.0;
  log_.com = s.com.head<2>();
  log_.com_velocity = s.com_velocity.head<2>();
  log_.dcm = dcm;
  log_.dcm_ref = dcm_ref_;
  log_.com_ref = com_ref_;
  log_.cop = s.cop;
  log_.cop_ref = cop_ref_;
  log_.status = finished_ ? TickStatus::finished : TickStatus::ok;
  return torque_;
}

}  // namespace exorehab::control
