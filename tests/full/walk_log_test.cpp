// Outputs of `exorehab walk`: the tick-log CSV (header, a row read back exactly), the summary
// JSON (keys, null for what did not happen), and atomic writing (no temporary left behind, no
// final file from a failed write, an older file kept intact).
#include "exorehab/io/walk_log.hpp"

#include "exorehab/common/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace exorehab::io {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double toDouble(const std::string& text) {
  std::size_t used = 0;
  const double value = std::stod(text, &used);
  EXPECT_EQ(used, text.size()) << text;
  return value;
}

/// A row whose every field holds a distinct value that is not round in decimal.
sim::TickRow fakeRow(int k) {
  sim::TickRow row;
  control::TickLog& log = row.log;
  const double b = 0.1 * (k + 1) + 1.0 / 3.0;
  log.time = 1.234567891234 + k * 1e-3;
  log.phase = control::PhaseKind::single_support;
  log.support = control::Side::right;
  log.step = 3 + k;
  log.sigma = b + 0.01;
  log.sigma_ref = b + 0.02;
  log.target_velocity = b + 0.03;
  log.granted_velocity = b + 0.04;
  log.target_time = b + 0.05;
  log.planned_time = b + 0.06;
  log.band_min = b + 0.07;
  log.band_max = b + 0.08;
  log.band_count = 2;
  log.band_gap_min = b + 0.071;
  log.band_gap_max = b + 0.072;
  log.landing_offset = {b + 0.073, -(b + 0.074)};
  log.com = {b + 0.09, -(b + 0.10)};
  log.com_velocity = {b + 0.11, -(b + 0.12)};
  log.dcm = {b + 0.13, -(b + 0.14)};
  log.dcm_ref = {b + 0.15, -(b + 0.16)};
  log.com_ref = {b + 0.17, -(b + 0.18)};
  log.cop = {b + 0.19, -(b + 0.20)};
  log.cop_cmd = {b + 0.21, -(b + 0.22)};
  log.cop_ref = {b + 0.23, -(b + 0.24)};
  log.polygon = {-0.047 - b, 0.283 + b, -0.051 - b, 0.052 + b};
  log.planner_status = planning::PlanStatus::overridden;
  log.planned = true;
  log.solve_us = 1.5 + b;
  log.status = control::TickStatus::held_invalid_sensors;
  log.joint_error = 1e-5 * b;
  log.hazards = control::bit(control::Hazard::encoder_stuck) |
                control::bit(control::Hazard::dcm_unrecoverable);
  log.fall_warning = true;
  log.sole_force = {300.0 + b, 400.0 - b};
  row.tick_us = 41.25 + b;
  row.fallen = true;
  row.help_force = 7.5 + b;
  row.patient_torque = 12.25 + b;
  row.patient_hip_torque = -(8.5 + b);
  log.observed_torque << 3.0 + b, -(11.5 + b), 0.5, 1.0, 2.0, -2.5;
  row.com_truth = {b + 0.25, -(b + 0.26), 0.9};
  row.sole_truth = {Eigen::Vector3d(0.1, 0.1, 0.0125 + b), Eigen::Vector3d(0.2, -0.1, 0.07 - b)};
  return row;
}

sim::WalkResult fakeResult(int rows) {
  sim::WalkResult r;
  r.completed = true;
  r.steps_completed = 2;
  r.steps_planned = 2;
  r.single_support_durations = {0.9, 1.05};
  r.end_of_step_com_errors = {0.004, 0.012};
  r.max_reference_cop_outside = 0.0;
  r.max_help_force = 0.0;
  r.tick_min_us = 30.0;
  r.tick_mean_us = 45.0;
  r.tick_p99_us = 80.0;
  r.tick_max_us = 150.0;
  r.simulated_time = 5.6;
  r.wall_time = 0.56;
  for (int k = 0; k < rows; ++k) r.rows.push_back(fakeRow(k));
  return r;
}

/// A fresh empty directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "walk_log_test.XXXXXX").string();
    path_ = ::mkdtemp(pattern.data());
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename());
    return names;
  }

 private:
  fs::path path_;
};

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(WalkLog, HeaderHasTheIssuesColumnsInOrder) {
  std::ostringstream out;
  writeWalkLogHeader(out);
  const std::string header = out.str();
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header.back(), '\n');
  const std::vector<std::string> names = splitCsv(header.substr(0, header.size() - 1));
  const std::vector<std::string> expected{
      "time",          "phase",         "support",        "step",          "sigma",
      "sigma_ref",     "v_t",           "sigma_ref_rate", "T_t",           "T_opt",
      "band_min",      "band_max",      "com_x",          "com_y",         "com_vx",
      "com_vy",        "xi_x",          "xi_y",           "xi_ref_x",      "xi_ref_y",
      "com_ref_x",     "com_ref_y",     "cop_x",          "cop_y",         "u_d_x",
      "u_d_y",         "u_ref_x",       "u_ref_y",        "polygon_x_min", "polygon_x_max",
      "polygon_y_min", "polygon_y_max", "planner_status", "solve_us",      "tick_us",
      "help_force",    "fallen"};
  ASSERT_GE(names.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(names[i], expected[i]) << i;
  EXPECT_EQ(names.size(), walkLogColumns().size());
  EXPECT_EQ(names.size(), kWalkLogColumnCount);
}

// Every field written reads back to the same value (numbers bit-exact) under its column's name.
TEST(WalkLog, RowRoundTrips) {
  const sim::TickRow row = fakeRow(4);
  std::ostringstream out;
  writeWalkLogRow(out, row);
  const std::string text = out.str();
  ASSERT_EQ(text.back(), '\n');
  const std::vector<std::string> fields = splitCsv(text.substr(0, text.size() - 1));
  const auto& columns = walkLogColumns();
  ASSERT_EQ(fields.size(), columns.size()) << text;
  std::map<std::string, std::string> value;
  for (std::size_t i = 0; i < columns.size(); ++i) value[std::string(columns[i])] = fields[i];

  const control::TickLog& log = row.log;
  EXPECT_EQ(value["phase"], "single_support");
  EXPECT_EQ(value["support"], "right");
  EXPECT_EQ(value["step"], "7");
  EXPECT_EQ(value["planner_status"], "overridden");
  EXPECT_EQ(value["fallen"], "1");
  EXPECT_EQ(value["tick_status"], "held_invalid_sensors");
  // Bits 3 (encoder_stuck) and 6 (dcm_unrecoverable), docs/safety.md.
  EXPECT_EQ(value["hazards"], std::to_string((1 << 3) | (1 << 6)));
  EXPECT_EQ(value["fall_warning"], "1");
  EXPECT_EQ(value["band_count"], "2");
  const std::map<std::string, double> numbers{
      {"time", log.time},
      {"sigma", log.sigma},
      {"sigma_ref", log.sigma_ref},
      {"v_t", log.target_velocity},
      {"sigma_ref_rate", log.granted_velocity},
      {"T_t", log.target_time},
      {"T_opt", log.planned_time},
      {"band_min", log.band_min},
      {"band_max", log.band_max},
      {"com_x", log.com.x()},
      {"com_y", log.com.y()},
      {"com_vx", log.com_velocity.x()},
      {"com_vy", log.com_velocity.y()},
      {"xi_x", log.dcm.x()},
      {"xi_y", log.dcm.y()},
      {"xi_ref_x", log.dcm_ref.x()},
      {"xi_ref_y", log.dcm_ref.y()},
      {"com_ref_x", log.com_ref.x()},
      {"com_ref_y", log.com_ref.y()},
      {"cop_x", log.cop.x()},
      {"cop_y", log.cop.y()},
      {"u_d_x", log.cop_cmd.x()},
      {"u_d_y", log.cop_cmd.y()},
      {"u_ref_x", log.cop_ref.x()},
      {"u_ref_y", log.cop_ref.y()},
      {"polygon_x_min", log.polygon.x_min},
      {"polygon_x_max", log.polygon.x_max},
      {"polygon_y_min", log.polygon.y_min},
      {"polygon_y_max", log.polygon.y_max},
      {"solve_us", log.solve_us},
      {"tick_us", row.tick_us},
      {"help_force", row.help_force},
      {"joint_error", log.joint_error},
      {"com_truth_x", row.com_truth.x()},
      {"com_truth_y", row.com_truth.y()},
      {"patient_torque", row.patient_torque},
      {"force_left", log.sole_force[0]},
      {"force_right", log.sole_force[1]},
      {"sole_left_z", row.sole_truth[0].z()},
      {"sole_right_z", row.sole_truth[1].z()},
      {"band_gap_min", log.band_gap_min},
      {"band_gap_max", log.band_gap_max},
      {"step_offset_x", log.landing_offset.x()},
      {"step_offset_y", log.landing_offset.y()},
      {"observed_torque", std::abs(log.observed_torque[1])},  // the largest, made so
      {"observed_hip_torque", log.observed_torque[0]},
      {"patient_hip_torque", row.patient_hip_torque},
  };
  for (const auto& [name, expected] : numbers) {
    ASSERT_TRUE(value.count(name)) << name;
    EXPECT_EQ(toDouble(value[name]), expected) << name << " = " << value[name];
  }
  // Every column is checked above, as a word or as a number.
  EXPECT_EQ(numbers.size() + 9, columns.size());
}

// A phase whose strategy planned nothing (the moved nominal transfer) writes its status as
// "none", whatever the last plan's status was.
TEST(WalkLog, AnUnplannedPhaseWritesNoStatus) {
  sim::TickRow row = fakeRow(1);
  row.log.planner_status = planning::PlanStatus::infeasible;
  row.log.planned = false;
  std::ostringstream out;
  writeWalkLogRow(out, row);
  const std::vector<std::string> fields = splitCsv(out.str().substr(0, out.str().size() - 1));
  const auto& columns = walkLogColumns();
  const auto at = std::find(columns.begin(), columns.end(), "planner_status") - columns.begin();
  EXPECT_EQ(fields[static_cast<std::size_t>(at)], "none");
}

TEST(WalkLog, WholeLogIsAHeaderAndOneLinePerTick) {
  const sim::WalkResult result = fakeResult(5);
  std::ostringstream out;
  writeWalkLog(out, result);
  std::istringstream in(out.str());
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    EXPECT_EQ(splitCsv(line).size(), walkLogColumns().size()) << line;
  }
  EXPECT_EQ(lines, 6);
}

TEST(WalkLog, NonFiniteNumbersAreWrittenAsWords) {
  sim::TickRow row = fakeRow(0);
  row.log.planned_time = std::numeric_limits<double>::quiet_NaN();
  row.log.band_max = std::numeric_limits<double>::infinity();
  std::ostringstream out;
  writeWalkLogRow(out, row);
  EXPECT_NE(out.str().find(",nan,"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find(",inf,"), std::string::npos) << out.str();
}

TEST(WalkSummary, HasTheDocumentedKeysInOrder) {
  WalkRunInfo info;
  info.strategy = "tr";
  info.pace = "square:0.6,400";
  const Json summary = walkSummaryJson(fakeResult(0), info);
  const std::vector<std::string> expected{"outcome",
                                          "strategy",
                                          "pace",
                                          "steps_completed",
                                          "steps_planned",
                                          "patient_landings",
                                          "single_support_durations_s",
                                          "max_reference_cop_outside_m",
                                          "end_of_step_com_error_m",
                                          "tick_us",
                                          "fall_reason",
                                          "fall_time_s",
                                          "stop_reason",
                                          "stop_time_s",
                                          "fall_warning_time_s",
                                          "hazards",
                                          "simulated_time_s",
                                          "wall_time_s",
                                          "realtime_factor",
                                          "max_help_force_N",
                                          "plant",
                                          "setup"};
  std::vector<std::string> keys;
  for (const auto& item : summary.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(summary["outcome"], "completed");
  EXPECT_EQ(summary["strategy"], "tr");
  EXPECT_EQ(summary["pace"], "square:0.6,400");
  EXPECT_EQ(summary["single_support_durations_s"], Json::array({0.9, 1.05}));
  EXPECT_EQ(summary["end_of_step_com_error_m"].size(), 2u);
  for (const char* key : {"min", "mean", "p99", "max"}) {
    EXPECT_TRUE(summary["tick_us"][key].is_number()) << key;
  }
  EXPECT_EQ(summary["tick_us"]["p99"], 80.0);
  EXPECT_TRUE(summary["fall_reason"].is_null());
  EXPECT_TRUE(summary["fall_time_s"].is_null());
  EXPECT_DOUBLE_EQ(summary["realtime_factor"].get<double>(), 10.0);
}

TEST(WalkSummary, AFallIsReportedWithItsReasonAndTime) {
  sim::WalkResult result = fakeResult(0);
  result.completed = false;
  result.fall = sim::FallReason::pelvis_low;
  result.fall_time = 3.25;
  result.tick_max_us = std::numeric_limits<double>::quiet_NaN();
  const Json summary = walkSummaryJson(result, {});
  EXPECT_EQ(summary["outcome"], "fell");
  EXPECT_EQ(summary["fall_reason"], sim::toString(sim::FallReason::pelvis_low));
  EXPECT_EQ(summary["fall_time_s"], 3.25);
  EXPECT_TRUE(summary["tick_us"]["max"].is_null());  // JSON has no NaN
  // Neither a fall nor a completed walk (time limit, not at rest).
  result.fall = sim::FallReason::none;
  EXPECT_EQ(walkSummaryJson(result, {})["outcome"], "incomplete");
}

TEST(AtomicWrite, WritesTheFileAndLeavesNoTemporary) {
  TempDir dir;
  const fs::path target = dir.path() / "log.csv";
  writeWalkLogFile(fakeResult(3), target.string());
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"log.csv"});
  std::ostringstream expected;
  writeWalkLog(expected, fakeResult(3));
  EXPECT_EQ(readFile(target), expected.str());

  const Json summary = walkSummaryJson(fakeResult(0), {});
  writeWalkSummaryFile(summary, (dir.path() / "summary.json").string());
  EXPECT_EQ(dir.entries().size(), 2u);
  EXPECT_EQ(Json::parse(readFile(dir.path() / "summary.json")), summary);
}

TEST(AtomicWrite, AFailedWriteLeavesNoFinalFileAndNoTemporary) {
  TempDir dir;
  const fs::path target = dir.path() / "summary.json";
  EXPECT_THROW(writeFileAtomically(target.string(),
                                   [](std::ostream& out) {
                                     out << "{\"outcome\": ";  // half a file, then a failure
                                     throw std::runtime_error("interrupted");
                                   }),
               std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());

  // A stream error (badbit) counts as a failure too.
  EXPECT_THROW(writeFileAtomically(target.string(),
                                   [](std::ostream& out) {
                                     out << "partial";
                                     out.setstate(std::ios::badbit);
                                   }),
               std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicWrite, AFailedWriteKeepsTheOlderFileIntact) {
  TempDir dir;
  const fs::path target = dir.path() / "log.csv";
  writeFileAtomically(target.string(), [](std::ostream& out) { out << "old complete file\n"; });
  EXPECT_THROW(writeFileAtomically(target.string(),
                                   [](std::ostream& out) {
                                     out << "new";
                                     throw std::runtime_error("interrupted");
                                   }),
               std::runtime_error);
  EXPECT_EQ(readFile(target), "old complete file\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"log.csv"});
}

TEST(AtomicWrite, AnUnwritableDirectoryIsAnErrorAndCreatesNothing) {
  TempDir dir;
  const fs::path target = dir.path() / "missing" / "log.csv";
  EXPECT_THROW(writeWalkLogFile(fakeResult(1), target.string()), std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());
}

/// The id of a process that has exited and been reaped: no process has it right after.
pid_t exitedProcessId() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(AtomicWrite, StaleTemporariesOfKilledWritersAreRemovedLiveOnesKept) {
  TempDir dir;
  const auto touch = [&dir](const std::string& name) {
    std::ofstream(dir.path() / name) << "half a fi";
  };
  const std::string dead = std::to_string(exitedProcessId());
  const std::string alive = std::to_string(::getpid());
  touch("log.csv.tmp." + dead);        // a walk killed before its rename
  touch("summary.json.tmp." + alive);  // a writer still at work (this process)
  touch("summary.json.tmp.12ab");      // not a process id: not a temporary of ours
  touch("notes.tmp.txt");              // an ordinary file
  writeFileAtomically((dir.path() / "log.csv").string(), [](std::ostream& out) { out << "x\n"; });
  EXPECT_EQ(common::removeStaleTemporaries(dir.path().string()), 1);
  std::vector<std::string> expected = {"log.csv", "notes.tmp.txt", "summary.json.tmp." + alive,
                                       "summary.json.tmp.12ab"};
  std::vector<std::string> left = dir.entries();
  std::sort(left.begin(), left.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(left, expected);
  EXPECT_EQ(common::removeStaleTemporaries((dir.path() / "missing").string()), 0);
}

}  // namespace
}  // namespace exorehab::io
