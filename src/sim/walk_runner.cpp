#include "exorehab/sim/walk_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "exorehab/gait/gait_model.hpp"
#include "exorehab/gait/nominal_gait.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulated_patient.hpp"
#include "exorehab/sim/walk_reference_builder.hpp"

namespace exorehab::sim {

double PaceProfile::ratioAt(double time_in_step) const noexcept {
  switch (kind) {
    case Kind::nominal:
      return 1.0;
    case Kind::square:
      return time_in_step < duration ? magnitude : 1.0;
    case Kind::estimate:
    case Kind::patient:
      return std::numeric_limits<double>::quiet_NaN();
    case Kind::table: {
      if (table_time.empty()) return 1.0;
      if (time_in_step <= table_time.front()) return table_ratio.front();
      if (time_in_step >= table_time.back()) return table_ratio.back();
      const auto it = std::upper_bound(table_time.begin(), table_time.end(), time_in_step);
      const std::size_t k = static_cast<std::size_t>(it - table_time.begin());
      const double w = (time_in_step - table_time[k - 1]) / (table_time[k] - table_time[k - 1]);
      return (1 - w) * table_ratio[k - 1] + w * table_ratio[k];
    }
  }
  return 1.0;
}

std::vector<double> parseNumberList(const std::string& text, const std::string& what,
                                    bool positive) {
  std::vector<double> values;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(value) || (positive && !(value > 0.0))) {
      throw std::invalid_argument(what + ": '" + item + "' is not a " +
                                  (positive ? "positive number" : "number"));
    }
    values.push_back(value);
  }
  if (values.empty()) throw std::invalid_argument(what + ": expected a comma-separated list");
  return values;
}

std::vector<double> parsePositiveList(const std::string& text, const std::string& what) {
  return parseNumberList(text, what, true);
}

PaceProfile parsePace(const std::string& text) {
  PaceProfile pace;
  if (text == "nominal") return pace;
  if (text == "estimate") {
    pace.kind = PaceProfile::Kind::estimate;
    return pace;
  }
  if (text.rfind("patient:", 0) == 0) {
    pace.kind = PaceProfile::Kind::patient;
    pace.step_ratios = parsePositiveList(text.substr(8), "--pace patient:R1,R2,...");
    return pace;
  }
  if (text.rfind("square:", 0) == 0) {
    const std::string body = text.substr(7);
    const auto comma = body.find(',');
    if (comma == std::string::npos) {
      throw std::invalid_argument("--pace square:MAGNITUDE,DURATION_MS: missing ',' in '" + text +
                                  "'");
    }
    std::size_t used = 0;
    double magnitude = 0.0, duration_ms = 0.0;
    try {
      magnitude = std::stod(body.substr(0, comma), &used);
      if (used != comma) throw std::invalid_argument("trailing");
      const std::string d = body.substr(comma + 1);
      duration_ms = std::stod(d, &used);
      if (used != d.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::invalid_argument("--pace square:MAGNITUDE,DURATION_MS: not two numbers in '" +
                                  text + "'");
    }
    if (!(magnitude > 0.0) || !std::isfinite(magnitude)) {
      throw std::invalid_argument("--pace square: MAGNITUDE must be > 0, got " + body);
    }
    if (!(duration_ms >= 0.0) || !std::isfinite(duration_ms)) {
      throw std::invalid_argument("--pace square: DURATION_MS must be >= 0, got " + body);
    }
    pace.kind = PaceProfile::Kind::square;
    pace.magnitude = magnitude;
    pace.duration = duration_ms * 1e-3;
    return pace;
  }
  std::ifstream file(text);
  if (!file) {
    throw std::invalid_argument("--pace: '" + text +
                                "' is neither nominal, estimate, square:M,D nor a readable file");
  }
  return parsePaceTable(file, text);
}

PaceProfile parsePaceTable(std::istream& rows, const std::string& name) {
  PaceProfile pace;
  pace.kind = PaceProfile::Kind::table;
  std::string line;
  int number = 0;
  bool header = true;
  while (std::getline(rows, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // a file saved with CRLF
    if (line.empty()) continue;
    if (header) {  // first non-empty line: the header "time_s,ratio"
      header = false;
      continue;
    }
    const std::string where = "pace file " + name + ":" + std::to_string(number);
    const std::vector<double> row = parseNumberList(line, where + ": expected 'time_s,ratio'");
    if (row.size() != 2) {
      throw std::invalid_argument(where + ": expected 'time_s,ratio', got '" + line + "'");
    }
    const double t = row[0], r = row[1];
    if (!(r > 0.0)) throw std::invalid_argument(where + ": ratio must be > 0");
    if (!pace.table_time.empty() && !(t > pace.table_time.back())) {
      throw std::invalid_argument(where + ": times must increase");
    }
    pace.table_time.push_back(t);
    pace.table_ratio.push_back(r);
  }
  if (pace.table_time.empty()) {
    throw std::invalid_argument("pace file " + name + " has no row after its header");
  }
  return pace;
}

double distanceOutside(const Eigen::Vector2d& p, const planning::SupportPolygon& u) noexcept {
  const double dx = std::max({u.x_min - p.x(), 0.0, p.x() - u.x_max});
  const double dy = std::max({u.y_min - p.y(), 0.0, p.y() - u.y_max});
  return std::hypot(dx, dy);
}

namespace {

// Every numeric gait parameter, the first swing side and the sole: what the gait depends on.
bool sameGait(const gait::GaitParameters& a, const gait::GaitParameters& b) {
  gait::GaitParameters x = a, y = b;
  const auto table_x = gait::gaitParameterTable(x);
  const auto table_y = gait::gaitParameterTable(y);
  for (std::size_t i = 0; i < table_x.size(); ++i) {
    const double vx = std::visit([](auto* p) { return static_cast<double>(*p); }, table_x[i].value);
    const double vy = std::visit([](auto* p) { return static_cast<double>(*p); }, table_y[i].value);
    if (vx != vy) return false;
  }
  const planning::SupportPolygon &u = a.sole, &w = b.sole;
  return a.footsteps.first_swing == b.footsteps.first_swing && u.x_min == w.x_min &&
         u.x_max == w.x_max && u.y_min == w.y_min && u.y_max == w.y_max;
}

std::shared_ptr<const mjModel> shareModel(model::MjModelPtr model) {
  return std::shared_ptr<const mjModel>(model.release(), model::MjModelDeleter{});
}

model::MjModelPtr copyModel(const mjModel& model) {
  model::MjModelPtr copy(mj_copyModel(nullptr, &model));
  if (!copy) throw std::runtime_error("walk: MuJoCo could not copy a compiled model");
  return copy;
}

// Figures of a walk gathered tick by tick without a tick log: planner solve times, CoP
// tracking, overridden single-support ticks.
class WalkFigures {
 public:
  explicit WalkFigures(std::size_t ticks) { solves_us_.reserve(ticks); }

  void add(const control::TickLog& log) noexcept {
    if (log.solve_us > 0.0 && solves_us_.size() < solves_us_.capacity()) {
      solves_us_.push_back(log.solve_us);
    }
    if (log.status == control::TickStatus::ok || log.status == control::TickStatus::stopping) {
      max_cop_error_ = std::max(max_cop_error_, (log.cop - log.cop_cmd).norm());
    }
    if (log.phase == control::PhaseKind::single_support) {
      ++single_support_ticks_;
      if (log.planner_status == planning::PlanStatus::overridden) ++overridden_ticks_;
    }
  }

  void writeTo(WalkResult& result) {
    result.max_cop_tracking_error = max_cop_error_;
    result.overridden_share =
        single_support_ticks_ > 0
            ? static_cast<double>(overridden_ticks_) / static_cast<double>(single_support_ticks_)
            : 0.0;
    if (!solves_us_.empty()) {
      std::sort(solves_us_.begin(), solves_us_.end());
      result.solve_p99_us =
          solves_us_[std::min(solves_us_.size() - 1, solves_us_.size() * 99 / 100)];
    }
  }

 private:
  std::vector<double> solves_us_;
  double max_cop_error_ = 0.0;
  std::size_t single_support_ticks_ = 0, overridden_ticks_ = 0;
};

// The force of the step pushes acting at `now` [N]; a push starts once its step's single
// support has lasted `phase` x the nominal single support, then lasts its duration.
Eigen::Vector3d stepPushForce(const std::vector<StepPush>& pushes, const control::TickLog& log,
                              double in_step, double nominal_single_support, double now,
                              std::vector<double>& started) noexcept {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < pushes.size(); ++i) {
    const StepPush& push = pushes[i];
    if (started[i] < 0.0 && log.phase == control::PhaseKind::single_support &&
        log.step == push.step && in_step >= push.phase * nominal_single_support) {
      started[i] = now;
    }
    if (started[i] >= 0.0 && now < started[i] + push.duration) force += push.force;
  }
  return force;
}

}  // namespace

bool PreparedWalk::matches(const WalkSetup& setup) const {
  return sameGait(gait, setup.gait) &&
         belief_mjcf == model::generateMjcf(setup.controller_model, model::ModelUse::simulation) &&
         plant_mjcf ==
             withGroundFaults(model::generateMjcf(setup.plant_model, model::ModelUse::simulation),
                              setup.simulator.faults.ground);
}

std::shared_ptr<const PreparedWalk> prepareWalk(const WalkSetup& setup) {
  auto prepared = std::make_shared<PreparedWalk>();
  prepared->controller_model = setup.controller_model;
  prepared->plant_model = setup.plant_model;
  prepared->gait = setup.gait;
  const model::GeneratedModel belief_model =
      model::generateModel(setup.controller_model, model::ModelUse::simulation);
  prepared->belief_mjcf = belief_model.mjcf;
  // The ground faults change the plant's MJCF only (the controller keeps its flat ground).
  prepared->plant_mjcf =
      withGroundFaults(model::generateMjcf(setup.plant_model, model::ModelUse::simulation),
                       setup.simulator.faults.ground);
  prepared->belief = shareModel(model::loadMjcfString(prepared->belief_mjcf));
  prepared->plant = prepared->plant_mjcf == prepared->belief_mjcf
                        ? prepared->belief
                        : shareModel(model::loadMjcfString(prepared->plant_mjcf));
  model::MujocoRobotModel belief(copyModel(*prepared->belief));
  const Eigen::VectorXd standing = model::standingConfiguration(belief_model.posture);
  const gait::NominalGait nominal =
      gait::NominalGait::build(setup.gait, belief, standing, gait::jointLimits(belief));
  prepared->reference = makeWalkReference(nominal);
  prepared->start = nominal.configurations().col(0);
  return prepared;
}

struct SteppedWalk::State {
  State(std::shared_ptr<const PreparedWalk> prepared_walk, const WalkSetup& walk_setup)
      : prepared(std::move(prepared_walk)),
        setup(walk_setup),
        belief(copyModel(*prepared->belief)),
        belief_targets(copyModel(*prepared->belief)),
        simulator(setup.plant_model, copyModel(*prepared->plant), setup.simulator),
        config(periodic(setup.controller, setup.simulator.control_period)),
        controller(config, belief, belief_targets, prepared->reference, prepared->start),
        limit(setup.time_limit_factor * prepared->reference.duration() + setup.settle_time),
        capacity(static_cast<std::size_t>(limit / config.period) + kSpareTicks),
        simulated_patient(setup.simulator.patient, setup.simulator.control_period,
                          setup.simulator.noise.seed),
        figures(capacity),
        push_started(setup.step_pushes.size(), -1.0) {
    // Both start at rest in the gait's first configuration (its CoM over the ankles), the
    // plant's pelvis height adjusted to its own legs.
    simulator.reset(simulator.placedOnGround(prepared->start), Eigen::VectorXd::Zero(18));
    result.steps_planned = static_cast<int>(prepared->reference.steps.size());
    tick_us.reserve(capacity);
    if (setup.keep_log) result.rows.reserve(capacity);
    wall_start = std::chrono::steady_clock::now();
  }

  double applyPatient(const control::TickLog& log, double sensor_time, const TickCommand& command);
  void record(const control::TickLog& log, double tick_time_us, double largest_patient_torque);

  static control::WalkControllerConfig periodic(control::WalkControllerConfig config,
                                                double period) {
    config.period = period;
    return config;
  }

  /// Ticks reserved beyond the time limit's count (rounding of limit / period).
  static constexpr std::size_t kSpareTicks = 16;

  std::shared_ptr<const PreparedWalk> prepared;
  WalkSetup setup;
  // The controller's model of the robot, evaluated at the estimate and at its targets.
  model::MujocoRobotModel belief;
  model::MujocoRobotModel belief_targets;
  Simulator simulator;
  control::WalkControllerConfig config;
  control::WalkController controller;
  double limit;  ///< [s]
  std::size_t capacity;
  // The simulated patient (pace `patient:...`) on the swing leg; its random walk is seeded from
  // the sensor-noise seed.
  SimulatedPatient simulated_patient;
  WalkFigures figures;
  std::vector<double> push_started;
  std::vector<double> tick_us;
  WalkResult result;
  std::chrono::steady_clock::time_point wall_start;
  double step_start = 0.0;
  int last_step = -1;
  double finished_at = -1.0;
  bool ended = false;
  double pace = 1.0;
  control::Vector12 exoskeleton_torque = control::Vector12::Zero();
  control::Vector12 patient_torque = control::Vector12::Zero();
  TickRow last_row;
  WalkInput input;  ///< what setup.on_tick changes while the walk runs (exorehab view)
};

SteppedWalk::SteppedWalk(std::shared_ptr<const PreparedWalk> prepared, const WalkSetup& setup)
    : state_(std::make_unique<State>(std::move(prepared), setup)) {}

SteppedWalk::~SteppedWalk() = default;

bool SteppedWalk::running() const noexcept {
  return !state_->ended && state_->simulator.time() < state_->limit;
}

// The patient's side of a tick, after the controller's: a new step starts the simulated
// patient's clock, who then acts (or not) on the swing leg; the command's torques, when given,
// replace theirs on the plant. Returns the largest |tau_u| applied [N m].
double SteppedWalk::State::applyPatient(const control::TickLog& log, double sensor_time,
                                        const TickCommand& command) {
  const bool patient = setup.pace.kind == PaceProfile::Kind::patient;
  if (log.step != last_step && log.step >= 0) {
    step_start = sensor_time;
    if (patient) {
      const control::ReferenceStep& step =
          prepared->reference.steps[static_cast<std::size_t>(log.step)];
      const std::vector<double>& ratios = setup.pace.step_ratios;
      simulated_patient.startStep(
          step.swing_path, control::opposite(step.support),
          ratios[static_cast<std::size_t>(log.step) % ratios.size()] * input.effort_scale);
    }
  }
  last_step = log.step;
  const bool driving = patient && log.phase == control::PhaseKind::single_support && log.step >= 0;
  const TruthState& leg = simulator.truth();
  simulated_patient.tick(leg.q.segment<12>(7), leg.v.segment<12>(6), driving);
  patient_torque = command.patient_torque ? *command.patient_torque : simulated_patient.torques();
  simulator.setPatientTorques(patient_torque);
  return command.patient_torque ? command.patient_torque->cwiseAbs().maxCoeff()
                                : simulated_patient.largestTorque();
}

// After the plant's step: the tick's row, then the end of the walk (a fall, or settled for
// settle_time after the last step).
void SteppedWalk::State::record(const control::TickLog& log, double tick_time_us,
                                double largest_patient_torque) {
  const double help = simulator.truth().practitioner_force.head<2>().norm();
  result.max_help_force = std::max(result.max_help_force, help);
  const TruthState& truth = simulator.truth();
  const bool single = log.phase == control::PhaseKind::single_support;
  const int swing_hip = control::RobotModel::kLegJointCount *
                        static_cast<int>(control::opposite(log.support));  // hip flexion first
  last_row = {log,
              tick_time_us,
              simulator.fallReason() != FallReason::none,
              help,
              largest_patient_torque,
              single ? patient_torque[swing_hip] : 0.0,
              truth.sole_position,
              truth.sole_contact,
              truth.com,
              truth.q};
  if (setup.keep_log) result.rows.push_back(last_row);
  if (setup.on_tick && !setup.on_tick(last_row, input)) {
    ended = true;
    return;
  }
  if (simulator.fallReason() != FallReason::none) {
    result.fall = simulator.fallReason();
    result.fall_time = simulator.time();
    ended = true;
    return;
  }
  if (controller.finished()) {
    if (finished_at < 0.0) finished_at = simulator.time();
    if (simulator.time() - finished_at >= setup.settle_time) ended = true;
  }
}

void SteppedWalk::tick(const TickCommand& command) {
  State& s = *state_;
  const control::WalkReference& reference = s.prepared->reference;
  const WalkSetup& setup = s.setup;
  Simulator& simulator = s.simulator;
  const control::SensorReadings& sensors = simulator.sensors();
  const double in_step = sensors.time - s.step_start;
  s.pace =
      command.pace_ratio ? *command.pace_ratio : setup.pace.ratioAt(in_step) * s.input.effort_scale;
  if (s.input.stop || (setup.stop_at >= 0.0 && sensors.time >= setup.stop_at)) {
    s.controller.requestStop();
  }
  const auto t0 = std::chrono::steady_clock::now();
  const control::Vector12& torque = s.controller.tick(sensors, s.pace);
  const auto t1 = std::chrono::steady_clock::now();
  const double tick_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  s.tick_us.push_back(tick_us);
  const control::TickLog& log = s.controller.log();
  const double largest_patient_torque = s.applyPatient(log, sensors.time, command);
  s.figures.add(log);
  simulator.setPushForce(stepPushForce(setup.step_pushes, log, sensors.time - s.step_start,
                                       setup.gait.timing.single_support, sensors.time,
                                       s.push_started) +
                         s.input.push);
  if (log.phase == control::PhaseKind::single_support) {
    s.result.max_reference_cop_outside =
        std::max(s.result.max_reference_cop_outside, distanceOutside(log.cop_ref, log.polygon));
  }
  s.exoskeleton_torque = torque;
  simulator.setExoskeletonTorques(torque);
  if (setup.simulator.practitioner.mode == PractitionerMode::nominal_path) {
    // The practitioner guides the pelvis along its nominal path (at the nominal clock).
    double weight = 0.0;
    const int k = reference.sampleIndex(std::min(sensors.time, reference.duration()), weight);
    simulator.setPractitionerTarget(reference.pelvis.col(k), Eigen::Vector3d::Zero());
  }
  simulator.step();
  s.record(log, tick_us, largest_patient_torque);
}

WalkResult SteppedWalk::result() const {
  const State& s = *state_;
  WalkResult result = s.result;
  WalkFigures figures = s.figures;
  figures.writeTo(result);
  for (const double started : s.push_started) {
    if (started >= 0.0 && result.push_time < 0.0) result.push_time = started;
  }
  result.simulated_time = s.simulator.time();
  result.plant_load = s.simulator.plantLoad();
  result.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - s.wall_start).count();
  result.steps_completed = s.controller.stepsCompleted();
  result.patient_landings = s.controller.patientLandings();
  result.single_support_durations = s.controller.singleSupportDurations();
  result.end_of_step_com_errors = s.controller.endOfStepComErrors();
  const bool still = s.simulator.truth().com_velocity.head<2>().norm() < s.setup.still_velocity;
  const control::WalkController& controller = s.controller;
  // A stop decided in the last step or the final transfer still ends the walk's steps: that
  // walk is completed (its stop reason is kept).
  const bool all_steps = result.steps_completed == result.steps_planned;
  result.completed = result.fall == FallReason::none && controller.finished() && all_steps && still;
  result.stopped_safely =
      result.fall == FallReason::none && controller.stopped() && !all_steps && still;
  result.stop_reason = controller.stopReason();
  result.stop_time = controller.stopTime();
  result.fall_warning_time = controller.safety().fall_warning_time;
  result.hazards_seen = controller.safety().seen;
  if (!s.tick_us.empty()) {
    std::vector<double> sorted = s.tick_us;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0.0;
    for (const double t : sorted) sum += t;
    result.tick_min_us = sorted.front();
    result.tick_mean_us = sum / static_cast<double>(sorted.size());
    result.tick_p99_us = sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)];
    result.tick_max_us = sorted.back();
  }
  return result;
}

WalkResult SteppedWalk::finish() {
  std::vector<TickRow> rows = std::move(state_->result.rows);
  state_->result.rows.clear();
  WalkResult result = this->result();
  result.rows = std::move(rows);
  state_->ended = true;
  return result;
}

const Simulator& SteppedWalk::simulator() const noexcept {
  return state_->simulator;
}
const control::WalkController& SteppedWalk::controller() const noexcept {
  return state_->controller;
}
const TickRow& SteppedWalk::lastRow() const noexcept {
  return state_->last_row;
}
const Eigen::Matrix<double, 12, 1>& SteppedWalk::exoskeletonTorques() const noexcept {
  return state_->exoskeleton_torque;
}
const Eigen::Matrix<double, 12, 1>& SteppedWalk::patientTorques() const noexcept {
  return state_->patient_torque;
}
double SteppedWalk::lastPaceRatio() const noexcept {
  return state_->pace;
}
long SteppedWalk::ticks() const noexcept {
  return static_cast<long>(state_->tick_us.size());
}
const WalkSetup& SteppedWalk::setup() const noexcept {
  return state_->setup;
}
const PreparedWalk& SteppedWalk::prepared() const noexcept {
  return *state_->prepared;
}

namespace {

// The walk of `setup` on `prepared`, which the caller knows to match it: a SteppedWalk run to
// its end with no command. `prepared` outlives the walk (the caller holds it).
WalkResult runPreparedWalk(const PreparedWalk& prepared, const WalkSetup& setup) {
  SteppedWalk walk(
      std::shared_ptr<const PreparedWalk>(std::shared_ptr<const PreparedWalk>(), &prepared), setup);
  while (walk.running()) walk.tick();
  return walk.finish();
}

}  // namespace

WalkResult runWalk(const WalkSetup& setup) {
  return runPreparedWalk(*prepareWalk(setup), setup);  // prepared from this set-up: it matches
}

WalkResult runWalk(const PreparedWalk& prepared, const WalkSetup& setup) {
  if (!prepared.matches(setup)) {
    throw std::invalid_argument("walk: the prepared patient does not match the walk's set-up");
  }
  return runPreparedWalk(prepared, setup);
}

}  // namespace exorehab::sim
