// summary.json of a campaign: completion rates with Wilson intervals, overall and per class.
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "exorehab/campaign/campaign_results.hpp"
#include "exorehab/campaign/case_faults.hpp"

namespace exorehab::campaign {
namespace {

constexpr double kSecondsPerMinute = 60.0;
/// Throughput is also counted in ten-step walks (the standard walk): steps completed / 10.
constexpr double kStepsPerThroughputWalk = 10.0;

// The class a case falls in for one grouping (e.g. "effort" -> "pushing").
struct Grouping {
  const char* name;
  std::vector<const char*> classes;
  std::function<const char*(const CampaignCase&)> classOf;
};

const std::vector<Grouping>& groupings() {
  static const std::vector<Grouping> list = {
      {"effort",
       {"holding_back", "near_nominal", "pushing"},
       [](const CampaignCase& c) { return effortClass(c.meanEffort()); }},
      {"behaviour",
       {"insistent", "adaptive"},
       [](const CampaignCase& c) { return c.behaviour == "adaptive" ? "adaptive" : "insistent"; }},
      {"mismatch", {"no", "yes"}, [](const CampaignCase& c) { return c.mismatch ? "yes" : "no"; }},
      {"pushed", {"no", "yes"}, [](const CampaignCase& c) { return c.pushed ? "yes" : "no"; }},
      {"help", {"no", "yes"}, [](const CampaignCase& c) { return c.help ? "yes" : "no"; }},
  };
  return list;
}

// Outcomes counted by their word, so that a new outcome (e.g. stopped_safely) is counted as it
// comes; completed, stopped_safely, fell and incomplete also have their own key, every other
// word counts among the errors.
struct Tally {
  int walks = 0;
  int falls_warned = 0;  ///< falls with a fall warning at or before them
  std::map<std::string, int> outcomes;
  void add(const WalkOutcome& w) {
    ++walks;
    ++outcomes[w.outcome];
    if (w.warnedFall()) ++falls_warned;
  }
  int count(const std::string& outcome) const {
    const auto it = outcomes.find(outcome);
    return it == outcomes.end() ? 0 : it->second;
  }
  Json json() const {
    const int completed = count("completed");
    const int stopped = count("stopped_safely");
    const int fell = count("fell");
    const int incomplete = count("incomplete");
    const auto ci = wilsonInterval(completed, walks);
    const auto safe_ci = wilsonInterval(completed + stopped, walks);
    const auto rate = [this](int n) { return walks > 0 ? static_cast<double>(n) / walks : 0.0; };
    Json by_word = Json::object();
    for (const auto& [word, n] : outcomes) by_word[word] = n;
    return {{"walks", walks},
            {"completed", completed},
            {"stopped_safely", stopped},
            {"fell", fell},
            {"falls_warned", falls_warned},
            {"incomplete", incomplete},
            {"errors", walks - completed - stopped - fell - incomplete},
            {"outcomes", by_word},
            {"completion_rate", rate(completed)},
            {"wilson95", {ci[0], ci[1]}},
            {"safe_rate", rate(completed + stopped)},
            {"safe_wilson95", {safe_ci[0], safe_ci[1]}}};
  }
};

// The fault classes of a case: every family it has a fault of, or "none".
std::vector<std::string> faultClasses(const CampaignCase& c) {
  std::vector<std::string> classes;
  for (const FaultFamily& family : faultFamilies()) {
    if (family.has(c)) classes.emplace_back(family.name);
  }
  if (classes.empty()) classes.emplace_back("none");
  return classes;
}

Json strategySummary(control::Strategy strategy, const std::vector<CaseRecord>& records,
                     const std::vector<CampaignCase>& cases) {
  Tally overall;
  std::vector<std::vector<Tally>> per_class;
  for (const Grouping& g : groupings()) per_class.emplace_back(g.classes.size());
  std::map<std::string, Tally> per_fault;  // a case counts in each family it has a fault of
  per_fault["none"];
  for (const FaultFamily& family : faultFamilies()) per_fault[family.name];
  for (std::size_t r = 0; r < records.size(); ++r) {
    for (const WalkOutcome& w : records[r].walks) {
      if (w.strategy != strategy) continue;
      overall.add(w);
      for (std::size_t g = 0; g < groupings().size(); ++g) {
        const Grouping& grouping = groupings()[g];
        const std::string name = grouping.classOf(cases[r]);
        for (std::size_t k = 0; k < grouping.classes.size(); ++k) {
          if (name == grouping.classes[k]) per_class[g][k].add(w);
        }
      }
      for (const std::string& fault : faultClasses(cases[r])) per_fault[fault].add(w);
    }
  }
  Json classes;
  for (std::size_t g = 0; g < groupings().size(); ++g) {
    Json group;
    for (std::size_t k = 0; k < groupings()[g].classes.size(); ++k) {
      group[groupings()[g].classes[k]] = per_class[g][k].json();
    }
    classes[groupings()[g].name] = group;
  }
  Json faults;
  faults["none"] = per_fault["none"].json();
  for (const FaultFamily& family : faultFamilies())
    faults[family.name] = per_fault[family.name].json();
  classes["faults"] = faults;
  return {{"overall", overall.json()}, {"classes", classes}};
}

Json timingJson(const CampaignTiming& t) {
  const double core_minutes = t.wall_time * t.jobs / kSecondsPerMinute;
  const double cpu_minutes = t.cpu_time / kSecondsPerMinute;
  return {{"wall_time_s", t.wall_time},
          {"jobs", t.jobs},
          {"walks_run", t.walks},
          {"run_directories_written", t.logs_written},
          {"cpu_time_s", t.cpu_time},
          {"walks_per_core_minute", core_minutes > 0 ? t.walks / core_minutes : 0.0},
          {"walks_per_cpu_minute", cpu_minutes > 0 ? t.walks / cpu_minutes : 0.0},
          {"steps_run", t.steps},
          {"ten_step_walks_per_core_minute",
           core_minutes > 0 ? t.steps / kStepsPerThroughputWalk / core_minutes : 0.0}};
}

std::string percent(const Json& tally) {
  char text[128];
  const Json& ci = tally.at("wilson95");
  std::snprintf(text, sizeof text, "%4d/%-4d %5.1f %% [%5.1f, %5.1f] stop %-3d fell %-3d",
                tally.at("completed").get<int>(), tally.at("walks").get<int>(),
                100.0 * tally.at("completion_rate").get<double>(), 100.0 * ci[0].get<double>(),
                100.0 * ci[1].get<double>(), tally.at("stopped_safely").get<int>(),
                tally.at("fell").get<int>());
  return text;
}

// Completed or stopped safely out of the walks, its rate [95 % CI], and the falls the
// controller warned of out of the falls.
std::string safePercent(const Json& tally) {
  char text[128];
  const Json& ci = tally.at("safe_wilson95");
  std::snprintf(text, sizeof text, "%4d/%-4d %5.1f %% [%5.1f, %5.1f] warned %d/%d",
                tally.at("completed").get<int>() + tally.at("stopped_safely").get<int>(),
                tally.at("walks").get<int>(), 100.0 * tally.at("safe_rate").get<double>(),
                100.0 * ci[0].get<double>(), 100.0 * ci[1].get<double>(),
                tally.at("falls_warned").get<int>(), tally.at("fell").get<int>());
  return text;
}

}  // namespace

Json campaignSummaryJson(const CampaignSpec& spec, const std::vector<CaseRecord>& records,
                         int cases_expected, const CampaignTiming& timing) {
  std::vector<CampaignCase> cases;
  cases.reserve(records.size());
  for (const CaseRecord& r : records) cases.push_back(drawCase(spec, r.index));
  Json strategies;
  for (const control::Strategy s : spec.strategies) {
    strategies[control::toString(s)] = strategySummary(s, records, cases);
  }
  return {{"campaign", spec.name},
          {"cases_expected", cases_expected},
          {"cases_done", static_cast<int>(records.size())},
          {"complete", static_cast<int>(records.size()) == cases_expected},
          {"effort_classes",
           {{"holding_back_below", kHoldingBackBelow}, {"pushing_above", kPushingAbove}}},
          {"strategies", strategies},
          {"timing", timingJson(timing)}};
}

std::string campaignSummaryTable(const Json& summary) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "campaign %s: %d of %d cases\n",
                summary.at("campaign").get<std::string>().c_str(),
                summary.at("cases_done").get<int>(), summary.at("cases_expected").get<int>());
  out += line;
  const Json& strategies = summary.at("strategies");
  std::snprintf(line, sizeof line, "%-24s", "completed [95 % CI]");
  out += line;
  for (const auto& [name, s] : strategies.items()) {
    std::snprintf(line, sizeof line, " | %-50s", name.c_str());
    out += line;
  }
  out += "\n";
  const auto row = [&](const std::string& label,
                       const std::function<const Json&(const Json&)>& at) {
    std::snprintf(line, sizeof line, "%-24s", label.c_str());
    out += line;
    for (const auto& [name, s] : strategies.items()) out += " | " + percent(at(s));
    out += "\n";
  };
  row("all", [](const Json& s) -> const Json& { return s.at("overall"); });
  // The safety monitor's share (docs/safety.md): completed or stopped safely, and the falls.
  std::snprintf(line, sizeof line, "%-24s", "completed or stopped");
  out += line;
  for (const auto& [name, s] : strategies.items()) out += " | " + safePercent(s.at("overall"));
  out += "\n";
  const Json& first = strategies.begin().value().at("classes");
  for (const auto& [group, classes] : first.items()) {
    for (const auto& [name, tally] : classes.items()) {
      if (tally.at("walks").get<int>() == 0) continue;
      row(group + ": " + name, [g = group, n = name](const Json& s) -> const Json& {
        return s.at("classes").at(g).at(n);
      });
    }
  }
  const Json& t = summary.at("timing");
  std::snprintf(line, sizeof line,
                "%d walks in %.1f s on %d workers: %.1f walks per core-minute (%.1f per "
                "CPU-minute), %.1f ten-step walks per core-minute (%d steps)\n",
                t.at("walks_run").get<int>(), t.at("wall_time_s").get<double>(),
                t.at("jobs").get<int>(), t.at("walks_per_core_minute").get<double>(),
                t.at("walks_per_cpu_minute").get<double>(),
                t.at("ten_step_walks_per_core_minute").get<double>(), t.at("steps_run").get<int>());
  out += line;
  return out;
}

}  // namespace exorehab::campaign
