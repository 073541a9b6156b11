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

/// Levels of the stack of tasks, highest priority first.
constexpr int kLevelContacts = 0;
constexpr int kLevelCom = 1;
constexpr int kLevelPelvis = 2;
constexpr int kLevelPosture = 3;
/// Rows of the levels: L0 contacts (a support foot 6 + the swing leg 6, or two feet), L1 CoM
/// (3), L2 pelvis roll and pitch (2), L3 posture (12 joints).
constexpr int kContactRows = 12, kComRows = 3, kPelvisRows = 2, kPostureRows = 12;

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

namespace {

/// Checks the configuration and the reference, and that both robot models describe the same
/// robot (sizes and frames). Throws std::invalid_argument. Configuration time.
void validateController(const WalkControllerConfig& config, const WalkReference& reference,
                        const RobotModel& estimation_robot, const RobotModel& target_robot,
                        const EstimatorModel& estimator) {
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
  if (target_robot.configurationSize() != estimation_robot.configurationSize() ||
      target_robot.velocitySize() != estimation_robot.velocitySize() ||
      target_robot.frameId("left_sole") != estimator.sole_frame[0] ||
      target_robot.frameId("right_sole") != estimator.sole_frame[1] ||
      target_robot.frameId("pelvis") != estimator.pelvis_frame) {
    throw std::invalid_argument(
        "walk controller: the estimation and target robot models must describe the same robot");
  }
}

/// The constant part of the controller; updates `estimation_robot` at q (frame ids, sensor
/// height). Throws std::invalid_argument (see validateController). Configuration time.
WalkControllerModel makeControllerModel(const WalkControllerConfig& config,
                                        RobotModel& estimation_robot,
                                        const RobotModel& target_robot,
                                        const WalkReference& reference,
                                        const Eigen::VectorXd& initial_q) {
  WalkControllerModel model{config, reference, makeEstimatorModel(estimation_robot, initial_q),
                            estimation_robot.velocitySize()};
  validateController(config, reference, estimation_robot, target_robot, model.estimator);
  model.estimator.com_velocity_filter_time = config.com_velocity_filter_time;
  model.estimator.imu_orientation_filter_time = config.imu_orientation_filter_time;
  return model;
}

/// The data of the controller at rest in `initial_q`, every buffer sized; updates
/// `target_robot` at (initial_q, 0). `estimation_robot` was updated at initial_q by
/// makeControllerModel(). Configuration time.
WalkControllerData makeControllerData(const WalkControllerModel& model,
                                      const RobotModel& estimation_robot, RobotModel& target_robot,
                                      const Eigen::VectorXd& initial_q) {
  const int nv = model.velocity_size;
  const std::array<int, 2>& soles = model.estimator.sole_frame;
  WalkControllerData data(
      nv, planning::PlannerModel{model.reference.omega, model.config.planner_horizon});
  data.estimator = makeEstimatorData(estimation_robot, Side::left,
                                     estimation_robot.framePlacement(soles[0]).position);
  // Until the first tick, the estimate is the initial configuration at rest.
  data.estimator.state.q = initial_q;
  for (int side = 0; side < 2; ++side) {
    data.estimator.state.sole[side] = estimation_robot.framePlacement(soles[side]);
  }
  target_robot.update(initial_q, Eigen::VectorXd::Zero(nv));
  data.q_target = initial_q;
  data.ss_durations.reserve(model.reference.steps.size());
  data.end_errors.reserve(model.reference.steps.size());
  const Eigen::Vector3d com = target_robot.centerOfMass();
  data.com_ref = com.head<2>();
  data.cop_ref = com.head<2>();
  data.dcm_ref = com.head<2>();
  for (int side = 0; side < 2; ++side) {
    data.foot_reference[side] = target_robot.framePlacement(soles[side]);
  }
  return data;
}

}  // namespace

WalkControllerData::WalkControllerData(int velocity_size,
                                       const planning::PlannerModel& planner_model)
    : stack(velocity_size, {kContactRows, kComRows, kPelvisRows, kPostureRows}),
      planner(planner_model),
      v_target(Eigen::VectorXd::Zero(velocity_size)),
      acceleration(Eigen::VectorXd::Zero(velocity_size)),
      jacobian(Eigen::MatrixXd::Zero(6, velocity_size)),
      com_jacobian(Eigen::MatrixXd::Zero(3, velocity_size)),
      generalized(Eigen::VectorXd::Zero(velocity_size)),
      contact_jacobian(Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, velocity_size)) {}

WalkController::WalkController(const WalkControllerConfig& config, RobotModel& estimation_robot,
                               RobotModel& target_robot, const WalkReference& reference,
                               const Eigen::VectorXd& initial_q)
    : model_(makeControllerModel(config, estimation_robot, target_robot, reference, initial_q)),
      data_(makeControllerData(model_, estimation_robot, target_robot, initial_q)),
      estimation_robot_(estimation_robot),
      target_robot_(target_robot) {
  startPhase(0, 0.0);
}

double WalkController::nominalTime(double now) const noexcept {
  if (data_.finished) return model_.reference.duration();
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  if (phase.kind == PhaseKind::single_support) {
    return model_.reference.steps[phase.step].take_off + data_.tau;
  }
  const double elapsed = now - data_.phase_start;
  const double scale =
      data_.phase_duration > 0.0 ? (phase.end - phase.start) / data_.phase_duration : 1.0;
  return std::min(phase.start + elapsed * scale, phase.end);
}

void WalkController::startPhase(int index, double now) noexcept {
  data_.phase_index = index;
  data_.phase_start = now;
  const ReferencePhase& phase = model_.reference.phases[index];
  data_.phase_duration = phase.end - phase.start;
  // Re-anchor the odometry and the target model on the support foot at take-off (a foot that
  // just landed may still bounce or slide; in double support the previous anchor stays).
  const Side anchor = phase.kind == PhaseKind::single_support || index == 0
                          ? phase.support
                          : data_.estimator.anchor_side;
  if (anchor != data_.estimator.anchor_side) reanchor(data_.estimator, anchor);
  // Only placements are needed here (fillTasks() runs the full update every tick).
  target_robot_.updateKinematics(data_.q_target);
  const int anchor_frame = model_.estimator.sole_frame[static_cast<int>(anchor)];
  const Eigen::Vector3d shift =
      data_.estimator.anchor - target_robot_.framePlacement(anchor_frame).position;
  data_.q_target.head<3>() += shift;
  target_robot_.updateKinematics(data_.q_target);
  for (int side = 0; side < 2; ++side) {
    // Feet on the ground are held where they are (flat, at the estimated position).
    FramePlacement placement = target_robot_.framePlacement(model_.estimator.sole_frame[side]);
    if (data_.estimator.state.valid) {
      placement.position = data_.estimator.state.sole[side].position;
      placement.position.z() = data_.estimator.anchor.z();
    }
    const double yaw = std::atan2(placement.rotation(1, 0), placement.rotation(0, 0));
    placement.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    data_.foot_reference[side] = placement;
  }
  if (phase.kind == PhaseKind::single_support) {
    const ReferenceStep& step = model_.reference.steps[phase.step];
    data_.sigma = 0.0;
    data_.sigma_ref = 0.0;
    data_.path_done_at = -1.0;
    data_.sigma_rate = 0.0;
    data_.tau = 0.0;
    data_.tau_rate = 1.0;  // the nominal clock's rate, as in the double support before
    data_.tau_acceleration = 0.0;
    data_.patient_clock = 0.0;
    data_.sole_origin = data_.estimator.anchor;
    data_.plan_age = 0.0;
    data_.planner.reset();
    data_.phase_duration = step.touch_down - step.take_off;
    step.swing_path.evaluate(data_.sigma_ref,
                             data_.swing_point);  // the new path's start, until the tick
  } else {
    data_.ds_has_plan = false;
    data_.ds_solved = false;
    doubleSupportFrame(phase.support);
    referenceDoubleSupport(now);
  }
}

void WalkController::updatePhase(double now) noexcept {
  if (data_.finished) return;
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const double elapsed = now - data_.phase_start;
  bool done = false;
  if (phase.kind == PhaseKind::single_support) {
    const ReferenceStep& step = model_.reference.steps[phase.step];
    const double length = step.swing_path.length();
    const int swing = static_cast<int>(opposite(step.support));
    const bool path_done = data_.sigma_ref >= length * (1.0 - 1e-9);
    const bool touched = data_.estimator.state.normal_force[swing] > model_.config.touch_down_force;
    const double nominal = step.touch_down - step.take_off;
    if (path_done && data_.path_done_at < 0.0) data_.path_done_at = now;
    done = (path_done && touched) ||
           (path_done && now - data_.path_done_at > model_.config.touch_down_wait) ||
           elapsed > model_.config.max_step_extension * nominal;
    if (done) {
      data_.ss_durations.push_back(elapsed);
      const Eigen::Vector2d goal(step.goal.x.position + data_.sole_origin.x(),
                                 step.goal.y.position + data_.sole_origin.y());
      data_.end_errors.push_back((data_.estimator.state.com.head<2>() - goal).norm());
      data_.previous_step_mean_rate_ratio = elapsed > 0.0 ? nominal / elapsed : 1.0;
      ++data_.steps_completed;
    }
  } else {
    done = elapsed >= data_.phase_duration;
  }
  if (!done) return;
  if (data_.phase_index + 1 >= static_cast<int>(model_.reference.phases.size())) {
    data_.finished = true;
    return;
  }
  startPhase(data_.phase_index + 1, now);
}

void WalkController::referenceSingleSupport(double now, double v_t, double patient_time) noexcept {
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const ReferenceStep& step = model_.reference.steps[phase.step];
  const double length = step.swing_path.length();
  const double dt = model_.config.period;
  const double omega = model_.reference.omega;
  const double remaining = std::max(length - data_.sigma_ref, 0.0);
  data_.log.target_time = v_t > 0.0 ? remaining / v_t : 0.0;
  if (model_.config.strategy == Strategy::time_rescaling) {
    data_.sigma_rate = v_t;
    // Nominal CoM replayed at the patient's pace: tau = s^-1(sigma*), u* from eq. (3). With a
    // pre-recorded pace tau is the patient's own clock (sigma* = s(tau) exactly, no division
    // by s' where the nominal swing is at rest).
    const double tau_next =
        std::isfinite(patient_time) ? patient_time
        : data_.sigma_ref >= length
            ? data_.tau + dt
            : step.swing_path.timeAt(std::min(data_.sigma_ref + v_t * dt, length));
    const double rate = (tau_next - data_.tau) / dt;
    const double blend = dt / (model_.config.tr_filter_time + dt);
    data_.tau_acceleration += blend * ((rate - data_.tau_rate) / dt - data_.tau_acceleration);
    const double tau_acceleration = data_.tau_acceleration;
    data_.tau_rate = rate;
    double weight = 0.0;
    const int k = model_.reference.sampleIndex(step.take_off + data_.tau, weight);
    const int k1 = std::min(k + 1, static_cast<int>(model_.reference.com.cols()) - 1);
    const Eigen::Vector2d c =
        (1 - weight) * model_.reference.com.col(k) + weight * model_.reference.com.col(k1);
    const Eigen::Vector2d cd = (1 - weight) * model_.reference.com_velocity.col(k) +
                               weight * model_.reference.com_velocity.col(k1);
    const Eigen::Vector2d u =
        (1 - weight) * model_.reference.cop.col(k) + weight * model_.reference.cop.col(k1);
    const Eigen::Vector2d cdd = omega * omega * (c - u);
    // c*(t) = C(tau(t)): c*' = C' tau', c*'' = C'' tau'^2 + C' tau''.
    data_.com_ref = c - step.support_sole.head<2>() + data_.sole_origin.head<2>();
    data_.com_ref_velocity = cd * data_.tau_rate;
    const Eigen::Vector2d acceleration =
        cdd * data_.tau_rate * data_.tau_rate + cd * std::clamp(tau_acceleration, -1e3, 1e3);
    data_.cop_ref = data_.com_ref - acceleration / (omega * omega);
    data_.dcm_ref = data_.com_ref + data_.com_ref_velocity / omega;
    data_.log.planned_time = data_.log.target_time;
    data_.log.planner_status = planning::PlanStatus::granted;
    data_.log.band_min = 0.0;
    data_.log.band_max = 0.0;
    data_.log.solve_us = 0.0;
    data_.tau = tau_next;
  } else {
    planning::PlanRequest request;
    const EstimatedState& s = data_.estimator.state;
    if (model_.config.planning_start == PlanningStart::previous_plan &&
        data_.planner.data().has_plan) {
      const planning::PlanSample next = data_.planner.sample(data_.plan_age + dt);
      request.start.x = {next.x.com, next.x.velocity};
      request.start.y = {next.y.com, next.y.velocity};
    } else {
      request.start.x = {s.com.x() - data_.sole_origin.x(), s.com_velocity.x()};
      request.start.y = {s.com.y() - data_.sole_origin.y(), s.com_velocity.y()};
    }
    request.goal = step.goal;
    const planning::SupportPolygon& u = step.polygon;
    const double m = model_.config.polygon_margin;
    request.polygon = {u.x_min + m, u.x_max - m, u.y_min + m, u.y_max - m};
    request.target_time = std::max(data_.log.target_time, planning::kMinimumDuration);
    request.remaining_path = remaining;
    const auto start = std::chrono::steady_clock::now();
    const planning::PlanResult& result = data_.planner.solve(request);
    const auto end = std::chrono::steady_clock::now();
    data_.log.solve_us = std::chrono::duration<double, std::micro>(end - start).count();
    data_.log.planner_status = result.status;
    data_.log.band_min = result.band.count > 0 ? result.band.range[0].lower : 0.0;
    data_.log.band_max =
        result.band.count > 0 ? result.band.range[result.band.count - 1].upper : 0.0;
    if (result.status == planning::PlanStatus::granted ||
        result.status == planning::PlanStatus::overridden) {
      data_.plan_age = 0.0;
      data_.log.planned_time = result.time;
      data_.sigma_rate = result.time > 0.0 ? remaining / result.time : 0.0;
    } else {
      data_.plan_age += dt;  // keep following the previous plan
      data_.log.planned_time = std::max(data_.log.planned_time - dt, 0.0);
    }
    if (!data_.planner.data().has_plan) {
      // No feasible plan yet in this step: grant the patient's pace and hold the CoM
      // reference on the measured state, so that the admittance does not fight the start.
      data_.sigma_rate = v_t;
      data_.com_ref = s.com.head<2>();
      data_.com_ref_velocity = s.com_velocity.head<2>();
      data_.dcm_ref = data_.com_ref + data_.com_ref_velocity / omega;
      data_.cop_ref = clampToPolygon(data_.dcm_ref, placed(step.polygon, data_.sole_origin, m));
    } else {
      const planning::PlanSample sample = data_.planner.sample(data_.plan_age);
      data_.com_ref = Eigen::Vector2d(sample.x.com, sample.y.com) + data_.sole_origin.head<2>();
      data_.com_ref_velocity = Eigen::Vector2d(sample.x.velocity, sample.y.velocity);
      data_.cop_ref = Eigen::Vector2d(sample.x.cop, sample.y.cop) + data_.sole_origin.head<2>();
      data_.dcm_ref = Eigen::Vector2d(sample.x.dcm, sample.y.dcm) + data_.sole_origin.head<2>();
    }
  }
  if (model_.config.strategy == Strategy::time_rescaling && std::isfinite(patient_time)) {
    data_.sigma_ref = step.swing_path.arcLength(std::min(data_.tau, step.swing_path.duration()));
  } else {
    data_.sigma_ref = std::min(data_.sigma_ref + data_.sigma_rate * dt, length);
  }
  if (model_.config.strategy == Strategy::online_planning) {
    data_.tau = step.swing_path.timeAt(data_.sigma_ref);
  }
  (void)now;
}

Eigen::Vector2d WalkController::landingError(int step) const noexcept {
  const ReferenceStep& nominal = model_.reference.steps[static_cast<std::size_t>(step)];
  return (data_.foot_reference[static_cast<int>(nominal.support)].position - nominal.support_sole)
      .head<2>();
}

Eigen::Vector2d WalkController::finalFeetShift() const noexcept {
  const Eigen::Vector2d nominal_mid =
      0.5 * (model_.reference.final_soles[0] + model_.reference.final_soles[1]).head<2>();
  const Eigen::Vector2d actual_mid =
      0.5 * (data_.foot_reference[0].position + data_.foot_reference[1].position).head<2>();
  return actual_mid - nominal_mid;
}

void WalkController::doubleSupportFrame(Side taking_weight) noexcept {
  const planning::SupportPolygon& sole = model_.reference.sole_polygon;
  const Eigen::Vector2d centre_offset(0.5 * (sole.x_min + sole.x_max),
                                      0.5 * (sole.y_min + sole.y_max));
  const double half_length = 0.5 * (sole.x_max - sole.x_min) - model_.config.polygon_margin;
  const double half_width = 0.5 * (sole.y_max - sole.y_min) - model_.config.polygon_margin;
  const int to = static_cast<int>(taking_weight);
  const int from = static_cast<int>(opposite(taking_weight));
  const Eigen::Vector2d a = data_.foot_reference[from].position.head<2>() + centre_offset;
  const Eigen::Vector2d b = data_.foot_reference[to].position.head<2>() + centre_offset;
  Eigen::Vector2d axis = b - a;
  const double distance = axis.norm();
  axis = distance > 1e-6 ? Eigen::Vector2d(axis / distance) : Eigen::Vector2d::UnitX();
  data_.corridor_rotation.col(0) = axis;
  data_.corridor_rotation.col(1) = Eigen::Vector2d(-axis.y(), axis.x());
  data_.corridor_origin = 0.5 * (a + b);
  // Half-width r of the corridor between the sole centres, and how far e it reaches past each
  // centre while its corners (+-e along the axis, +-r across) stay inside that sole.
  const double r = 0.6 * half_width;
  const auto inside = [&](double e) {
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector2d corner = e * axis + side * r * data_.corridor_rotation.col(1);
      if (std::abs(corner.x()) > half_length || std::abs(corner.y()) > half_width) return false;
    }
    return true;
  };
  double e_in = 0.0, e_out = half_length;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (e_in + e_out);
    (inside(mid) ? e_in : e_out) = mid;
  }
  data_.corridor_polygon = {-0.5 * distance - e_in, 0.5 * distance + e_in, -r, r};
  Eigen::Vector2d corners[8];
  for (int side = 0; side < 2; ++side) {
    const planning::SupportPolygon u =
        placed(sole, data_.foot_reference[side].position, model_.config.polygon_margin);
    corners[4 * side + 0] = {u.x_min, u.y_min};
    corners[4 * side + 1] = {u.x_max, u.y_min};
    corners[4 * side + 2] = {u.x_max, u.y_max};
    corners[4 * side + 3] = {u.x_min, u.y_max};
  }
  data_.ds_hull = convexHull(corners, 8);
}

void WalkController::referenceDoubleSupport(double now) noexcept {
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const double omega = model_.reference.omega;
  if (model_.config.strategy == Strategy::online_planning &&
      model_.config.double_support == DoubleSupportReference::planned && !data_.ds_solved &&
      !data_.finished) {
    data_.ds_solved = true;  // once per phase: an infeasible start replays the nominal transfer
    // Once, at the phase start: from the current state to the nominal state at the phase end,
    // in a duration scaled by the previous step's mean pace.
    const EstimatedState& s = data_.estimator.state;
    // Goal: the next single support's nominal start state, relative to where its support foot
    // actually is; after the last step, the nominal final state relative to the actual feet.
    Eigen::Vector2d goal_c, goal_v;
    if (phase.step < static_cast<int>(model_.reference.steps.size())) {
      const ReferenceStep& next = model_.reference.steps[phase.step];
      const Eigen::Vector2d sole =
          data_.foot_reference[static_cast<int>(next.support)].position.head<2>();
      goal_c = Eigen::Vector2d(next.start.x.position, next.start.y.position) + sole;
      goal_v = Eigen::Vector2d(next.start.x.velocity, next.start.y.velocity);
    } else {
      double weight = 0.0;
      const int k = model_.reference.sampleIndex(phase.end, weight);
      goal_c = model_.reference.com.col(k) + finalFeetShift();
      goal_v = model_.reference.com_velocity.col(k);
    }
    const double target_time =
        (phase.end - phase.start) / std::clamp(data_.previous_step_mean_rate_ratio, 0.25, 4.0);
    const planning::PlannerModel model{omega, model_.config.planner_horizon};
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
      const planning::PlanStatus result = planning::solve(model, request, data_.ds_plan);
      const bool planned =
          result == planning::PlanStatus::granted || result == planning::PlanStatus::overridden;
      if (planned) {
        data_.ds_rotation = rotation;
        data_.ds_origin = origin;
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
            widestRectangleHalfWidth(data_.ds_hull, origin, axis, half + room, half + room);
        if (width < 0.01) continue;
        status = solveIn(rotation, origin, {-half - room, half + room, -width, width});
        if (status == planning::PlanStatus::granted || status == planning::PlanStatus::overridden) {
          break;
        }
      }
    }
    if (status != planning::PlanStatus::granted && status != planning::PlanStatus::overridden) {
      status = solveIn(data_.corridor_rotation, data_.corridor_origin, data_.corridor_polygon);
    }
    data_.ds_has_plan =
        status == planning::PlanStatus::granted || status == planning::PlanStatus::overridden;
    if (data_.ds_has_plan) data_.phase_duration = data_.ds_plan.result.time;
    data_.log.planner_status = status;
    data_.log.target_time = target_time;
    data_.log.planned_time = data_.ds_has_plan ? data_.ds_plan.result.time : 0.0;
  }
  const double elapsed = now - data_.phase_start;
  if (data_.ds_has_plan) {
    const planning::PlanSample sample = planning::samplePlan(data_.ds_plan, elapsed);
    data_.com_ref =
        data_.ds_rotation * Eigen::Vector2d(sample.x.com, sample.y.com) + data_.ds_origin;
    data_.com_ref_velocity =
        data_.ds_rotation * Eigen::Vector2d(sample.x.velocity, sample.y.velocity);
    data_.cop_ref =
        data_.ds_rotation * Eigen::Vector2d(sample.x.cop, sample.y.cop) + data_.ds_origin;
    data_.dcm_ref =
        data_.ds_rotation * Eigen::Vector2d(sample.x.dcm, sample.y.dcm) + data_.ds_origin;
    return;
  }
  // Nominal double support replayed (TR, or OP without a plan), or standing at the end.
  double weight = 0.0;
  const double t = data_.finished ? model_.reference.duration() : nominalTime(now);
  const int k = model_.reference.sampleIndex(t, weight);
  const int k1 = std::min(k + 1, static_cast<int>(model_.reference.com.cols()) - 1);
  const double scale =
      data_.finished ? 0.0 : (phase.end - phase.start) / std::max(data_.phase_duration, 1e-6);
  data_.com_ref =
      (1 - weight) * model_.reference.com.col(k) + weight * model_.reference.com.col(k1);
  data_.com_ref_velocity = scale * ((1 - weight) * model_.reference.com_velocity.col(k) +
                                    weight * model_.reference.com_velocity.col(k1));
  data_.cop_ref = data_.finished ? data_.com_ref
                                 : Eigen::Vector2d((1 - weight) * model_.reference.cop.col(k) +
                                                   weight * model_.reference.cop.col(k1));
  if (phase.step >= static_cast<int>(model_.reference.steps.size()) || data_.finished) {
    // Final transfer and standing: relative to where the feet actually are, not where the
    // nominal footsteps put them (a few cm of landing error would leave the CoM off-centre).
    const Eigen::Vector2d shift = finalFeetShift();
    data_.com_ref += shift;
    data_.cop_ref += shift;
  } else if (phase.step > 0) {
    // Between two steps: the single supports are planned relative to the actual support
    // soles, so the transfer is too. The landing error of the sole giving the weight is blended
    // into that of the sole taking it, linearly over the phase: with s(t) = (1 - w) d_from +
    // w d_to, c* + s, c*' + s', u* + s is again a LIP trajectory (s'' = 0).
    const double w = std::clamp(elapsed / std::max(data_.phase_duration, 1e-6), 0.0, 1.0);
    const Eigen::Vector2d from = landingError(phase.step - 1);
    const Eigen::Vector2d to = landingError(phase.step);
    data_.com_ref += (1.0 - w) * from + w * to;
    data_.cop_ref += (1.0 - w) * from + w * to;
    if (w < 1.0) data_.com_ref_velocity += (to - from) / std::max(data_.phase_duration, 1e-6);
  }
  data_.dcm_ref = data_.com_ref + data_.com_ref_velocity / omega;
}

void WalkController::fillTasks(double now) noexcept {
  const TaskGains& g = model_.config.tasks;
  const int nv = target_robot_.velocitySize();
  const double omega = model_.reference.omega;
  target_robot_.update(data_.q_target, data_.v_target);
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const bool single = !data_.finished && phase.kind == PhaseKind::single_support;
  const Side support = phase.support;

  // L0: feet on the ground held in place; in single support, the swing leg on P(sigma*).
  TaskLevel& contacts = data_.stack.level(kLevelContacts);
  contacts.matrix.setZero();
  contacts.target.setZero();
  int row = 0;
  data_.contact_count = 0;
  for (int side = 0; side < 2; ++side) {
    if (single && side != static_cast<int>(support)) continue;
    const int frame = model_.estimator.sole_frame[side];
    target_robot_.frameJacobian(frame, data_.jacobian);
    data_.contact_jacobian.middleRows<6>(6 * data_.contact_count++) = data_.jacobian;
    const FramePlacement current = target_robot_.framePlacement(frame);
    Eigen::Matrix<double, 6, 1> error;
    error.head<3>() = data_.foot_reference[side].position - current.position;
    error.tail<3>() = rotationError(data_.foot_reference[side].rotation, current.rotation);
    Eigen::Matrix<double, 6, 1> velocity;
    velocity.noalias() = data_.jacobian * data_.v_target;
    contacts.matrix.block(row, 0, 6, nv) = data_.jacobian;
    contacts.target.segment<6>(row) = g.foot_stiffness * error - g.foot_damping * velocity;
    row += 6;
  }
  if (single) {
    const guide::PathPoint& point = data_.swing_point;
    const int offset = 6 + 6 * static_cast<int>(opposite(support));
    for (int i = 0; i < 6; ++i) {
      contacts.matrix(row + i, offset + i) = 1.0;
      const double q = data_.q_target[offset + 1 + i];
      const double v = data_.v_target[offset + i];
      contacts.target[row + i] = g.swing_stiffness * (point.position[i] - q) +
                                 g.swing_damping * (point.tangent[i] * data_.sigma_rate - v);
    }
  }

  // L1: CoM acceleration realising the LIP with the commanded CoP, c'' = omega^2 (c - u_d),
  // around the reference, plus the constant height.
  TaskLevel& com = data_.stack.level(kLevelCom);
  target_robot_.centerOfMassJacobian(data_.com_jacobian);
  const Eigen::Vector3d c = target_robot_.centerOfMass();
  Eigen::Vector3d cd;
  cd.noalias() = data_.com_jacobian * data_.v_target;
  com.matrix = data_.com_jacobian;
  data_.log.com_target = c;
  const Eigen::Vector2d lip = omega * omega * (data_.com_ref - data_.log.cop_cmd);
  com.target.head<2>() = lip + g.com_stiffness * (data_.com_ref - c.head<2>()) +
                         g.com_damping * (data_.com_ref_velocity - cd.head<2>());
  com.target[2] = g.com_stiffness * (model_.reference.com_height - c.z()) - g.com_damping * cd.z();

  // L2: pelvis roll and pitch level (world x, y angular accelerations).
  TaskLevel& pelvis = data_.stack.level(kLevelPelvis);
  target_robot_.frameJacobian(model_.estimator.pelvis_frame, data_.jacobian);
  const FramePlacement pelvis_placement =
      target_robot_.framePlacement(model_.estimator.pelvis_frame);
  const Eigen::Vector3d up = pelvis_placement.rotation.col(2);
  const Eigen::Vector3d tilt = up.cross(Eigen::Vector3d::UnitZ());  // rotate up onto z
  Eigen::Vector3d angular;
  angular.noalias() = data_.jacobian.bottomRows<3>() * data_.v_target;
  pelvis.matrix = data_.jacobian.block(3, 0, 2, nv);
  pelvis.target = g.pelvis_stiffness * tilt.head<2>() - g.pelvis_damping * angular.head<2>();

  // L3: posture toward the nominal gait at the current nominal time.
  TaskLevel& posture = data_.stack.level(kLevelPosture);
  posture.matrix.setZero();
  double weight = 0.0;
  const int k = model_.reference.sampleIndex(nominalTime(now), weight);
  const int k1 = std::min(k + 1, static_cast<int>(model_.reference.joints.cols()) - 1);
  data_.posture =
      (1 - weight) * model_.reference.joints.col(k) + weight * model_.reference.joints.col(k1);
  for (int i = 0; i < 12; ++i) {
    posture.matrix(i, 6 + i) = 1.0;
    posture.target[i] = g.posture_stiffness * (data_.posture[i] - data_.q_target[7 + i]) -
                        g.posture_damping * data_.v_target[6 + i];
  }
}

void WalkController::computeFeedforward() noexcept {
  // tau = (M a + h)_joints - J_c,joints^T f, the contact wrenches f balancing the base rows:
  // J_c,base^T f = (M a + h)_base (one foot: exact; two: weighted least norm by load share).
  target_robot_.inverseDynamics(data_.acceleration, data_.generalized);
  const Eigen::Matrix<double, 6, 1> base = data_.generalized.head<6>();
  Eigen::Matrix<double, 12, 1> wrench = Eigen::Matrix<double, 12, 1>::Zero();
  if (data_.contact_count == 1) {
    const Eigen::Matrix<double, 6, 6> a = data_.contact_jacobian.topLeftCorner<6, 6>().transpose();
    wrench.head<6>() = a.partialPivLu().solve(base);
  } else {
    // Share of the weight on the left foot from where the commanded CoP lies between the sole
    // centres (not the sole frames, which sit under the ankles: with the feet a step apart, the
    // frames would put a CoP at the rear sole's centre about a quarter of the way across).
    const planning::SupportPolygon& sole = model_.reference.sole_polygon;
    const Eigen::Vector3d centre(0.5 * (sole.x_min + sole.x_max), 0.5 * (sole.y_min + sole.y_max),
                                 0.0);
    const Eigen::Vector2d left =
        (data_.foot_reference[0].position + data_.foot_reference[0].rotation * centre).head<2>();
    const Eigen::Vector2d right =
        (data_.foot_reference[1].position + data_.foot_reference[1].rotation * centre).head<2>();
    const Eigen::Vector2d across = left - right;
    const double share = std::clamp(
        across.squaredNorm() > 0.0 ? (data_.log.cop_cmd - right).dot(across) / across.squaredNorm()
                                   : 0.5,
        0.05, 0.95);
    Eigen::Matrix<double, 6, 12> a;
    a.leftCols<6>() = data_.contact_jacobian.block<6, 6>(0, 0).transpose();
    a.rightCols<6>() = data_.contact_jacobian.block<6, 6>(6, 0).transpose();
    Eigen::Matrix<double, 12, 1> weight;
    weight.head<6>().setConstant(share);
    weight.tail<6>().setConstant(1.0 - share);
    const Eigen::Matrix<double, 6, 6> gram = a * weight.asDiagonal() * a.transpose();
    wrench = weight.asDiagonal() * a.transpose() * gram.ldlt().solve(base);
  }
  const int joints = static_cast<int>(data_.generalized.size()) - 6;
  data_.feedforward = data_.generalized.tail(joints);
  data_.feedforward.noalias() -=
      data_.contact_jacobian.topRows(6 * data_.contact_count).rightCols(joints).transpose() *
      wrench.head(6 * data_.contact_count);
  if (!data_.feedforward.allFinite()) data_.feedforward.setZero();
}

void WalkController::computeTorques(const SensorReadings& sensors) noexcept {
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const bool single = !data_.finished && phase.kind == PhaseKind::single_support;
  const Vector12 position_error = data_.q_target.tail<12>() - sensors.joint_position;
  const Vector12 velocity_error = data_.v_target.tail<12>() - sensors.joint_velocity;
  data_.log.joint_error = position_error.cwiseAbs().maxCoeff();
  data_.torque = model_.config.support_stiffness.cwiseProduct(position_error) +
                 model_.config.support_damping.cwiseProduct(velocity_error);
  if (model_.config.feedforward) data_.torque += data_.feedforward;
  if (single) {
    const guide::PathPoint& point = data_.swing_point;
    const int offset = 6 * static_cast<int>(opposite(phase.support));
    data_.torque.segment<6>(offset) = guide::virtualGuideTorque(
        model_.config.guide, point.position, point.tangent, data_.sigma_rate,
        sensors.joint_position.segment<6>(offset), sensors.joint_velocity.segment<6>(offset));
    if (model_.config.feedforward)
      data_.torque.segment<6>(offset) += data_.feedforward.segment<6>(offset);
  }
}

const Vector12& WalkController::tick(const SensorReadings& sensors, double pace_ratio) noexcept {
  const double now = sensors.time;
  const double dt = model_.config.period;
  data_.log.time = now;
  if (!control::estimate(model_.estimator, estimation_robot_, sensors, data_.estimator)) {
    data_.log.status = TickStatus::held_invalid_sensors;
    return data_.torque;  // last safe torques
  }
  const EstimatedState& s = data_.estimator.state;
  updatePhase(now);
  const ReferencePhase& phase = model_.reference.phases[data_.phase_index];
  const bool single = !data_.finished && phase.kind == PhaseKind::single_support;
  const double omega = model_.reference.omega;

  double v_t = 0.0;
  double patient_time = std::numeric_limits<double>::quiet_NaN();
  if (single) {
    const ReferenceStep& step = model_.reference.steps[phase.step];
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
      data_.patient_clock += ratio * dt;
      patient_time = data_.patient_clock;
      const double tau = model_.config.strategy == Strategy::time_rescaling
                             ? std::min(data_.patient_clock, step.swing_path.duration())
                             : data_.swing_point.time;  // s^-1(sigma*)
      v_t = ratio * step.swing_path.speed(tau);
    } else {
      // data_.swing_point is P(sigma*), T(sigma*) at the current sigma* (evaluated at the end of
      // the previous tick, or at the phase start).
      const guide::PathPoint& point = data_.swing_point;
      const int offset = 6 * static_cast<int>(opposite(step.support));
      v_t = guide::targetVelocity(model_.config.guide, point.position, point.tangent,
                                  sensors.joint_position.segment<6>(offset),
                                  sensors.joint_velocity.segment<6>(offset));
    }
    const double raw = v_t;
    v_t = std::clamp(v_t, model_.config.pace_min * nominal_speed,
                     model_.config.pace_max * nominal_speed);
    data_.sigma =
        std::isfinite(patient_time)
            ? step.swing_path.arcLength(std::min(patient_time, step.swing_path.duration()))
            : std::min(data_.sigma + v_t * dt, step.swing_path.length());
    // TR replays the patient's clock itself; OP needs a strictly positive, saturated v_t.
    referenceSingleSupport(
        now,
        model_.config.strategy == Strategy::time_rescaling && std::isfinite(patient_time) ? raw
                                                                                          : v_t,
        patient_time);
    // P(sigma*), T(sigma*) once per tick, for the swing task and the guide's torque.
    step.swing_path.evaluate(data_.sigma_ref, data_.swing_point);
    data_.log.polygon = placed(step.polygon, data_.sole_origin, 0.0);
  } else {
    referenceDoubleSupport(now);
    data_.log.solve_us = 0.0;
    data_.log.polygon =
        boundingBox(placed(model_.reference.sole_polygon, data_.foot_reference[0].position, 0.0),
                    placed(model_.reference.sole_polygon, data_.foot_reference[1].position, 0.0));
  }

  // Eq. (4): DCM admittance per axis, then the commanded CoP kept inside the support.
  const Eigen::Vector2d dcm = s.com.head<2>() + s.com_velocity.head<2>() / omega;
  Eigen::Vector2d cop_cmd(commandedCop(model_.config.admittance_x, omega, data_.cop_ref.x(),
                                       data_.dcm_ref.x(), dcm.x(), dt, data_.admittance_x),
                          commandedCop(model_.config.admittance_y, omega, data_.cop_ref.y(),
                                       data_.dcm_ref.y(), dcm.y(), dt, data_.admittance_y));
  if (single) {
    cop_cmd = clampToPolygon(cop_cmd, data_.log.polygon);
  } else {
    cop_cmd = projectOntoHull(data_.ds_hull, cop_cmd);
  }
  data_.log.cop_cmd = cop_cmd;

  // Stack of tasks -> joint accelerations, integrated into position and velocity targets.
  fillTasks(now);
  if (data_.stack.solve() == StackStatus::solved) {
    data_.acceleration = data_.stack.solution();
    if (model_.config.feedforward) computeFeedforward();
    data_.v_target += data_.acceleration * dt;
    target_robot_.integrate(data_.q_target, data_.v_target, dt, data_.q_target);
  }
  computeTorques(sensors);

  data_.log.phase = data_.finished ? PhaseKind::double_support : phase.kind;
  data_.log.support = phase.support;
  data_.log.step = single ? phase.step : -1;
  data_.log.sigma = data_.sigma;
  data_.log.sigma_ref = data_.sigma_ref;
  data_.log.target_velocity = v_t;
  data_.log.granted_velocity = single ? data_.sigma_rate : 0.0;
  data_.log.com = s.com.head<2>();
  data_.log.com_velocity = s.com_velocity.head<2>();
  data_.log.dcm = dcm;
  data_.log.dcm_ref = data_.dcm_ref;
  data_.log.com_ref = data_.com_ref;
  data_.log.cop = s.cop;
  data_.log.cop_ref = data_.cop_ref;
  data_.log.status = data_.finished ? TickStatus::finished : TickStatus::ok;
  return data_.torque;
}

}  // namespace exorehab::control
