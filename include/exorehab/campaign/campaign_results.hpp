// What a campaign keeps: one record per finished case (DIR/cases/case-NNNNNN.json, written
// atomically, so an interrupted campaign keeps every finished case and resumes from them), and
// the tables built from the records: DIR/cases.csv (one row per case and strategy) and
// DIR/summary.json (completion rates with 95 % Wilson intervals, overall and per class).
// Configuration-time I/O: allocates and throws.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::campaign {

using Json = nlohmann::ordered_json;

/// One strategy's walk of a case, as the campaign reports it.
struct WalkOutcome {
  control::Strategy strategy = control::Strategy::online_planning;
  std::string outcome = "error";  ///< completed | stopped_safely | fell | incomplete | error
  std::string error;              ///< what went wrong, for outcome "error"
  int steps_completed = 0, steps_planned = 0;
  int patient_landings = 0;  ///< single supports ended at a patient's landing
  std::string fall_reason = "none";
  double fall_time = 0.0;      ///< [s]
  std::string stop_reason;     ///< the hazard that started a safe stop; "" without one
  double stop_time = -1.0;     ///< [s]; < 0 without a stop
  double warning_time = -1.0;  ///< the controller's first fall warning [s]; < 0 without one
  std::string hazards;         ///< every hazard found, names joined by '+'
  /// A fall the controller warned of beforehand (a fall warning at or before the fall).
  bool warnedFall() const noexcept {
    return outcome == "fell" && warning_time >= 0.0 && warning_time <= fall_time;
  }
  double single_support_min = 0, single_support_mean = 0, single_support_max = 0;  ///< [s]
  double max_help_force = 0.0;                                                     ///< [N]
  double max_cop_tracking_error = 0.0;  ///< |CoP - u_d| [m]
  double overridden_share = 0.0;        ///< [-]
  double solve_p99_us = 0.0;            ///< timing [us]
  double wall_time = 0.0;               ///< timing [s]
};

/// The outcome of a walk result.
WalkOutcome summarizeWalk(control::Strategy strategy, const sim::WalkResult& result);

/// A finished case: its index and one outcome per strategy of the spec, in the spec's order.
struct CaseRecord {
  int index = 0;
  std::vector<WalkOutcome> walks;
};

/// The record as JSON (with the case's drawn parameters, for whoever reads the file alone).
Json caseRecordJson(const CaseRecord& record, const CampaignCase& drawn);
/// The record of a JSON written by caseRecordJson(). Throws std::invalid_argument.
CaseRecord caseRecordFromJson(const Json& json);

/// Where the record of case `index` lives in `dir` (DIR/cases/case-NNNNNN.json).
std::string caseRecordPath(const std::string& dir, int index);
/// Writes the record atomically.
void writeCaseRecord(const std::string& dir, const CaseRecord& record, const CampaignCase& drawn);
/// Every record in `dir`, by increasing index. A file that does not parse is reported in
/// `unreadable` (and its case counts as not done).
std::vector<CaseRecord> readCaseRecords(const std::string& dir,
                                        std::vector<std::string>* unreadable = nullptr);

/// 95 % Wilson score interval of `successes` out of `trials` ([0, 1] when trials is 0).
std::array<double, 2> wilsonInterval(int successes, int trials) noexcept;

/// cases.csv: a header line, then one row per record and strategy (by case, then the spec's
/// strategy order): the drawn parameters, then the outcome columns of WalkOutcome.
void writeCasesCsv(std::ostream& out, const CampaignSpec& spec,
                   const std::vector<CaseRecord>& records);

/// How long the campaign ran and how fast: only timing, kept apart from the results so that
/// two runs of one spec give the same results.
struct CampaignTiming {
  double wall_time = 0.0;  ///< [s]
  int jobs = 1;            ///< worker processes
  int walks = 0;           ///< walks run
  int steps = 0;           ///< steps completed by the walks run (a fallen walk counts its own)
  int logs_written = 0;    ///< run directories written (failed walks, or all with --keep-logs)
  double cpu_time = 0.0;   ///< user + system time of the workers [s]
};

/// summary.json: the spec's name, the cases expected and done, per strategy the completion
/// rate with its Wilson interval, overall and per class (effort, mismatch, pushed, behaviour,
/// help), and `timing` (wall time, jobs, walks per core-minute = walks / (wall minutes x jobs),
/// walks per CPU-minute, and ten-step walks per core-minute = steps completed / 10 / (wall
/// minutes x jobs): a walk that falls early is cheap, so walks alone overstate throughput).
Json campaignSummaryJson(const CampaignSpec& spec, const std::vector<CaseRecord>& records,
                         int cases_expected, const CampaignTiming& timing);

/// The summary as a table for the terminal.
std::string campaignSummaryTable(const Json& summary);

}  // namespace exorehab::campaign
