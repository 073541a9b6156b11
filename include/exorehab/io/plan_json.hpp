// JSON lines of `exorehab plan`: one planning problem in, one answer out (the planner:
// docs/design.md, "Online planning").
//
// In (support-sole frame; optional keys in brackets):
//   {"omega": 3.4, "x0": [cx, cy, vx, vy], "xf": [cx, cy, vx, vy],
//    "polygon": [xmin, xmax, ymin, ymax], "target_time": 0.8,
//    ["horizon": 5.0], ["samples": N], ["remaining_path": 0.6]}
// Out:
//   {"status": "granted"|"overridden"|"infeasible"|"invalid", "time": T_opt,
//    "intervals": [[lo, hi], ...], "cost": ..., "message": "...",
//    ["t": [...], "u": [[ux, uy], ...], "c": [[cx, cy], ...]], ["band": [[vlo, vhi], ...]]}
//
// Not on the real-time path: allocates and uses nlohmann-json freely.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "exorehab/planning/online_planner.hpp"

namespace exorehab::io {

/// JSON value of this interface: keys keep their insertion order, so answers read in the
/// documented order (status first).
using Json = nlohmann::ordered_json;

/// Most samples one line may ask for (keeps a malformed line from exhausting memory).
inline constexpr int kMaxPlanSamples = 100'000;

/// One problem of the `exorehab plan` stream, as read from its JSON line.
struct PlanProblem {
  planning::PlannerModel model;     ///< "omega" [rad/s], "horizon" [s] (default 5 s)
  planning::PlanRequest request;    ///< "x0", "xf", "polygon", "target_time", "remaining_path"
  int samples = 0;                  ///< "samples": N >= 2 evenly spaced samples; 0 = none asked
  bool has_remaining_path = false;  ///< "remaining_path" given: the answer carries "band"
};

/// Outcome of reading one line: a problem, or what is wrong with the line.
struct PlanProblemParse {
  bool ok = false;
  PlanProblem problem;  ///< meaningful only when ok
  std::string error;    ///< names the offending key or the JSON syntax error; empty when ok
};

/// Reads one problem from a JSON text. Never throws: every malformed input (not JSON, not an
/// object, missing or unknown key, wrong type, wrong array length, non-finite number, samples
/// not an integer in [2, kMaxPlanSamples], horizon not positive) gives ok = false and a
/// message naming what is wrong. Range checks of the planner itself (omega <= 0, inverted
/// polygon, target time <= 0) are left to planning::solve, which answers "invalid" for them.
PlanProblemParse parsePlanLine(std::string_view line);

/// Same, from an already parsed JSON value (the checks after the syntax).
PlanProblemParse parsePlanProblem(const Json& value);

/// The JSON object of a problem (inverse of parsePlanLine): for writing query streams.
Json planProblemToJson(const PlanProblem& problem);

/// The plan sampled at N evenly spaced times over [0, T_opt], endpoints included.
struct PlanSamples {
  std::vector<double> t;                 ///< [s]
  std::vector<std::array<double, 2>> u;  ///< CoP (ux, uy) [m]
  std::vector<std::array<double, 2>> c;  ///< CoM (cx, cy) [m]
};

/// `count` samples of the plan stored in `data` (planning::samplePlan) over [0, duration];
/// empty when count < 2.
PlanSamples samplePlanEvenly(const planning::PlannerData& data, double duration, int count);

/// The answer object for a solved problem: status, time, intervals, cost, message, plus "t",
/// "u", "c" when `samples` is given (empty arrays when there is no plan) and "band" when
/// `with_band` is set.
Json planResultToJson(const planning::PlanResult& result, const PlanSamples* samples = nullptr,
                      bool with_band = false);

/// The "invalid" answer for a line that could not be read, with `message` saying why.
Json invalidLineToJson(std::string_view message);

/// One JSON line (no trailing newline): compact, numbers in shortest round-trip form (every
/// double reads back bit-exact), invalid UTF-8 replaced instead of throwing.
std::string toJsonLine(const Json& value);

/// Solves one line of the stream and returns its answer line (no trailing newline).
/// A fresh planner per line: the answer depends on that line only.
std::string answerPlanLine(std::string_view line);

}  // namespace exorehab::io
