// Drawing one case of a campaign: every parameter from its own counter-based stream.
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/control/joint_names.hpp"

namespace exorehab::campaign {
namespace {

// The noise seed of a case keeps 31 bits: readable in any tool, positive in every integer type.
constexpr int kNoiseSeedShift = 33;

const Distribution& distribution(const CampaignSpec& spec, const std::string& key) {
  for (const auto& [name, d] : spec.parameters) {
    if (name == key) return d;
  }
  throw std::logic_error("campaign spec has no parameter '" + key + "'");
}

// Index in [0, n) from a uniform draw.
std::size_t pick(double u, std::size_t n) noexcept {
  return std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)));
}

bool isInteger(const std::string& key) {
  for (const CampaignParameter& p : campaignParameterTable()) {
    if (key == p.key) return p.integer;
  }
  return false;
}

// `stream` tells draws of one key apart within a case (e.g. the effort of each step).
double drawNumber(const CampaignSpec& spec, const std::string& key, int index,
                  const std::string& stream = "") {
  const Distribution& d = distribution(spec, key);
  CaseRandom random(spec.seed, static_cast<std::uint64_t>(index), key + stream);
  switch (d.kind) {
    case Distribution::Kind::fixed:
      return d.numbers.at(0);
    case Distribution::Kind::choice:
      return d.numbers.at(pick(random.uniform(), d.numbers.size()));
    case Distribution::Kind::uniform: {
      const double low = d.numbers.at(0), high = d.numbers.at(1);
      if (isInteger(key)) {
        return low + static_cast<double>(
                         pick(random.uniform(), static_cast<std::size_t>(high - low) + 1));
      }
      return low + (high - low) * random.uniform();
    }
  }
  return d.numbers.at(0);
}

std::string drawWord(const CampaignSpec& spec, const std::string& key, int index) {
  const Distribution& d = distribution(spec, key);
  CaseRandom random(spec.seed, static_cast<std::uint64_t>(index), key);
  if (d.kind == Distribution::Kind::choice)
    return d.words.at(pick(random.uniform(), d.words.size()));
  return d.words.at(0);
}

// True with the drawn probability of `key` (its own stream for the coin).
bool drawChance(const CampaignSpec& spec, const std::string& key, int index) {
  const double probability = drawNumber(spec, key, index);
  return CaseRandom(spec.seed, static_cast<std::uint64_t>(index), std::string(key).append("#coin"))
             .uniform() < probability;
}

void drawPatient(const CampaignSpec& spec, int i, CampaignCase& c) {
  c.mass = drawNumber(spec, "patient.mass", i);
  c.height = drawNumber(spec, "patient.height", i);
  c.efforts.clear();
  const bool per_case = drawWord(spec, "patient.effort_draw", i) == "per_case";
  for (int step = 0; step < spec.steps; ++step) {
    std::string stream = "#";
    stream += std::to_string(per_case ? 0 : step);
    c.efforts.push_back(drawNumber(spec, "patient.effort", i, stream));
  }
  c.behaviour = drawWord(spec, "patient.behaviour", i);
  c.effort_variation = drawWord(spec, "patient.effort_variation", i);
  c.effort_ramp = drawNumber(spec, "patient.effort_ramp", i);
  c.effort_walk_std = drawNumber(spec, "patient.effort_walk_std", i);
  c.reaction_delay = drawNumber(spec, "patient.reaction_delay", i);
  c.torque_limit = drawNumber(spec, "patient.torque_limit", i);
  c.sideways_torque = drawNumber(spec, "patient.sideways_torque", i);
  c.lift_torque = drawNumber(spec, "patient.lift_torque", i);
  c.mismatch = drawChance(spec, "mismatch.probability", i);
  c.plant_mass = c.mass;
  c.plant_height = c.height;
  if (c.mismatch) {
    c.plant_mass = c.mass * (1.0 + drawNumber(spec, "mismatch.mass", i));
    c.plant_height = c.height * (1.0 + drawNumber(spec, "mismatch.height", i));
  }
}

void drawSurroundings(const CampaignSpec& spec, int i, CampaignCase& c) {
  c.noise_seed =
      CaseRandom(spec.seed, static_cast<std::uint64_t>(i), "noise.seed").next() >> kNoiseSeedShift;
  c.noise_scale = drawNumber(spec, "noise.scale", i);
  c.help = drawChance(spec, "help.probability", i);
  c.help_force_cap = drawNumber(spec, "help.force_cap", i);
  c.pushed = drawChance(spec, "push.probability", i);
  if (c.pushed) {
    c.push_force = drawNumber(spec, "push.force", i);
    c.push_direction = drawNumber(spec, "push.direction", i);
    c.push_step = static_cast<int>(drawNumber(spec, "push.step", i));
    c.push_phase = drawNumber(spec, "push.phase", i);
    c.push_duration = drawNumber(spec, "push.duration", i);
  }
  c.friction = drawNumber(spec, "ground.friction", i);
}

// The enumerator of `all` named `word` (a word the spec's table admits).
template <typename Enum, std::size_t N>
Enum fromWord(const std::string& word, const std::array<Enum, N>& all) {
  for (const Enum e : all) {
    if (word == sim::toString(e)) return e;
  }
  throw std::logic_error("campaign: no fault word '" + word + "'");
}

int jointIndex(const std::string& name) {
  for (std::size_t j = 0; j < control::kModelJointCount; ++j) {
    if (control::jointName(j) == name) return static_cast<int>(j);
  }
  throw std::logic_error("campaign: no joint '" + name + "'");
}

constexpr std::array kAxes{sim::FaultAxis::x, sim::FaultAxis::y, sim::FaultAxis::z};
constexpr std::array kGroups{sim::SensorGroup::all, sim::SensorGroup::joints, sim::SensorGroup::imu,
                             sim::SensorGroup::force};

// The sensor fault of faults.sensor.kind, with the parameters that kind uses (only those are
// drawn, each from its own stream).
void drawSensorFault(const CampaignSpec& spec, int i, CampaignCase& c) {
  if (!drawChance(spec, "faults.sensor.probability", i)) return;
  const std::string kind = drawWord(spec, "faults.sensor.kind", i);
  c.sensor_fault = kind;
  sim::SensorFaults& s = c.faults.sensors;
  const double start = drawNumber(spec, "faults.sensor.start_time", i);
  const sim::FaultWindow window{start, drawNumber(spec, "faults.sensor.duration", i)};
  if (kind == "force_dropout") {
    s.force_dropout = {drawWord(spec, "faults.sensor.side", i) == "left" ? 0 : 1, window};
  } else if (kind == "imu_bias") {
    s.imu_bias = {drawNumber(spec, "faults.sensor.imu_bias", i),
                  fromWord(drawWord(spec, "faults.sensor.axis", i), kAxes), start};
  } else if (kind == "imu_drift") {
    s.imu_drift = {drawNumber(spec, "faults.sensor.imu_drift", i),
                   fromWord(drawWord(spec, "faults.sensor.axis", i), kAxes), start};
  } else if (kind == "encoder_stuck" || kind == "encoder_noisy") {
    s.encoder.joint = jointIndex(drawWord(spec, "faults.sensor.joint", i));
    s.encoder.window = window;
    if (kind == "encoder_noisy") {
      s.encoder.mode = sim::EncoderFaultMode::noisy;
      s.encoder.noise = drawNumber(spec, "faults.sensor.encoder_noise", i);
    }
  } else if (kind == "nan_burst") {
    s.nan_burst = {fromWord(drawWord(spec, "faults.sensor.nan_group", i), kGroups), window};
  } else if (kind == "latency") {
    s.latency_ticks = static_cast<int>(drawNumber(spec, "faults.sensor.latency_ticks", i));
  } else if (kind == "dropped_packets") {
    s.drop_probability = drawNumber(spec, "faults.sensor.drop_probability", i);
  }
}

void drawOtherFaults(const CampaignSpec& spec, int i, CampaignCase& c) {
  if (drawChance(spec, "faults.actuator.probability", i)) {
    c.actuator_fault = drawWord(spec, "faults.actuator.kind", i);
    const int joint = jointIndex(drawWord(spec, "faults.actuator.joint", i));
    sim::ActuatorFaults& a = c.faults.actuators;
    if (c.actuator_fault == "torque_limit") {
      a.torque_limit = {joint, drawNumber(spec, "faults.actuator.fraction", i)};
    } else {
      a.torque_loss = {joint,
                       {drawNumber(spec, "faults.actuator.start_time", i),
                        drawNumber(spec, "faults.actuator.duration", i)}};
    }
  }
  if (drawChance(spec, "faults.ground.probability", i)) {
    c.ground_fault = drawWord(spec, "faults.ground.kind", i);
    sim::GroundFaults& g = c.faults.ground;
    if (c.ground_fault == "slope") {
      g.slope_pitch_deg = drawNumber(spec, "faults.ground.slope_pitch_deg", i);
      g.slope_roll_deg = drawNumber(spec, "faults.ground.slope_roll_deg", i);
    } else {
      g.bump.height = drawNumber(spec, "faults.ground.bump_height", i);
      c.bump_step = static_cast<int>(drawNumber(spec, "faults.ground.bump_step", i));
    }
  }
  c.model_fault = drawChance(spec, "faults.model.probability", i);
  if (c.model_fault) {
    c.thigh_length_change = drawNumber(spec, "faults.model.thigh_length", i);
    c.shank_length_change = drawNumber(spec, "faults.model.shank_length", i);
  }
}

}  // namespace

CampaignCase drawCase(const CampaignSpec& spec, int index) {
  if (index < 0 || index >= spec.cases) {
    throw std::invalid_argument("campaign: case " + std::to_string(index) + " is not in 0.." +
                                std::to_string(spec.cases - 1));
  }
  CampaignCase c;
  c.index = index;
  drawPatient(spec, index, c);
  drawSurroundings(spec, index, c);
  drawSensorFault(spec, index, c);
  drawOtherFaults(spec, index, c);
  return c;
}

}  // namespace exorehab::campaign
