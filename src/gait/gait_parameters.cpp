// Parameters of the nominal gait: table, validation, YAML.
#include "exorehab/gait/gait_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "exorehab/common/yaml_tree.hpp"

namespace exorehab::gait {
namespace {

constexpr std::string_view kFirstSwingKey = "footsteps.first_swing";
// A duration is a whole number of samples when within this many samples of one.
constexpr double kSampleRounding = 1e-6;

[[noreturn]] void reject(std::string_view key, const std::string& why) {
  throw std::invalid_argument("gait parameter '" + std::string(key) + "': " + why);
}

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

double read(const GaitParameterEntry& e) {
  if (const auto* d = std::get_if<double*>(&e.value)) return **d;
  return static_cast<double>(*std::get<int*>(e.value));
}

void checkWholeSamples(std::string_view key, double duration, double rate) {
  const double samples = duration * rate;
  if (std::abs(samples - std::round(samples)) > kSampleRounding) {
    reject(key,
           number(duration) + " s is not a whole number of samples at " + number(rate) + " Hz");
  }
}

void checkInside(std::string_view key, double value, double lower, double upper,
                 std::string_view what) {
  if (!(value > lower && value < upper)) {
    reject(key, number(value) + " m is not strictly inside the " + std::string(what) + " (" +
                    number(lower) + ", " + number(upper) + ") m");
  }
}

constexpr std::string_view kConfiguration = "gait configuration";

/// One leaf of the YAML document: the first swing side, or a number for the table.
void parseLeaf(GaitParameters& parameters, const std::string& key, const YAML::Node& value) {
  if (!value.IsScalar()) reject(key, "expected a single value");
  if (key == kFirstSwingKey) {
    const std::string side = common::trimmed(value.Scalar());
    if (side == "left") {
      parameters.footsteps.first_swing = SupportSide::left;
    } else if (side == "right") {
      parameters.footsteps.first_swing = SupportSide::right;
    } else {
      reject(key, "expected 'left' or 'right', got '" + side + "'");
    }
    return;
  }
  const std::string what = "gait parameter '" + key + "'";
  setGaitParameter(parameters, key, common::parseFiniteNumber(value.Scalar(), what));
}

}  // namespace

std::vector<GaitParameterEntry> gaitParameterTable(GaitParameters& p) {
  std::vector<GaitParameterEntry> t;
  t.push_back({"footsteps.steps", &p.footsteps.steps, 1, 1000, "-"});
  t.push_back({"footsteps.step_length", &p.footsteps.step_length, 0.0, 0.6, "m"});
  t.push_back({"footsteps.lateral_spacing", &p.footsteps.lateral_spacing, 0.0, 0.6, "m"});
  t.push_back({"timing.single_support", &p.timing.single_support, 0.2, 5.0, "s"});
  t.push_back({"timing.double_support", &p.timing.double_support, 0.05, 5.0, "s"});
  t.push_back({"timing.initial_transfer", &p.timing.initial_transfer, 0.3, 10.0, "s"});
  t.push_back({"timing.final_transfer", &p.timing.final_transfer, 0.3, 10.0, "s"});
  t.push_back({"timing.sample_rate", &p.timing.sample_rate, 50.0, 20000.0, "Hz"});
  t.push_back({"com.lowering", &p.com.lowering, 0.0, 0.3, "m"});
  t.push_back({"com.gravity", &p.com.gravity, 1.0, 20.0, "m/s^2"});
  t.push_back({"com.standing_x", &p.com.standing_x, -0.5, 0.5, "m"});
  t.push_back({"com.heel_x", &p.com.heel_x, -0.5, 0.5, "m"});
  t.push_back({"com.toe_x", &p.com.toe_x, -0.5, 0.5, "m"});
  t.push_back({"com.last_step_toe_x", &p.com.last_step_toe_x, -0.5, 0.5, "m"});
  t.push_back({"com.inward_y", &p.com.inward_y, -0.2, 0.2, "m"});
  t.push_back({"swing.clearance", &p.swing.clearance, 0.005, 0.3, "m"});
  t.push_back({"swing.lift_peak", &p.swing.lift_peak, 0.5, 0.85, "-"});
  t.push_back({"ik.tolerance", &p.ik.tolerance, 1e-14, 1e-3, "m, rad"});
  t.push_back({"ik.max_iterations", &p.ik.max_iterations, 1, 1000, "-"});
  t.push_back({"ik.damping", &p.ik.damping, 0.0, 1.0, "-"});
  t.push_back({"ik.stride", &p.ik.stride, 1, 50, "samples"});
  t.push_back({"sole.x_min", &p.sole.x_min, -0.5, 0.0, "m"});
  t.push_back({"sole.x_max", &p.sole.x_max, 0.0, 0.6, "m"});
  t.push_back({"sole.y_min", &p.sole.y_min, -0.3, 0.0, "m"});
  t.push_back({"sole.y_max", &p.sole.y_max, 0.0, 0.3, "m"});
  return t;
}

void setGaitParameter(GaitParameters& parameters, std::string_view key, double value) {
  for (auto& entry : gaitParameterTable(parameters)) {
    if (entry.key != key) continue;
    if (auto* d = std::get_if<double*>(&entry.value)) {
      **d = value;
    } else {
      if (!std::isfinite(value) || value != std::round(value) || std::abs(value) > 1e9) {
        reject(key, "expected a whole number, got " + number(value));
      }
      *std::get<int*>(entry.value) = static_cast<int>(value);
    }
    return;
  }
  reject(key, "unknown key");
}

void validate(const GaitParameters& parameters) {
  GaitParameters copy = parameters;  // the table needs mutable pointers
  for (const auto& entry : gaitParameterTable(copy)) {
    const double value = read(entry);
    if (!std::isfinite(value) || value < entry.lower || value > entry.upper) {
      reject(entry.key, number(value) + " " + entry.unit + " is outside [" + number(entry.lower) +
                            ", " + number(entry.upper) + "] " + entry.unit);
    }
  }
  const auto& t = parameters.timing;
  checkWholeSamples("timing.single_support", t.single_support, t.sample_rate);
  checkWholeSamples("timing.double_support", t.double_support, t.sample_rate);
  checkWholeSamples("timing.initial_transfer", t.initial_transfer, t.sample_rate);
  checkWholeSamples("timing.final_transfer", t.final_transfer, t.sample_rate);
  const auto& sole = parameters.sole;
  const auto& c = parameters.com;
  checkInside("com.standing_x", c.standing_x, sole.x_min, sole.x_max, "sole");
  checkInside("com.heel_x", c.heel_x, sole.x_min, sole.x_max, "sole");
  checkInside("com.toe_x", c.toe_x, sole.x_min, sole.x_max, "sole");
  checkInside("com.last_step_toe_x", c.last_step_toe_x, sole.x_min, sole.x_max, "sole");
  // The sole frames are world-aligned: inward is -y on the left sole and +y on the right one,
  // so the CoP's lateral coordinate is +-inward_y; it must be inside both sides of the sole.
  const double half_width = std::min(-sole.y_min, sole.y_max);
  if (!(std::abs(c.inward_y) < half_width)) {
    reject("com.inward_y", number(c.inward_y) + " m is not strictly inside the sole half-width " +
                               number(half_width) + " m");
  }
}

GaitParameters parseGaitParameters(std::string_view yaml_text) {
  GaitParameters parameters;
  const YAML::Node root = common::parseYaml(yaml_text, kConfiguration);
  common::forEachLeaf(root, kConfiguration, "gait parameter",
                      [&parameters](const std::string& key, const YAML::Node& value) {
                        parseLeaf(parameters, key, value);
                      });
  validate(parameters);
  return parameters;
}

GaitParameters loadGaitParameters(const std::string& path) {
  std::string text;
  try {
    text = common::readTextFile(path, kConfiguration);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());  // an unreadable file is an I/O error, not a bad value
  }
  try {
    return parseGaitParameters(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

std::string defaultGaitConfigPath() {
  return std::string(EXOREHAB_SOURCE_DIR) + "/configs/gait.yaml";
}

void applyGaitOverride(std::string_view assignment, GaitParameters& parameters) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw std::invalid_argument("--set expects key=value, got '" + std::string(assignment) + "'");
  }
  const std::string key(assignment.substr(0, equals));
  const std::string text(assignment.substr(equals + 1));
  if (key == "footsteps.first_swing") {
    if (text != "left" && text != "right") {
      throw std::invalid_argument(
          "gait parameter 'footsteps.first_swing': expected 'left' or "
          "'right', got '" +
          text + "'");
    }
    parameters.footsteps.first_swing = text == "left" ? SupportSide::left : SupportSide::right;
    return;
  }
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) {
    throw std::invalid_argument("gait parameter '" + key + "': expected a number, got '" + text +
                                "'");
  }
  setGaitParameter(parameters, key, value);
}

}  // namespace exorehab::gait
