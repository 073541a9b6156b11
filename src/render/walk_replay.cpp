#include "exorehab/render/walk_replay.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace exorehab::render {
namespace {

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// Column indices of log.csv by name, checked to hold every column the overlays use.
class LogColumns {
 public:
  LogColumns(const std::string& header, const std::string& path) {
    const std::vector<std::string> names = splitFields(header);
    for (std::size_t i = 0; i < names.size(); ++i) index_[names[i]] = i;
    width_ = names.size();
    for (const char* name : kUsed) {
      if (!index_.count(name)) {
        throw std::runtime_error("render: " + path + " has no column '" + name +
                                 "' (is it the log.csv of exorehab walk?)");
      }
    }
  }
  std::size_t operator[](const std::string& name) const { return index_.at(name); }
  std::size_t width() const { return width_; }

 private:
  static constexpr const char* kUsed[] = {
      "time",          "phase",         "step",          "v_t",          "sigma_ref_rate",
      "com_x",         "com_y",         "xi_x",          "xi_y",         "cop_x",
      "cop_y",         "u_d_x",         "u_d_y",         "u_ref_x",      "u_ref_y",
      "polygon_x_min", "polygon_x_max", "polygon_y_min", "polygon_y_max"};
  std::unordered_map<std::string, std::size_t> index_;
  std::size_t width_ = 0;
};

// One row of log.csv as an overlay.
WalkOverlay parseOverlay(const std::vector<std::string>& fields, const LogColumns& columns,
                         const std::string& where) {
  const auto number = [&](const char* name) {
    const std::string& text = fields[columns[name]];
    double value = 0.0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size()) {
      throw std::runtime_error(where + ": column '" + name + "' is not a number: '" + text + "'");
    }
    return value;
  };
  const auto point = [&](const char* x, const char* y) {
    return Eigen::Vector2d(number(x), number(y));
  };
  WalkOverlay overlay;
  overlay.time = number("time");
  overlay.single_support = fields[columns["phase"]] == "single_support";
  overlay.step = static_cast<int>(number("step"));
  overlay.target_velocity = number("v_t");
  overlay.granted_velocity = number("sigma_ref_rate");
  overlay.com = point("com_x", "com_y");
  overlay.dcm = point("xi_x", "xi_y");
  overlay.cop = point("cop_x", "cop_y");
  overlay.cop_cmd = point("u_d_x", "u_d_y");
  overlay.cop_ref = point("u_ref_x", "u_ref_y");
  overlay.polygon = {number("polygon_x_min"), number("polygon_x_max"), number("polygon_y_min"),
                     number("polygon_y_max")};
  return overlay;
}

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("render: cannot read " + path.string() +
                             " (exorehab walk writes it; runs saved before replay existed must "
                             "be walked again)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

WalkOverlay overlayOf(const control::TickLog& log) {
  WalkOverlay overlay;
  overlay.time = log.time;
  overlay.single_support = log.phase == control::PhaseKind::single_support;
  overlay.step = log.step;
  overlay.target_velocity = log.target_velocity;
  overlay.granted_velocity = log.granted_velocity;
  overlay.com = log.com;
  overlay.dcm = log.dcm;
  overlay.cop = log.cop;
  overlay.cop_cmd = log.cop_cmd;
  overlay.cop_ref = log.cop_ref;
  overlay.polygon = log.polygon;
  return overlay;
}

const WalkOverlay& WalkReplay::overlayAt(double t) const {
  const auto after =
      std::upper_bound(overlays.begin(), overlays.end(), t,
                       [](double value, const WalkOverlay& o) { return value < o.time; });
  return after == overlays.begin() ? overlays.front() : *(after - 1);
}

std::vector<WalkOverlay> readWalkOverlays(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("render: cannot read " + path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("render: " + path + " is empty");
  const LogColumns columns(line, path);
  std::vector<WalkOverlay> overlays;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::string where = "render: " + path + ":" + std::to_string(number);
    const std::vector<std::string> fields = splitFields(line);
    if (fields.size() != columns.width()) {
      throw std::runtime_error(where + ": " + std::to_string(fields.size()) + " fields, expected " +
                               std::to_string(columns.width()));
    }
    overlays.push_back(parseOverlay(fields, columns, where));
  }
  if (overlays.empty()) throw std::runtime_error("render: " + path + " has no tick");
  return overlays;
}

WalkReplay loadWalkReplay(const std::string& run_dir) {
  const std::filesystem::path dir(run_dir);
  if (!std::filesystem::is_directory(dir)) {
    throw std::runtime_error("render: run directory " + run_dir + " does not exist");
  }
  WalkReplay replay;
  replay.plant_mjcf = readText(dir / "plant.xml");
  readText(dir / "replay.csv");  // a clear message when it is missing
  replay.trajectory = io::readReplayFile((dir / "replay.csv").string());
  replay.overlays = readWalkOverlays((dir / "log.csv").string());
  const auto summary = nlohmann::json::parse(readText(dir / "summary.json"), nullptr, false);
  if (summary.is_discarded() || !summary.is_object()) {
    throw std::runtime_error("render: " + (dir / "summary.json").string() + " is not JSON");
  }
  replay.title = summary.value("strategy", std::string("?")) + ", pace " +
                 summary.value("pace", std::string("?")) + ", " +
                 summary.value("outcome", std::string("?"));
  return replay;
}

}  // namespace exorehab::render
