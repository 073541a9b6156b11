// Drawing one case of a campaign: every parameter from its own counter-based stream.
#include <cmath>
#include <stdexcept>
#include <string>

#include "exorehab/campaign/campaign_spec.hpp"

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
  return c;
}

}  // namespace exorehab::campaign
