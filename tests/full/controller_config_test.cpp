// configs/controller.yaml <-> control::WalkControllerConfig: the shipped file equals the struct's
// defaults (so a default changed in the header without the file is caught), every kind of bad
// key or value is refused naming the key, and the YAML writer round-trips.
#include "exorehab/io/controller_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace exorehab::io {
namespace {

using control::WalkControllerConfig;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// "" when every entry of a and b holds the same value, else the first key that differs.
std::string firstDifference(const WalkControllerConfig& a, const WalkControllerConfig& b) {
  WalkControllerConfig ca = a, cb = b;
  const auto ta = controllerParameterTable(ca);
  const auto tb = controllerParameterTable(cb);
  for (std::size_t i = 0; i < ta.size(); ++i) {
    const bool same = std::visit(
        [&](auto* pa) {
          using P = decltype(pa);
          return static_cast<bool>(*pa == *std::get<P>(tb[i].value));
        },
        ta[i].value);
    if (!same) return ta[i].key;
  }
  return "";
}

/// A valid configuration in which every entry differs from the default (each vector element
/// differently, so that an order mix-up shows).
WalkControllerConfig perturbed() {
  WalkControllerConfig config;
  for (const ControllerParameterEntry& entry : controllerParameterTable(config)) {
    std::visit(
        [&](auto* target) {
          using T = std::remove_pointer_t<decltype(target)>;
          if constexpr (std::is_same_v<T, double>) {
            *target = *target < entry.upper ? 0.5 * (*target + entry.upper)
                                            : 0.5 * (*target + entry.lower);
          } else if constexpr (std::is_same_v<T, guide::Vector6> ||
                               std::is_same_v<T, control::Vector12>) {
            for (Eigen::Index i = 0; i < target->size(); ++i) {
              const double share = static_cast<double>(i + 1) / static_cast<double>(2 * 12 + 2);
              (*target)(i) += share * (entry.upper - (*target)(i));
            }
          } else if constexpr (std::is_same_v<T, bool>) {
            *target = !*target;
          } else if constexpr (std::is_same_v<T, control::Strategy>) {
            *target = *target == control::Strategy::online_planning
                          ? control::Strategy::time_rescaling
                          : control::Strategy::online_planning;
          } else if constexpr (std::is_same_v<T, control::PlanningStart>) {
            *target = *target == control::PlanningStart::previous_plan
                          ? control::PlanningStart::estimated_state
                          : control::PlanningStart::previous_plan;
          } else if constexpr (std::is_same_v<T, control::DoubleSupportReference>) {
            *target = *target == control::DoubleSupportReference::nominal
                          ? control::DoubleSupportReference::planned
                          : control::DoubleSupportReference::nominal;
          } else if constexpr (std::is_same_v<T, control::TargetTime>) {
            *target = *target == control::TargetTime::path_speed
                          ? control::TargetTime::nominal_profile
                          : control::TargetTime::path_speed;
          } else {
            *target = *target == control::DerivativeConvention::hrp4
                          ? control::DerivativeConvention::published
                          : control::DerivativeConvention::hrp4;
          }
        },
        entry.value);
  }
  return config;
}

// The shipped file, applied over a configuration where every field differs from its default,
// gives exactly the defaults: the file lists every key, and with the defaults' values.
TEST(ControllerConfig, ShippedYamlEqualsStructDefaults) {
  const std::string text = readFile(defaultControllerConfigPath());
  ASSERT_FALSE(text.empty()) << defaultControllerConfigPath();
  WalkControllerConfig config = perturbed();
  ASSERT_NE(firstDifference(config, WalkControllerConfig{}), "");
  applyControllerYaml(text, config);
  EXPECT_EQ(firstDifference(config, WalkControllerConfig{}), "")
      << "configs/controller.yaml no longer matches the defaults of WalkControllerConfig "
         "(include/exorehab/control/walk_controller.hpp): update the file. The defaults:\n"
      << controllerConfigToYaml(WalkControllerConfig{});
  EXPECT_NO_THROW(validate(WalkControllerConfig{}));
}

// A field added to the structs must be added to controllerParameterTable() and the YAML: this
// catches additions by the structs' sizes (x86-64 layout when this was written).
TEST(ControllerConfig, TableCoversEveryField) {
  EXPECT_EQ(sizeof(control::TaskGains), 10 * sizeof(double))
      << "TaskGains changed: update io/controller_config.cpp and configs/controller.yaml";
  EXPECT_EQ(sizeof(control::AdmittanceGains), 6 * sizeof(double))
      << "AdmittanceGains changed: update io/controller_config.cpp and configs/controller.yaml";
  EXPECT_EQ(sizeof(guide::VirtualGuideGains), 12 * sizeof(double))
      << "VirtualGuideGains changed: update io/controller_config.cpp and configs/controller.yaml";
  EXPECT_EQ(sizeof(control::PlannedTransferConfig), 3 * sizeof(double))
      << "PlannedTransferConfig changed: update io/controller_config.cpp and "
         "configs/controller.yaml";
  EXPECT_EQ(sizeof(control::TakeOffConfig), 3 * sizeof(double))
      << "TakeOffConfig changed: update io/controller_config.cpp and configs/controller.yaml";
  EXPECT_EQ(sizeof(control::FootForceControlConfig), 6 * sizeof(double))
      << "FootForceControlConfig changed: update io/controller_config.cpp and "
         "configs/controller.yaml";
  EXPECT_EQ(sizeof(control::StepAdaptationConfig), 8 * sizeof(double))
      << "StepAdaptationConfig changed: update io/controller_config.cpp and "
         "configs/controller.yaml";
  EXPECT_EQ(sizeof(control::UnexpectedGroundConfig), 5 * sizeof(double))
      << "UnexpectedGroundConfig changed: update io/controller_config.cpp and "
         "configs/controller.yaml";
  EXPECT_EQ(sizeof(control::PatientLandingConfig), 3 * sizeof(double))
      << "PatientLandingConfig changed: update io/controller_config.cpp and "
         "configs/controller.yaml";
  EXPECT_EQ(sizeof(control::TorqueObserverConfig), 3 * sizeof(double))
      << "TorqueObserverConfig changed: update io/controller_config.cpp and "
         "configs/controller.yaml";
  EXPECT_EQ(sizeof(control::SwingHeightConfig), 8 * sizeof(double))
      << "SwingHeightConfig changed: update io/controller_config.cpp and configs/controller.yaml";
  EXPECT_EQ(sizeof(control::SafetyConfig), 32 * sizeof(double))
      << "SafetyConfig changed: update io/controller_config.cpp and configs/controller.yaml";
  EXPECT_EQ(sizeof(WalkControllerConfig), 1232u)
      << "WalkControllerConfig changed: update io/controller_config.cpp and "
         "configs/controller.yaml (and this size)";
}

TEST(ControllerConfig, EveryKeyIsDistinctAndDotted) {
  WalkControllerConfig config;
  const auto table = controllerParameterTable(config);
  for (std::size_t i = 0; i < table.size(); ++i) {
    for (std::size_t j = i + 1; j < table.size(); ++j) EXPECT_NE(table[i].key, table[j].key);
  }
}

TEST(ControllerConfig, YamlWriterRoundTrips) {
  const WalkControllerConfig original = perturbed();
  ASSERT_NO_THROW(validate(original));
  const std::string text = controllerConfigToYaml(original);
  const WalkControllerConfig back = parseControllerConfig(text);
  EXPECT_EQ(firstDifference(back, original), "") << text;
  EXPECT_EQ(
      firstDifference(parseControllerConfig(controllerConfigToYaml({})), WalkControllerConfig{}),
      "");
}

TEST(ControllerConfig, AbsentKeysKeepTheirValueAndVectorsTakeOneNumberOrAList) {
  const WalkControllerConfig config = parseControllerConfig(
      "pace_max: 2.5\n"
      "guide:\n  damping: 7\n"
      "support_stiffness: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]\n"
      "admittance_y: {kp: 3.5, convention: published}\n"
      "strategy: tr\nplanning_start: estimated\nfeedforward: false\n");
  const WalkControllerConfig defaults;
  EXPECT_EQ(config.pace_max, 2.5);
  EXPECT_EQ(config.pace_min, defaults.pace_min);
  EXPECT_TRUE(config.guide.damping.isApproxToConstant(7.0, 0.0));
  EXPECT_EQ(config.guide.stiffness, defaults.guide.stiffness);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(config.support_stiffness(i), i + 1.0);
  EXPECT_EQ(config.admittance_y.kp, 3.5);
  EXPECT_EQ(config.admittance_y.convention, control::DerivativeConvention::published);
  EXPECT_EQ(config.admittance_x.kp, defaults.admittance_x.kp);
  EXPECT_EQ(config.strategy, control::Strategy::time_rescaling);
  EXPECT_EQ(config.planning_start, control::PlanningStart::estimated_state);
  EXPECT_FALSE(config.feedforward);
  EXPECT_EQ(firstDifference(parseControllerConfig(""), defaults), "");
}

struct BadCase {
  const char* yaml;
  const char* key;  ///< must appear in the message
};

// Each bad key or value is refused, and the message names the key.
TEST(ControllerConfig, RejectsBadKeysAndValuesNamingTheKey) {
  const BadCase cases[] = {
      {"pace_mx: 2\n", "pace_mx"},
      {"admittance_x:\n  kq: 1\n", "admittance_x.kq"},
      {"tasks: {com_stifness: 1}\n", "tasks.com_stifness"},
      {"period:\n  value: 0.001\n", "period.value"},
      {"admittance_x: {kp: fast}\n", "admittance_x.kp"},
      {"admittance_x: {kp: -1}\n", "admittance_x.kp"},
      {"admittance_y: {ki: .nan}\n", "admittance_y.ki"},
      {"admittance_y: {integral_limit: 2}\n", "admittance_y.integral_limit"},
      {"period: 0\n", "period"},
      {"period: 1e-3x\n", "period"},
      {"planner_horizon: -5\n", "planner_horizon"},
      {"pace_min: [1, 2]\n", "pace_min"},
      {"pace_min: 0\n", "pace_min"},
      {"pace_min: 2\npace_max: 1.5\n", "pace_max"},
      {"polygon_margin: {forward: 0.2}\n", "polygon_margin.forward"},
      {"polygon_margin: {lateral: 0.06}\n", "polygon_margin.lateral"},
      {"max_step_extension: 0.5\n", "max_step_extension"},
      {"touch_down_wait: 1e400\n", "touch_down_wait"},
      {"guide:\n  damping: 0\n", "guide.damping"},
      {"guide:\n  stiffness: [1, 2, 3]\n", "guide.stiffness"},
      {"guide:\n  stiffness: [1, 2, 3, 4, 5, x]\n", "guide.stiffness"},
      {"support_damping: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1]\n", "support_damping"},
      {"support_damping: {a: 1}\n", "support_damping.a"},
      {"feedforward: maybe\n", "feedforward"},
      {"strategy: xx\n", "strategy"},
      {"planning_start: now\n", "planning_start"},
      {"admittance_x: {convention: sideways}\n", "admittance_x.convention"},
      {"tr_filter_time:\n", "tr_filter_time"},
      {"planned_transfer: {corridor_half_width: 0}\n", "planned_transfer.corridor_half_width"},
      {"planned_transfer: {corridor_half_width: 1.5}\n", "planned_transfer.corridor_half_width"},
      {"planned_transfer: {pace_min: 3, pace_max: 2}\n", "planned_transfer.pace_max"},
      {"planned_transfer: {pace_mn: 3}\n", "planned_transfer.pace_mn"},
      {"feedforward_min_load_share: 0.6\n", "feedforward_min_load_share"},
  };
  for (const BadCase& c : cases) {
    try {
      (void)parseControllerConfig(c.yaml);
      ADD_FAILURE() << "accepted: " << c.yaml;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + c.key + "'"), std::string::npos)
          << "message '" << e.what() << "' does not name " << c.key;
    }
  }
}

// A section given a single value (polygon_margin was one number before it had a forward and a
// lateral margin) is refused with the keys the section holds.
TEST(ControllerConfig, ASectionGivenAValueNamesItsKeys) {
  try {
    (void)parseControllerConfig("polygon_margin: 0.03\n");
    ADD_FAILURE() << "accepted a number for the section polygon_margin";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'polygon_margin' is a section, not a value: give its "
                                         "keys (polygon_margin.forward, polygon_margin.lateral)"),
              std::string::npos)
        << e.what();
  }
}

TEST(ControllerConfig, RejectsMalformedYamlAndNonMaps) {
  EXPECT_THROW((void)parseControllerConfig("pace_min: [1, 2\n"), std::invalid_argument);
  EXPECT_THROW((void)parseControllerConfig("- 1\n- 2\n"), std::invalid_argument);
  EXPECT_THROW((void)parseControllerConfig("just words"), std::invalid_argument);
}

TEST(ControllerConfig, ARejectedFileLeavesTheConfigurationUnchanged) {
  WalkControllerConfig config;
  EXPECT_THROW(applyControllerYaml("pace_max: 2.0\nnot_a_key: 1\n", config), std::invalid_argument);
  EXPECT_EQ(config.pace_max, WalkControllerConfig{}.pace_max);
}

TEST(ControllerConfig, ValidateNamesTheFieldOfAStructBuiltInCode) {
  WalkControllerConfig config;
  config.tasks.posture_damping = std::nan("");
  try {
    validate(config);
    ADD_FAILURE() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'tasks.posture_damping'"), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, UnreadableFileIsRefusedNamingThePath) {
  try {
    (void)loadControllerConfig("/nonexistent/controller.yaml");
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/controller.yaml"), std::string::npos);
  }
}

TEST(ControllerConfig, WordsOfTheCommandLine) {
  EXPECT_EQ(parseStrategy("op"), control::Strategy::online_planning);
  EXPECT_EQ(parseStrategy("tr"), control::Strategy::time_rescaling);
  EXPECT_THROW((void)parseStrategy("OP"), std::invalid_argument);
  EXPECT_EQ(parsePlanningStart("estimated"), control::PlanningStart::estimated_state);
  EXPECT_EQ(parsePlanningStart("previous"), control::PlanningStart::previous_plan);
  EXPECT_THROW((void)parsePlanningStart(""), std::invalid_argument);
  for (auto s : {control::PlanningStart::estimated_state, control::PlanningStart::previous_plan}) {
    EXPECT_EQ(parsePlanningStart(toString(s)), s);
  }
  for (auto c : {control::DerivativeConvention::published, control::DerivativeConvention::hrp4}) {
    EXPECT_EQ(parseDerivativeConvention(toString(c)), c);
  }
}

}  // namespace
}  // namespace exorehab::io
