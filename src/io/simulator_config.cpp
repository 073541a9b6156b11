#include "exorehab/io/simulator_config.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "yaml_tree.hpp"

namespace exorehab::io {
namespace {

struct NumberEntry {
  const char* key;
  double* value;
  double lower;
  double upper;
  bool lower_exclusive;
  const char* unit;
};

std::string quoted(std::string_view key) {
  return "simulator parameter '" + std::string(key) + "'";
}

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<NumberEntry> numberTable(sim::SimulatorConfig& c) {
  sim::SensorNoise& n = c.noise;
  return {
      {"control_period", &c.control_period, 0.0, 0.1, true, "s"},
      {"noise.joint_position", &n.joint_position, 0.0, 1.0, false, "rad"},
      {"noise.joint_velocity", &n.joint_velocity, 0.0, 10.0, false, "rad/s"},
      {"noise.imu_orientation", &n.imu_orientation, 0.0, 1.0, false, "rad"},
      {"noise.imu_angular_velocity", &n.imu_angular_velocity, 0.0, 10.0, false, "rad/s"},
      {"noise.imu_linear_acceleration", &n.imu_linear_acceleration, 0.0, 100.0, false, "m/s^2"},
      {"noise.force", &n.force, 0.0, 1000.0, false, "N"},
      {"noise.torque", &n.torque, 0.0, 100.0, false, "N m"},
      {"practitioner.stiffness", &c.practitioner.stiffness, 0.0, 1e5, false, "N/m"},
      {"practitioner.damping", &c.practitioner.damping, 0.0, 1e4, false, "N s/m"},
      {"practitioner.force_cap", &c.practitioner.force_cap, 0.0, 1000.0, true, "N"},
      {"patient.stiffness", &c.patient.stiffness, 0.0, 1e5, false, "N m/rad"},
      {"patient.damping", &c.patient.damping, 0.0, 1e4, false, "N m s/rad"},
      {"patient.torque_limit.hip_flexion", &c.patient.torque_limit[0], 0.0, 1000.0, false, "N m"},
      {"patient.torque_limit.hip_abduction", &c.patient.torque_limit[1], 0.0, 1000.0, false, "N m"},
      {"patient.torque_limit.hip_rotation", &c.patient.torque_limit[2], 0.0, 1000.0, false, "N m"},
      {"patient.torque_limit.knee", &c.patient.torque_limit[3], 0.0, 1000.0, false, "N m"},
      {"patient.torque_limit.ankle_flexion", &c.patient.torque_limit[4], 0.0, 1000.0, false, "N m"},
      {"patient.torque_limit.ankle_inversion", &c.patient.torque_limit[5], 0.0, 1000.0, false, "N m"},
      {"fall.pelvis_height_ratio", &c.fall.pelvis_height_ratio, 0.0, 1.0, true, "-"},
      {"fall.pelvis_tilt_deg", &c.fall.pelvis_tilt_deg, 0.0, 90.0, true, "deg"},
  };
}

double number(std::string_view key, const YAML::Node& node) {
  if (!node.IsScalar()) throw std::invalid_argument(quoted(key) + " must be a number");
  return detail::parseFiniteNumber(node.Scalar(), quoted(key));
}

void checkRange(std::string_view key, double value, double lower, double upper, bool exclusive,
                std::string_view unit) {
  detail::checkInRange(quoted(key), value, lower, upper, exclusive, unit);
}

sim::Push parsePush(const YAML::Node& node, std::size_t index) {
  const std::string where = "pushes[" + std::to_string(index) + "]";
  if (!node.IsMap()) {
    throw std::invalid_argument(quoted(where) + " must be a map {start_time, duration, force}");
  }
  sim::Push push;
  bool has_force = false;
  for (const auto& item : node) {
    const std::string name = item.first.as<std::string>();
    const std::string key = where + "." + name;
    const YAML::Node& value = item.second;
    if (name == "start_time") {
      push.start_time = number(key, value);
      checkRange(key, push.start_time, 0.0, kInf, false, "s");
    } else if (name == "duration") {
      push.duration = number(key, value);
      checkRange(key, push.duration, 0.0, 10.0, true, "s");
    } else if (name == "force") {
      if (!value.IsSequence() || value.size() != 3) {
        throw std::invalid_argument(quoted(key) + ": expected a list of 3 numbers [N]");
      }
      for (std::size_t i = 0; i < 3; ++i) {
        push.force[static_cast<Eigen::Index>(i)] = number(key, value[i]);
      }
      has_force = true;
    } else {
      throw std::invalid_argument("simulator configuration: unknown key '" + key + "'");
    }
  }
  if (!has_force) throw std::invalid_argument(quoted(where) + " needs a force [N]");
  return push;
}

void validate(sim::SimulatorConfig& config) {
  for (const NumberEntry& e : numberTable(config)) {
    checkRange(e.key, *e.value, e.lower, e.upper, e.lower_exclusive, e.unit);
  }
}

}  // namespace

std::string defaultSimulatorConfigPath() {
#ifdef EXOREHAB_SOURCE_DIR
  return std::string(EXOREHAB_SOURCE_DIR) + "/configs/simulator.yaml";
#else
  return "configs/simulator.yaml";
#endif
}

sim::SimulatorConfig parseSimulatorConfig(std::string_view yaml_text) {
  const YAML::Node root = detail::parseYaml(yaml_text, "simulator configuration");
  sim::SimulatorConfig config;
  std::vector<NumberEntry> table = numberTable(config);
  detail::forEachLeaf(
      root, "simulator configuration", "simulator parameter",
      [&](const std::string& key, const YAML::Node& node) {
        if (key == "pushes") {
          if (!node.IsSequence()) {
            throw std::invalid_argument(quoted(key) + " must be a list of pushes");
          }
          config.pushes.clear();
          for (std::size_t i = 0; i < node.size(); ++i)
            config.pushes.push_back(parsePush(node[i], i));
          return;
        }
        if (key == "noise.seed") {
          const double seed = number(key, node);
          if (!(seed >= 0.0 && seed <= 9007199254740992.0 && std::floor(seed) == seed)) {
            throw std::invalid_argument(quoted(key) + ": expected a whole number >= 0");
          }
          config.noise.seed = static_cast<std::uint64_t>(seed);
          return;
        }
        if (key == "practitioner.enabled") {
          const std::string word = node.IsScalar() ? detail::trimmed(node.Scalar()) : "";
          if (word != "true" && word != "false") {
            throw std::invalid_argument(quoted(key) + ": expected true or false");
          }
          config.practitioner.enabled = word == "true";
          return;
        }
        for (const NumberEntry& e : table) {
          if (key == e.key) {
            *e.value = number(key, node);
            return;
          }
        }
        throw std::invalid_argument("simulator configuration: unknown key '" + key + "'");
      });
  validate(config);
  return config;
}

sim::SimulatorConfig loadSimulatorConfig(const std::string& path) {
  const std::string text = detail::readTextFile(path, "simulator configuration");
  try {
    return parseSimulatorConfig(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

std::string simulatorConfigToYaml(const sim::SimulatorConfig& config) {
  sim::SimulatorConfig copy = config;
  std::string out;
  std::string section;
  for (const NumberEntry& e : numberTable(copy)) {
    const std::string key = e.key;
    const auto dot = key.find('.');
    std::string name = key;
    if (dot != std::string::npos) {
      const std::string prefix = key.substr(0, dot);
      if (prefix != section) {
        out += prefix + ":\n";
        if (prefix == "noise") out += "  seed: " + std::to_string(copy.noise.seed) + "\n";
        if (prefix == "practitioner") {
          out += std::string("  enabled: ") + (copy.practitioner.enabled ? "true" : "false") + "\n";
        }
      }
      section = prefix;
      name = "  " + key.substr(dot + 1);
    }
    out += name + ": " + detail::formatNumber(*e.value) + "\n";
  }
  out += "pushes:";
  if (copy.pushes.empty()) out += " []";
  out += "\n";
  for (const sim::Push& p : copy.pushes) {
    out += "  - {start_time: " + detail::formatNumber(p.start_time) +
           ", duration: " + detail::formatNumber(p.duration) + ", force: [" +
           detail::formatNumber(p.force.x()) + ", " + detail::formatNumber(p.force.y()) + ", " +
           detail::formatNumber(p.force.z()) + "]}\n";
  }
  return out;
}

}  // namespace exorehab::io
