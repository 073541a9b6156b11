#include "exorehab/io/replay_log.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "exorehab/common/atomic_file.hpp"
#include "exorehab/control/joint_names.hpp"
#include "exorehab/io/walk_log.hpp"

namespace exorehab::io {
namespace {

std::string headerLine() {
  std::string line;
  for (const std::string& column : replayColumns()) {
    if (!line.empty()) line += ',';
    line += column;
  }
  return line;
}

// One row: the time, then the configuration.
void writeRow(std::ostream& out, const sim::TickRow& row) {
  std::string line;
  appendNumber(line, row.log.time);
  for (int i = 0; i < sim::kPlantConfigurationSize; ++i) {
    line += ',';
    appendNumber(line, row.q_truth[i]);
  }
  line += '\n';
  out << line;
}

// Parses the comma-separated numbers of `line` into `values`; false when one is not a finite
// number or there are not exactly values.size() of them.
bool parseRow(const std::string& line, std::vector<double>& values) {
  const char* cursor = line.data();
  const char* end = line.data() + line.size();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto [next, error] = std::from_chars(cursor, end, values[i]);
    if (error != std::errc() || !std::isfinite(values[i])) return false;
    cursor = next;
    if (i + 1 < values.size()) {
      if (cursor == end || *cursor != ',') return false;
      ++cursor;
    }
  }
  return cursor == end;
}

}  // namespace

std::size_t ReplayTrajectory::sampleAt(double t) const {
  const auto after = std::upper_bound(time.begin(), time.end(), t);
  return after == time.begin() ? 0 : static_cast<std::size_t>(after - time.begin()) - 1;
}

std::vector<std::string> replayColumns() {
  std::vector<std::string> columns{"time",      "pelvis_x",  "pelvis_y",  "pelvis_z",
                                   "pelvis_qw", "pelvis_qx", "pelvis_qy", "pelvis_qz"};
  for (std::size_t j = 0; j < control::kModelJointCount; ++j) {
    columns.push_back(control::jointName(j));
  }
  return columns;
}

void writeReplayFile(const sim::WalkResult& result, const std::string& path, double period) {
  if (result.rows.empty()) throw std::invalid_argument("replay: the walk kept no tick log");
  if (!(period > 0.0)) throw std::invalid_argument("replay: the sampling period must be > 0");
  common::writeFileAtomically(path, [&result, period](std::ostream& out) {
    out << headerLine() << '\n';
    double next = result.rows.front().log.time;
    for (std::size_t i = 0; i < result.rows.size(); ++i) {
      const sim::TickRow& row = result.rows[i];
      if (row.log.time >= next || i + 1 == result.rows.size()) {
        writeRow(out, row);
        next = row.log.time + period;
      }
    }
  });
}

ReplayTrajectory readReplayFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("replay: cannot read " + path);
  std::string line;
  if (!std::getline(in, line) || line != headerLine()) {
    throw std::runtime_error("replay: " + path + ":1: the header is not that of replay.csv (" +
                             headerLine().substr(0, 40) + "...)");
  }
  ReplayTrajectory trajectory;
  std::vector<double> values(replayColumns().size());
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::string where = "replay: " + path + ":" + std::to_string(number);
    if (!parseRow(line, values)) {
      throw std::runtime_error(where + ": expected " + std::to_string(values.size()) +
                               " finite numbers separated by commas");
    }
    if (!trajectory.time.empty() && !(values[0] > trajectory.time.back())) {
      throw std::runtime_error(where + ": times must increase");
    }
    trajectory.time.push_back(values[0]);
    trajectory.configuration.emplace_back(Eigen::Map<const PlantConfiguration>(values.data() + 1));
  }
  if (trajectory.time.empty()) throw std::runtime_error("replay: " + path + " has no row");
  return trajectory;
}

}  // namespace exorehab::io
