// Campaigns in Python: exorehab.run_campaign() runs a spec as `exorehab campaign SPEC -o DIR`
// (worker processes, resumable) and returns its summary and its cases as arrays.
#include <pybind11/stl.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bindings.hpp"
#include "exorehab/campaign/campaign_runner.hpp"
#include "exorehab/campaign/worker_pool.hpp"

namespace exorehab::python {
namespace {

std::vector<std::string> splitLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool isNumber(const std::string& text) {
  if (text.empty()) return false;
  std::size_t used = 0;
  try {
    (void)std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size();
}

// cases.csv (commas never occur inside a cell: the writer replaces them) as column -> array: a
// column of numbers only is float64, any other str.
py::dict csvColumns(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("run_campaign: cannot read " + path);
  std::string line;
  std::getline(file, line);
  const std::vector<std::string> names = splitLine(line);
  std::vector<std::vector<std::string>> cells(names.size());
  while (std::getline(file, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> row = splitLine(line);
    if (row.size() != names.size()) {
      throw std::runtime_error("run_campaign: " + path + ": a row of " +
                               std::to_string(row.size()) + " cells under " +
                               std::to_string(names.size()) + " columns");
    }
    for (std::size_t c = 0; c < names.size(); ++c) cells[c].push_back(row[c]);
  }
  py::dict columns;
  for (std::size_t c = 0; c < names.size(); ++c) {
    const std::vector<std::string>& column = cells[c];
    const bool numeric = !column.empty() && std::all_of(column.begin(), column.end(), isNumber);
    if (numeric) {
      std::vector<double> values;
      values.reserve(column.size());
      for (const std::string& text : column) values.push_back(std::stod(text));
      columns[py::str(names[c])] = toArray(values);
    } else {
      columns[py::str(names[c])] = toWordArray(column);
    }
  }
  return columns;
}

py::dict runCampaign(const std::string& spec_path, const std::string& output, int jobs,
                     const std::string& shard, bool keep_logs, int logged_cases) {
  const campaign::CampaignSpec spec = campaign::loadCampaignSpec(spec_path);
  io::checkOutputDirectory(output);
  if (jobs < 0) throw std::invalid_argument("jobs: expected N >= 1 (0: every core)");
  if (logged_cases < 0) throw std::invalid_argument("logged_cases: expected N >= 0");
  campaign::CampaignRunOptions run;
  run.output = output;
  run.jobs = jobs == 0 ? campaign::availableCores() : jobs;
  const auto slash = shard.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    run.shard = std::stoi(shard.substr(0, slash));
    run.shards = std::stoi(shard.substr(slash + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("shard: expected I/N with 0 <= I < N, got '" + shard + "'");
  }
  if (run.shards < 1 || run.shard < 0 || run.shard >= run.shards) {
    throw std::invalid_argument("shard: expected I/N with 0 <= I < N, got '" + shard + "'");
  }
  run.keep_logs = keep_logs;
  run.logged_cases = logged_cases;
  campaign::CampaignRunResult result;
  {
    py::gil_scoped_release release;  // the workers are processes; the parent only waits
    result = campaign::runCampaign(spec, run);
  }
  if (result.interrupted) {
    throw py::value_error("run_campaign: interrupted; the finished cases are kept in " + output +
                          "/cases: call again to resume");
  }
  py::dict out;
  out["summary"] = toPython(result.summary);
  out["cases"] = csvColumns((std::filesystem::path(output) / "cases.csv").string());
  out["cases_run"] = result.cases_run;
  out["cases_skipped"] = result.cases_skipped;
  out["failures"] = result.failures;
  out["table"] = campaign::campaignSummaryTable(result.summary);
  return out;
}

constexpr const char* kCampaignDoc =
    R"(Runs a campaign spec as `exorehab campaign SPEC -o DIR` (README, "exorehab
campaign"): randomised walks of simulated patients on `jobs` worker processes (0: every core),
only the cases of `shard` ('I/N'), resumed when DIR already holds some of the same spec.

  spec          the spec's YAML file (e.g. configs/campaigns/smoke.yaml)
  output        DIR: cases/, cases.csv, summary.json, spec.yaml and failed walks' run dirs
  keep_logs     a run directory with its tick log for every walk
  logged_cases  failed walks keep their log.csv in at most this many cases
Returns a dict: summary (summary.json: completion rates with 95 % Wilson intervals, overall and
per class), cases (cases.csv as column -> array: one element per case and strategy; numeric
columns float64 [units in the column names], the others str), cases_run, cases_skipped,
failures (workers that died), table (the summary as `exorehab campaign` prints it). Cost: the
walks, about 1-3 s of CPU per walk of 3 steps.)";

}  // namespace

void defineCampaign(py::module_& m) {
  m.def("run_campaign", &runCampaign, kCampaignDoc, py::arg("spec"), py::arg("output"),
        py::kw_only(), py::arg("jobs") = 1, py::arg("shard") = "0/1", py::arg("keep_logs") = false,
        py::arg("logged_cases") = 10);
}

}  // namespace exorehab::python
