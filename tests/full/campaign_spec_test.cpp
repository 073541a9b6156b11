// Campaign specs: validation messages, case draws as a pure function of (spec, seed, index),
// the draws' distributions, shards, and the Wilson interval against published values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "exorehab/campaign/campaign_results.hpp"
#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/io/controller_config.hpp"

namespace exorehab::campaign {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseCampaignSpec(yaml);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(CampaignSpec, RefusesBadInputNamingTheKey) {
  EXPECT_NE(errorOf("cases: 10\nbogus: 1\n").find("unknown key 'bogus'"), std::string::npos);
  EXPECT_NE(errorOf("patient: {weight: 3}\n").find("unknown key 'patient.weight'"),
            std::string::npos);
  EXPECT_NE(errorOf("patient: {mass: {uniform: [90, 60]}}\n").find("'patient.mass.uniform'"),
            std::string::npos);
  EXPECT_NE(errorOf("patient: {mass: {uniform: [60]}}\n").find("[low, high]"), std::string::npos);
  EXPECT_NE(errorOf("patient: {mass: 500}\n").find("'patient.mass'"), std::string::npos);
  EXPECT_NE(errorOf("patient: {mass: heavy}\n").find("'patient.mass'"), std::string::npos);
  EXPECT_NE(errorOf("patient: {behaviour: lazy}\n").find("insistent, adaptive"), std::string::npos);
  EXPECT_NE(errorOf("patient: {behaviour: {uniform: [1, 2]}}\n").find("cannot be uniform"),
            std::string::npos);
  EXPECT_NE(errorOf("patient: {mass: {choice: []}}\n").find("non-empty"), std::string::npos);
  EXPECT_NE(errorOf("patient: {mass: {normal: [70, 5]}}\n").find("unknown distribution 'normal'"),
            std::string::npos);
  EXPECT_NE(errorOf("cases: 2.5\n").find("'cases'"), std::string::npos);
  EXPECT_NE(errorOf("cases: 0\n").find("'cases'"), std::string::npos);
  EXPECT_NE(errorOf("strategies: [op, xx]\n").find("op or tr"), std::string::npos);
  EXPECT_NE(errorOf("strategies: [op, op]\n").find("twice"), std::string::npos);
  EXPECT_NE(errorOf("steps: 3\npush: {step: 3}\n").find("'push.step'"), std::string::npos);
  EXPECT_NE(errorOf("push: {step: 1.5}\n").find("whole number"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2]\n").find("expected a YAML map"), std::string::npos);
  EXPECT_NE(errorOf("patient:\n  mass:\n").find("'patient.mass' has no value"), std::string::npos);
  EXPECT_EQ(errorOf("cases: 3\npatient: {mass: {uniform: [60, 90]}}\n"), "");
}

// Every spec shipped under configs/campaigns/ loads (README names each), and its name is its
// file's: a key renamed in the loader cannot leave a committed campaign that no longer runs.
TEST(CampaignSpec, EveryShippedSpecLoads) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(io::defaultControllerConfigPath()).parent_path() / "campaigns";
  int specs = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    CampaignSpec spec;
    ASSERT_NO_THROW(spec = loadCampaignSpec(entry.path().string())) << entry.path();
    EXPECT_EQ(spec.name, entry.path().stem().string()) << entry.path();
    ++specs;
  }
  EXPECT_GE(specs, 5) << dir;  // smoke, patients, robustness, faults, segment_corner
}

TEST(CampaignSpec, DumpParsesBackToTheSameSpec) {
  const CampaignSpec spec = parseCampaignSpec(
      "name: t\ncases: 40\nseed: 9\nsteps: 4\nstrategies: [tr]\n"
      "patient: {mass: {uniform: [60, 90]}, behaviour: {choice: [adaptive, insistent]},\n"
      "  effort: {choice: [0.5, 1.25]}}\npush: {probability: 0.5, step: {uniform: [1, 3]}}\n");
  const std::string text = campaignSpecToYaml(spec);
  const CampaignSpec again = parseCampaignSpec(text);
  EXPECT_EQ(campaignSpecToYaml(again), text);
  for (int i = 0; i < spec.cases; ++i) {
    EXPECT_EQ(drawCase(spec, i).mass, drawCase(again, i).mass);
    EXPECT_EQ(drawCase(spec, i).efforts, drawCase(again, i).efforts);
  }
}

// A fuzz finding: a name holding 0xFF and NUL was accepted and written back as bytes that did
// not read back. Texts are printable UTF-8, and the dump quotes them.
TEST(CampaignSpec, TextsArePrintableAndQuotedInTheDump) {
  const std::string fuzzed = std::string("name: a\xff") + '\0' + "b\n";
  EXPECT_NE(errorOf(fuzzed).find("'name': expected printable UTF-8 text"), std::string::npos);
  EXPECT_NE(errorOf("name: \"a\\tb\"\n").find("a control character at byte 1"), std::string::npos);
  EXPECT_NE(errorOf("name: \xc0\xaf\n").find("malformed UTF-8 at byte 0"), std::string::npos);
  EXPECT_NE(errorOf("name: \xed\xa0\x80\n").find("malformed UTF-8"), std::string::npos);
  EXPECT_NE(errorOf("configs: {gait: \"x\\u0001\"}\n").find("'configs.gait'"), std::string::npos);
  // Texts YAML gives meaning to, and a non-ASCII one, survive the dump.
  const std::string name = "a: \"b\" \\ #c [d] \xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80";
  CampaignSpec spec = parseCampaignSpec("cases: 3\n");
  spec.name = name;
  spec.gait_config = "dir #1/gait: x.yaml";
  const CampaignSpec again = parseCampaignSpec(campaignSpecToYaml(spec));
  EXPECT_EQ(again.name, name);
  EXPECT_EQ(again.gait_config, spec.gait_config);
  EXPECT_EQ(campaignSpecToYaml(again), campaignSpecToYaml(spec));
}

TEST(CampaignSpec, CaseIsAPureFunctionOfSpecSeedAndIndex) {
  const std::string yaml =
      "cases: 200\nseed: 5\npatient: {mass: {uniform: [60, 90]}, effort: {uniform: [0.5, 1.5]}}\n"
      "mismatch: {probability: 0.5, mass: {uniform: [-0.1, 0.1]}}\n";
  const CampaignSpec spec = parseCampaignSpec(yaml);
  // Drawing in another order, or a spec with one more key, leaves every case as it was.
  const CampaignSpec more = parseCampaignSpec(yaml + "ground: {friction: {uniform: [0.5, 1]}}\n");
  for (int i = spec.cases - 1; i >= 0; --i) {
    const CampaignCase a = drawCase(spec, i), b = drawCase(more, i);
    EXPECT_EQ(a.mass, b.mass);
    EXPECT_EQ(a.efforts, b.efforts);
    EXPECT_EQ(a.plant_mass, b.plant_mass);
    EXPECT_EQ(a.noise_seed, b.noise_seed);
  }
  // Another seed draws other cases.
  const CampaignSpec other = parseCampaignSpec(yaml + "seed: 6\n");
  int equal = 0;
  for (int i = 0; i < spec.cases; ++i) equal += drawCase(spec, i).mass == drawCase(other, i).mass;
  EXPECT_EQ(equal, 0);
}

TEST(CampaignSpec, DrawsFollowTheirDistributions) {
  const CampaignSpec spec = parseCampaignSpec(
      "cases: 4000\nsteps: 2\npatient: {mass: {uniform: [60, 90]},\n"
      "  behaviour: {choice: [insistent, adaptive]}}\n"
      "mismatch: {probability: 0.25, mass: 0.1}\npush: {probability: 0.5, step: {uniform: [0, "
      "1]}}\n");
  double sum = 0, low = 1e9, high = -1e9;
  std::map<std::string, int> behaviours;
  int mismatched = 0, pushed = 0, step_one = 0;
  for (int i = 0; i < spec.cases; ++i) {
    const CampaignCase c = drawCase(spec, i);
    sum += c.mass;
    low = std::min(low, c.mass);
    high = std::max(high, c.mass);
    ++behaviours[c.behaviour];
    mismatched += c.mismatch;
    EXPECT_DOUBLE_EQ(c.plant_mass, c.mismatch ? c.mass * 1.1 : c.mass);
    pushed += c.pushed;
    step_one += c.pushed && c.push_step == 1;
  }
  const double n = spec.cases;
  // Uniform on [60, 90]: mean 75, standard error 30 / sqrt(12 n) ~ 0.14 kg.
  EXPECT_NEAR(sum / n, 75.0, 0.6);
  EXPECT_GE(low, 60.0);
  EXPECT_LE(high, 90.0);
  EXPECT_LT(low, 60.1);
  EXPECT_GT(high, 89.9);
  // Binomial shares within about 4 standard errors.
  EXPECT_NEAR(behaviours["adaptive"] / n, 0.5, 0.032);
  EXPECT_NEAR(mismatched / n, 0.25, 0.028);
  EXPECT_NEAR(pushed / n, 0.5, 0.032);
  EXPECT_NEAR(step_one / static_cast<double>(pushed), 0.5, 0.045);
}

// Fault families are off unless the spec draws them; drawn, every fault is a pure function of
// (spec, seed, index), each parameter within its range, and the other draws are unchanged.
TEST(CampaignSpec, FaultsAreOffByDefaultAndDrawnPurely) {
  const std::string base = "cases: 400\nseed: 4\nsteps: 3\npatient: {mass: {uniform: [60, 90]}}\n";
  const CampaignSpec plain = parseCampaignSpec(base);
  const CampaignSpec faulty =
      parseCampaignSpec(base +
                        "faults:\n  sensor: {probability: 0.5}\n  actuator: {probability: 0.5}\n"
                        "  ground: {probability: 0.5}\n  model: {probability: 0.5}\n");
  std::map<std::string, int> sensor_kinds;
  int actuators = 0, grounds = 0, models = 0;
  for (int i = 0; i < plain.cases; ++i) {
    const CampaignCase a = drawCase(plain, i), b = drawCase(faulty, i);
    EXPECT_EQ(a.sensor_fault, "none");
    EXPECT_EQ(a.actuator_fault, "none");
    EXPECT_EQ(a.ground_fault, "none");
    EXPECT_FALSE(a.model_fault);
    EXPECT_TRUE(a.faults == exorehab::sim::SimulatorFaults{});
    EXPECT_EQ(a.mass, b.mass) << "the faults' draws leave the others alone";
    EXPECT_EQ(a.noise_seed, b.noise_seed);
    const CampaignCase again = drawCase(faulty, i);
    EXPECT_TRUE(again.faults == b.faults);
    EXPECT_EQ(again.sensor_fault, b.sensor_fault);
    ++sensor_kinds[b.sensor_fault];
    const exorehab::sim::SensorFaults& s = b.faults.sensors;
    EXPECT_EQ(s.any(), b.sensor_fault != "none") << b.sensor_fault;
    if (b.sensor_fault == "latency") {
      EXPECT_GE(s.latency_ticks, 1);
      EXPECT_LE(s.latency_ticks, 3);
    }
    if (b.sensor_fault == "imu_bias") {
      EXPECT_LE(std::abs(s.imu_bias.angle), 0.05);
    }
    if (b.sensor_fault == "force_dropout") {
      EXPECT_GE(s.force_dropout.window.start_time, 1.0);
      EXPECT_LE(s.force_dropout.window.start_time, 4.0);
      EXPECT_GE(s.force_dropout.window.duration, 0.01);
    }
    actuators += b.actuator_fault != "none";
    if (b.actuator_fault == "torque_limit") {
      EXPECT_EQ(b.faults.actuators.torque_limit.fraction, 0.5);
    }
    grounds += b.ground_fault != "none";
    if (b.ground_fault == "slope") {
      EXPECT_LE(std::abs(b.faults.ground.slope_pitch_deg), 3.0);
    }
    if (b.ground_fault == "bump") {
      EXPECT_GE(b.faults.ground.bump.height, 0.01);
      EXPECT_LE(b.faults.ground.bump.height, 0.02);
    }
    models += b.model_fault;
    if (b.model_fault) {
      EXPECT_LE(std::abs(b.thigh_length_change), 0.05);
    }
  }
  const double n = plain.cases;
  // Binomial(400, 0.5) shares within 4 standard errors (0.1); 8 sensor kinds all drawn.
  EXPECT_NEAR((n - sensor_kinds["none"]) / n, 0.5, 0.1);
  EXPECT_EQ(sensor_kinds.size(), 9u);
  EXPECT_NEAR(actuators / n, 0.5, 0.1);
  EXPECT_NEAR(grounds / n, 0.5, 0.1);
  EXPECT_NEAR(models / n, 0.5, 0.1);
  // The dump parses back to the same spec, faults included.
  const std::string text = campaignSpecToYaml(faulty);
  EXPECT_NE(text.find("faults:\n  sensor:\n    probability: 0.5"), std::string::npos) << text;
  EXPECT_EQ(campaignSpecToYaml(parseCampaignSpec(text)), text);
}

TEST(CampaignSpec, RefusesBadFaultKeysNamingThem) {
  EXPECT_NE(errorOf("faults: {sensor: {kind: gps}}\n").find("'faults.sensor.kind'"),
            std::string::npos);
  EXPECT_NE(errorOf("faults: {sensor: {probability: 2}}\n").find("'faults.sensor.probability'"),
            std::string::npos);
  EXPECT_NE(errorOf("faults: {bogus: 1}\n").find("unknown key 'faults.bogus'"), std::string::npos);
  EXPECT_NE(errorOf("faults: {sensor: {rate: 1}}\n").find("unknown key 'faults.sensor.rate'"),
            std::string::npos);
  EXPECT_NE(errorOf("faults: {actuator: {joint: left_elbow}}\n").find("left_knee"),
            std::string::npos);
  EXPECT_NE(errorOf("faults: {sensor: {latency_ticks: 4}}\n").find("faults.sensor.latency_ticks"),
            std::string::npos);
  EXPECT_NE(errorOf("steps: 3\nfaults: {ground: {bump_step: 3}}\n").find("faults.ground.bump_step"),
            std::string::npos);
  EXPECT_NE(errorOf("faults: {ground: {slope_pitch_deg: {uniform: [3, -3]}}}\n")
                .find("faults.ground.slope_pitch_deg.uniform"),
            std::string::npos);
}

TEST(CampaignSpec, PerCaseEffortIsOneEffortForEveryStep) {
  const CampaignSpec per_step =
      parseCampaignSpec("cases: 50\nsteps: 4\npatient: {effort: {uniform: [0.5, 1.5]}}\n");
  const CampaignSpec per_case = parseCampaignSpec(
      "cases: 50\nsteps: 4\npatient: {effort: {uniform: [0.5, 1.5]}, effort_draw: per_case}\n");
  int varied = 0;
  for (int i = 0; i < 50; ++i) {
    const std::vector<double> e = drawCase(per_case, i).efforts;
    ASSERT_EQ(e.size(), 4u);
    for (const double x : e) EXPECT_EQ(x, e[0]);
    EXPECT_EQ(e[0], drawCase(per_step, i).efforts[0]);  // the first step's draw, kept
    const std::vector<double> f = drawCase(per_step, i).efforts;
    varied += f[1] != f[0];
  }
  EXPECT_EQ(varied, 50);
}

TEST(CampaignSpec, ShardsPartitionTheCases) {
  for (const int shards : {1, 3, 7}) {
    std::set<int> seen;
    for (int s = 0; s < shards; ++s) {
      for (const int i : shardCases(20, s, shards)) {
        EXPECT_EQ(i % shards, s);
        EXPECT_TRUE(seen.insert(i).second) << "case " << i << " in two shards";
      }
    }
    EXPECT_EQ(seen.size(), 20u);
  }
  EXPECT_THROW(shardCases(20, 3, 3), std::invalid_argument);
  EXPECT_THROW(shardCases(20, 0, 0), std::invalid_argument);
}

TEST(CampaignSpec, EffortClassesAtTheirBounds) {
  EXPECT_STREQ(effortClass(0.89), "holding_back");
  EXPECT_STREQ(effortClass(0.9), "near_nominal");
  EXPECT_STREQ(effortClass(1.1), "near_nominal");
  EXPECT_STREQ(effortClass(1.11), "pushing");
}

// Published values of the 95 % Wilson score interval (e.g. Newcombe 1998, Table I).
TEST(CampaignResults, WilsonIntervalMatchesPublishedValues) {
  const auto check = [](int k, int n, double lo, double hi) {
    const auto ci = wilsonInterval(k, n);
    EXPECT_NEAR(ci[0], lo, 5e-5) << k << "/" << n;
    EXPECT_NEAR(ci[1], hi, 5e-5) << k << "/" << n;
  };
  check(81, 263, 0.2553, 0.3662);
  check(15, 148, 0.0624, 0.1605);
  check(0, 20, 0.0, 0.1611);
  check(1, 29, 0.0061, 0.1718);
  check(10, 10, 0.7225, 1.0);
  const auto none = wilsonInterval(0, 0);
  EXPECT_EQ(none[0], 0.0);
  EXPECT_EQ(none[1], 1.0);
}

TEST(CampaignResults, RecordRoundTripsThroughJson) {
  const CampaignSpec spec = parseCampaignSpec("cases: 3\n");
  CaseRecord record;
  record.index = 2;
  WalkOutcome w;
  w.strategy = control::Strategy::time_rescaling;
  w.outcome = "fell";
  w.steps_completed = 3;
  w.fall_reason = "pelvis_tilted";
  w.fall_time = 4.25;
  w.single_support_min = 0.1 / 3.0;
  w.max_cop_tracking_error = 0.0123456789012345;
  record.walks = {w};
  const CaseRecord back =
      caseRecordFromJson(Json::parse(caseRecordJson(record, drawCase(spec, 2)).dump()));
  ASSERT_EQ(back.walks.size(), 1u);
  EXPECT_EQ(back.index, 2);
  EXPECT_EQ(back.walks[0].strategy, control::Strategy::time_rescaling);
  EXPECT_EQ(back.walks[0].outcome, "fell");
  EXPECT_EQ(back.walks[0].single_support_min, w.single_support_min);
  EXPECT_EQ(back.walks[0].max_cop_tracking_error, w.max_cop_tracking_error);
  EXPECT_THROW(caseRecordFromJson(Json::parse("{\"case\": 1}")), std::invalid_argument);
}

}  // namespace
}  // namespace exorehab::campaign
