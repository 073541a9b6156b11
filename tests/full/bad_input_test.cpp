// Regression tests of the fuzz targets' findings (fuzz/, README "Bad input"): each input the
// fuzzer (or the review of a reader) found mishandled is rejected with std::invalid_argument and
// a message naming what is wrong, and the well-formed inputs next to it are still accepted.
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>

#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/io/controller_config.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/io/simulator_config.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab {
namespace {

/// The message of the std::invalid_argument that `read` throws ("" when it throws nothing).
template <class Read>
std::string rejection(Read&& read) {
  try {
    read();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

sim::PaceProfile paceTable(const std::string& text) {
  std::istringstream rows(text);
  return sim::parsePaceTable(rows, "pace.csv");
}

// Found by review while writing fuzz_pace: rows were read with `>>`, which stops at the first
// character that is not part of a number, so "0.5,0.8abc" was taken as ratio 0.8.
TEST(BadInput, PaceRowWithTrailingCharactersIsRejectedNamingTheLine) {
  const std::string message = rejection([] { paceTable("time_s,ratio\n0,1\n0.5,0.8abc\n"); });
  EXPECT_NE(message.find("pace.csv:3"), std::string::npos) << message;
  EXPECT_NE(message.find("0.8abc"), std::string::npos) << message;
  EXPECT_NE(rejection([] { paceTable("time_s,ratio\n0,1,2\n"); }).find("time_s,ratio"),
            std::string::npos);
  EXPECT_NE(rejection([] { paceTable("time_s,ratio\n0;1\n"); }), "");
}

TEST(BadInput, PaceTableKeepsItsWellFormedRows) {
  // CRLF line ends and empty lines are fine; the values are read exactly.
  const sim::PaceProfile pace = paceTable("time_s,ratio\r\n0,1\r\n\r\n0.25,0.5\r\n");
  ASSERT_EQ(pace.table_time.size(), 2u);
  EXPECT_EQ(pace.table_time[1], 0.25);
  EXPECT_EQ(pace.table_ratio[1], 0.5);
  EXPECT_EQ(pace.ratioAt(0.125), 0.75);  // linear in between: (1 + 0.5) / 2
  EXPECT_NE(rejection([] { paceTable("time_s,ratio\n"); }).find("no row"), std::string::npos);
  EXPECT_NE(rejection([] { paceTable("time_s,ratio\n0,1\n0,2\n"); }).find("increase"),
            std::string::npos);
  EXPECT_NE(rejection([] { paceTable("time_s,ratio\n0,0\n"); }).find("ratio must be > 0"),
            std::string::npos);
}

/// Every YAML reader of the project, over its defaults.
void readEveryYaml(const std::string& text, const char* reader) {
  const std::string name = reader;
  if (name == "controller") io::parseControllerConfig(text);
  if (name == "simulator") io::parseSimulatorConfig(text);
  if (name == "gait") gait::parseGaitParameters(text);
  if (name == "campaign") campaign::parseCampaignSpec(text);
  if (name == "model") {
    model::ModelParameters parameters;
    io::applyModelYaml(text, parameters);
  }
}

// Found by fuzz_simulator_yaml: a map key that is not a scalar ("?\n: :\n", an explicit empty
// key) escaped as yaml-cpp's TypedBadConversion instead of a message; every reader read its
// keys with as<std::string>(), so all five are checked, at the top and nested.
TEST(BadInput, YamlKeyThatIsNotANameIsRejectedByEveryReader) {
  const char* documents[] = {
      "?\n: :\n",          // the fuzzer's input: an empty key
      "? [a, b]\n: 1\n",   // a list as a key
      "{? {x: 1} : 2}\n",  // a map as a key
  };
  for (const char* reader : {"controller", "simulator", "gait", "campaign", "model"}) {
    for (const char* text : documents) {
      const std::string message = rejection([&] { readEveryYaml(text, reader); });
      EXPECT_NE(message.find("a key must be a name"), std::string::npos)
          << reader << " on '" << text << "': '" << message << "'";
    }
  }
  // Nested, the message names the map the key is in.
  const std::string nested =
      rejection([] { readEveryYaml("patient:\n  ? [x]\n  : 1\n", "model"); });
  EXPECT_NE(nested.find("patient"), std::string::npos) << nested;
  const std::string pushes =
      rejection([] { readEveryYaml("pushes:\n  - {? [t] : 1, duration: 0.1}\n", "simulator"); });
  EXPECT_NE(pushes.find("pushes[0]"), std::string::npos) << pushes;
  const std::string distribution =
      rejection([] { readEveryYaml("patient:\n  mass: {? [u] : [60, 90]}\n", "campaign"); });
  EXPECT_NE(distribution.find("patient.mass"), std::string::npos) << distribution;
  // Ordinary keys still read.
  EXPECT_EQ(rejection([] { readEveryYaml("patient:\n  mass: 80\n", "model"); }), "");
}

TEST(BadInput, GaitOverrideNamesTheKeyOrTheForm) {
  gait::GaitParameters parameters;
  EXPECT_NE(rejection([&] {
              gait::applyGaitOverride("swing.clearance", parameters);
            }).find("--set expects key=value"),
            std::string::npos);
  EXPECT_NE(rejection([&] {
              gait::applyGaitOverride("swing.clearance=4cm", parameters);
            }).find("swing.clearance"),
            std::string::npos);
  EXPECT_NE(rejection([&] {
              gait::applyGaitOverride("footsteps.first_swing=up", parameters);
            }).find("'left' or 'right'"),
            std::string::npos);
  gait::applyGaitOverride("footsteps.first_swing=right", parameters);
  EXPECT_EQ(parameters.footsteps.first_swing, gait::SupportSide::right);
}

}  // namespace
}  // namespace exorehab
