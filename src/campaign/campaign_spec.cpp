#include "exorehab/campaign/campaign_spec.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "exorehab/common/yaml_tree.hpp"
#include "exorehab/control/joint_names.hpp"

namespace exorehab::campaign {
namespace {

// 2^-53: a 53-bit integer times this is a double uniform in [0, 1).
constexpr double kUnitFromBits = 1.0 / 9007199254740992.0;

std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  state += 0x9e3779b97f4a7c15ULL;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// FNV-1a of the parameter's name: a stable number per key.
std::uint64_t nameHash(const std::string& name) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

// The model's joint names, the words of a joint-valued key.
std::vector<std::string> jointWords() {
  std::vector<std::string> words;
  for (std::size_t j = 0; j < control::kModelJointCount; ++j)
    words.push_back(control::jointName(j));
  return words;
}

// A choice among every joint, as the default distribution's YAML text (kept alive: the table
// holds a pointer to it).
const char* jointChoice() {
  static const std::string text = [] {
    std::string list;
    for (const std::string& name : jointWords()) list += (list.empty() ? "" : ", ") + name;
    return "{choice: [" + list + "]}";
  }();
  return text.c_str();
}

}  // namespace

CaseRandom::CaseRandom(std::uint64_t seed, std::uint64_t case_index,
                       const std::string& parameter) noexcept
    : state_(seed) {
  std::uint64_t mix = seed;
  state_ = splitmix64(mix) ^ nameHash(parameter);
  mix = state_ + case_index;
  state_ = splitmix64(mix);
}

std::uint64_t CaseRandom::next() noexcept {
  return splitmix64(state_);
}

double CaseRandom::uniform() noexcept {
  return static_cast<double>(next() >> 11) * kUnitFromBits;
}

const std::vector<CampaignParameter>& campaignParameterTable() {
  static const std::vector<CampaignParameter> table = {
      {"patient.mass", "kg", 30, 200, false, {}, "75", "body mass of the patient (controller)"},
      {"patient.height", "m", 1.2, 2.2, false, {}, "1.75", "height of the patient (controller)"},
      {"patient.effort", "-", 0.1, 3, false, {}, "1", "own pace ratio, drawn anew for each step"},
      {"patient.effort_draw",
       "",
       0,
       0,
       false,
       {"per_step", "per_case"},
       "per_step",
       "per_step: a new effort every step; per_case: one effort for the whole walk"},
      {"patient.behaviour",
       "",
       0,
       0,
       false,
       {"insistent", "adaptive"},
       "insistent",
       "insistent: keeps pushing; adaptive: eases while the guide resists"},
      {"patient.effort_variation",
       "",
       0,
       0,
       false,
       {"constant", "ramp", "random_walk"},
       "constant",
       "how the ratio changes within a step"},
      {"patient.effort_ramp", "-", -2, 2, false, {}, "0", "ramp: ratio change over a step"},
      {"patient.effort_walk_std",
       "1/sqrt(s)",
       0,
       5,
       false,
       {},
       "0",
       "random_walk: intensity of the ratio's walk"},
      {"patient.reaction_delay", "s", 0, 0.5, false, {}, "0", "patient's reaction delay"},
      {"patient.torque_limit",
       "N m",
       0,
       200,
       false,
       {},
       "40",
       "cap of the patient's torque on every swing joint"},
      {"patient.sideways_torque",
       "N m",
       -100,
       100,
       false,
       {},
       "0",
       "across the path: hip abduction, foot outward"},
      {"patient.lift_torque",
       "N m",
       -100,
       100,
       false,
       {},
       "0",
       "across the path: hip and knee flexion, foot up"},
      {"mismatch.probability",
       "-",
       0,
       1,
       false,
       {},
       "0",
       "share of cases whose plant differs from the controller's belief"},
      {"mismatch.mass", "-", -0.5, 0.5, false, {}, "0", "plant mass / belief - 1, when mismatched"},
      {"mismatch.height",
       "-",
       -0.2,
       0.2,
       false,
       {},
       "0",
       "plant height / belief - 1, when mismatched"},
      {"noise.scale",
       "-",
       0,
       20,
       false,
       {},
       "1",
       "multiplies every sensor-noise deviation of the simulator YAML"},
      {"help.probability", "-", 0, 1, false, {}, "0", "share of cases with the practitioner"},
      {"help.force_cap", "N", 1e-3, 1000, false, {}, "20", "practitioner's force cap"},
      {"push.probability", "-", 0, 1, false, {}, "0", "share of cases pushed at the pelvis"},
      {"push.force", "N", 0, 5000, false, {}, "100", "horizontal push force"},
      {"push.direction", "deg", -360, 360, false, {}, "0", "0 forward, 90 to the left"},
      {"push.step", "-", 0, 1000, true, {}, "2", "single support pushed, from 0"},
      {"push.phase",
       "-",
       0,
       1,
       false,
       {},
       "0.5",
       "push start, fraction of the nominal single support"},
      {"push.duration", "s", 1e-3, 2, false, {}, "0.1", "push duration"},
      {"ground.friction",
       "-",
       0.05,
       3,
       false,
       {},
       "1",
       "sliding friction of the soles and the ground (plant)"},
      // Fault families (docs/faults.md), each off (probability 0) unless the spec says so; the
      // ranges are those of the fault campaign (configs/campaigns/faults.yaml).
      {"faults.sensor.probability",
       "-",
       0,
       1,
       false,
       {},
       "0",
       "share of cases with a sensor fault"},
      {"faults.sensor.kind",
       "",
       0,
       0,
       false,
       {"force_dropout", "imu_bias", "imu_drift", "encoder_stuck", "encoder_noisy", "nan_burst",
        "latency", "dropped_packets"},
       "{choice: [force_dropout, imu_bias, imu_drift, encoder_stuck, encoder_noisy, nan_burst, "
       "latency, dropped_packets]}",
       "which sensor fault"},
      {"faults.sensor.start_time",
       "s",
       0,
       1000,
       false,
       {},
       "{uniform: [1, 4]}",
       "when the sensor fault starts"},
      {"faults.sensor.duration",
       "s",
       1e-3,
       1000,
       false,
       {},
       "{uniform: [0.01, 0.2]}",
       "how long a dropout, stuck or noisy encoder or NaN burst lasts"},
      {"faults.sensor.side",
       "",
       0,
       0,
       false,
       {"left", "right"},
       "{choice: [left, right]}",
       "force_dropout: which sole's sensor"},
      {"faults.sensor.joint", "", 0, 0, false, jointWords(), jointChoice(),
       "encoder_stuck, encoder_noisy: which joint's encoder"},
      {"faults.sensor.axis",
       "",
       0,
       0,
       false,
       {"x", "y", "z"},
       "{choice: [x, y, z]}",
       "imu_bias, imu_drift: about which IMU axis"},
      {"faults.sensor.imu_bias",
       "rad",
       -1,
       1,
       false,
       {},
       "{uniform: [-0.05, 0.05]}",
       "imu_bias: the attitude step"},
      {"faults.sensor.imu_drift",
       "rad/s",
       -1,
       1,
       false,
       {},
       "{uniform: [-0.02, 0.02]}",
       "imu_drift: the attitude drift rate"},
      {"faults.sensor.encoder_noise",
       "rad",
       0,
       1,
       false,
       {},
       "{uniform: [0.005, 0.02]}",
       "encoder_noisy: standard deviation of the extra noise"},
      {"faults.sensor.nan_group",
       "",
       0,
       0,
       false,
       {"all", "joints", "imu", "force"},
       "{choice: [all, joints, imu, force]}",
       "nan_burst: which readings"},
      {"faults.sensor.latency_ticks",
       "-",
       1,
       3,
       true,
       {},
       "{uniform: [1, 3]}",
       "latency: delay of every reading in control periods"},
      {"faults.sensor.drop_probability",
       "-",
       0,
       1,
       false,
       {},
       "{uniform: [0.01, 0.1]}",
       "dropped_packets: per-tick chance of a lost packet"},
      {"faults.actuator.probability",
       "-",
       0,
       1,
       false,
       {},
       "0",
       "share of cases with an actuator fault"},
      {"faults.actuator.kind",
       "",
       0,
       0,
       false,
       {"torque_limit", "torque_loss"},
       "{choice: [torque_limit, torque_loss]}",
       "which actuator fault"},
      {"faults.actuator.joint", "", 0, 0, false, jointWords(), jointChoice(), "which joint"},
      {"faults.actuator.fraction",
       "-",
       0,
       1,
       false,
       {},
       "0.5",
       "torque_limit: the reduced limit, a fraction of the actuator's"},
      {"faults.actuator.start_time",
       "s",
       0,
       1000,
       false,
       {},
       "{uniform: [1, 4]}",
       "torque_loss: when the torque is lost"},
      {"faults.actuator.duration",
       "s",
       1e-3,
       1000,
       false,
       {},
       "{uniform: [0.005, 0.05]}",
       "torque_loss: for how long"},
      {"faults.ground.probability", "-", 0, 1, false, {}, "0", "share of cases on a faulty ground"},
      {"faults.ground.kind",
       "",
       0,
       0,
       false,
       {"slope", "bump"},
       "{choice: [slope, bump]}",
       "slope: a tilted floor; bump: a box under one step's landing"},
      {"faults.ground.slope_pitch_deg",
       "deg",
       -10,
       10,
       false,
       {},
       "{uniform: [-3, 3]}",
       "slope: > 0 uphill"},
      {"faults.ground.slope_roll_deg",
       "deg",
       -10,
       10,
       false,
       {},
       "{uniform: [-3, 3]}",
       "slope: > 0 rising to the left"},
      {"faults.ground.bump_height",
       "m",
       0,
       0.1,
       false,
       {},
       "{uniform: [0.01, 0.02]}",
       "bump: its height"},
      // From step 1: step 0 lands one step length (less than a sole) ahead of where the same
      // foot stands at the start, so a bump there would be under the standing foot's toes.
      {"faults.ground.bump_step",
       "-",
       1,
       1000,
       true,
       {},
       "1",
       "bump: under the landing of this step (from 1)"},
      {"faults.model.probability",
       "-",
       0,
       1,
       false,
       {},
       "0",
       "share of cases whose plant's segment lengths differ from the belief"},
      {"faults.model.thigh_length",
       "-",
       -0.2,
       0.2,
       false,
       {},
       "{uniform: [-0.05, 0.05]}",
       "plant thigh length / belief - 1"},
      {"faults.model.shank_length",
       "-",
       -0.2,
       0.2,
       false,
       {},
       "{uniform: [-0.05, 0.05]}",
       "plant shank length / belief - 1"},
  };
  return table;
}

double CampaignCase::meanEffort() const noexcept {
  if (efforts.empty()) return 1.0;
  return std::accumulate(efforts.begin(), efforts.end(), 0.0) / static_cast<double>(efforts.size());
}

const char* effortClass(double mean_effort) noexcept {
  if (mean_effort < kHoldingBackBelow) return "holding_back";
  if (mean_effort > kPushingAbove) return "pushing";
  return "near_nominal";
}

std::vector<int> shardCases(int cases, int shard, int shards) {
  if (shards < 1 || shard < 0 || shard >= shards) {
    throw std::invalid_argument("--shard I/N: expected 0 <= I < N, got " + std::to_string(shard) +
                                "/" + std::to_string(shards));
  }
  std::vector<int> indices;
  for (int i = shard; i < cases; i += shards) indices.push_back(i);
  return indices;
}

}  // namespace exorehab::campaign
