#include "exorehab/io/walk_log.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <ostream>
#include <stdexcept>

namespace exorehab::io {

void appendNumber(std::string& line, double value) {
  std::array<char, 32> buffer{};
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (error == std::errc()) line.append(buffer.data(), end);
}

namespace {

/// A JSON number, or null when it is not finite (JSON has no NaN).
Json number(double value) {
  return std::isfinite(value) ? Json(value) : Json(nullptr);
}

Json numbers(const std::vector<double>& values) {
  Json array = Json::array();
  for (double v : values) array.push_back(number(v));
  return array;
}

}  // namespace

const std::vector<std::string_view>& walkLogColumns() {
  static const std::vector<std::string_view> columns{"time",
                                                     "phase",
                                                     "support",
                                                     "step",
                                                     "sigma",
                                                     "sigma_ref",
                                                     "v_t",
                                                     "sigma_ref_rate",
                                                     "T_t",
                                                     "T_opt",
                                                     "band_min",
                                                     "band_max",
                                                     "com_x",
                                                     "com_y",
                                                     "com_vx",
                                                     "com_vy",
                                                     "xi_x",
                                                     "xi_y",
                                                     "xi_ref_x",
                                                     "xi_ref_y",
                                                     "com_ref_x",
                                                     "com_ref_y",
                                                     "cop_x",
                                                     "cop_y",
                                                     "u_d_x",
                                                     "u_d_y",
                                                     "u_ref_x",
                                                     "u_ref_y",
                                                     "polygon_x_min",
                                                     "polygon_x_max",
                                                     "polygon_y_min",
                                                     "polygon_y_max",
                                                     "planner_status",
                                                     "solve_us",
                                                     "tick_us",
                                                     "help_force",
                                                     "fallen",
                                                     "tick_status",
                                                     "joint_error",
                                                     "com_truth_x",
                                                     "com_truth_y",
                                                     "patient_torque",
                                                     "force_left",
                                                     "force_right",
                                                     "sole_left_z",
                                                     "sole_right_z",
                                                     "hazards",
                                                     "fall_warning",
                                                     "band_count",
                                                     "band_gap_min",
                                                     "band_gap_max",
                                                     "step_offset_x",
                                                     "step_offset_y",
                                                     "observed_torque",
                                                     "observed_hip_torque",
                                                     "patient_hip_torque"};
  return columns;
}

void writeWalkLogHeader(std::ostream& out) {
  std::string line;
  for (std::string_view column : walkLogColumns()) {
    if (!line.empty()) line += ',';
    line += column;
  }
  line += '\n';
  out << line;
}

WalkLogCells walkLogCells(const sim::TickRow& row) noexcept {
  const control::TickLog& log = row.log;
  WalkLogCells cells{};
  std::size_t i = 0;
  const auto num = [&cells, &i](double value) { cells[i++] = {WalkLogCell::Kind::number, value}; };
  const auto whole = [&cells, &i](long value) {
    cells[i++] = {WalkLogCell::Kind::integer, 0.0, value};
  };
  const auto word = [&cells, &i](const char* text) {
    cells[i++] = {WalkLogCell::Kind::word, 0.0, 0, text};
  };
  num(log.time);
  word(control::toString(log.phase));
  word(control::toString(log.support));
  whole(log.step);
  for (double v : {log.sigma, log.sigma_ref, log.target_velocity, log.granted_velocity,
                   log.target_time, log.planned_time, log.band_min, log.band_max}) {
    num(v);
  }
  for (const Eigen::Vector2d* v : {&log.com, &log.com_velocity, &log.dcm, &log.dcm_ref,
                                   &log.com_ref, &log.cop, &log.cop_cmd, &log.cop_ref}) {
    num(v->x());
    num(v->y());
  }
  for (double v : {log.polygon.x_min, log.polygon.x_max, log.polygon.y_min, log.polygon.y_max}) {
    num(v);
  }
  word(log.planned ? planning::toString(log.planner_status) : "none");
  num(log.solve_us);
  num(row.tick_us);
  num(row.help_force);
  whole(row.fallen ? 1 : 0);
  word(toString(log.status));
  num(log.joint_error);
  num(row.com_truth.x());
  num(row.com_truth.y());
  num(row.patient_torque);
  num(log.sole_force[0]);
  num(log.sole_force[1]);
  num(row.sole_truth[0].z());
  num(row.sole_truth[1].z());
  whole(static_cast<long>(log.hazards));
  whole(log.fall_warning ? 1 : 0);
  whole(log.band_count);
  num(log.band_gap_min);
  num(log.band_gap_max);
  num(log.landing_offset.x());
  num(log.landing_offset.y());
  num(log.observed_torque.cwiseAbs().maxCoeff());
  num(log.observed_torque[0]);
  num(row.patient_hip_torque);
  return cells;
}

void writeWalkLogRow(std::ostream& out, const sim::TickRow& row) {
  std::string line;
  line.reserve(512);
  bool first = true;
  for (const WalkLogCell& cell : walkLogCells(row)) {
    if (!first) line += ',';
    first = false;
    switch (cell.kind) {
      case WalkLogCell::Kind::number:
        appendNumber(line, cell.number);
        break;
      case WalkLogCell::Kind::integer:
        line += std::to_string(cell.integer);
        break;
      case WalkLogCell::Kind::word:
        line += cell.word;
        break;
    }
  }
  line += '\n';
  out << line;
}

void writeWalkLog(std::ostream& out, const sim::WalkResult& result) {
  writeWalkLogHeader(out);
  for (const sim::TickRow& row : result.rows) writeWalkLogRow(out, row);
}

const char* toString(control::TickStatus status) noexcept {
  switch (status) {
    case control::TickStatus::ok:
      return "ok";
    case control::TickStatus::held_invalid_sensors:
      return "held_invalid_sensors";
    case control::TickStatus::stopping:
      return "stopping";
    case control::TickStatus::stopped:
      return "stopped";
    case control::TickStatus::finished:
      return "finished";
  }
  return "ok";
}

const char* walkOutcome(const sim::WalkResult& result) noexcept {
  if (result.fall != sim::FallReason::none) return "fell";
  if (result.stopped_safely) return "stopped_safely";
  return result.completed ? "completed" : "incomplete";
}

std::string hazardNames(control::HazardSet hazards) {
  std::string names;
  for (int i = 0; i < control::kHazardCount; ++i) {
    const auto hazard = static_cast<control::Hazard>(i);
    if ((hazards & control::bit(hazard)) == 0) continue;
    if (!names.empty()) names += '+';
    names += control::toString(hazard);
  }
  return names;
}

Json walkSummaryJson(const sim::WalkResult& result, const WalkRunInfo& info) {
  const bool fell = result.fall != sim::FallReason::none;
  Json summary;
  summary["outcome"] = walkOutcome(result);
  summary["strategy"] = info.strategy;
  summary["pace"] = info.pace;
  summary["steps_completed"] = result.steps_completed;
  summary["steps_planned"] = result.steps_planned;
  summary["patient_landings"] = result.patient_landings;
  summary["single_support_durations_s"] = numbers(result.single_support_durations);
  summary["max_reference_cop_outside_m"] = number(result.max_reference_cop_outside);
  summary["end_of_step_com_error_m"] = numbers(result.end_of_step_com_errors);
  summary["tick_us"] = {{"min", number(result.tick_min_us)},
                        {"mean", number(result.tick_mean_us)},
                        {"p99", number(result.tick_p99_us)},
                        {"max", number(result.tick_max_us)}};
  summary["fall_reason"] = fell ? Json(sim::toString(result.fall)) : Json(nullptr);
  summary["fall_time_s"] = fell ? number(result.fall_time) : Json(nullptr);
  const bool stopped = result.stop_time >= 0.0;
  summary["stop_reason"] = stopped ? Json(control::toString(result.stop_reason)) : Json(nullptr);
  summary["stop_time_s"] = stopped ? number(result.stop_time) : Json(nullptr);
  summary["fall_warning_time_s"] =
      result.fall_warning_time >= 0.0 ? number(result.fall_warning_time) : Json(nullptr);
  summary["hazards"] = hazardNames(result.hazards_seen);
  summary["simulated_time_s"] = number(result.simulated_time);
  summary["wall_time_s"] = number(result.wall_time);
  summary["realtime_factor"] =
      result.wall_time > 0.0 ? number(result.simulated_time / result.wall_time) : Json(nullptr);
  summary["max_help_force_N"] = number(result.max_help_force);
  summary["plant"] = {{"max_contacts", result.plant_load.max_contacts},
                      {"max_constraint_rows", result.plant_load.max_constraint_rows},
                      {"buffer_overflowed", result.plant_load.overflowed}};
  summary["setup"] = {{"planning_start", info.planning_start},
                      {"seed", info.seed},
                      {"help_force_cap_N", number(info.help_force_cap)},
                      {"patient_mass_kg", number(info.patient_mass)},
                      {"patient_height_m", number(info.patient_height)},
                      {"plant_mass_kg", number(info.plant_mass)},
                      {"plant_height_m", number(info.plant_height)}};
  return summary;
}

void writeWalkLogFile(const sim::WalkResult& result, const std::string& path) {
  writeFileAtomically(path, [&result](std::ostream& out) { writeWalkLog(out, result); });
}

void writeWalkSummaryFile(const Json& summary, const std::string& path) {
  writeFileAtomically(path, [&summary](std::ostream& out) { out << summary.dump(2) << '\n'; });
}

}  // namespace exorehab::io
