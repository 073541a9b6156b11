#include "exorehab/campaign/campaign_results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "exorehab/campaign/case_faults.hpp"
#include "exorehab/common/atomic_file.hpp"
#include "exorehab/io/walk_log.hpp"

namespace exorehab::campaign {
namespace {

// z of the two-sided 95 % normal quantile.
constexpr double kWilsonZ95 = 1.959963984540054;
// Digits of the numbers in cases.csv: enough to tell every drawn value apart.
constexpr int kCsvDigits = 10;
constexpr const char* kRecordPrefix = "case-";

std::string csvNumber(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", kCsvDigits, value);
  return text;
}

// A time that may be absent (< 0): empty when it is.
std::string csvTime(double seconds) {
  return seconds >= 0.0 ? csvNumber(seconds) : std::string();
}

const char* strategyName(control::Strategy s) noexcept {
  return control::toString(s);
}

control::Strategy strategyFromName(const std::string& name) {
  if (name == "op") return control::Strategy::online_planning;
  if (name == "tr") return control::Strategy::time_rescaling;
  throw std::invalid_argument("campaign record: unknown strategy '" + name + "'");
}

}  // namespace

WalkOutcome summarizeWalk(control::Strategy strategy, const sim::WalkResult& r) {
  WalkOutcome w;
  w.strategy = strategy;
  w.outcome = io::walkOutcome(r);
  w.steps_completed = r.steps_completed;
  w.steps_planned = r.steps_planned;
  w.patient_landings = r.patient_landings;
  w.fall_reason = sim::toString(r.fall);
  w.fall_time = r.fall == sim::FallReason::none ? 0.0 : r.fall_time;
  w.stop_reason = r.stop_time >= 0.0 ? control::toString(r.stop_reason) : "";
  w.stop_time = r.stop_time;
  w.warning_time = r.fall_warning_time;
  w.hazards = io::hazardNames(r.hazards_seen);
  const auto& ss = r.single_support_durations;
  if (!ss.empty()) {
    w.single_support_min = *std::min_element(ss.begin(), ss.end());
    w.single_support_max = *std::max_element(ss.begin(), ss.end());
    double sum = 0.0;
    for (const double d : ss) sum += d;
    w.single_support_mean = sum / static_cast<double>(ss.size());
  }
  w.max_help_force = r.max_help_force;
  w.max_cop_tracking_error = r.max_cop_tracking_error;
  w.overridden_share = r.overridden_share;
  w.solve_p99_us = r.solve_p99_us;
  w.wall_time = r.wall_time;
  if (r.plant_load.overflowed) {  // dropped contacts: the outcome means nothing
    w.outcome = "error";
    w.error = plantOverflowMessage(r.plant_load);
  }
  return w;
}

Json caseRecordJson(const CaseRecord& record, const CampaignCase& c) {
  Json j;
  j["case"] = record.index;
  j["parameters"] = {{"mass_kg", c.mass},
                     {"height_m", c.height},
                     {"plant_mass_kg", c.plant_mass},
                     {"plant_height_m", c.plant_height},
                     {"efforts", c.efforts},
                     {"behaviour", c.behaviour},
                     {"noise_seed", c.noise_seed},
                     {"pushed", c.pushed},
                     {"help", c.help}};
  Json walks = Json::array();
  for (const WalkOutcome& w : record.walks) {
    walks.push_back(
        {{"strategy", strategyName(w.strategy)},
         {"outcome", w.outcome},
         {"error", w.error},
         {"steps_completed", w.steps_completed},
         {"steps_planned", w.steps_planned},
         {"fall_reason", w.fall_reason},
         {"fall_time_s", w.fall_time},
         {"stop_reason", w.stop_reason},
         {"stop_time_s", w.stop_time},
         {"fall_warning_time_s", w.warning_time},
         {"hazards", w.hazards},
         {"patient_landings", w.patient_landings},
         {"single_support_s", {w.single_support_min, w.single_support_mean, w.single_support_max}},
         {"max_help_force_N", w.max_help_force},
         {"max_cop_tracking_error_m", w.max_cop_tracking_error},
         {"overridden_share", w.overridden_share},
         {"solve_p99_us", w.solve_p99_us},
         {"wall_time_s", w.wall_time}});
  }
  j["walks"] = walks;
  return j;
}

CaseRecord caseRecordFromJson(const Json& j) {
  try {
    CaseRecord record;
    record.index = j.at("case").get<int>();
    for (const Json& w : j.at("walks")) {
      WalkOutcome o;
      o.strategy = strategyFromName(w.at("strategy").get<std::string>());
      o.outcome = w.at("outcome").get<std::string>();
      o.error = w.at("error").get<std::string>();
      o.steps_completed = w.at("steps_completed").get<int>();
      o.steps_planned = w.at("steps_planned").get<int>();
      o.fall_reason = w.at("fall_reason").get<std::string>();
      o.fall_time = w.at("fall_time_s").get<double>();
      // Records written before the safety monitor have none of its keys.
      o.stop_reason = w.value("stop_reason", std::string());
      o.stop_time = w.value("stop_time_s", -1.0);
      o.warning_time = w.value("fall_warning_time_s", -1.0);
      o.hazards = w.value("hazards", std::string());
      o.patient_landings = w.value("patient_landings", 0);  // records before the count: none
      const Json& ss = w.at("single_support_s");
      o.single_support_min = ss.at(0).get<double>();
      o.single_support_mean = ss.at(1).get<double>();
      o.single_support_max = ss.at(2).get<double>();
      o.max_help_force = w.at("max_help_force_N").get<double>();
      o.max_cop_tracking_error = w.at("max_cop_tracking_error_m").get<double>();
      o.overridden_share = w.at("overridden_share").get<double>();
      o.solve_p99_us = w.at("solve_p99_us").get<double>();
      o.wall_time = w.at("wall_time_s").get<double>();
      record.walks.push_back(o);
    }
    return record;
  } catch (const Json::exception& e) {
    throw std::invalid_argument(std::string("campaign record: ") + e.what());
  }
}

std::string caseRecordPath(const std::string& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "%s%06d.json", kRecordPrefix, index);
  return (std::filesystem::path(dir) / "cases" / name).string();
}

void writeCaseRecord(const std::string& dir, const CaseRecord& record, const CampaignCase& drawn) {
  const std::string path = caseRecordPath(dir, record.index);
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  const std::string text = caseRecordJson(record, drawn).dump() + "\n";
  common::writeFileAtomically(path, [&text](std::ostream& out) { out << text; });
}

std::vector<CaseRecord> readCaseRecords(const std::string& dir,
                                        std::vector<std::string>* unreadable) {
  namespace fs = std::filesystem;
  std::vector<CaseRecord> records;
  const fs::path folder = fs::path(dir) / "cases";
  if (!fs::is_directory(folder)) return records;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kRecordPrefix, 0) != 0 || entry.path().extension() != ".json") continue;
    try {
      std::ifstream in(entry.path());
      records.push_back(caseRecordFromJson(Json::parse(in)));
    } catch (const std::exception& e) {
      if (unreadable) unreadable->push_back(entry.path().string() + ": " + e.what());
    }
  }
  std::sort(records.begin(), records.end(),
            [](const CaseRecord& a, const CaseRecord& b) { return a.index < b.index; });
  return records;
}

std::array<double, 2> wilsonInterval(int successes, int trials) noexcept {
  if (trials <= 0) return {0.0, 1.0};
  const double n = trials, p = successes / n, z2 = kWilsonZ95 * kWilsonZ95;
  const double denominator = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denominator;
  const double half = kWilsonZ95 * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denominator;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

void writeCasesCsv(std::ostream& out, const CampaignSpec& spec,
                   const std::vector<CaseRecord>& records) {
  out << "case,strategy,mass_kg,height_m,mismatch,plant_mass_kg,plant_height_m,mean_effort,"
         "effort_class,efforts,behaviour,effort_variation,effort_ramp,effort_walk_std,"
         "reaction_delay_s,patient_torque_limit_Nm,sideways_torque_Nm,lift_torque_Nm,noise_seed,"
         "noise_scale,help,help_force_cap_N,pushed,push_force_N,push_direction_deg,push_step,"
         "push_phase,push_duration_s,friction,"
      << faultCsvHeader()
      << ",outcome,steps_completed,steps_planned,fall_reason,"
         "fall_time_s,single_support_min_s,single_support_mean_s,single_support_max_s,"
         "max_help_force_N,max_cop_tracking_error_m,overridden_share,error,stop_reason,"
         "stop_time_s,fall_warning_time_s,hazards,patient_landings,solve_p99_us,wall_time_s\n";
  for (const CaseRecord& record : records) {
    const CampaignCase c = drawCase(spec, record.index);
    std::string efforts;
    for (const double e : c.efforts) {
      if (!efforts.empty()) efforts += ';';
      efforts += csvNumber(e);
    }
    std::ostringstream drawn;
    drawn << csvNumber(c.mass) << ',' << csvNumber(c.height) << ',' << (c.mismatch ? 1 : 0) << ','
          << csvNumber(c.plant_mass) << ',' << csvNumber(c.plant_height) << ','
          << csvNumber(c.meanEffort()) << ',' << effortClass(c.meanEffort()) << ',' << efforts
          << ',' << c.behaviour << ',' << c.effort_variation << ',' << csvNumber(c.effort_ramp)
          << ',' << csvNumber(c.effort_walk_std) << ',' << csvNumber(c.reaction_delay) << ','
          << csvNumber(c.torque_limit) << ',' << csvNumber(c.sideways_torque) << ','
          << csvNumber(c.lift_torque) << ',' << c.noise_seed << ',' << csvNumber(c.noise_scale)
          << ',' << (c.help ? 1 : 0) << ',' << csvNumber(c.help ? c.help_force_cap : 0.0) << ','
          << (c.pushed ? 1 : 0) << ',' << csvNumber(c.push_force) << ','
          << csvNumber(c.push_direction) << ',' << c.push_step << ',' << csvNumber(c.push_phase)
          << ',' << csvNumber(c.push_duration) << ',' << csvNumber(c.friction) << ','
          << faultCsvColumns(c);
    for (const WalkOutcome& w : record.walks) {
      std::string error = w.error;
      std::replace(error.begin(), error.end(), ',', ';');
      std::replace(error.begin(), error.end(), '\n', ' ');
      out << record.index << ',' << strategyName(w.strategy) << ',' << drawn.str() << ','
          << w.outcome << ',' << w.steps_completed << ',' << w.steps_planned << ',' << w.fall_reason
          << ',' << csvNumber(w.fall_time) << ',' << csvNumber(w.single_support_min) << ','
          << csvNumber(w.single_support_mean) << ',' << csvNumber(w.single_support_max) << ','
          << csvNumber(w.max_help_force) << ',' << csvNumber(w.max_cop_tracking_error) << ','
          << csvNumber(w.overridden_share) << ',' << error << ',' << w.stop_reason << ','
          << csvTime(w.stop_time) << ',' << csvTime(w.warning_time) << ',' << w.hazards << ','
          << w.patient_landings << ',' << csvNumber(w.solve_p99_us) << ',' << csvNumber(w.wall_time)
          << '\n';
    }
  }
}

}  // namespace exorehab::campaign
