// The faults of one campaign case (the spec's faults.* keys, docs/faults.md): how they enter its
// walk, its replay command, its cases.csv columns and the summary's fault classes. Configuration
// time: allocates and throws.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::campaign {

/// Puts the faults of `drawn` into `setup` (after the case's own set-up): the simulator's fault
/// section; a bump as long as the plant's sole, under the whole sole at the landing footprint of
/// step drawn.bump_step of the nominal footstep plan; the plant's exo.thigh_length and
/// exo.shank_length scaled by 1 + change.
void applyCaseFaults(const CampaignCase& drawn, sim::WalkSetup& setup);

/// The `exorehab walk` options a replay of `drawn` needs beyond its simulator.yaml (which
/// already holds the sensor, actuator and ground faults): --plant-set for the segment lengths.
/// `plant` is the case's plant model; empty without a model fault.
std::string caseFaultReplayOptions(const CampaignCase& drawn, const model::ModelParameters& plant);

/// The fault columns of cases.csv: the header's names (comma-separated, no leading comma) and
/// one case's values in the same order.
const char* faultCsvHeader() noexcept;
std::string faultCsvColumns(const CampaignCase& drawn);

/// A fault family of the summary (sensor, actuator, ground, model, push) and whether a case has
/// a fault of it; "none" is the class of the cases with no fault of any family.
struct FaultFamily {
  const char* name;
  std::function<bool(const CampaignCase&)> has;
};
const std::vector<FaultFamily>& faultFamilies();

}  // namespace exorehab::campaign
