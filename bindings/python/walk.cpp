// Walks in Python: exorehab.walk() runs one as `exorehab walk` does and returns an
// exorehab.WalkRun (summary.json as a dict, log.csv as numpy arrays); exorehab.Simulation runs
// one tick by tick (reset() / step()), the caller setting the patient's pace ratio or joint
// torques each tick and reading the state.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "bindings.hpp"
#include "exorehab/control/joint_names.hpp"
#include "exorehab/io/walk_log.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::python {
namespace {

using Vector12 = Eigen::Matrix<double, 12, 1>;

// A finished (or paused) walk: its set-up and result.
struct WalkRun {
  sim::WalkSetup setup;
  sim::WalkResult result;
  io::WalkRunInfo info;
};

// log.csv's columns as arrays: numbers float64, whole numbers int64, words str.
py::dict logArrays(const std::vector<sim::TickRow>& rows) {
  const std::vector<std::string_view>& names = io::walkLogColumns();
  const std::size_t n = rows.size();
  std::vector<io::WalkLogCells> cells;
  cells.reserve(n);
  for (const sim::TickRow& row : rows) cells.push_back(io::walkLogCells(row));
  const io::WalkLogCells kinds = io::walkLogCells(sim::TickRow{});
  py::dict columns;
  for (std::size_t c = 0; c < names.size(); ++c) {
    const py::str name{std::string(names[c])};
    switch (kinds[c].kind) {
      case io::WalkLogCell::Kind::number: {
        py::array_t<double> column(static_cast<py::ssize_t>(n));
        double* out = column.mutable_data();
        for (std::size_t i = 0; i < n; ++i) out[i] = cells[i][c].number;
        columns[name] = column;
        break;
      }
      case io::WalkLogCell::Kind::integer: {
        py::array_t<std::int64_t> column(static_cast<py::ssize_t>(n));
        std::int64_t* out = column.mutable_data();
        for (std::size_t i = 0; i < n; ++i) out[i] = cells[i][c].integer;
        columns[name] = column;
        break;
      }
      case io::WalkLogCell::Kind::word: {
        std::vector<std::string> words;
        words.reserve(n);
        for (std::size_t i = 0; i < n; ++i) words.emplace_back(cells[i][c].word);
        columns[name] = toWordArray(words);
        break;
      }
    }
  }
  return columns;
}

// The same columns as one numpy structured array (one record per tick).
py::object logRecords(const std::vector<sim::TickRow>& rows) {
  const py::dict columns = logArrays(rows);
  py::list dtype;
  for (const auto item : columns) {
    dtype.append(py::make_tuple(item.first, item.second.attr("dtype")));
  }
  py::object records = py::module_::import("numpy").attr("empty")(
      static_cast<py::ssize_t>(rows.size()), py::arg("dtype") = dtype);
  for (const auto item : columns) records[item.first] = item.second;
  return records;
}

WalkRun runWalk(const std::string& strategy, const std::string& pace,
                const std::optional<std::string>& output, const py::kwargs& options) {
  WalkRun run;
  run.setup = walkSetup(strategy, pace, options);
  if (output) io::checkOutputDirectory(*output);
  run.info = io::walkRunInfo(run.setup, pace);
  {
    py::gil_scoped_release release;  // seconds of simulation: other Python threads may run
    run.result = sim::runWalk(run.setup);
  }
  if (output) io::writeWalkRun(*output, run.setup, run.result, run.info);
  return run;
}

constexpr const char* kWalkDoc =
    R"(Runs one closed-loop walk in simulation, exactly as `exorehab walk`.

  strategy  'op' (online planning) or 'tr' (time rescaling)
  pace      'nominal', 'estimate', 'square:MAGNITUDE,DURATION_MS', 'patient:R1,R2,...' or a
            CSV file of time_s,ratio rows (README, `exorehab walk`)
  output    a run directory to write as `exorehab walk -o` does (default: none)
Keyword options, the flags of `exorehab walk` with underscores:
  steps, mass [kg], height [m], plant_mass [kg], plant_height [m], help_force [N],
  planning_start ('estimated'|'previous'), config, gait_config, model_config, sim_config (YAML
  paths), set (model key=value overrides), seed, noiseless (bool), step_push (a list of
  'STEP,PHASE,DURATION_S,FX_N,FY_N' strings or 5-number sequences).
Returns a WalkRun. ValueError names a bad option before anything runs. Cost: the walk, about
3-6 s for 10 steps (the GIL is released meanwhile).)";

constexpr const char* kSimulationDoc = R"(One walk stepped by the caller, the Gymnasium-like shape:

  sim = exorehab.Simulation('op', pace='estimate', steps=4)
  obs, info = sim.reset()
  while True:
      obs, terminated, truncated, info = sim.step(pace_ratio=1.2)   # or patient_torques=tau
      if terminated or truncated: break

Each step() is one control tick (1 ms): the sensors -> the controller -> the plant. The action
replaces, for that tick, the pace of `pace` (pace_ratio: ratio to the nominal path speed [-],
NaN: eq. (2) reads v_t from the swing leg) and/or the simulated patient's muscle torques
(patient_torques: 12 joint torques [N m], left leg first, Simulation.joint_names). With no
action a step does what `exorehab walk` does, bit for bit. There is no reward: the task is the
caller's to define from the observation. Arguments: those of exorehab.walk() (no output).
Simulation.joint_names: the 12 joints of joint_position, patient_torques, ..., left leg first;
Simulation.observation_keys: what the observation dict holds, with units.)";

// A stepped walk and what it is built from; reset() builds a new walk on the same patient.
class Simulation {
 public:
  Simulation(const std::string& strategy, const std::string& pace, const py::kwargs& options)
      : setup_(walkSetup(strategy, pace, options)), pace_(pace) {
    prepared_ = sim::prepareWalk(setup_);
    walk_ = std::make_unique<sim::SteppedWalk>(prepared_, setup_);
  }

  py::tuple reset(std::optional<std::uint64_t> seed) {
    if (seed) setup_.simulator.noise.seed = *seed;
    walk_ = std::make_unique<sim::SteppedWalk>(prepared_, setup_);
    return py::make_tuple(observation(), info());
  }

  py::tuple step(std::optional<double> pace_ratio, const py::object& patient_torques) {
    if (!walk_->running()) {
      throw std::runtime_error("Simulation.step: the walk is over; call reset()");
    }
    sim::TickCommand command;
    command.pace_ratio = pace_ratio;
    if (!patient_torques.is_none()) command.patient_torque = torques(patient_torques);
    walk_->tick(command);
    const bool over = !walk_->running();
    const bool terminated = over && (walk_->lastRow().fallen || walk_->controller().finished());
    return py::make_tuple(observation(), terminated, over && !terminated, info());
  }

  WalkRun result() const { return {setup_, walk_->result(), io::walkRunInfo(setup_, pace_)}; }

  double time() const { return walk_->simulator().time(); }
  bool running() const { return walk_->running(); }
  long ticks() const { return walk_->ticks(); }
  double controlPeriod() const { return setup_.simulator.control_period; }

 private:
  static Vector12 torques(const py::object& value) {
    std::vector<double> numbers;
    try {
      numbers = value.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw std::invalid_argument("patient_torques: expected 12 numbers [N m]");
    }
    if (numbers.size() != 12) {
      throw std::invalid_argument("patient_torques: expected 12 numbers [N m], got " +
                                  std::to_string(numbers.size()));
    }
    Vector12 tau;
    for (int j = 0; j < 12; ++j) {
      tau(j) = numbers[static_cast<std::size_t>(j)];
      if (!std::isfinite(tau(j))) throw std::invalid_argument("patient_torques: not finite");
    }
    return tau;
  }

  py::dict info() const {
    py::dict d;
    d["ticks"] = walk_->ticks();
    d["steps_completed"] = walk_->controller().stepsCompleted();
    d["steps_planned"] = static_cast<int>(prepared_->reference.steps.size());
    d["fall_reason"] = sim::toString(walk_->simulator().fallReason());
    d["finished"] = walk_->controller().finished();
    return d;
  }

  py::dict observation() const;

  sim::WalkSetup setup_;
  std::string pace_;
  std::shared_ptr<const sim::PreparedWalk> prepared_;
  std::unique_ptr<sim::SteppedWalk> walk_;
};

py::dict Simulation::observation() const {
  const sim::TickRow& row = walk_->lastRow();
  const control::TickLog& log = row.log;
  const control::SensorReadings& sensors = walk_->simulator().sensors();
  const sim::TruthState& truth = walk_->simulator().truth();
  py::dict d;
  d["time"] = sensors.time;
  d["tick_time"] = log.time;
  d["phase"] = control::toString(log.phase);
  d["support"] = control::toString(log.support);
  d["step"] = log.step;
  d["sigma"] = log.sigma;
  d["sigma_ref"] = log.sigma_ref;
  d["v_t"] = log.target_velocity;
  d["sigma_ref_rate"] = log.granted_velocity;
  d["T_t"] = log.target_time;
  d["T_opt"] = log.planned_time;
  d["band"] = Eigen::Vector2d(log.band_min, log.band_max);
  d["com"] = Eigen::Vector2d(log.com);
  d["com_velocity"] = Eigen::Vector2d(log.com_velocity);
  d["dcm"] = Eigen::Vector2d(log.dcm);
  d["dcm_ref"] = Eigen::Vector2d(log.dcm_ref);
  d["com_ref"] = Eigen::Vector2d(log.com_ref);
  d["cop"] = Eigen::Vector2d(log.cop);
  d["u_d"] = Eigen::Vector2d(log.cop_cmd);
  d["u_ref"] = Eigen::Vector2d(log.cop_ref);
  d["polygon"] =
      Eigen::Vector4d(log.polygon.x_min, log.polygon.x_max, log.polygon.y_min, log.polygon.y_max);
  d["planner_status"] = planning::toString(log.planner_status);
  d["tick_status"] = io::toString(log.status);
  d["joint_position"] = Vector12(sensors.joint_position);
  d["joint_velocity"] = Vector12(sensors.joint_velocity);
  d["joint_torque"] = Vector12(sensors.joint_torque);
  d["joint_torque_limit"] = Vector12(sensors.joint_torque_limit);
  const Eigen::Quaterniond& q = sensors.imu_orientation;
  d["imu_orientation"] = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  d["imu_angular_velocity"] = Eigen::Vector3d(sensors.imu_angular_velocity);
  d["imu_linear_acceleration"] = Eigen::Vector3d(sensors.imu_linear_acceleration);
  Eigen::Matrix<double, 2, 6> wrench;
  for (int s = 0; s < 2; ++s) {
    wrench.row(s) << sensors.sole[static_cast<std::size_t>(s)].force.transpose(),
        sensors.sole[static_cast<std::size_t>(s)].torque.transpose();
  }
  d["sole_wrench"] = wrench;
  d["q"] = Eigen::VectorXd(truth.q);
  d["v"] = Eigen::VectorXd(truth.v);
  d["com_truth"] = Eigen::Vector3d(truth.com);
  d["com_velocity_truth"] = Eigen::Vector3d(truth.com_velocity);
  Eigen::Matrix<double, 2, 3> soles;
  soles.row(0) = truth.sole_position[0].transpose();
  soles.row(1) = truth.sole_position[1].transpose();
  d["sole_position_truth"] = soles;
  d["sole_contact_truth"] = py::make_tuple(truth.sole_contact[0], truth.sole_contact[1]);
  d["exoskeleton_torque"] = Vector12(walk_->exoskeletonTorques());
  d["patient_torque"] = Vector12(walk_->patientTorques());
  d["pace_ratio"] = walk_->lastPaceRatio();
  d["help_force"] = row.help_force;
  d["fallen"] = row.fallen;
  return d;
}

std::vector<std::string> logColumnNames() {
  std::vector<std::string> names;
  for (std::string_view c : io::walkLogColumns()) names.emplace_back(c);
  return names;
}

std::vector<std::string> jointNames() {
  std::vector<std::string> names;
  for (std::size_t j = 0; j < control::kModelJointCount; ++j)
    names.push_back(control::jointName(j));
  return names;
}

constexpr const char* kObservationDoc =
    "The observation (a dict): time [s] (of the next tick's sensors); the last tick's controller "
    "log: tick_time [s] (its sensors' time), phase, support, step, sigma [rad], sigma_ref [rad] "
    "(sigma*), v_t [rad/s], "
    "sigma_ref_rate [rad/s] (granted), T_t, T_opt [s], band [rad/s], com [m], com_velocity "
    "[m/s], dcm, dcm_ref, com_ref, cop (measured), u_d (commanded), u_ref (u*) [m], polygon "
    "[xmin, xmax, ymin, ymax] [m], planner_status, tick_status; the sensors the controller reads: "
    "joint_position [rad], joint_velocity [rad/s], joint_torque (delivered) [N m] (12), "
    "joint_torque_limit (reported) [N m] (12), "
    "imu_orientation (w, x, y, z), "
    "imu_angular_velocity [rad/s], imu_linear_acceleration [m/s^2], sole_wrench (2 x 6: left, "
    "right; force [N], torque [N m]); the simulator's truth (never seen by the controller): q "
    "(19) [m, -, rad], v (18) [m/s, rad/s], com_truth [m], com_velocity_truth [m/s], "
    "sole_position_truth (2 x 3) [m], sole_contact_truth; exoskeleton_torque and patient_torque "
    "(12) [N m] applied in the last tick, pace_ratio [-] given to the controller, help_force "
    "[N], fallen.";

}  // namespace

void defineWalk(py::module_& m) {
  py::class_<WalkRun> walk_run(m, "WalkRun",
                               "A walk's result (exorehab.walk, Simulation.result). "
                               "WalkRun.columns: log.csv's column names, in order.");
  walk_run
      .def_property_readonly(
          "summary",
          [](const WalkRun& r) { return toPython(io::walkSummaryJson(r.result, r.info)); },
          "summary.json of `exorehab walk` as a dict: outcome, steps_completed, "
          "single_support_durations_s [s], max_reference_cop_outside_m, "
          "end_of_step_com_error_m, tick_us, fall_reason, fall_time_s, ... and setup")
      .def_property_readonly(
          "log", [](const WalkRun& r) { return logArrays(r.result.rows); },
          "log.csv of `exorehab walk` as a dict of column -> array (one element per tick): "
          "numbers float64, step, fallen, hazards and fall_warning int64, words str; columns and "
          "units in "
          "include/exorehab/io/walk_log.hpp (README). Built on each access: keep it.")
      .def(
          "log_records", [](const WalkRun& r) { return logRecords(r.result.rows); },
          "The log as one numpy structured array (one record per tick, fields named as the "
          "columns).")
      .def_property_readonly(
          "outcome", [](const WalkRun& r) { return io::walkOutcome(r.result); },
          "'completed', 'fell' or 'incomplete'")
      .def_property_readonly(
          "ticks", [](const WalkRun& r) { return r.result.rows.size(); }, "rows of the log")
      .def(
          "write",
          [](const WalkRun& r, const std::string& dir) {
            io::checkOutputDirectory(dir);
            io::writeWalkRun(dir, r.setup, r.result, r.info);
          },
          py::arg("dir"),
          "Writes the run directory as `exorehab walk -o DIR`: controller.yaml, simulator.yaml, "
          "log.csv, summary.json (last), each atomically.");

  m.def("walk", &runWalk, kWalkDoc, py::arg("strategy"), py::arg("pace") = "nominal", py::kw_only(),
        py::arg("output") = py::none());

  py::class_<Simulation> simulation(m, "Simulation", kSimulationDoc);
  simulation
      .def(py::init<const std::string&, const std::string&, const py::kwargs&>(),
           py::arg("strategy"), py::arg("pace") = "nominal",
           "Builds the walk (models, nominal gait: about 0.5 s) at time 0, ready to step.")
      .def("reset", &Simulation::reset, py::kw_only(), py::arg("seed") = py::none(),
           "Starts the walk again at time 0 (with the sensor-noise seed `seed` when given). "
           "Returns (observation, info).")
      .def("step", &Simulation::step, py::kw_only(), py::arg("pace_ratio") = py::none(),
           py::arg("patient_torques") = py::none(),
           "One control tick with the action. Returns (observation, terminated (fell or walked "
           "and settled), truncated (time limit), info (ticks, steps_completed, steps_planned, "
           "fall_reason, finished)). RuntimeError once the walk is over.")
      .def("result", &Simulation::result, "The walk so far as a WalkRun (summary and log).")
      .def_property_readonly("time", &Simulation::time, "simulated time [s]")
      .def_property_readonly("running", &Simulation::running, "whether step() may be called")
      .def_property_readonly("ticks", &Simulation::ticks, "ticks run since reset()")
      .def_property_readonly("control_period", &Simulation::controlPeriod, "one step() [s]");
  walk_run.attr("columns") = logColumnNames();
  simulation.attr("joint_names") = jointNames();
  simulation.attr("observation_keys") = std::string(kObservationDoc);
}

}  // namespace exorehab::python
