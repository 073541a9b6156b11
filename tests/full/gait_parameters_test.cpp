// Gait configuration: the shipped YAML file, and every kind of bad value rejected by name.
#include <gtest/gtest.h>

#include <cctype>
#include <string>

#include <stdexcept>
#include <string>

#include "exorehab/gait/gait_parameters.hpp"

namespace exorehab::gait {
namespace {

// The message of the std::invalid_argument `yaml` raises, or "" if it parses.
std::string rejection(const std::string& yaml) {
  try {
    parseGaitParameters(yaml);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(GaitParameters, ShippedFileHoldsTheDefaults) {
  const GaitParameters file = loadGaitParameters(defaultGaitConfigPath());
  const GaitParameters defaults;
  EXPECT_EQ(file.footsteps.steps, defaults.footsteps.steps);
  EXPECT_DOUBLE_EQ(file.footsteps.step_length, defaults.footsteps.step_length);
  EXPECT_EQ(file.footsteps.first_swing, defaults.footsteps.first_swing);
  EXPECT_DOUBLE_EQ(file.timing.single_support, defaults.timing.single_support);
  EXPECT_DOUBLE_EQ(file.timing.double_support, defaults.timing.double_support);
  EXPECT_DOUBLE_EQ(file.com.lowering, defaults.com.lowering);
  EXPECT_DOUBLE_EQ(file.com.heel_x, defaults.com.heel_x);
  EXPECT_DOUBLE_EQ(file.com.toe_x, defaults.com.toe_x);
  EXPECT_DOUBLE_EQ(file.swing.clearance, defaults.swing.clearance);
  EXPECT_DOUBLE_EQ(file.swing.lift_peak, defaults.swing.lift_peak);
  EXPECT_DOUBLE_EQ(file.sole.x_min, -0.057);
  EXPECT_DOUBLE_EQ(file.sole.x_max, 0.293);
  EXPECT_DOUBLE_EQ(file.sole.y_max - file.sole.y_min, 0.122);
  EXPECT_NO_THROW(validate(defaults));
}

TEST(GaitParameters, ReadsValuesOverTheDefaults) {
  const GaitParameters p = parseGaitParameters(
      "footsteps: {steps: 4, first_swing: left}\ntiming: {single_support: 1.1}\n");
  EXPECT_EQ(p.footsteps.steps, 4);
  EXPECT_EQ(p.footsteps.first_swing, SupportSide::left);
  EXPECT_DOUBLE_EQ(p.timing.single_support, 1.1);
  EXPECT_DOUBLE_EQ(p.timing.double_support, 0.3);
  EXPECT_EQ(parseGaitParameters("").footsteps.steps, 10);
}

TEST(GaitParameters, SetsByDottedKey) {
  GaitParameters p;
  setGaitParameter(p, "footsteps.step_length", 0.15);
  setGaitParameter(p, "footsteps.steps", 6);
  EXPECT_DOUBLE_EQ(p.footsteps.step_length, 0.15);
  EXPECT_EQ(p.footsteps.steps, 6);
  EXPECT_THROW(setGaitParameter(p, "footsteps.steps", 2.5), std::invalid_argument);
  EXPECT_THROW(setGaitParameter(p, "footsteps.stride", 0.3), std::invalid_argument);
}

struct BadCase {
  const char* yaml;
  const char* key;  // must appear in the message
};

class GaitParametersRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(GaitParametersRejects, NamingTheParameter) {
  const std::string message = rejection(GetParam().yaml);
  ASSERT_FALSE(message.empty()) << GetParam().yaml << " was accepted";
  EXPECT_NE(message.find(GetParam().key), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(
    BadValues, GaitParametersRejects,
    ::testing::Values(BadCase{"footsteps: {steps: 0}", "footsteps.steps"},
                      BadCase{"footsteps: {steps: 3.5}", "footsteps.steps"},
                      BadCase{"footsteps: {step_length: -0.1}", "footsteps.step_length"},
                      BadCase{"footsteps: {lateral_spacing: -0.2}", "footsteps.lateral_spacing"},
                      BadCase{"footsteps: {first_swing: middle}", "footsteps.first_swing"},
                      BadCase{"footsteps: {stride: 0.4}", "footsteps.stride"},
                      BadCase{"timing: {single_support: 0}", "timing.single_support"},
                      BadCase{"timing: {double_support: 0.3005}", "timing.double_support"},
                      BadCase{"timing: {single_support: fast}", "timing.single_support"},
                      BadCase{"timing: {sample_rate: .nan}", "timing.sample_rate"},
                      BadCase{"com: {lowering: -0.01}", "com.lowering"},
                      BadCase{"com: {heel_x: -0.06}", "com.heel_x"},
                      BadCase{"com: {toe_x: 0.30}", "com.toe_x"},
                      BadCase{"com: {inward_y: 0.07}", "com.inward_y"},
                      BadCase{"swing: {clearance: 0}", "swing.clearance"},
                      BadCase{"swing: {lift_peak: 0.95}", "swing.lift_peak"},
                      BadCase{"sole: {x_max: -0.1}", "sole.x_max"},
                      BadCase{"ik: {max_iterations: 0}", "ik.max_iterations"},
                      BadCase{"ik: {stride: 0}", "ik.stride"},
                      BadCase{"ik: {stride: 2.5}", "ik.stride"},
                      BadCase{"swing: [1, 2]", "swing"},
                      BadCase{"unknown_section: {a: 1}", "unknown_section.a"}),
    // Test names from the case index and its key (ctest shows them instead of a byte dump).
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      std::string name = std::to_string(param_info.index) + "_" + param_info.param.key;
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

TEST(GaitParameters, RejectsMalformedYamlAndMissingFile) {
  EXPECT_FALSE(rejection("footsteps: {steps: [").empty());
  EXPECT_THROW(loadGaitParameters("/nonexistent/gait.yaml"), std::runtime_error);
}

}  // namespace
}  // namespace exorehab::gait
