#include "exorehab/io/simulator_config.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "exorehab/common/yaml_tree.hpp"
#include "exorehab/control/joint_names.hpp"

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

/// Bound of every patient torque [N m]: far above any human joint's strength (a strong adult's
/// knee extensors reach about 250 N m), a guard against a unit slip.
constexpr double kTorqueCap = 1000.0;

constexpr const char* kTorqueLimitKey = "patient.torque_limit";

/// Largest fault angle, angular rate or encoder noise accepted [rad, rad/s]: about 57 degrees,
/// far beyond any fault a campaign draws, a guard against degrees given for radians.
constexpr double kMaxFaultAngle = 1.0;
/// Ground faults' bounds (sim::withGroundFaults checks the same): slopes [deg], bump [m], and
/// where a bump may lie, within the floor plane's 20 m half size [m].
constexpr double kMaxSlopeDeg = 10.0;
constexpr double kMaxBumpHeight = 0.1;
constexpr double kGroundExtent = 10.0;

constexpr std::array kFaultAxes{sim::FaultAxis::x, sim::FaultAxis::y, sim::FaultAxis::z};
constexpr std::array kSensorGroups{sim::SensorGroup::all, sim::SensorGroup::joints,
                                   sim::SensorGroup::imu, sim::SensorGroup::force};
constexpr std::array kEncoderModes{sim::EncoderFaultMode::stuck, sim::EncoderFaultMode::noisy};

constexpr std::array kPractitionerModes{sim::PractitionerMode::tipping,
                                        sim::PractitionerMode::nominal_path};
constexpr std::array kBehaviours{sim::PatientBehaviour::insistent, sim::PatientBehaviour::adaptive};
constexpr std::array kEffortVariations{sim::EffortVariation::constant, sim::EffortVariation::ramp,
                                       sim::EffortVariation::random_walk};

std::vector<NumberEntry> numberTable(sim::SimulatorConfig& c) {
  sim::SensorNoise& n = c.noise;
  sim::SimulatedPatientGains& p = c.patient;
  return {
      {"control_period", &c.control_period, 0.0, 0.1, true, "s"},
      {"noise.joint_position", &n.joint_position, 0.0, 1.0, false, "rad"},
      {"noise.joint_velocity", &n.joint_velocity, 0.0, 10.0, false, "rad/s"},
      {"noise.imu_orientation", &n.imu_orientation, 0.0, 1.0, false, "rad"},
      {"noise.imu_angular_velocity", &n.imu_angular_velocity, 0.0, 10.0, false, "rad/s"},
      {"noise.imu_linear_acceleration", &n.imu_linear_acceleration, 0.0, 100.0, false, "m/s^2"},
      {"noise.force", &n.force, 0.0, 1000.0, false, "N"},
      {"noise.torque", &n.torque, 0.0, 100.0, false, "N m"},
      {"noise.joint_torque", &n.joint_torque, 0.0, 100.0, false, "N m"},
      {"practitioner.stiffness", &c.practitioner.stiffness, 0.0, 1e5, false, "N/m"},
      {"practitioner.damping", &c.practitioner.damping, 0.0, 1e4, false, "N s/m"},
      {"practitioner.force_cap", &c.practitioner.force_cap, 0.0, 1000.0, true, "N"},
      {"practitioner.tilt_threshold_deg", &c.practitioner.tilt_threshold_deg, 0.0, 90.0, false,
       "deg"},
      {"practitioner.dcm_margin", &c.practitioner.dcm_margin, 0.0, 1.0, false, "m"},
      {"patient.stiffness", &p.stiffness, 0.0, 1e5, false, "N m/rad"},
      {"patient.damping", &p.damping, 0.0, 1e4, false, "N m s/rad"},
      {"patient.torque_limit.hip_flexion", &p.torque_limit[0], 0.0, kTorqueCap, false, "N m"},
      {"patient.torque_limit.hip_abduction", &p.torque_limit[1], 0.0, kTorqueCap, false, "N m"},
      {"patient.torque_limit.hip_rotation", &p.torque_limit[2], 0.0, kTorqueCap, false, "N m"},
      {"patient.torque_limit.knee", &p.torque_limit[3], 0.0, kTorqueCap, false, "N m"},
      {"patient.torque_limit.ankle_flexion", &p.torque_limit[4], 0.0, kTorqueCap, false, "N m"},
      {"patient.torque_limit.ankle_inversion", &p.torque_limit[5], 0.0, kTorqueCap, false, "N m"},
      {"patient.reaction_delay", &p.reaction_delay, 0.0, 1.0, false, "s"},
      {"patient.effort_ramp", &p.effort_ramp, -2.0, 2.0, false, "-"},
      {"patient.effort_walk_std", &p.effort_walk_std, 0.0, 10.0, false, "1/sqrt(s)"},
      {"patient.sideways_torque", &p.sideways_torque, -kTorqueCap, kTorqueCap, false, "N m"},
      {"patient.lift_torque", &p.lift_torque, -kTorqueCap, kTorqueCap, false, "N m"},
      {"patient.adaptive_gain", &p.adaptive_gain, 0.0, 1000.0, false, "1/rad"},
      {"patient.adaptive_time", &p.adaptive_time, 0.0, 10.0, false, "s"},
      {"fall.pelvis_height_ratio", &c.fall.pelvis_height_ratio, 0.0, 1.0, true, "-"},
      {"fall.pelvis_tilt_deg", &c.fall.pelvis_tilt_deg, 0.0, 90.0, true, "deg"},
  };
}

/// The plain numbers of the `faults:` section (docs/faults.md). Times are of the simulated clock.
std::vector<NumberEntry> faultNumberTable(sim::SimulatorFaults& f) {
  sim::SensorFaults& s = f.sensors;
  sim::ActuatorFaults& a = f.actuators;
  sim::GroundFaults& g = f.ground;
  return {
      {"faults.sensors.force_dropout.start_time", &s.force_dropout.window.start_time, 0.0, kInf,
       false, "s"},
      {"faults.sensors.force_dropout.duration", &s.force_dropout.window.duration, 0.0, kInf, false,
       "s"},
      {"faults.sensors.imu_bias.angle", &s.imu_bias.angle, -kMaxFaultAngle, kMaxFaultAngle, false,
       "rad"},
      {"faults.sensors.imu_bias.start_time", &s.imu_bias.start_time, 0.0, kInf, false, "s"},
      {"faults.sensors.imu_drift.rate", &s.imu_drift.rate, -kMaxFaultAngle, kMaxFaultAngle, false,
       "rad/s"},
      {"faults.sensors.imu_drift.start_time", &s.imu_drift.start_time, 0.0, kInf, false, "s"},
      {"faults.sensors.encoder.noise", &s.encoder.noise, 0.0, kMaxFaultAngle, false, "rad"},
      {"faults.sensors.encoder.start_time", &s.encoder.window.start_time, 0.0, kInf, false, "s"},
      {"faults.sensors.encoder.duration", &s.encoder.window.duration, 0.0, kInf, false, "s"},
      {"faults.sensors.nan_burst.start_time", &s.nan_burst.window.start_time, 0.0, kInf, false,
       "s"},
      {"faults.sensors.nan_burst.duration", &s.nan_burst.window.duration, 0.0, kInf, false, "s"},
      {"faults.sensors.drop_probability", &s.drop_probability, 0.0, 1.0, false, "-"},
      {"faults.actuators.torque_limit.fraction", &a.torque_limit.fraction, 0.0, 1.0, false, "-"},
      {"faults.actuators.torque_loss.start_time", &a.torque_loss.window.start_time, 0.0, kInf,
       false, "s"},
      {"faults.actuators.torque_loss.duration", &a.torque_loss.window.duration, 0.0, kInf, false,
       "s"},
      {"faults.ground.slope_pitch_deg", &g.slope_pitch_deg, -kMaxSlopeDeg, kMaxSlopeDeg, false,
       "deg"},
      {"faults.ground.slope_roll_deg", &g.slope_roll_deg, -kMaxSlopeDeg, kMaxSlopeDeg, false,
       "deg"},
      {"faults.ground.bump.height", &g.bump.height, 0.0, kMaxBumpHeight, false, "m"},
      {"faults.ground.bump.x", &g.bump.x, -kGroundExtent, kGroundExtent, false, "m"},
      {"faults.ground.bump.y", &g.bump.y, -kGroundExtent, kGroundExtent, false, "m"},
      {"faults.ground.bump.length", &g.bump.length, 0.0, kGroundExtent, true, "m"},
      {"faults.ground.bump.width", &g.bump.width, 0.0, kGroundExtent, true, "m"},
  };
}

double number(std::string_view key, const YAML::Node& node) {
  if (!node.IsScalar()) throw std::invalid_argument(quoted(key) + " must be a number");
  return common::parseFiniteNumber(node.Scalar(), quoted(key));
}

void checkRange(std::string_view key, double value, double lower, double upper, bool exclusive,
                std::string_view unit) {
  common::checkInRange(quoted(key), value, lower, upper, exclusive, unit);
}

/// The enumerator of `allowed` whose name (sim::toString) is the word at `node`. Throws
/// std::invalid_argument naming the key and the allowed words.
template <typename Enum, std::size_t N>
Enum word(std::string_view key, const YAML::Node& node, const std::array<Enum, N>& allowed) {
  const std::string text = node.IsScalar() ? common::trimmed(node.Scalar()) : "";
  std::string expected;
  for (std::size_t i = 0; i < N; ++i) {
    if (text == sim::toString(allowed[i])) return allowed[i];
    expected += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(sim::toString(allowed[i]));
  }
  throw std::invalid_argument(quoted(key) + ": expected " + expected + ", got '" + text + "'");
}

/// The message for `key`, under patient.torque_limit, that names no leg joint.
std::string unknownJointMessage(const std::string& key) {
  std::string joints;
  for (const std::string_view name : control::kLegJointNames) {
    joints += std::string(joints.empty() ? "" : ", ") + std::string(name);
  }
  return "simulator configuration: unknown joint in '" + key + "': expected a number or a map of " +
         joints;
}

/// "none" (-1) or the name of one of `names` (its index). Throws naming the key and the names.
template <typename Names>
int nameIndex(std::string_view key, const YAML::Node& node, const Names& names) {
  const std::string text = node.IsScalar() ? common::trimmed(node.Scalar()) : "";
  if (text == "none") return -1;
  std::string expected = "none";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (text == names[i]) return static_cast<int>(i);
    expected += ", " + std::string(names[i]);
  }
  throw std::invalid_argument(quoted(key) + ": expected " + expected + ", got '" + text + "'");
}

/// The joint names of the model, in its order (left leg first).
std::array<std::string, 12> jointNames() {
  std::array<std::string, 12> names;
  for (std::size_t i = 0; i < names.size(); ++i) names[i] = control::jointName(i);
  return names;
}

/// Name of a side or joint index (-1: "none").
std::string indexName(int index, const std::array<std::string, 12>& joints) {
  return index < 0 ? "none" : joints[static_cast<std::size_t>(index)];
}
std::string sideName(int side) {
  return side < 0 ? "none" : std::string(control::kSideNames[static_cast<std::size_t>(side)]);
}

/// The fault keys that are words or whole numbers; false if `key` is none of them.
bool parseFaultWord(const std::string& key, const YAML::Node& node, sim::SimulatorFaults& f) {
  static const std::array<std::string, 12> joints = jointNames();
  sim::SensorFaults& s = f.sensors;
  if (key == "faults.sensors.force_dropout.side") {
    s.force_dropout.side = nameIndex(key, node, control::kSideNames);
  } else if (key == "faults.sensors.imu_bias.axis") {
    s.imu_bias.axis = word(key, node, kFaultAxes);
  } else if (key == "faults.sensors.imu_drift.axis") {
    s.imu_drift.axis = word(key, node, kFaultAxes);
  } else if (key == "faults.sensors.encoder.joint") {
    s.encoder.joint = nameIndex(key, node, joints);
  } else if (key == "faults.sensors.encoder.mode") {
    s.encoder.mode = word(key, node, kEncoderModes);
  } else if (key == "faults.sensors.nan_burst.group") {
    s.nan_burst.group = word(key, node, kSensorGroups);
  } else if (key == "faults.sensors.latency_ticks") {
    const double ticks = number(key, node);
    if (!(ticks >= 0.0 && ticks <= sim::kMaxLatencyTicks && std::floor(ticks) == ticks)) {
      throw std::invalid_argument(quoted(key) +
                                  ": expected a whole number of control periods "
                                  "in [0, 3]");
    }
    s.latency_ticks = static_cast<int>(ticks);
  } else if (key == "faults.actuators.torque_limit.joint") {
    f.actuators.torque_limit.joint = nameIndex(key, node, joints);
  } else if (key == "faults.actuators.torque_loss.joint") {
    f.actuators.torque_loss.joint = nameIndex(key, node, joints);
  } else {
    return false;
  }
  return true;
}

/// Words of the enumerations and other keys that are not plain numbers; false if `key` is none.
bool parseSpecialKey(const std::string& key, const YAML::Node& node, sim::SimulatorConfig& c) {
  if (key == "practitioner.mode") {
    c.practitioner.mode = word(key, node, kPractitionerModes);
  } else if (key == "patient.behaviour") {
    c.patient.behaviour = word(key, node, kBehaviours);
  } else if (key == "patient.effort_variation") {
    c.patient.effort_variation = word(key, node, kEffortVariations);
  } else if (parseFaultWord(key, node, c.faults)) {
  } else if (key == kTorqueLimitKey) {  // a scalar: the same cap on every joint
    const double cap = number(key, node);
    checkRange(key, cap, 0.0, kTorqueCap, false, "N m");
    c.patient.torque_limit.fill(cap);
  } else {
    return false;
  }
  return true;
}

/// Writes `leaves` (dotted keys, values) as nested YAML maps, two spaces per level; keys that
/// share a prefix must be adjacent.
std::string nestedYaml(const std::vector<std::pair<std::string, std::string>>& leaves) {
  std::string out;
  std::vector<std::string> open;  // the maps the previous leaf was in
  for (const auto& [key, value] : leaves) {
    std::vector<std::string> parts;
    for (std::size_t start = 0;;) {
      const std::size_t dot = key.find('.', start);
      parts.push_back(key.substr(start, dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    std::size_t shared = 0;
    while (shared < open.size() && shared + 1 < parts.size() && open[shared] == parts[shared]) {
      ++shared;
    }
    open.resize(shared);
    for (std::size_t level = shared; level + 1 < parts.size(); ++level) {
      out += std::string(2 * level, ' ') + parts[level] + ":\n";
      open.push_back(parts[level]);
    }
    out += std::string(2 * (parts.size() - 1), ' ') + parts.back() + ": " + value + "\n";
  }
  return out;
}

sim::Push parsePush(const YAML::Node& node, std::size_t index) {
  const std::string where = "pushes[" + std::to_string(index) + "]";
  if (!node.IsMap()) {
    throw std::invalid_argument(quoted(where) + " must be a map {start_time, duration, force}");
  }
  sim::Push push;
  bool has_force = false;
  for (const auto& item : node) {
    const std::string name = common::keyName(item.first, quoted(where));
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
  for (const NumberEntry& e : faultNumberTable(config.faults)) {
    checkRange(e.key, *e.value, e.lower, e.upper, e.lower_exclusive, e.unit);
  }
}

/// The `faults:` section's leaves in the order of configs/simulator.yaml (words included).
std::vector<std::pair<std::string, std::string>> faultLeaves(sim::SimulatorFaults faults) {
  static const std::array<std::string, 12> joints = jointNames();
  const sim::SensorFaults& s = faults.sensors;
  const sim::ActuatorFaults& a = faults.actuators;
  std::vector<std::pair<std::string, std::string>> words{
      {"faults.sensors.force_dropout.side", sideName(s.force_dropout.side)},
      {"faults.sensors.imu_bias.axis", sim::toString(s.imu_bias.axis)},
      {"faults.sensors.imu_drift.axis", sim::toString(s.imu_drift.axis)},
      {"faults.sensors.encoder.joint", indexName(s.encoder.joint, joints)},
      {"faults.sensors.encoder.mode", sim::toString(s.encoder.mode)},
      {"faults.sensors.nan_burst.group", sim::toString(s.nan_burst.group)},
      {"faults.sensors.latency_ticks", std::to_string(s.latency_ticks)},
      {"faults.actuators.torque_limit.joint", indexName(a.torque_limit.joint, joints)},
      {"faults.actuators.torque_loss.joint", indexName(a.torque_loss.joint, joints)},
  };
  std::vector<std::pair<std::string, std::string>> leaves;
  for (const NumberEntry& e : faultNumberTable(faults)) {
    const std::string key = e.key;
    const std::string group = key.substr(0, key.rfind('.'));
    // The words of a group go first, so that every group's keys stay adjacent.
    for (auto& w : words) {
      if (!w.first.empty() && w.first.substr(0, w.first.rfind('.')) == group) {
        leaves.push_back(w);
        w.first.clear();
      }
    }
    leaves.emplace_back(key, common::formatNumber(*e.value));
  }
  for (const auto& w : words) {
    if (!w.first.empty()) leaves.push_back(w);  // groups without numbers (latency_ticks' own)
  }
  return leaves;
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
  const YAML::Node root = common::parseYaml(yaml_text, "simulator configuration");
  sim::SimulatorConfig config;
  std::vector<NumberEntry> table = numberTable(config);
  std::vector<NumberEntry> fault_table = faultNumberTable(config.faults);
  common::forEachLeaf(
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
          const std::string flag = node.IsScalar() ? common::trimmed(node.Scalar()) : "";
          if (flag != "true" && flag != "false") {
            throw std::invalid_argument(quoted(key) + ": expected true or false");
          }
          config.practitioner.enabled = flag == "true";
          return;
        }
        if (parseSpecialKey(key, node, config)) return;
        for (const NumberEntry& e : table) {
          if (key == e.key) {
            *e.value = number(key, node);
            return;
          }
        }
        for (const NumberEntry& e : fault_table) {
          if (key == e.key) {
            *e.value = number(key, node);
            return;
          }
        }
        if (key.rfind(std::string(kTorqueLimitKey) + ".", 0) == 0) {
          throw std::invalid_argument(unknownJointMessage(key));
        }
        throw std::invalid_argument("simulator configuration: unknown key '" + key + "'");
      });
  validate(config);
  return config;
}

sim::SimulatorConfig withSimulatorSetting(const sim::SimulatorConfig& config,
                                          const std::string& assignment) {
  const std::size_t equals = assignment.find('=');
  const std::string key = common::trimmed(assignment.substr(0, equals));
  if (equals == std::string::npos || key.empty()) {
    throw std::invalid_argument("simulator setting '" + assignment + "': expected KEY=VALUE");
  }
  const std::string value = common::trimmed(assignment.substr(equals + 1));
  if (value.empty()) throw std::invalid_argument(quoted(key) + " has no value");
  // The whole configuration as YAML (exact), the one leaf replaced, read back: the same checks
  // and messages as the file's.
  YAML::Node root = common::parseYaml(simulatorConfigToYaml(config), "simulator configuration");
  try {
    YAML::Node node = root;
    for (std::size_t start = 0;;) {
      const std::size_t dot = key.find('.', start);
      const std::string part = key.substr(start, dot - start);
      if (part.empty() || !node.IsMap()) {
        throw std::invalid_argument("simulator configuration: unknown key '" + key + "'");
      }
      node.reset(node[part]);
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    node = YAML::Load(value);
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(quoted(key) + ": malformed value '" + value + "'");
  }
  YAML::Emitter out;
  out << root;
  return parseSimulatorConfig(out.c_str());
}

sim::SimulatorConfig loadSimulatorConfig(const std::string& path) {
  const std::string text = common::readTextFile(path, "simulator configuration");
  try {
    return parseSimulatorConfig(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

std::string simulatorConfigToYaml(const sim::SimulatorConfig& config) {
  sim::SimulatorConfig copy = config;
  std::vector<std::pair<std::string, std::string>> leaves;
  std::string section;
  for (const NumberEntry& e : numberTable(copy)) {
    const std::string key = e.key;
    const std::string prefix = key.substr(0, key.find('.'));
    if (prefix != section) {  // the section's words first
      if (prefix == "noise") leaves.emplace_back("noise.seed", std::to_string(copy.noise.seed));
      if (prefix == "practitioner") {
        leaves.emplace_back("practitioner.enabled", copy.practitioner.enabled ? "true" : "false");
        leaves.emplace_back("practitioner.mode", sim::toString(copy.practitioner.mode));
      }
      if (prefix == "patient") {
        leaves.emplace_back("patient.behaviour", sim::toString(copy.patient.behaviour));
        leaves.emplace_back("patient.effort_variation",
                            sim::toString(copy.patient.effort_variation));
      }
      section = prefix;
    }
    leaves.emplace_back(key, common::formatNumber(*e.value));
  }
  for (auto& leaf : faultLeaves(copy.faults)) leaves.push_back(std::move(leaf));
  std::string out = nestedYaml(leaves);
  out += "pushes:";
  if (copy.pushes.empty()) out += " []";
  out += "\n";
  for (const sim::Push& p : copy.pushes) {
    out += "  - {start_time: " + common::formatNumber(p.start_time) +
           ", duration: " + common::formatNumber(p.duration) + ", force: [" +
           common::formatNumber(p.force.x()) + ", " + common::formatNumber(p.force.y()) + ", " +
           common::formatNumber(p.force.z()) + "]}\n";
  }
  return out;
}

}  // namespace exorehab::io
