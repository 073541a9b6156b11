// Running a campaign: the cases of a spec (or of one shard of it) on worker processes, one
// record per finished case, resumable; merging shard directories; the walk of one case.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "exorehab/campaign/campaign_results.hpp"
#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/sim/walk_runner.hpp"

namespace exorehab::campaign {

/// The configuration every case starts from (the YAML files of the spec, loaded once): one
/// configuration for every case, written into the campaign's directory.
struct CampaignBase {
  model::ModelParameters model;
  gait::GaitParameters gait;
  control::WalkControllerConfig controller;
  sim::SimulatorConfig simulator;
};

/// Loads the spec's configuration files (the project's configs/ where the spec names none),
/// with the spec's number of steps. Throws std::invalid_argument naming the file and key.
CampaignBase loadCampaignBase(const CampaignSpec& spec);

/// The walk of case `drawn` for `strategy`: the base with the case's patient, plant, simulated
/// patient (its per-step efforts as a `patient:` pace), noise, help, push and friction.
sim::WalkSetup caseWalkSetup(const CampaignBase& base, const CampaignCase& drawn,
                             control::Strategy strategy);

/// Options of one campaign run.
struct CampaignRunOptions {
  std::string output;      ///< DIR
  int jobs = 1;            ///< worker processes
  int shard = 0;           ///< this run's slice ...
  int shards = 1;          ///< ... of this many
  bool keep_logs = false;  ///< a run directory with its tick log for every walk
  /// Failed walks always get a run directory (summary.json, simulator.yaml, replay.sh); their
  /// tick log (log.csv, 3-5 MB) is written for at most this many cases, evenly spread over the
  /// spec's indices (so that a campaign never writes gigabytes); replay.sh rebuilds any other.
  int logged_cases = 10;
  /// Progress, called in the parent: cases done so far in this run, cases of this run, falls
  /// per strategy so far (spec order), elapsed [s].
  std::function<void(int done, int total, const std::vector<int>& falls, double elapsed)> progress;
};

/// What a run did.
struct CampaignRunResult {
  int cases_in_shard = 0;
  int cases_skipped = 0;  ///< already in DIR from an earlier run
  int cases_run = 0;
  bool interrupted = false;
  std::vector<std::string> failures;  ///< workers that died, unreadable records
  Json summary;                       ///< summary.json as written (empty if interrupted)
};

/// Runs the shard's cases not yet in DIR (DIR/spec.yaml must match when DIR holds a campaign),
/// then writes DIR/cases.csv and DIR/summary.json from every record of the shard. Throws
/// std::invalid_argument for a DIR of another campaign or bad options.
CampaignRunResult runCampaign(const CampaignSpec& spec, const CampaignRunOptions& options);

/// Joins the records of `inputs` (directories of one spec, e.g. shards) into `output`: the
/// same cases.csv and results of summary.json as one run of the spec. Throws
/// std::invalid_argument when the inputs hold different specs or disagree on a case.
Json mergeCampaigns(const std::vector<std::string>& inputs, const std::string& output);

}  // namespace exorehab::campaign
