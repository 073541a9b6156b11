#include "exorehab/campaign/campaign_runner.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "exorehab/campaign/case_faults.hpp"
#include "exorehab/campaign/worker_pool.hpp"
#include "exorehab/common/atomic_file.hpp"
#include "exorehab/common/yaml_tree.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/io/simulator_config.hpp"
#include "exorehab/io/walk_log.hpp"

namespace exorehab::campaign {
namespace fs = std::filesystem;
namespace {

constexpr double kDegrees = std::numbers::pi / 180.0;

std::string orDefault(const std::string& path, const std::string& fallback) {
  return path.empty() ? fallback : path;
}

void writeText(const fs::path& path, const std::string& text) {
  common::writeFileAtomically(path.string(), [&text](std::ostream& out) { out << text; });
}

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The files that fix a campaign: the spec as used and the configuration every case starts from.
std::vector<std::pair<std::string, std::string>> campaignFiles(const CampaignSpec& spec,
                                                               const CampaignBase& base) {
  return {{"spec.yaml", "# campaign spec as used (exorehab campaign)\n" + campaignSpecToYaml(spec)},
          {"controller.yaml", "# controller configuration of every case\n" +
                                  io::controllerConfigToYaml(base.controller)},
          {"simulator.yaml", "# simulator configuration every case starts from\n" +
                                 io::simulatorConfigToYaml(base.simulator)}};
}

// The temporaries a killed earlier run left in the campaign's directories (its own files, the
// case records, the failed walks' run directories): this run owns the directory now.
void removeStaleTemporariesOfCampaign(const fs::path& dir) {
  common::removeStaleTemporaries(dir.string());
  common::removeStaleTemporaries((dir / "cases").string());
  std::error_code error;
  for (const auto& run : fs::directory_iterator(dir / "runs", error)) {
    if (run.is_directory(error)) common::removeStaleTemporaries(run.path().string());
  }
}

// Writes the campaign's files into `dir`, or checks that the ones there are the same.
void claimDirectory(const std::string& dir, const CampaignSpec& spec, const CampaignBase& base) {
  fs::create_directories(dir);
  removeStaleTemporariesOfCampaign(dir);
  for (const auto& [name, text] : campaignFiles(spec, base)) {
    const fs::path path = fs::path(dir) / name;
    if (fs::exists(path)) {
      if (readText(path) != text) {
        throw std::invalid_argument(
            "-o " + dir + ": holds another campaign (its " + name +
            " differs from this one's); resume only with the same spec and configurations, or "
            "choose another directory");
      }
    } else {
      writeText(path, text);
    }
  }
}

std::string outcomeWords(const CaseRecord& record) {
  std::string line;
  for (const WalkOutcome& w : record.walks) {
    if (!line.empty()) line += ' ';
    line += w.outcome;
  }
  return line;
}

// The run directory of a walk kept for diagnosis: DIR/runs/case-NNNNNN-<strategy>/.
// The case's efforts as a `walk --pace` text, exact (shortest round-trip numbers).
std::string patientPace(const CampaignCase& c) {
  std::string pace = "patient:";
  for (const double e : c.efforts) {
    if (pace.back() != ':') pace += ',';
    pace += common::formatNumber(e);
  }
  return pace;
}

// The `exorehab walk` command that replays the walk alone, from the run directory's files.
std::string replayCommand(const CampaignSpec& spec, const CampaignCase& c,
                          const sim::WalkSetup& setup, const fs::path& run) {
  using common::formatNumber;
  const std::string pace = patientPace(c);
  std::string command =
      "exorehab walk --strategy " + std::string(control::toString(setup.controller.strategy)) +
      " --steps " + std::to_string(spec.steps) + " --pace " + pace + " --mass " +
      formatNumber(c.mass) + " --height " + formatNumber(c.height) + " --plant-mass " +
      formatNumber(c.plant_mass) + " --plant-height " + formatNumber(c.plant_height) +
      " --set exo.sole.friction=" + formatNumber(c.friction) +
      " --set simulation.ground_friction=" + formatNumber(c.friction);
  for (const sim::StepPush& p : setup.step_pushes) {
    command += " --step-push " + std::to_string(p.step) + "," + formatNumber(p.phase) + "," +
               formatNumber(p.duration) + "," + formatNumber(p.force.x()) + "," +
               formatNumber(p.force.y());
  }
  command += caseFaultReplayOptions(c, setup.plant_model);  // the rest: in simulator.yaml
  if (!spec.model_config.empty()) command += " --model-config " + spec.model_config;
  if (!spec.gait_config.empty()) command += " --gait-config " + spec.gait_config;
  command += " --config " + (run.parent_path().parent_path() / "controller.yaml").string();
  command += " --sim-config " + (run / "simulator.yaml").string();
  return command + " -o " + (run / "replay").string();
}

void writeWalkRun(const std::string& dir, const CampaignSpec& spec, const CampaignCase& drawn,
                  const sim::WalkSetup& setup, const sim::WalkResult& result) {
  char name[48];
  std::snprintf(name, sizeof name, "case-%06d-%s", drawn.index,
                control::toString(setup.controller.strategy));
  const fs::path run = fs::absolute(fs::path(dir) / "runs" / name);
  fs::create_directories(run);
  io::WalkRunInfo info;
  info.strategy = control::toString(setup.controller.strategy);
  info.planning_start = io::toString(setup.controller.planning_start);
  info.pace = patientPace(drawn);
  info.seed = setup.simulator.noise.seed;
  info.help_force_cap = setup.simulator.practitioner.enabled ? drawn.help_force_cap : 0.0;
  info.patient_mass = drawn.mass;
  info.patient_height = drawn.height;
  info.plant_mass = drawn.plant_mass;
  info.plant_height = drawn.plant_height;
  writeText(run / "simulator.yaml", io::simulatorConfigToYaml(setup.simulator));
  writeText(run / "replay.sh", "#!/bin/sh\n# replays this walk alone (exorehab on PATH)\n" +
                                   replayCommand(spec, drawn, setup, run) + "\n");
  if (setup.keep_log) io::writeWalkLogFile(result, (run / "log.csv").string());
  io::writeWalkSummaryFile(io::walkSummaryJson(result, info), (run / "summary.json").string());
}

// Runs every strategy of one case on the worker's prepared patient (rebuilt only when the
// patient changes), writes the failed walks' run directories and the case's record.
class CaseWorker {
 public:
  CaseWorker(const CampaignSpec& spec, const CampaignBase& base, const CampaignRunOptions& options)
      : spec_(spec), base_(base), options_(options) {}

  std::string operator()(int index) {
    const CampaignCase drawn = drawCase(spec_, index);
    CaseRecord record;
    record.index = index;
    logs_written_ = 0;
    for (const control::Strategy strategy : spec_.strategies) {
      record.walks.push_back(runOne(drawn, strategy));
    }
    writeCaseRecord(options_.output, record, drawn);
    return outcomeWords(record) + " logs=" + std::to_string(logs_written_);
  }

 private:
  WalkOutcome runOne(const CampaignCase& drawn, control::Strategy strategy) {
    sim::WalkSetup setup = caseWalkSetup(base_, drawn, strategy);
    // A tick log (3-5 MB for 10 steps) only for the logged cases; the rows stay in memory (no
    // measurable cost next to the physics) and reach the disk only if the walk fails.
    const bool logged = options_.keep_logs || isLoggedCase(drawn.index);
    setup.keep_log = logged;
    try {
      if (!prepared_ || !prepared_->matches(setup)) prepared_ = sim::prepareWalk(setup);
      const sim::WalkResult result = sim::runWalk(*prepared_, setup);
      WalkOutcome outcome = summarizeWalk(strategy, result);
      if (options_.keep_logs || outcome.outcome != "completed") {
        writeWalkRun(options_.output, spec_, drawn, setup, result);
        logs_written_ += logged ? 1 : 0;
      }
      return outcome;
    } catch (const std::exception& e) {
      WalkOutcome failed;
      failed.strategy = strategy;
      failed.outcome = "error";
      failed.error = e.what();
      return failed;
    }
  }

  // Whether case `index` keeps its failed walks' tick logs: every stride-th case, the stride
  // chosen so that at most options_.logged_cases cases do.
  bool isLoggedCase(int index) const noexcept {
    if (options_.logged_cases <= 0) return false;
    const int stride =
        std::max(1, (spec_.cases + options_.logged_cases - 1) / options_.logged_cases);
    return index % stride == 0;
  }

  const CampaignSpec& spec_;
  const CampaignBase& base_;
  const CampaignRunOptions& options_;
  std::shared_ptr<const sim::PreparedWalk> prepared_;
  int logs_written_ = 0;  // run directories of the current case
};

int logsOf(const std::string& line) {
  const std::size_t at = line.find("logs=");
  return at == std::string::npos ? 0 : std::stoi(line.substr(at + 5));
}

std::vector<CaseRecord> recordsOf(const std::string& dir, const std::set<int>& wanted,
                                  std::vector<std::string>& unreadable) {
  std::vector<CaseRecord> kept;
  for (CaseRecord& r : readCaseRecords(dir, &unreadable)) {
    if (wanted.count(r.index)) kept.push_back(std::move(r));
  }
  return kept;
}

Json writeResults(const std::string& dir, const CampaignSpec& spec,
                  const std::vector<CaseRecord>& records, int expected,
                  const CampaignTiming& timing) {
  common::writeFileAtomically((fs::path(dir) / "cases.csv").string(),
                              [&](std::ostream& out) { writeCasesCsv(out, spec, records); });
  const Json summary = campaignSummaryJson(spec, records, expected, timing);
  writeText(fs::path(dir) / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace

CampaignBase loadCampaignBase(const CampaignSpec& spec) {
  CampaignBase base;
  const std::string model_path = orDefault(spec.model_config, io::defaultModelConfigPath());
  if (!spec.model_config.empty() || fs::exists(model_path)) {
    io::applyModelYamlFile(model_path, base.model);
  }
  const std::string gait_path = orDefault(spec.gait_config, gait::defaultGaitConfigPath());
  if (!spec.gait_config.empty() || fs::exists(gait_path)) {
    base.gait = gait::loadGaitParameters(gait_path);
  }
  gait::setGaitParameter(base.gait, "footsteps.steps", spec.steps);
  gait::validate(base.gait);
  const std::string controller =
      orDefault(spec.controller_config, io::defaultControllerConfigPath());
  if (!spec.controller_config.empty() || fs::exists(controller)) {
    base.controller = io::loadControllerConfig(controller);
  }
  const std::string simulator = orDefault(spec.simulator_config, io::defaultSimulatorConfigPath());
  if (!spec.simulator_config.empty() || fs::exists(simulator)) {
    base.simulator = io::loadSimulatorConfig(simulator);
  }
  return base;
}

sim::WalkSetup caseWalkSetup(const CampaignBase& base, const CampaignCase& c,
                             control::Strategy strategy) {
  sim::WalkSetup setup;
  setup.controller = base.controller;
  setup.controller.strategy = strategy;
  setup.gait = base.gait;
  setup.controller_model = base.model;
  model::setParameter(setup.controller_model, "patient.mass", c.mass);
  model::setParameter(setup.controller_model, "patient.height", c.height);
  // The friction belongs to the plant's contacts; the controller's model has no contact, so it
  // takes the same value and both models stay one compiled model when the patient matches.
  model::setParameter(setup.controller_model, "exo.sole.friction", c.friction);
  model::setParameter(setup.controller_model, "simulation.ground_friction", c.friction);
  model::validate(setup.controller_model);
  setup.plant_model = setup.controller_model;
  model::setParameter(setup.plant_model, "patient.mass", c.plant_mass);
  model::setParameter(setup.plant_model, "patient.height", c.plant_height);
  model::validate(setup.plant_model);

  setup.simulator = base.simulator;
  sim::SensorNoise& noise = setup.simulator.noise;
  for (double* sigma : {&noise.joint_position, &noise.joint_velocity, &noise.imu_orientation,
                        &noise.imu_angular_velocity, &noise.imu_linear_acceleration, &noise.force,
                        &noise.torque, &noise.joint_torque}) {
    *sigma *= c.noise_scale;
  }
  noise.seed = c.noise_seed;
  setup.simulator.practitioner.enabled = c.help;
  setup.simulator.practitioner.force_cap = c.help_force_cap;
  sim::SimulatedPatientGains& patient = setup.simulator.patient;
  patient.torque_limit.fill(c.torque_limit);
  patient.behaviour = c.behaviour == "adaptive" ? sim::PatientBehaviour::adaptive
                                                : sim::PatientBehaviour::insistent;
  patient.effort_variation = c.effort_variation == "ramp" ? sim::EffortVariation::ramp
                             : c.effort_variation == "random_walk"
                                 ? sim::EffortVariation::random_walk
                                 : sim::EffortVariation::constant;
  patient.effort_ramp = c.effort_ramp;
  patient.effort_walk_std = c.effort_walk_std;
  patient.reaction_delay = c.reaction_delay;
  patient.sideways_torque = c.sideways_torque;
  patient.lift_torque = c.lift_torque;

  setup.pace.kind = sim::PaceProfile::Kind::patient;
  setup.pace.step_ratios = c.efforts;
  setup.keep_log = false;
  if (c.pushed) {
    sim::StepPush push;
    push.step = c.push_step;
    push.phase = c.push_phase;
    push.duration = c.push_duration;
    const double angle = c.push_direction * kDegrees;
    push.force = Eigen::Vector3d(c.push_force * std::cos(angle), c.push_force * std::sin(angle), 0);
    setup.step_pushes.push_back(push);
  }
  applyCaseFaults(c, setup);
  return setup;
}

CampaignRunResult runCampaign(const CampaignSpec& spec, const CampaignRunOptions& options) {
  if (options.output.empty()) throw std::invalid_argument("-o DIR must not be empty");
  const std::vector<int> shard = shardCases(spec.cases, options.shard, options.shards);
  const CampaignBase base = loadCampaignBase(spec);
  claimDirectory(options.output, spec, base);

  CampaignRunResult result;
  result.cases_in_shard = static_cast<int>(shard.size());
  const std::set<int> wanted(shard.begin(), shard.end());
  std::set<int> done;
  for (const CaseRecord& r : recordsOf(options.output, wanted, result.failures))
    done.insert(r.index);
  std::vector<int> pending;
  for (const int i : shard) {
    if (!done.count(i)) pending.push_back(i);
  }
  result.cases_skipped = static_cast<int>(shard.size() - pending.size());

  CampaignTiming timing;
  timing.jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(pending.size())));
  std::vector<int> falls(spec.strategies.size(), 0);
  int finished = 0;
  CaseWorker worker(spec, base, options);
  const PoolRun run = runInWorkers(
      pending, options.jobs, [&worker](int index) { return worker(index); },
      [&](int, const std::string& line) {
        ++finished;
        std::istringstream words(line);
        std::string word;
        for (std::size_t s = 0; s < falls.size() && words >> word; ++s) {
          if (word == "fell") ++falls[s];
        }
        timing.logs_written += logsOf(line);
      },
      [&](double elapsed) {
        if (options.progress)
          options.progress(finished, static_cast<int>(pending.size()), falls, elapsed);
      });
  result.cases_run = finished;
  result.interrupted = run.interrupted;
  for (const std::string& f : run.failures) result.failures.push_back(f);
  if (run.interrupted) return result;

  const std::vector<CaseRecord> records = recordsOf(options.output, wanted, result.failures);
  timing.wall_time = run.wall_time;
  timing.cpu_time = run.cpu_time;
  timing.walks = finished * static_cast<int>(spec.strategies.size());
  for (const CaseRecord& r : records) {
    if (done.count(r.index)) continue;  // finished by an earlier run: not this run's time
    for (const WalkOutcome& w : r.walks) timing.steps += w.steps_completed;
  }
  result.summary = writeResults(options.output, spec, records, result.cases_in_shard, timing);
  return result;
}

Json mergeCampaigns(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.empty()) throw std::invalid_argument("campaign merge: no input directory");
  const std::string spec_text = readText(fs::path(inputs.front()) / "spec.yaml");
  if (spec_text.empty()) {
    throw std::invalid_argument("campaign merge: " + inputs.front() + " holds no spec.yaml");
  }
  const CampaignSpec spec = parseCampaignSpec(spec_text);
  fs::create_directories(output);
  std::map<int, std::string> texts;  // case -> record text
  CampaignTiming timing;
  timing.jobs = 0;
  for (const std::string& dir : inputs) {
    for (const char* name : {"spec.yaml", "controller.yaml", "simulator.yaml"}) {
      if (readText(fs::path(dir) / name) != readText(fs::path(inputs.front()) / name)) {
        throw std::invalid_argument("campaign merge: " + dir + "/" + name + " differs from " +
                                    inputs.front() + "/" + name + " (not the same campaign)");
      }
    }
    for (const CaseRecord& r : readCaseRecords(dir)) {
      const std::string text = readText(caseRecordPath(dir, r.index));
      const auto [it, inserted] = texts.emplace(r.index, text);
      if (!inserted && caseRecordFromJson(Json::parse(it->second)).walks.size() != r.walks.size()) {
        throw std::invalid_argument("campaign merge: case " + std::to_string(r.index) +
                                    " disagrees between the inputs");
      }
    }
    std::ifstream summary(fs::path(dir) / "summary.json");
    if (summary) {
      const Json t = Json::parse(summary).at("timing");
      timing.wall_time = std::max(timing.wall_time, t.at("wall_time_s").get<double>());
      timing.jobs += t.at("jobs").get<int>();
      timing.walks += t.at("walks_run").get<int>();
      timing.steps += t.value("steps_run", 0);  // summaries of earlier releases lack it
      timing.logs_written += t.at("run_directories_written").get<int>();
      timing.cpu_time += t.at("cpu_time_s").get<double>();
    }
  }
  for (const char* name : {"spec.yaml", "controller.yaml", "simulator.yaml"}) {
    writeText(fs::path(output) / name, readText(fs::path(inputs.front()) / name));
  }
  for (const auto& [index, text] : texts) {
    fs::create_directories(fs::path(caseRecordPath(output, index)).parent_path());
    writeText(caseRecordPath(output, index), text);
  }
  // The failed walks' run directories come along (their replay.sh still names the input's
  // files, which hold the same configurations).
  for (const std::string& dir : inputs) {
    const fs::path runs = fs::path(dir) / "runs";
    if (fs::is_directory(runs)) {
      fs::create_directories(fs::path(output) / "runs");
      fs::copy(runs, fs::path(output) / "runs",
               fs::copy_options::recursive | fs::copy_options::skip_existing);
    }
  }
  std::set<int> all;
  for (int i = 0; i < spec.cases; ++i) all.insert(i);
  std::vector<std::string> unreadable;
  const std::vector<CaseRecord> records = recordsOf(output, all, unreadable);
  timing.jobs = std::max(1, timing.jobs);
  return writeResults(output, spec, records, spec.cases, timing);
}

}  // namespace exorehab::campaign
