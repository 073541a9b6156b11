// `exorehab campaign SPEC.yaml -o DIR`: randomised walks of simulated patients on worker
// processes (configs/campaigns/*.yaml; the spec's keys in README), resumable, sharded; and
// `exorehab campaign merge DIR... -o DIR`, which joins shards into the result of one run.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "command_registry.hpp"
#include "exorehab/campaign/campaign_runner.hpp"
#include "exorehab/campaign/worker_pool.hpp"
#include "walk_setup_options.hpp"

namespace exorehab::apps {
namespace {

// Plain progress lines (not a terminal) come this often [s].
constexpr double kPlainProgressPeriod = 10.0;
constexpr int kBarWidth = 28;

struct CampaignOptions {
  std::string spec;
  std::string output;
  int jobs = 0;  // 0: every core
  std::string shard = "0/1";
  bool keep_logs = false;
  int logged_cases = 10;
  std::vector<std::string> merge_inputs;
  std::string merge_output;
};

std::string duration(double seconds) {
  char text[32];
  const int s = static_cast<int>(seconds + 0.5);
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%dh%02dm", s / 3600, s / 60 % 60);
  } else {
    std::snprintf(text, sizeof text, "%dm%02ds", s / 60, s % 60);
  }
  return text;
}

class Progress {
 public:
  Progress(const campaign::CampaignSpec& spec) : spec_(spec), terminal_(::isatty(2) != 0) {}

  void operator()(int done, int total, const std::vector<int>& falls, double elapsed) {
    const bool last = done == total;
    if (!terminal_ && !last && elapsed - printed_at_ < kPlainProgressPeriod) return;
    if (!terminal_ && last && done == printed_done_) return;
    printed_at_ = elapsed;
    printed_done_ = done;
    std::string fall_text;
    for (std::size_t s = 0; s < falls.size(); ++s) {
      fall_text += std::string(s ? ", " : "") + control::toString(spec_.strategies[s]) + " " +
                   std::to_string(falls[s]);
    }
    const double left = done > 0 ? elapsed / done * (total - done) : 0.0;
    const std::string eta = done > 0 ? duration(left) + " left" : "estimating";
    if (terminal_) {
      const int filled = total > 0 ? kBarWidth * done / total : kBarWidth;
      std::fprintf(stderr, "\r[%s%s] %d/%d cases  falls: %s  %s elapsed, %s   ",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(kBarWidth - filled), '-').c_str(), done,
                   total, fall_text.c_str(), duration(elapsed).c_str(), eta.c_str());
      if (last) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "campaign: %d/%d cases, falls %s, %s elapsed, %s\n", done, total,
                   fall_text.c_str(), duration(elapsed).c_str(), eta.c_str());
    }
    std::fflush(stderr);
  }

 private:
  const campaign::CampaignSpec& spec_;
  bool terminal_;
  double printed_at_ = -1e9;
  int printed_done_ = -1;
};

void runCampaignCommand(const CampaignOptions& options) {
  if (options.spec.empty()) {
    throw std::invalid_argument("campaign: expected SPEC.yaml (or the merge subcommand)");
  }
  if (options.output.empty()) throw std::invalid_argument("campaign: -o DIR is required");
  const campaign::CampaignSpec spec = campaign::loadCampaignSpec(options.spec);
  checkOutputDirectory(options.output);
  campaign::CampaignRunOptions run;
  run.output = options.output;
  if (options.jobs < 0) throw std::invalid_argument("--jobs: expected N >= 1 (0: every core)");
  run.jobs = options.jobs == 0 ? campaign::availableCores() : options.jobs;
  std::tie(run.shard, run.shards) = parseShard(options.shard);
  run.keep_logs = options.keep_logs;
  if (options.logged_cases < 0) throw std::invalid_argument("--logged-cases: expected N >= 0");
  run.logged_cases = options.logged_cases;
  Progress progress(spec);
  run.progress = [&progress](int done, int total, const std::vector<int>& falls, double t) {
    progress(done, total, falls, t);
  };
  std::fprintf(stderr, "campaign %s: shard %d/%d, %d workers, into %s\n", spec.name.c_str(),
               run.shard, run.shards, run.jobs, run.output.c_str());
  const campaign::CampaignRunResult result = campaign::runCampaign(spec, run);
  for (const std::string& failure : result.failures) {
    std::fprintf(stderr, "campaign: %s\n", failure.c_str());
  }
  if (result.interrupted) {
    std::fprintf(stderr,
                 "\ncampaign: interrupted; the %d finished cases are kept in %s/cases: run the "
                 "same command again to resume\n",
                 result.cases_skipped + result.cases_run, run.output.c_str());
    std::exit(130);
  }
  if (result.cases_skipped > 0) {
    std::printf("resumed: %d of %d cases were already done\n", result.cases_skipped,
                result.cases_in_shard);
  }
  std::printf("%s", campaign::campaignSummaryTable(result.summary).c_str());
  std::printf("wrote %s/cases.csv, %s/summary.json\n", run.output.c_str(), run.output.c_str());
  if (!result.failures.empty()) std::exit(1);
}

void runMergeCommand(const CampaignOptions& options) {
  if (options.merge_output.empty())
    throw std::invalid_argument("campaign merge: -o DIR is required");
  checkOutputDirectory(options.merge_output);
  for (const std::string& dir : options.merge_inputs) {
    if (!std::filesystem::is_directory(dir)) {
      throw std::invalid_argument("campaign merge: '" + dir + "' is not a directory");
    }
  }
  const campaign::Json summary =
      campaign::mergeCampaigns(options.merge_inputs, options.merge_output);
  std::printf("%s", campaign::campaignSummaryTable(summary).c_str());
  std::printf("wrote %s/cases.csv, %s/summary.json\n", options.merge_output.c_str(),
              options.merge_output.c_str());
}

void setupCampaign(CLI::App& sub) {
  auto options = std::make_shared<CampaignOptions>();
  sub.add_option("spec", options->spec, "campaign spec (YAML, e.g. configs/campaigns/smoke.yaml)");
  sub.add_option("-o,--output", options->output,
                 "campaign directory (created; an existing one of the same spec is resumed)");
  sub.add_option("--jobs", options->jobs, "worker processes (default 0: every core)")
      ->capture_default_str();
  sub.add_option("--shard", options->shard,
                 "run only the cases i with i % N == I, as I/N (0 <= I < N)")
      ->capture_default_str();
  sub.add_flag("--keep-logs", options->keep_logs,
               "write a run directory (log.csv, summary.json) for every walk, not only the "
               "failed ones");
  sub.add_option("--logged-cases", options->logged_cases,
                 "failed walks keep their tick log (log.csv) in at most N cases, spread over the "
                 "spec (the other failed walks get their summary.json and replay.sh only)")
      ->capture_default_str();
  CLI::App* merge = sub.add_subcommand("merge", "join campaign directories (shards) into one");
  merge->add_option("inputs", options->merge_inputs, "campaign directories of one spec")
      ->required();
  merge->add_option("-o,--output", options->merge_output, "merged directory")->required();
  merge->callback([options] { runMergeCommand(*options); });
  sub.require_subcommand(0, 1);
  sub.callback([options, merge] {
    if (!merge->parsed()) runCampaignCommand(*options);
  });
}

const RegisterCommand registered{
    {"campaign", "randomised patient walks on worker processes: completion rates per class",
     setupCampaign}};

}  // namespace
}  // namespace exorehab::apps
