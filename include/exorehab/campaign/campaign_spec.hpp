// A campaign: many randomised walks of simulated patients, each case drawn from the spec's
// distributions as a pure function of (spec, seed, case index), so that the same cases come out
// on any machine, in any order, in any number of shards. Configuration time only: allocates and
// throws std::invalid_argument naming the key.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "exorehab/control/walk_controller.hpp"
#include "exorehab/sim/simulator_faults.hpp"

namespace exorehab::campaign {

/// How one parameter is drawn: a fixed value, a uniform range [low, high] (integers: every
/// whole number in it, equally likely), or one of a list of choices (equally likely).
struct Distribution {
  enum class Kind { fixed, uniform, choice };
  Kind kind = Kind::fixed;
  std::vector<double> numbers;     ///< fixed: {value}; uniform: {low, high}; choice: the values
  std::vector<std::string> words;  ///< the same for a word-valued parameter (fixed or choice)
  bool isWord() const noexcept { return !words.empty(); }
};

/// Counter-based generator of one parameter's draw: splitmix64 on (seed, case, parameter), so
/// that adding a parameter to a spec does not change the others' draws. Portable: the same
/// numbers with every compiler and standard library.
class CaseRandom {
 public:
  CaseRandom(std::uint64_t seed, std::uint64_t case_index, const std::string& parameter) noexcept;
  /// Next 64 random bits.
  std::uint64_t next() noexcept;
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept;

 private:
  std::uint64_t state_;
};

/// The spec of `exorehab campaign` (configs/campaigns/*.yaml; README lists every key). Each
/// entry of `parameters` is a dotted key (e.g. "patient.mass") and its distribution; the keys
/// and their kinds are those of campaignParameterTable().
struct CampaignSpec {
  std::string name = "campaign";
  int cases = 1;           ///< number of cases [-]
  std::uint64_t seed = 1;  ///< of every draw
  std::vector<control::Strategy> strategies{control::Strategy::online_planning,
                                            control::Strategy::time_rescaling};
  int steps = 10;                 ///< steps of every walk [-]
  std::string controller_config;  ///< YAML paths; empty: the project's configs/*.yaml
  std::string simulator_config;
  std::string model_config;
  std::string gait_config;
  std::vector<std::pair<std::string, Distribution>> parameters;  ///< every key, defaults filled
};

/// One drawable key of the spec.
struct CampaignParameter {
  const char* key;                 ///< dotted key, e.g. "patient.mass"
  const char* unit;                ///< e.g. "kg", "-" ; "" for words
  double lower, upper;             ///< admissible range of every value (numbers)
  bool integer;                    ///< whole numbers only
  std::vector<std::string> words;  ///< allowed words (word-valued keys), else empty
  const char* default_text;        ///< the default distribution, as YAML text
  const char* meaning;             ///< one line for the README and the spec's dump
};

/// Every drawable key, in the order of the spec's dump and of cases.csv.
const std::vector<CampaignParameter>& campaignParameterTable();

/// The drawn parameters of one case (shared by every strategy of that case).
struct CampaignCase {
  int index = 0;
  double mass = 75.0, height = 1.75;              ///< the controller's patient [kg], [m]
  bool mismatch = false;                          ///< the plant differs from the belief
  double plant_mass = 75.0, plant_height = 1.75;  ///< the simulated patient [kg], [m]
  std::vector<double> efforts;                    ///< own pace ratio per step [-]
  std::string behaviour = "insistent";            ///< insistent | adaptive
  std::string effort_variation = "constant";      ///< constant | ramp | random_walk
  double effort_ramp = 0.0, effort_walk_std = 0.0;
  double reaction_delay = 0.0;                      ///< [s]
  double torque_limit = 40.0;                       ///< every swing joint [N m]
  double sideways_torque = 0.0, lift_torque = 0.0;  ///< [N m]
  std::uint64_t noise_seed = 1;
  double noise_scale = 1.0;  ///< multiplies every sensor-noise deviation [-]
  bool help = false;
  double help_force_cap = 20.0;  ///< [N]
  bool pushed = false;
  double push_force = 0.0;      ///< [N]
  double push_direction = 0.0;  ///< [deg], 0 forward, 90 to the left
  int push_step = 0;            ///< single support hit, from 0
  double push_phase = 0.5;      ///< fraction of the nominal single support [-]
  double push_duration = 0.1;   ///< [s]
  double friction = 1.0;        ///< sliding friction of soles and ground [-]
  // Faults (faults.* of the spec, docs/faults.md): each family drawn with its own probability.
  std::string sensor_fault = "none";    ///< none or a word of faults.sensor.kind
  std::string actuator_fault = "none";  ///< none, torque_limit or torque_loss
  std::string ground_fault = "none";    ///< none, slope or bump
  bool model_fault = false;             ///< the plant's thigh and shank lengths differ
  /// The drawn faults of the simulator; the bump's position is set from bump_step by the runner.
  sim::SimulatorFaults faults;
  int bump_step = 0;                 ///< the bump lies under the landing of this step [-]
  double thigh_length_change = 0.0;  ///< plant / belief - 1, with model_fault [-]
  double shank_length_change = 0.0;  ///< [-]

  double meanEffort() const noexcept;
};

/// Case `index` of `spec`: every parameter drawn by its own CaseRandom. Pure: the same
/// (spec, index) gives the same case everywhere.
CampaignCase drawCase(const CampaignSpec& spec, int index);

/// "holding_back" (mean effort < 0.9), "near_nominal" (0.9 to 1.1), "pushing" (> 1.1).
const char* effortClass(double mean_effort) noexcept;

/// Effort class bounds [-].
inline constexpr double kHoldingBackBelow = 0.9;
inline constexpr double kPushingAbove = 1.1;

/// Parses the spec's YAML text over the defaults and validates it. Throws std::invalid_argument
/// "campaign spec: '<key>': ..." naming what is wrong (unknown key, wrong kind, out of range,
/// bounds reversed, empty choice).
CampaignSpec parseCampaignSpec(const std::string& yaml_text);

/// parseCampaignSpec() of the file at `path`; messages start with the path.
CampaignSpec loadCampaignSpec(const std::string& path);

/// The spec as YAML with every key explicit (defaults included), which parses back to the
/// same spec: DIR/spec.yaml, and what a resumed or merged campaign must match.
std::string campaignSpecToYaml(const CampaignSpec& spec);

/// The cases of shard `shard` of `shards` (0 <= shard < shards): indices i with i % shards ==
/// shard, increasing.
std::vector<int> shardCases(int cases, int shard, int shards);

}  // namespace exorehab::campaign
