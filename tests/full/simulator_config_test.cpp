// configs/simulator.yaml <-> sim::SimulatorConfig: the shipped file is the built-in defaults,
// the writer round-trips, bad keys and values are refused naming the key; and a push read from
// YAML acts on the plant as physics says (momentum change of the whole body = F dt).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "exorehab/io/simulator_config.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulator.hpp"

namespace {

using exorehab::io::parseSimulatorConfig;
using exorehab::sim::SimulatorConfig;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void expectSame(const SimulatorConfig& a, const SimulatorConfig& b) {
  EXPECT_EQ(a.control_period, b.control_period);
  EXPECT_EQ(a.noise.joint_position, b.noise.joint_position);
  EXPECT_EQ(a.noise.joint_velocity, b.noise.joint_velocity);
  EXPECT_EQ(a.noise.imu_orientation, b.noise.imu_orientation);
  EXPECT_EQ(a.noise.imu_angular_velocity, b.noise.imu_angular_velocity);
  EXPECT_EQ(a.noise.imu_linear_acceleration, b.noise.imu_linear_acceleration);
  EXPECT_EQ(a.noise.force, b.noise.force);
  EXPECT_EQ(a.noise.torque, b.noise.torque);
  EXPECT_EQ(a.noise.joint_torque, b.noise.joint_torque);
  EXPECT_EQ(a.noise.seed, b.noise.seed);
  EXPECT_EQ(a.practitioner.enabled, b.practitioner.enabled);
  EXPECT_EQ(a.practitioner.stiffness, b.practitioner.stiffness);
  EXPECT_EQ(a.practitioner.damping, b.practitioner.damping);
  EXPECT_EQ(a.practitioner.force_cap, b.practitioner.force_cap);
  EXPECT_EQ(a.practitioner.mode, b.practitioner.mode);
  EXPECT_EQ(a.practitioner.tilt_threshold_deg, b.practitioner.tilt_threshold_deg);
  EXPECT_EQ(a.practitioner.dcm_margin, b.practitioner.dcm_margin);
  EXPECT_EQ(a.patient.stiffness, b.patient.stiffness);
  EXPECT_EQ(a.patient.damping, b.patient.damping);
  EXPECT_EQ(a.patient.torque_limit, b.patient.torque_limit);
  EXPECT_EQ(a.patient.behaviour, b.patient.behaviour);
  EXPECT_EQ(a.patient.reaction_delay, b.patient.reaction_delay);
  EXPECT_EQ(a.patient.effort_variation, b.patient.effort_variation);
  EXPECT_EQ(a.patient.effort_ramp, b.patient.effort_ramp);
  EXPECT_EQ(a.patient.effort_walk_std, b.patient.effort_walk_std);
  EXPECT_EQ(a.patient.sideways_torque, b.patient.sideways_torque);
  EXPECT_EQ(a.patient.lift_torque, b.patient.lift_torque);
  EXPECT_EQ(a.patient.adaptive_gain, b.patient.adaptive_gain);
  EXPECT_EQ(a.patient.adaptive_time, b.patient.adaptive_time);
  EXPECT_EQ(a.fall.pelvis_height_ratio, b.fall.pelvis_height_ratio);
  EXPECT_EQ(a.fall.pelvis_tilt_deg, b.fall.pelvis_tilt_deg);
  ASSERT_EQ(a.pushes.size(), b.pushes.size());
  for (std::size_t i = 0; i < a.pushes.size(); ++i) {
    EXPECT_EQ(a.pushes[i].start_time, b.pushes[i].start_time);
    EXPECT_EQ(a.pushes[i].duration, b.pushes[i].duration);
    EXPECT_EQ(a.pushes[i].force, b.pushes[i].force);
  }
  EXPECT_TRUE(a.faults == b.faults) << "faults differ";
}

// The fields expectSame() compares, in the structs' order: a field added to a struct changes its
// size, and this test then fails until the field is added here, to expectSame(), to the YAML
// reader and writer and to configs/simulator.yaml.
struct SensorNoiseFields {
  double joint_position, joint_velocity, imu_orientation, imu_angular_velocity,
      imu_linear_acceleration, force, torque, joint_torque;
  std::uint64_t seed;
};
struct PractitionerFields {
  bool enabled;
  exorehab::sim::PractitionerMode mode;
  double stiffness, damping, force_cap, tilt_threshold_deg, dcm_margin;
};
struct PatientFields {
  double stiffness, damping;
  std::array<double, 6> torque_limit;
  exorehab::sim::PatientBehaviour behaviour;
  double reaction_delay;
  exorehab::sim::EffortVariation effort_variation;
  double effort_ramp, effort_walk_std, sideways_torque, lift_torque, adaptive_gain, adaptive_time;
};
struct FallFields {
  double pelvis_height_ratio, pelvis_tilt_deg;
};

// The faults' structs compare with a defaulted operator== (every field); their sizes are pinned
// here so that a new field shows up in this test, the YAML reader and writer and the shipped file.
struct WindowFields {
  double start_time, duration;
};
struct SensorFaultFields {
  int side;
  WindowFields dropout;
  double bias;
  exorehab::sim::FaultAxis bias_axis;
  double bias_start, drift;
  exorehab::sim::FaultAxis drift_axis;
  double drift_start;
  int encoder_joint;
  exorehab::sim::EncoderFaultMode encoder_mode;
  double encoder_noise;
  WindowFields encoder_window;
  exorehab::sim::SensorGroup nan_group;
  WindowFields nan_window;
  int latency_ticks;
  double drop_probability;
};
struct ActuatorFaultFields {
  int limit_joint;
  double fraction;
  int loss_joint;
  WindowFields loss;
};
struct GroundFaultFields {
  double pitch, roll, height, x, y, length, width;
};
struct FaultFields {
  SensorFaultFields sensors;
  ActuatorFaultFields actuators;
  GroundFaultFields ground;
};

TEST(SimulatorConfig, ShippedYamlEqualsStructDefaults) {
  const std::string text = readFile(exorehab::io::defaultSimulatorConfigPath());
  ASSERT_FALSE(text.empty());
  expectSame(parseSimulatorConfig(text), SimulatorConfig{});
  EXPECT_EQ(sizeof(exorehab::sim::SensorNoise), sizeof(SensorNoiseFields));
  EXPECT_EQ(sizeof(exorehab::sim::FallCriteria), sizeof(FallFields));
  EXPECT_EQ(sizeof(exorehab::sim::PractitionerHelp), sizeof(PractitionerFields));
  EXPECT_EQ(sizeof(exorehab::sim::SimulatedPatientGains), sizeof(PatientFields));
  EXPECT_EQ(sizeof(exorehab::sim::SensorFaults), sizeof(SensorFaultFields));
  EXPECT_EQ(sizeof(exorehab::sim::ActuatorFaults), sizeof(ActuatorFaultFields));
  EXPECT_EQ(sizeof(exorehab::sim::GroundFaults), sizeof(GroundFaultFields));
  EXPECT_EQ(sizeof(SimulatorConfig), sizeof(double) + sizeof(SensorNoiseFields) +
                                         sizeof(PractitionerFields) + sizeof(PatientFields) +
                                         sizeof(std::vector<exorehab::sim::Push>) +
                                         sizeof(FallFields) + sizeof(FaultFields));
}

TEST(SimulatorConfig, YamlWriterRoundTripsWithPushes) {
  const SimulatorConfig c = parseSimulatorConfig(
      "noise: {force: 0.1, seed: 7}\n"
      "practitioner: {enabled: true, force_cap: 12.5}\n"
      "pushes:\n"
      "  - {start_time: 2.5, duration: 0.1, force: [0, 80, 0]}\n"
      "  - {start_time: 4, duration: 0.2, force: [-30, 0, 0.5]}\n");
  EXPECT_EQ(c.noise.force, 0.1);
  EXPECT_EQ(c.noise.seed, 7u);
  EXPECT_TRUE(c.practitioner.enabled);
  ASSERT_EQ(c.pushes.size(), 2u);
  EXPECT_EQ(c.pushes[1].force.x(), -30.0);
  EXPECT_EQ(c.noise.torque, SimulatorConfig{}.noise.torque) << "absent keys keep the default";
  expectSame(parseSimulatorConfig(exorehab::io::simulatorConfigToYaml(c)), c);
  expectSame(parseSimulatorConfig(exorehab::io::simulatorConfigToYaml(SimulatorConfig{})),
             SimulatorConfig{});
}

// Every patient and practitioner field away from its default, with values that need all 17
// digits, comes back exactly.
TEST(SimulatorConfig, YamlWriterRoundTripsThePatientAndPractitioner) {
  SimulatorConfig c;
  c.practitioner.mode = exorehab::sim::PractitionerMode::nominal_path;
  c.practitioner.tilt_threshold_deg = 7.0 / 3.0;
  c.practitioner.dcm_margin = 0.1 / 3.0;
  c.patient.torque_limit = {1.0 / 3.0, 2.0, 3.5, 4.0, 5.0 / 7.0, 6.0};
  c.patient.behaviour = exorehab::sim::PatientBehaviour::adaptive;
  c.patient.reaction_delay = 0.15;
  c.patient.effort_variation = exorehab::sim::EffortVariation::random_walk;
  c.patient.effort_ramp = -0.4 / 3.0;
  c.patient.effort_walk_std = 0.3;
  c.patient.sideways_torque = -2.0 / 3.0;
  c.patient.lift_torque = 1.25;
  c.patient.adaptive_gain = 2.0 / 3.0;
  c.patient.adaptive_time = 0.05;
  const std::string text = exorehab::io::simulatorConfigToYaml(c);
  expectSame(parseSimulatorConfig(text), c);
  EXPECT_NE(text.find("mode: nominal_path"), std::string::npos) << text;
  EXPECT_NE(text.find("effort_variation: random_walk"), std::string::npos) << text;
  EXPECT_NE(text.find("  torque_limit:\n    hip_flexion: "), std::string::npos) << text;
  c.patient.effort_variation = exorehab::sim::EffortVariation::ramp;
  expectSame(parseSimulatorConfig(exorehab::io::simulatorConfigToYaml(c)), c);
}

// Every fault away from its default, with values that need all 17 digits, comes back exactly.
TEST(SimulatorConfig, YamlWriterRoundTripsTheFaults) {
  SimulatorConfig c;
  auto& s = c.faults.sensors;
  s.force_dropout = {1, {1.0 / 3.0, 0.2}};
  s.imu_bias = {0.05 / 3.0, exorehab::sim::FaultAxis::y, 2.5};
  s.imu_drift = {-0.002, exorehab::sim::FaultAxis::z, 1.0};
  s.encoder = {7, exorehab::sim::EncoderFaultMode::noisy, 0.02, {3.0, 0.5}};
  s.nan_burst = {exorehab::sim::SensorGroup::joints, {4.0, 0.01}};
  s.latency_ticks = 2;
  s.drop_probability = 0.1 / 3.0;
  c.faults.actuators.torque_limit = {9, 0.5};
  c.faults.actuators.torque_loss = {2, {1.5, 0.02}};
  c.faults.ground.slope_pitch_deg = -2.0 / 3.0;
  c.faults.ground.slope_roll_deg = 1.5;
  c.faults.ground.bump = {0.015, 1.2, 0.1, 0.25, 0.12};
  const std::string text = exorehab::io::simulatorConfigToYaml(c);
  expectSame(parseSimulatorConfig(text), c);
  EXPECT_NE(text.find("joint: right_hip_abduction"), std::string::npos) << text;
  EXPECT_NE(text.find("side: right"), std::string::npos) << text;
  // One key set from KEY=VALUE, as `exorehab walk --fault` does.
  const SimulatorConfig one = exorehab::io::withSimulatorSetting(
      SimulatorConfig{}, "faults.sensors.encoder.joint=left_knee");
  EXPECT_EQ(one.faults.sensors.encoder.joint, 3);
  EXPECT_TRUE(one.faults.actuators == SimulatorConfig{}.faults.actuators);
  const SimulatorConfig again = exorehab::io::withSimulatorSetting(c, "noise.force=0.5");
  EXPECT_EQ(again.noise.force, 0.5);
  EXPECT_TRUE(again.faults == c.faults) << "the rest kept";
}

TEST(SimulatorConfig, RejectsBadFaultKeysNamingTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"faults: {sensors: {latency_ticks: 4}}", "faults.sensors.latency_ticks"},
      {"faults: {sensors: {latency_ticks: 1.5}}", "faults.sensors.latency_ticks"},
      {"faults: {sensors: {drop_probability: 1.2}}", "faults.sensors.drop_probability"},
      {"faults: {sensors: {force_dropout: {side: middle}}}", "none, left, right"},
      {"faults: {sensors: {force_dropout: {duration: -1}}}",
       "faults.sensors.force_dropout.duration"},
      {"faults: {sensors: {imu_bias: {axis: w}}}", "faults.sensors.imu_bias.axis"},
      {"faults: {sensors: {imu_bias: {angle: 3}}}", "faults.sensors.imu_bias.angle"},
      {"faults: {sensors: {imu_drift: {rate: abc}}}", "faults.sensors.imu_drift.rate"},
      {"faults: {sensors: {encoder: {joint: left_elbow}}}", "faults.sensors.encoder.joint"},
      {"faults: {sensors: {encoder: {mode: broken}}}", "stuck or noisy"},
      {"faults: {sensors: {nan_burst: {group: legs}}}", "all, joints, imu or force"},
      {"faults: {sensors: {gps: 1}}", "faults.sensors.gps"},
      {"faults: {actuators: {torque_limit: {fraction: 1.5}}}",
       "faults.actuators.torque_limit.fraction"},
      {"faults: {actuators: {torque_loss: {joint: knee}}}", "faults.actuators.torque_loss.joint"},
      {"faults: {ground: {slope_pitch_deg: 11}}", "faults.ground.slope_pitch_deg"},
      {"faults: {ground: {bump: {height: 0.2}}}", "faults.ground.bump.height"},
      {"faults: {ground: {bump: {width: 0}}}", "faults.ground.bump.width"},
  };
  for (const auto& [yaml, name] : cases) {
    try {
      (void)parseSimulatorConfig(yaml);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << yaml << " -> " << e.what();
    }
  }
  for (const auto& [setting, name] : std::initializer_list<std::pair<const char*, const char*>>{
           {"faults.sensors.latency=1", "faults.sensors.latency"},
           {"faults.sensors.latency_ticks", "expected KEY=VALUE"},
           {"faults.sensors.latency_ticks=", "faults.sensors.latency_ticks"},
           {"control_period.x=1", "control_period.x"},
           {"faults.sensors.latency_ticks=[1", "faults.sensors.latency_ticks"}}) {
    try {
      (void)exorehab::io::withSimulatorSetting(SimulatorConfig{}, setting);
      ADD_FAILURE() << "accepted: " << setting;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos)
          << setting << " -> " << e.what();
    }
  }
}

TEST(SimulatorConfig, TorqueLimitIsOneNumberOrAMapPerJoint) {
  const SimulatorConfig all = parseSimulatorConfig("patient: {torque_limit: 25}");
  for (const double cap : all.patient.torque_limit) EXPECT_EQ(cap, 25.0);
  const SimulatorConfig some =
      parseSimulatorConfig("patient: {torque_limit: {knee: 12, ankle_inversion: 3}}");
  const std::array<double, 6> expected{40.0, 40.0, 40.0, 12.0, 40.0, 3.0};
  EXPECT_EQ(some.patient.torque_limit, expected) << "absent joints keep the default";
  const SimulatorConfig words = parseSimulatorConfig(
      "patient: {behaviour: adaptive, effort_variation: ramp}\n"
      "practitioner: {mode: nominal_path}\n");
  EXPECT_EQ(words.patient.behaviour, exorehab::sim::PatientBehaviour::adaptive);
  EXPECT_EQ(words.patient.effort_variation, exorehab::sim::EffortVariation::ramp);
  EXPECT_EQ(words.practitioner.mode, exorehab::sim::PractitionerMode::nominal_path);
}

TEST(SimulatorConfig, RejectsBadKeysAndValuesNamingTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"noise: {forse: 1}", "noise.forse"},
      {"noise: {force: -1}", "noise.force"},
      {"noise: {force: abc}", "noise.force"},
      {"noise: {seed: 1.5}", "noise.seed"},
      {"noise: {seed: -2}", "noise.seed"},
      {"control_period: 0", "control_period"},
      {"fall: {pelvis_height_ratio: 1.5}", "fall.pelvis_height_ratio"},
      {"practitioner: {enabled: maybe}", "practitioner.enabled"},
      {"practitioner: {force_cap: 0}", "practitioner.force_cap"},
      {"pushes: {start_time: 1}", "pushes"},
      {"pushes: [{start_time: 1, duration: 0.1}]", "pushes[0]"},
      {"pushes: [{start_time: 1, duration: 0, force: [1, 0, 0]}]", "pushes[0].duration"},
      {"pushes: [{start_time: 1, duration: 0.1, force: [1, 0]}]", "pushes[0].force"},
      {"pushes: [{start: 1, force: [1, 0, 0]}]", "pushes[0].start"},
      {"noise:", "noise"},
      {"patient: {torque_limit: -1}", "patient.torque_limit"},
      {"patient: {torque_limit: {knee: 2000}}", "patient.torque_limit.knee"},
      {"patient: {torque_limit: {ankle: 10}}", "patient.torque_limit.ankle"},
      {"patient: {torque_limit: [1, 2]}", "patient.torque_limit"},
      {"patient: {behaviour: stubborn}", "insistent or adaptive"},
      {"patient: {behaviour: stubborn}", "patient.behaviour"},
      {"patient: {effort_variation: sine}", "constant, ramp or random_walk"},
      {"patient: {reaction_delay: -0.1}", "patient.reaction_delay"},
      {"patient: {reaction_delay: 2}", "patient.reaction_delay"},
      {"patient: {effort_ramp: 3}", "patient.effort_ramp"},
      {"patient: {effort_walk_std: -1}", "patient.effort_walk_std"},
      {"patient: {sideways_torque: 1e4}", "patient.sideways_torque"},
      {"patient: {lift_torque: abc}", "patient.lift_torque"},
      {"patient: {adaptive_gain: -1}", "patient.adaptive_gain"},
      {"patient: {adaptive_time: 11}", "patient.adaptive_time"},
      {"practitioner: {mode: always}", "tipping or nominal_path"},
      {"practitioner: {tilt_threshold_deg: 91}", "practitioner.tilt_threshold_deg"},
      {"practitioner: {dcm_margin: -0.01}", "practitioner.dcm_margin"},
      {"[1, 2]", "expected a YAML map"},
      {"noise: {force: [1", "malformed YAML"},
  };
  for (const auto& [yaml, name] : cases) {
    try {
      (void)parseSimulatorConfig(yaml);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << yaml << " -> " << e.what();
    }
  }
  EXPECT_THROW(exorehab::io::loadSimulatorConfig("/nonexistent/simulator.yaml"),
               std::invalid_argument);
}

// A push read from YAML: over its duration the whole body's horizontal momentum grows by
// F dt beyond what the (unchanged) ground reaction gives. Compared with the same standing
// plant without the push, while both are still upright.
TEST(SimulatorConfig, PushFromYamlChangesMomentumByItsImpulse) {
  exorehab::model::ModelParameters parameters;
  const Eigen::VectorXd q0 = exorehab::model::standingConfiguration(parameters);
  SimulatorConfig quiet = parseSimulatorConfig("noise: {joint_position: 0, joint_velocity: 0}\n");
  SimulatorConfig pushed = quiet;
  pushed.pushes =
      parseSimulatorConfig("pushes: [{start_time: 0.2, duration: 0.05, force: [0, 0, 0]}]").pushes;
  pushed.pushes[0].force = Eigen::Vector3d(0.0, 40.0, 0.0);
  exorehab::sim::Simulator a(parameters, quiet);
  exorehab::sim::Simulator b(parameters, pushed);
  a.reset(q0, Eigen::VectorXd::Zero(18));
  b.reset(q0, Eigen::VectorXd::Zero(18));
  double mass = 0.0;
  const mjModel& m = a.mujocoModel();
  for (int i = 0; i < m.nbody; ++i) mass += m.body_mass[i];
  // No torques at all: both collapse the same way; the push adds its impulse laterally.
  for (int i = 0; i < 200; ++i) {
    a.step();
    b.step();
  }
  const double before = b.truth().com_velocity.y() - a.truth().com_velocity.y();
  for (int i = 0; i < 50; ++i) {
    a.step();
    b.step();
  }
  const double after = b.truth().com_velocity.y() - a.truth().com_velocity.y();
  const double expected = 40.0 * 0.05 / mass;  // [m/s]
  EXPECT_NEAR(before, 0.0, 1e-9);
  // Friction at the soles resists part of it once the feet load differently: within 30 %.
  EXPECT_NEAR(after, expected, 0.3 * expected);
  EXPECT_GT(after, 0.5 * expected);
}

}  // namespace
