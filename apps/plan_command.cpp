// `exorehab plan`: the online planner over a stream of JSON lines (stdin -> stdout).
#include <iostream>
#include <string>
#include <string_view>

#include "command_registry.hpp"
#include "exorehab/io/plan_json.hpp"

namespace exorehab::apps {
namespace {

constexpr const char* kFormat = R"(
Reads one problem per line on stdin (support-sole frame, SI units):
  {"omega": 3.4, "x0": [cx, cy, vx, vy], "xf": [cx, cy, vx, vy],
   "polygon": [xmin, xmax, ymin, ymax], "target_time": 0.8}
  optional: "horizon" (longest duration searched, s, default 5), "samples" (N >= 2),
            "remaining_path" (L_max - sigma, rad: adds the feasible-velocity band)
Writes one answer per line on stdout, in the same order:
  {"status": "granted"|"overridden"|"infeasible"|"invalid", "time": T_opt,
   "intervals": [[lo, hi], ...], "cost": int |u|^2 dt, "message": "..."}
  with "samples": also "t", "u" ([[ux, uy], ...]), "c" ([[cx, cy], ...]) at N evenly spaced
  times over [0, T_opt]; with "remaining_path": also "band" ([[vlo, vhi], ...], rad/s).
A malformed line gets an "invalid" answer saying what is wrong; empty lines are skipped.)";

/// Whether a line holds only blanks (including the '\r' of CRLF input).
bool isBlank(std::string_view line) {
  return line.find_first_not_of(" \t\r\n\f\v") == std::string_view::npos;
}

int runPlan() {
  std::string line;
  while (std::getline(std::cin, line)) {
    if (isBlank(line)) continue;
    // One answer per problem, flushed at once: the stream can drive an interactive process.
    std::cout << io::answerPlanLine(line) << '\n' << std::flush;
  }
  return 0;
}

void setupPlan(CLI::App& sub) {
  sub.footer(kFormat);
  sub.callback([] { runPlan(); });
}

const RegisterCommand registered{
    {"plan", "Solve balance-planning problems (Problem 1), one JSON line each", setupPlan}};

}  // namespace
}  // namespace exorehab::apps
