#include "exorehab/io/controller_config.hpp"

#include "yaml_tree.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <type_traits>

namespace exorehab::io {
namespace {

using control::WalkControllerConfig;

std::string quoted(std::string_view key) {
  return "controller parameter '" + std::string(key) + "'";
}

double parseNumber(std::string_view key, const std::string& text) {
  return detail::parseFiniteNumber(text, quoted(key));
}

void addGains(std::vector<ControllerParameterEntry>& table, const std::string& prefix,
              control::AdmittanceGains& gains) {
  table.push_back({prefix + ".kp", &gains.kp, 0.0, 100.0, false, "1/s"});
  table.push_back({prefix + ".ki", &gains.ki, 0.0, 1000.0, false, "1/s^2"});
  table.push_back({prefix + ".kd", &gains.kd, 0.0, 10.0, false, "s"});
  table.push_back({prefix + ".integral_leak", &gains.integral_leak, 0.0, 1000.0, false, "1/s"});
  table.push_back({prefix + ".integral_limit", &gains.integral_limit, 0.0, 1.0, false, "m s"});
  table.push_back({prefix + ".convention", &gains.convention, 0.0, 0.0, false, ""});
}

template <typename Vector>
void setVector(std::string_view key, const YAML::Node& node, Vector& vector) {
  constexpr auto size = static_cast<std::size_t>(Vector::RowsAtCompileTime);
  if (node.IsScalar()) {
    vector.setConstant(parseNumber(key, node.Scalar()));
    return;
  }
  if (!node.IsSequence() || node.size() != size) {
    throw std::invalid_argument(quoted(key) + ": expected one number or a list of " +
                                std::to_string(size) + " numbers");
  }
  for (std::size_t i = 0; i < size; ++i) {
    if (!node[i].IsScalar()) {
      throw std::invalid_argument(quoted(key) + ": element " + std::to_string(i) +
                                  " is not a number");
    }
    vector(static_cast<Eigen::Index>(i)) = parseNumber(key, node[i].Scalar());
  }
}

std::string scalarWord(std::string_view key, const YAML::Node& node) {
  if (!node.IsScalar()) throw std::invalid_argument(quoted(key) + ": expected a word");
  return detail::trimmed(node.Scalar());
}

/// Sets the table entry of `key` from the YAML leaf `node` (kinds checked, ranges not).
void setEntry(const ControllerParameterEntry& entry, const YAML::Node& node) {
  const std::string& key = entry.key;
  std::visit(
      [&](auto* target) {
        using T = std::remove_pointer_t<decltype(target)>;
        if constexpr (std::is_same_v<T, double>) {
          if (!node.IsScalar()) {
            throw std::invalid_argument(quoted(key) + " must be a number, not a list or map");
          }
          *target = parseNumber(key, node.Scalar());
        } else if constexpr (std::is_same_v<T, guide::Vector6> ||
                             std::is_same_v<T, control::Vector12>) {
          setVector(key, node, *target);
        } else if constexpr (std::is_same_v<T, bool>) {
          const std::string word = scalarWord(key, node);
          if (word != "true" && word != "false") {
            throw std::invalid_argument(quoted(key) + ": expected true or false, got '" + word +
                                        "'");
          }
          *target = word == "true";
        } else {
          const std::string word = scalarWord(key, node);
          try {
            if constexpr (std::is_same_v<T, control::Strategy>) {
              *target = parseStrategy(word);
            } else if constexpr (std::is_same_v<T, control::PlanningStart>) {
              *target = parsePlanningStart(word);
            } else if constexpr (std::is_same_v<T, control::DoubleSupportReference>) {
              *target = parseDoubleSupportReference(word);
            } else if constexpr (std::is_same_v<T, control::TargetTime>) {
              *target = parseTargetTime(word);
            } else {
              *target = parseDerivativeConvention(word);
            }
          } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(quoted(key) + ": " + e.what());
          }
        }
      },
      entry.value);
}

/// "unknown key 'k'", or for a section given a value, the keys it holds (e.g. polygon_margin,
/// a single number before it had a forward and a lateral margin).
std::string unknownKeyMessage(const std::string& key,
                              const std::vector<ControllerParameterEntry>& table) {
  std::string members;
  for (const ControllerParameterEntry& entry : table) {
    if (entry.key.rfind(key + ".", 0) != 0) continue;
    members += (members.empty() ? "" : ", ") + entry.key;
  }
  if (members.empty()) return "unknown key '" + key + "'";
  return "'" + key + "' is a section, not a value: give its keys (" + members + ")";
}

void applyTree(const YAML::Node& root, const std::vector<ControllerParameterEntry>& table) {
  detail::forEachLeaf(
      root, "controller configuration", "controller parameter",
      [&](const std::string& key, const YAML::Node& node) {
        for (const ControllerParameterEntry& entry : table) {
          if (entry.key == key) {
            setEntry(entry, node);
            return;
          }
        }
        throw std::invalid_argument("controller configuration: " + unknownKeyMessage(key, table));
      });
}

void checkRange(const ControllerParameterEntry& entry, double value, const std::string& where) {
  detail::checkInRange(quoted(entry.key) + where, value, entry.lower, entry.upper,
                       entry.lower_exclusive, entry.unit);
}

template <typename Vector>
std::string formatVector(const Vector& vector) {
  std::string text = "[";
  for (Eigen::Index i = 0; i < vector.size(); ++i) {
    if (i > 0) text += ", ";
    text += detail::formatNumber(vector(i));
  }
  return text + "]";
}

/// The swing height's keys (`swing_height.*`, docs/design.md "Swing height").
void addSwingHeight(std::vector<ControllerParameterEntry>& t, control::SwingHeightConfig& c) {
  t.push_back({"swing_height.enabled", &c.enabled, 0.0, 0.0, false, ""});
  t.push_back({"swing_height.from_path_share", &c.from_path_share, 0.0, 1.0, false, "-"});
  t.push_back({"swing_height.ramp_share", &c.ramp_share, 0.0, 1.0, false, "-"});
  t.push_back({"swing_height.gain", &c.gain, 0.0, 2.0, false, "-"});
  t.push_back({"swing_height.max_correction", &c.max_correction, 0.0, 0.1, false, "m"});
  t.push_back({"swing_height.filter_time", &c.filter_time, 0.0, 1.0, false, "s"});
  t.push_back({"swing_height.max_support_tilt", &c.max_support_tilt, 0.0, 1.6, false, "rad"});
  t.push_back({"swing_height.max_rate", &c.max_rate, 0.0, 10.0, false, "m/s"});
}

/// The step adaptation's keys (`step_adaptation.*`, docs/design.md "Step adaptation").
void addStepAdaptation(std::vector<ControllerParameterEntry>& t, control::StepAdaptationConfig& c) {
  t.push_back({"step_adaptation.enabled", &c.enabled, 0.0, 0.0, false, ""});
  t.push_back({"step_adaptation.gain", &c.gain, 0.0, 10.0, false, "-"});
  t.push_back({"step_adaptation.deadband", &c.deadband, 0.0, 1.0, false, "m"});
  t.push_back({"step_adaptation.max_forward", &c.max_forward, 0.0, 0.5, false, "m"});
  t.push_back({"step_adaptation.max_backward", &c.max_backward, 0.0, 0.5, false, "m"});
  t.push_back({"step_adaptation.max_outward", &c.max_outward, 0.0, 0.5, false, "m"});
  t.push_back({"step_adaptation.max_inward", &c.max_inward, 0.0, 0.2, false, "m"});
  t.push_back({"step_adaptation.max_rate", &c.max_rate, 0.0, 10.0, true, "m/s"});
}

/// The patient's landing keys (`patient_landing.*`, docs/design.md).
void addPatientLanding(std::vector<ControllerParameterEntry>& t, control::PatientLandingConfig& c) {
  t.push_back({"patient_landing.enabled", &c.enabled, 0.0, 0.0, false, ""});
  t.push_back({"patient_landing.min_path_share", &c.min_path_share, 0.0, 1.0, false, "-"});
  t.push_back({"patient_landing.min_load_share", &c.min_load_share, 0.0, 1.0, false, "-"});
}

/// The unexpected ground's keys (`unexpected_ground.*`, docs/safety.md).
void addUnexpectedGround(std::vector<ControllerParameterEntry>& t,
                         control::UnexpectedGroundConfig& c) {
  t.push_back({"unexpected_ground.enabled", &c.enabled, 0.0, 0.0, false, ""});
  t.push_back({"unexpected_ground.min_path_share", &c.min_path_share, 0.0, 1.0, false, "-"});
  t.push_back({"unexpected_ground.min_height", &c.min_height, 0.0, 0.1, false, "m"});
  t.push_back({"unexpected_ground.press_depth", &c.press_depth, 0.0, 0.05, false, "m"});
  t.push_back({"unexpected_ground.rest_on_flat_sole", &c.rest_on_flat_sole, 0.0, 0.0, false, ""});
}

/// The safety monitor's keys (`safety.*`, docs/safety.md).
void addSafety(std::vector<ControllerParameterEntry>& t, control::SafetyConfig& c) {
  t.push_back({"safety.safe_stop", &c.safe_stop, 0.0, 0.0, false, ""});
  t.push_back({"safety.solve_stuck_joints", &c.solve_stuck_joints, 0.0, 0.0, false, ""});
  t.push_back({"safety.max_ground_tilt", &c.max_ground_tilt, 0.0, 1.5, false, "rad"});
  t.push_back({"safety.max_uphill_tilt", &c.max_uphill_tilt, 0.0, 1.5, false, "rad"});
  t.push_back({"safety.ground_tilt_time", &c.ground_tilt_time, 0.0, 10.0, false, "s"});
  t.push_back({"safety.actuator_deficit", &c.actuator_deficit, 0.0, 1000.0, false, "N m"});
  t.push_back({"safety.actuator_deficit_time", &c.actuator_deficit_time, 0.0, 10.0, false, "s"});
  t.push_back({"safety.drive_capacity_margin", &c.drive_capacity_margin, 0.0, 10.0, false, "-"});
  t.push_back({"safety.late_readings_time", &c.late_readings_time, 0.0, 10.0, false, "s"});
  t.push_back({"safety.max_imu_offset", &c.max_imu_offset, 0.0, 3.2, false, "rad"});
  t.push_back({"safety.max_imu_offset_change", &c.max_imu_offset_change, 0.0, 3.2, false, "rad"});
  t.push_back({"safety.max_sole_rise", &c.max_sole_rise, 0.0, 1.0, false, "m"});
  t.push_back({"safety.sole_rise_time", &c.sole_rise_time, 0.0, 10.0, false, "s"});
  t.push_back({"safety.sensor_hold_time", &c.sensor_hold_time, 0.0, 1.0, false, "s"});
  t.push_back({"safety.imu_coast_time", &c.imu_coast_time, 0.0, 1.0, false, "s"});
  t.push_back({"safety.force_coast_time", &c.force_coast_time, 0.0, 1.0, false, "s"});
  t.push_back({"safety.max_joint_speed", &c.max_joint_speed, 0.0, 1e3, true, "rad/s"});
  t.push_back({"safety.max_imu_rate", &c.max_imu_rate, 0.0, 1e3, true, "rad/s"});
  t.push_back({"safety.max_specific_force", &c.max_specific_force, 0.0, 1e4, true, "m/s^2"});
  t.push_back({"safety.max_sole_force", &c.max_sole_force, 0.0, 1e5, true, "N"});
  t.push_back({"safety.encoder_stuck_time", &c.encoder_stuck_time, 0.0, 1.0, true, "s"});
  t.push_back({"safety.encoder_moving_speed", &c.encoder_moving_speed, 0.0, 10.0, true, "rad/s"});
  t.push_back({"safety.encoder_recovery_time", &c.encoder_recovery_time, 0.0, 10.0, false, "s"});
  t.push_back({"safety.imu_disagreement", &c.imu_disagreement, 0.0, 1.6, true, "rad"});
  t.push_back({"safety.imu_disagreement_time", &c.imu_disagreement_time, 0.0, 1.0, false, "s"});
  t.push_back({"safety.planner_infeasible_time", &c.planner_infeasible_time, 0.0, 5.0, false, "s"});
  t.push_back({"safety.dcm_margin", &c.dcm_margin, 0.0, 1.0, false, "m"});
  t.push_back({"safety.touch_down_deadline", &c.touch_down_deadline, 0.0, 2.0, true, "s"});
  t.push_back({"safety.tick_budget", &c.tick_budget, 0.0, 1.0, true, "s"});
  t.push_back({"safety.tick_overruns", &c.tick_overruns, 1.0, 1e6, false, "-"});
  t.push_back({"safety.support_tracking_error", &c.support_tracking_error, 0.0, 1.0, false, "rad"});
  t.push_back({"safety.support_tracking_time", &c.support_tracking_time, 0.0, 1.0, false, "s"});
  t.push_back({"safety.stop_transfer_time", &c.stop_transfer_time, 0.0, 10.0, true, "s"});
}

}  // namespace

std::vector<ControllerParameterEntry> controllerParameterTable(WalkControllerConfig& c) {
  std::vector<ControllerParameterEntry> t;
  t.push_back({"strategy", &c.strategy, 0.0, 0.0, false, ""});
  t.push_back({"planning_start", &c.planning_start, 0.0, 0.0, false, ""});
  t.push_back({"double_support", &c.double_support, 0.0, 0.0, false, ""});
  t.push_back({"target_time", &c.target_time, 0.0, 0.0, false, ""});
  t.push_back({"planned_transfer.corridor_half_width", &c.planned_transfer.corridor_half_width, 0.0,
               1.0, true, "-"});
  t.push_back({"planned_transfer.pace_min", &c.planned_transfer.pace_min, 0.0, 10.0, true, "-"});
  t.push_back({"planned_transfer.pace_max", &c.planned_transfer.pace_max, 0.0, 20.0, true, "-"});
  t.push_back({"take_off.max_wait", &c.take_off.max_wait, 0.0, 5.0, false, "s"});
  t.push_back({"take_off.dcm_tolerance", &c.take_off.dcm_tolerance, 0.0, 1.0, true, "m"});
  t.push_back({"take_off.forward_allowance", &c.take_off.forward_allowance, 0.0, 1.0, false, "m"});
  t.push_back({"period", &c.period, 0.0, 0.1, true, "s"});
  t.push_back({"guide.stiffness", &c.guide.stiffness, 0.0, 1e5, false, "N m/rad"});
  t.push_back({"guide.damping", &c.guide.damping, 0.0, 1e4, true, "N m s/rad"});
  t.push_back({"support_stiffness", &c.support_stiffness, 0.0, 1e5, false, "N m/rad"});
  t.push_back({"support_damping", &c.support_damping, 0.0, 1e4, false, "N m s/rad"});
  addGains(t, "admittance_x", c.admittance_x);
  addGains(t, "admittance_y", c.admittance_y);
  t.push_back({"tasks.foot_stiffness", &c.tasks.foot_stiffness, 0.0, 1e5, false, "1/s^2"});
  t.push_back({"tasks.foot_damping", &c.tasks.foot_damping, 0.0, 1e4, false, "1/s"});
  t.push_back({"tasks.swing_stiffness", &c.tasks.swing_stiffness, 0.0, 1e5, false, "1/s^2"});
  t.push_back({"tasks.swing_damping", &c.tasks.swing_damping, 0.0, 1e4, false, "1/s"});
  t.push_back({"tasks.com_stiffness", &c.tasks.com_stiffness, 0.0, 1e5, false, "1/s^2"});
  t.push_back({"tasks.com_damping", &c.tasks.com_damping, 0.0, 1e4, false, "1/s"});
  t.push_back({"tasks.pelvis_stiffness", &c.tasks.pelvis_stiffness, 0.0, 1e5, false, "1/s^2"});
  t.push_back({"tasks.pelvis_damping", &c.tasks.pelvis_damping, 0.0, 1e4, false, "1/s"});
  t.push_back({"tasks.posture_stiffness", &c.tasks.posture_stiffness, 0.0, 1e5, false, "1/s^2"});
  t.push_back({"tasks.posture_damping", &c.tasks.posture_damping, 0.0, 1e4, false, "1/s"});
  t.push_back({"torque_observer.enabled", &c.torque_observer.enabled, 0.0, 0.0, false, ""});
  t.push_back({"torque_observer.feedforward", &c.torque_observer.feedforward, 0.0, 0.0, false, ""});
  t.push_back({"torque_observer.gain", &c.torque_observer.gain, 0.0, 1000.0, true, "1/s"});
  t.push_back({"torque_observer.velocity_fusion_time", &c.torque_observer.velocity_fusion_time, 0.0,
               10.0, false, "s"});
  t.push_back({"foot_force.enabled", &c.foot_force.enabled, 0.0, 0.0, false, ""});
  t.push_back({"foot_force.in_stops", &c.foot_force.in_stops, 0.0, 0.0, false, ""});
  t.push_back({"foot_force.cop_from_weight_split", &c.foot_force.cop_from_weight_split, 0.0, 0.0,
               false, ""});
  t.push_back({"foot_force.force_difference_admittance", &c.foot_force.force_difference_admittance,
               0.0, 0.1, false, "m/(N s)"});
  t.push_back(
      {"foot_force.cop_admittance", &c.foot_force.cop_admittance, 0.0, 1.0, false, "rad/(N m s)"});
  t.push_back({"foot_force.leak_time", &c.foot_force.leak_time, 0.0, 10.0, true, "s"});
  t.push_back({"foot_force.max_height_difference", &c.foot_force.max_height_difference, 0.0, 0.1,
               false, "m"});
  t.push_back({"foot_force.max_tilt", &c.foot_force.max_tilt, 0.0, 0.5, false, "rad"});
  addStepAdaptation(t, c.step_adaptation);
  addSwingHeight(t, c.swing_height);
  addUnexpectedGround(t, c.unexpected_ground);
  addPatientLanding(t, c.patient_landing);
  t.push_back({"pace_min", &c.pace_min, 0.0, 10.0, true, "-"});
  t.push_back({"pace_max", &c.pace_max, 0.0, 20.0, true, "-"});
  t.push_back({"polygon_margin.forward", &c.polygon_margin.forward, 0.0, 0.1, false, "m"});
  t.push_back({"polygon_margin.lateral", &c.polygon_margin.lateral, 0.0, 0.05, false, "m"});
  t.push_back({"touch_down_force", &c.touch_down_force, 0.0, 5000.0, false, "N"});
  t.push_back({"touch_down_wait", &c.touch_down_wait, 0.0, 1.0, false, "s"});
  t.push_back({"landing_wait", &c.landing_wait, 0.0, 2.0, false, "s"});
  t.push_back({"com_height_from_support", &c.com_height_from_support, 0.0, 0.0, false, ""});
  t.push_back({"com_height_level_time", &c.com_height_level_time, 0.0, 100.0, false, "s"});
  t.push_back({"max_latency_compensation", &c.max_latency_compensation, 0.0, 0.1, false, "s"});
  t.push_back({"late_readings_damping", &c.late_readings_damping, 0.0, 1.0, false, "-"});
  t.push_back({"max_step_extension", &c.max_step_extension, 1.0, 10.0, false, "-"});
  t.push_back({"feedforward", &c.feedforward, 0.0, 0.0, false, ""});
  t.push_back({"landed_leg_from_encoders", &c.landed_leg_from_encoders, 0.0, 0.0, false, ""});
  t.push_back({"finish_plan_after_landing", &c.finish_plan_after_landing, 0.0, 0.0, false, ""});
  t.push_back({"feedforward_min_load_share", &c.feedforward_min_load_share, 0.0, 0.5, false, "-"});
  t.push_back({"planner_horizon", &c.planner_horizon, 0.0, 60.0, true, "s"});
  t.push_back({"tr_filter_time", &c.tr_filter_time, 0.0, 1.0, false, "s"});
  t.push_back({"com_velocity_filter_time", &c.com_velocity_filter_time, 0.0, 1.0, false, "s"});
  t.push_back(
      {"imu_orientation_filter_time", &c.imu_orientation_filter_time, 0.0, 10.0, false, "s"});
  t.push_back({"imu_tilt_correction_time", &c.imu_tilt_correction_time, 0.0, 100.0, false, "s"});
  t.push_back({"imu_tilt_correction_margin", &c.imu_tilt_correction_margin, 0.0, 0.1, false, "m"});
  t.push_back(
      {"imu_tilt_correction_max_rate", &c.imu_tilt_correction_max_rate, 0.0, 1.0, false, "rad/s"});
  addSafety(t, c.safety);
  return t;
}

std::string defaultControllerConfigPath() {
#ifdef EXOREHAB_SOURCE_DIR
  return std::string(EXOREHAB_SOURCE_DIR) + "/configs/controller.yaml";
#else
  return "configs/controller.yaml";
#endif
}

void applyControllerYaml(std::string_view yaml_text, WalkControllerConfig& config) {
  const YAML::Node root = detail::parseYaml(yaml_text, "controller configuration");
  // Into a copy: a file rejected half-way leaves `config` as it was.
  WalkControllerConfig updated = config;
  applyTree(root, controllerParameterTable(updated));
  config = updated;
}

void validate(const WalkControllerConfig& config) {
  WalkControllerConfig copy = config;
  for (const ControllerParameterEntry& entry : controllerParameterTable(copy)) {
    std::visit(
        [&](const auto* target) {
          using T = std::remove_const_t<std::remove_pointer_t<decltype(target)>>;
          if constexpr (std::is_same_v<T, double>) {
            checkRange(entry, *target, "");
          } else if constexpr (std::is_same_v<T, guide::Vector6> ||
                               std::is_same_v<T, control::Vector12>) {
            for (Eigen::Index i = 0; i < target->size(); ++i) {
              checkRange(entry, (*target)(i), " element " + std::to_string(i));
            }
          }
        },
        entry.value);
  }
  if (!(config.pace_min < config.pace_max)) {
    throw std::invalid_argument(quoted("pace_max") + ": " + detail::formatNumber(config.pace_max) +
                                " must be greater than pace_min (" +
                                detail::formatNumber(config.pace_min) + ")");
  }
  const control::PlannedTransferConfig& transfer = config.planned_transfer;
  if (!(transfer.pace_min < transfer.pace_max)) {
    throw std::invalid_argument(quoted("planned_transfer.pace_max") + ": " +
                                detail::formatNumber(transfer.pace_max) +
                                " must be greater than planned_transfer.pace_min (" +
                                detail::formatNumber(transfer.pace_min) + ")");
  }
}

WalkControllerConfig parseControllerConfig(std::string_view yaml_text) {
  WalkControllerConfig config;
  applyControllerYaml(yaml_text, config);
  validate(config);
  return config;
}

WalkControllerConfig loadControllerConfig(const std::string& path) {
  const std::string text = detail::readTextFile(path, "controller configuration");
  try {
    return parseControllerConfig(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

std::string controllerConfigToYaml(const WalkControllerConfig& config) {
  WalkControllerConfig copy = config;
  std::string out;
  std::string section;
  for (const ControllerParameterEntry& entry : controllerParameterTable(copy)) {
    const auto dot = entry.key.find('.');
    std::string name = entry.key;
    if (dot != std::string::npos) {
      const std::string prefix = entry.key.substr(0, dot);
      name = entry.key.substr(dot + 1);
      if (prefix != section) out += prefix + ":\n";
      section = prefix;
      name = "  " + name;
    } else {
      section.clear();
    }
    const std::string value = std::visit(
        [](const auto* target) -> std::string {
          using T = std::remove_const_t<std::remove_pointer_t<decltype(target)>>;
          if constexpr (std::is_same_v<T, double>) {
            return detail::formatNumber(*target);
          } else if constexpr (std::is_same_v<T, guide::Vector6> ||
                               std::is_same_v<T, control::Vector12>) {
            return formatVector(*target);
          } else if constexpr (std::is_same_v<T, bool>) {
            return *target ? "true" : "false";
          } else {
            return toString(*target);
          }
        },
        entry.value);
    out += name + ": " + value + "\n";
  }
  return out;
}

control::Strategy parseStrategy(std::string_view text) {
  if (text == "op") return control::Strategy::online_planning;
  if (text == "tr") return control::Strategy::time_rescaling;
  throw std::invalid_argument("strategy must be 'op' or 'tr', got '" + std::string(text) + "'");
}

control::PlanningStart parsePlanningStart(std::string_view text) {
  if (text == "estimated") return control::PlanningStart::estimated_state;
  if (text == "previous") return control::PlanningStart::previous_plan;
  throw std::invalid_argument("planning start must be 'estimated' or 'previous', got '" +
                              std::string(text) + "'");
}

const char* toString(control::PlanningStart start) noexcept {
  return start == control::PlanningStart::estimated_state ? "estimated" : "previous";
}

control::DoubleSupportReference parseDoubleSupportReference(std::string_view text) {
  if (text == "nominal") return control::DoubleSupportReference::nominal;
  if (text == "planned") return control::DoubleSupportReference::planned;
  throw std::invalid_argument("double-support reference must be 'nominal' or 'planned', got '" +
                              std::string(text) + "'");
}

const char* toString(control::DoubleSupportReference reference) noexcept {
  return reference == control::DoubleSupportReference::planned ? "planned" : "nominal";
}

control::TargetTime parseTargetTime(std::string_view text) {
  if (text == "path_speed") return control::TargetTime::path_speed;
  if (text == "nominal_profile") return control::TargetTime::nominal_profile;
  throw std::invalid_argument("target time must be 'path_speed' or 'nominal_profile', got '" +
                              std::string(text) + "'");
}

const char* toString(control::TargetTime target_time) noexcept {
  return target_time == control::TargetTime::nominal_profile ? "nominal_profile" : "path_speed";
}

control::DerivativeConvention parseDerivativeConvention(std::string_view text) {
  if (text == "published") return control::DerivativeConvention::published;
  if (text == "hrp4") return control::DerivativeConvention::hrp4;
  throw std::invalid_argument("derivative convention must be 'published' or 'hrp4', got '" +
                              std::string(text) + "'");
}

const char* toString(control::DerivativeConvention convention) noexcept {
  return convention == control::DerivativeConvention::published ? "published" : "hrp4";
}

}  // namespace exorehab::io
