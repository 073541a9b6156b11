// libFuzzer target over the raw inputs of the online planner (docs/design.md, "Online planning"):
// no crash, no NaN, the status always one of the four, and every plan it grants or overrides is a
// real plan.
//
// Input layout (missing bytes read as zero):
//   bytes 0-1     mask: bit i set -> field i is the raw IEEE double of its 8 bytes;
//                 bit i clear -> its 8 bytes are a fraction mapped into a realistic range,
//                 so that most inputs are real solves and not only invalid ones
//   bytes 2-129   16 fields of 8 bytes: omega, horizon, x0 (cx, cy, vx, vy), xf (same),
//                 polygon (x_min, x_max or its width, y_min, y_max or its width),
//                 target time, remaining path
//   byte 130      when present: a second, warm-started solve one "tick" later, from the first
//                 plan's state after (1 + byte % 50) ms, as the controller does every tick
//   bytes 131-138 its target time (fraction of [0.001, 3.5] s)
//
// Run: make fuzz (or build-fuzz/fuzz/fuzz_planner -max_total_time=120 build-fuzz/corpus/planner).
// An empty corpus directory is seeded with a few walking problems by LLVMFuzzerInitialize.
// EXOREHAB_FUZZ_REALISTIC=1 maps every field into its realistic range whatever the mask (to
// look for bugs at the scale of a real walk only); -fork=1 -ignore_crashes=1 keeps going
// after a finding, each one written to its crash-* file.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "exorehab/planning/online_planner.hpp"

namespace {

using exorehab::planning::PlannerData;
using exorehab::planning::PlannerModel;
using exorehab::planning::PlanRequest;
using exorehab::planning::PlanResult;
using exorehab::planning::PlanStatus;

constexpr std::size_t kFieldCount = 16;
constexpr std::size_t kFieldsOffset = 2;
constexpr std::size_t kTickOffset = kFieldsOffset + 8 * kFieldCount;  // 130
constexpr std::size_t kInputSize = kTickOffset + 1 + 8;

/// Realistic range of each field in fraction mode, around a walking exoskeleton's scales
/// (docs/design.md, "The plant" and "Gait"): omega 2.5-4.5 rad/s, soles up to 0.4 m, CoM within
/// half a metre, target times up to a few seconds.
struct Range {
  double lower;
  double upper;
};
constexpr std::array<Range, kFieldCount> kRealistic = {{
    {2.5, 4.5},    // omega [rad/s]
    {0.05, 6.0},   // horizon [s]
    {-0.4, 0.5},   // x0 cx [m]
    {-0.3, 0.3},   // x0 cy [m]
    {-1.5, 1.5},   // x0 vx [m/s]
    {-1.0, 1.0},   // x0 vy [m/s]
    {-0.4, 0.5},   // xf cx [m]
    {-0.3, 0.3},   // xf cy [m]
    {-1.5, 1.5},   // xf vx [m/s]
    {-1.0, 1.0},   // xf vy [m/s]
    {-0.3, 0.1},   // polygon x_min [m]
    {0.0, 0.45},   // polygon width in x (x_max = x_min + width) [m]
    {-0.2, 0.05},  // polygon y_min [m]
    {0.0, 0.3},    // polygon width in y [m]
    {0.001, 3.5},  // target time [s]
    {-0.2, 2.0},   // remaining path [rad]
}};

struct Input {
  std::array<std::uint8_t, kInputSize> bytes{};
  std::size_t size = 0;
};

std::uint64_t word(const Input& in, std::size_t offset) {
  std::uint64_t w = 0;
  std::memcpy(&w, in.bytes.data() + offset, sizeof w);
  return w;
}

double fraction(std::uint64_t w) {
  return static_cast<double>(w >> 11) * 0x1.0p-53;
}

double rawDouble(std::uint64_t w) {
  double d = 0.0;
  std::memcpy(&d, &w, sizeof d);
  return d;
}

struct Fields {
  std::array<double, kFieldCount> value{};
  std::array<bool, kFieldCount> raw{};
};

/// EXOREHAB_FUZZ_REALISTIC=1 in the environment ignores the mask: every field realistic.
bool realisticOnly() {
  static const bool realistic = [] {
    const char* value = std::getenv("EXOREHAB_FUZZ_REALISTIC");
    return value != nullptr && std::string_view(value) == "1";
  }();
  return realistic;
}

Fields decode(const Input& in) {
  Fields f;
  const unsigned mask = realisticOnly() ? 0u : in.bytes[0] | (unsigned{in.bytes[1]} << 8);
  for (std::size_t i = 0; i < kFieldCount; ++i) {
    const std::uint64_t w = word(in, kFieldsOffset + 8 * i);
    f.raw[i] = ((mask >> i) & 1u) != 0;
    f.value[i] =
        f.raw[i] ? rawDouble(w)
                 : kRealistic[i].lower + (kRealistic[i].upper - kRealistic[i].lower) * fraction(w);
  }
  // In realistic mode the upper polygon bounds are widths above the lower ones.
  if (!f.raw[11]) f.value[11] += f.value[10];
  if (!f.raw[13]) f.value[13] += f.value[12];
  return f;
}

PlannerModel modelOf(const Fields& f) {
  return {f.value[0], f.value[1]};
}

PlanRequest requestOf(const Fields& f) {
  PlanRequest r;
  r.start = {{f.value[2], f.value[4]}, {f.value[3], f.value[5]}};
  r.goal = {{f.value[6], f.value[8]}, {f.value[7], f.value[9]}};
  r.polygon = {f.value[10], f.value[11], f.value[12], f.value[13]};
  r.target_time = f.value[14];
  r.remaining_path = f.value[15];
  return r;
}

[[noreturn]] void fail(const char* what, const PlannerModel& m, const PlanRequest& r,
                       const PlanResult& result) {
  std::fprintf(stderr,
               "fuzz_planner: %s\n  omega=%.17g horizon=%.17g\n"
               "  x0: cx=%.17g cy=%.17g vx=%.17g vy=%.17g\n"
               "  xf: cx=%.17g cy=%.17g vx=%.17g vy=%.17g\n"
               "  polygon: %.17g %.17g %.17g %.17g\n  target_time=%.17g remaining_path=%.17g\n"
               "  -> status=%d time=%.17g cost=%.17g terminal_error=%.17g intervals=%d\n",
               what, m.omega, m.horizon, r.start.x.position, r.start.y.position, r.start.x.velocity,
               r.start.y.velocity, r.goal.x.position, r.goal.y.position, r.goal.x.velocity,
               r.goal.y.velocity, r.polygon.x_min, r.polygon.x_max, r.polygon.y_min,
               r.polygon.y_max, r.target_time, r.remaining_path, static_cast<int>(result.status),
               result.time, result.cost, result.terminal_error, result.feasible.count);
  for (int i = 0; i < result.feasible.count && i < result.feasible.kCapacity; ++i) {
    const auto& interval = result.feasible.interval[static_cast<std::size_t>(i)];
    std::fprintf(stderr, "     [%.17g, %.17g]\n", interval.lower, interval.upper);
  }
  std::abort();
}

bool allFinite(const PlannerModel& m, const PlanRequest& r) {
  const double values[] = {m.omega,
                           m.horizon,
                           r.start.x.position,
                           r.start.x.velocity,
                           r.start.y.position,
                           r.start.y.velocity,
                           r.goal.x.position,
                           r.goal.x.velocity,
                           r.goal.y.position,
                           r.goal.y.velocity,
                           r.polygon.x_min,
                           r.polygon.x_max,
                           r.polygon.y_min,
                           r.polygon.y_max,
                           r.target_time};
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

/// Largest magnitude among the lengths of the problem [m], and of the velocities over omega.
double lengthScale(const PlannerModel& m, const PlanRequest& r) {
  const double omega = std::abs(m.omega);
  const double values[] = {r.start.x.position,
                           r.start.y.position,
                           r.goal.x.position,
                           r.goal.y.position,
                           r.start.x.velocity / omega,
                           r.start.y.velocity / omega,
                           r.goal.x.velocity / omega,
                           r.goal.y.velocity / omega,
                           r.polygon.x_min,
                           r.polygon.x_max,
                           r.polygon.y_min,
                           r.polygon.y_max};
  double scale = 0.0;
  for (double v : values) scale = std::fmax(scale, std::abs(v));
  return scale;
}

/// The invariants of one solve; aborts with the input when one is broken.
void check(const PlannerModel& m, const PlanRequest& r, const PlannerData& data) {
  const PlanResult& res = data.result;
  const int status = static_cast<int>(res.status);
  if (status < static_cast<int>(PlanStatus::granted) ||
      status > static_cast<int>(PlanStatus::invalid)) {
    fail("status is not one of the four", m, r, res);
  }
  if (std::memchr(res.message.data(), '\0', res.message.size()) == nullptr) {
    fail("message is not terminated", m, r, res);
  }
  const bool must_be_invalid = !allFinite(m, r) || !(m.omega > 0.0) || !(r.target_time > 0.0) ||
                               r.polygon.x_min > r.polygon.x_max ||
                               r.polygon.y_min > r.polygon.y_max;
  if (must_be_invalid && res.status != PlanStatus::invalid) {
    fail("invalid input not reported invalid", m, r, res);
  }
  if (res.feasible.count < 0 || res.feasible.count > res.feasible.kCapacity) {
    fail("interval count out of range", m, r, res);
  }
  if (res.band.count < 0 || res.band.count > res.band.kCapacity) {
    fail("band count out of range", m, r, res);
  }
  for (int i = 0; i < res.band.count; ++i) {
    const auto& range = res.band.range[static_cast<std::size_t>(i)];
    if (std::isnan(range.lower) || std::isnan(range.upper) || range.lower > range.upper) {
      fail("band range is NaN or inverted", m, r, res);
    }
  }
  if (res.status == PlanStatus::invalid) return;

  // The intervals: finite, sorted, disjoint, inside [0, horizon].
  const double time_tolerance = 1e-9 * (1.0 + std::abs(m.horizon));
  double previous_upper = -1.0;
  for (int i = 0; i < res.feasible.count; ++i) {
    const auto& interval = res.feasible.interval[static_cast<std::size_t>(i)];
    if (!std::isfinite(interval.lower) || !std::isfinite(interval.upper)) {
      fail("interval bound not finite", m, r, res);
    }
    if (interval.lower > interval.upper || interval.lower < 0.0 ||
        interval.upper > m.horizon + time_tolerance || interval.lower < previous_upper) {
      fail("intervals not sorted, disjoint and inside (0, horizon]", m, r, res);
    }
    previous_upper = interval.upper;
  }
  if (res.status == PlanStatus::infeasible) {
    if (res.feasible.count != 0) fail("infeasible but intervals reported", m, r, res);
    if (res.time != 0.0) fail("infeasible but time is not 0", m, r, res);
    return;
  }

  // granted / overridden: a real plan.
  const double T = res.time;
  if (!std::isfinite(T) || !(T > 0.0) || T > m.horizon + time_tolerance) {
    fail("time not finite or not inside (0, horizon]", m, r, res);
  }
  bool inside = false;
  for (int i = 0; i < res.feasible.count; ++i) {
    const auto& interval = res.feasible.interval[static_cast<std::size_t>(i)];
    inside =
        inside || (T >= interval.lower - time_tolerance && T <= interval.upper + time_tolerance);
  }
  if (!inside) fail("time not inside the reported intervals", m, r, res);
  // Granted: T = T_t, or T_t moved by at most kBoundarySnap onto a boundary of TT.
  bool on_boundary = false;
  for (int i = 0; i < res.feasible.count; ++i) {
    const auto& interval = res.feasible.interval[static_cast<std::size_t>(i)];
    on_boundary = on_boundary || T == interval.lower || T == interval.upper;
  }
  const double granted_slack =
      on_boundary ? exorehab::planning::kBoundarySnap + time_tolerance : time_tolerance;
  if (res.status == PlanStatus::granted && std::abs(T - r.target_time) > granted_slack) {
    fail("granted but time differs from the target time", m, r, res);
  }
  if (!std::isfinite(res.cost) || res.cost < 0.0) fail("cost not finite or negative", m, r, res);
  if (!std::isfinite(res.terminal_error)) fail("terminal error not finite", m, r, res);

  const double length_tolerance = 1e-9 * (1.0 + lengthScale(m, r));
  constexpr int kSamples = 17;
  for (int i = 0; i < kSamples; ++i) {
    const double t = i + 1 == kSamples ? T : T * i / (kSamples - 1.0);
    const auto s = exorehab::planning::samplePlan(data, t);
    const double values[] = {s.x.com, s.x.velocity, s.x.cop, s.x.dcm,
                             s.y.com, s.y.velocity, s.y.cop, s.y.dcm};
    for (double v : values) {
      if (!std::isfinite(v)) fail("plan sample not finite", m, r, res);
    }
    if (s.x.cop < r.polygon.x_min - length_tolerance ||
        s.x.cop > r.polygon.x_max + length_tolerance ||
        s.y.cop < r.polygon.y_min - length_tolerance ||
        s.y.cop > r.polygon.y_max + length_tolerance) {
      fail("CoP of the plan outside the polygon", m, r, res);
    }
  }
}

/// The controller's next tick: the state the plan reaches after dt, a new target time, and a
/// warm-started solve on the same PlannerData.
void nextTick(const Input& in, const PlannerModel& m, const PlanRequest& first, PlannerData& data) {
  const double dt = 1e-3 * (1 + in.bytes[kTickOffset] % 50);
  if (!(dt < data.result.time)) return;
  const auto s = exorehab::planning::samplePlan(data, dt);
  PlanRequest next = first;
  next.start = {{s.x.com, s.x.velocity}, {s.y.com, s.y.velocity}};
  next.target_time = 0.001 + 3.499 * fraction(word(in, kTickOffset + 1));
  exorehab::planning::solve(m, next, data);
  check(m, next, data);
}

/// A problem written in raw mode (all mask bits set), for the seed corpus.
Input rawInput(const std::array<double, kFieldCount>& values, int tick) {
  Input in;
  in.bytes[0] = 0xff;
  in.bytes[1] = 0xff;
  for (std::size_t i = 0; i < kFieldCount; ++i) {
    std::memcpy(in.bytes.data() + kFieldsOffset + 8 * i, &values[i], sizeof(double));
  }
  in.size = kTickOffset;
  if (tick >= 0) {
    in.bytes[kTickOffset] = static_cast<std::uint8_t>(tick);
    const std::uint64_t half = std::uint64_t{1} << 62;  // target 0.9 s or so
    std::memcpy(in.bytes.data() + kTickOffset + 1, &half, sizeof half);
    in.size = kInputSize;
  }
  return in;
}

/// Seeds: a nominal LIP step, slow and fast paces, standing still, a DCM outside the sole.
void writeSeeds(const std::filesystem::path& directory) {
  // omega, horizon, x0 (cx, cy, vx, vy), xf, polygon, target time, remaining path
  const std::array<std::array<double, kFieldCount>, 6> seeds = {{
      {3.4, 5.0, -0.1, 0.03, 0.2, -0.05, 0.1, 0.03, 0.2, 0.05, -0.057, 0.293, -0.061, 0.061, 0.9,
       0.6},
      {3.4, 5.0, -0.1, 0.03, 0.2, -0.05, 0.1, 0.03, 0.2, 0.05, -0.057, 0.293, -0.061, 0.061, 1.5,
       0.6},
      {3.4, 5.0, -0.1, 0.03, 0.2, -0.05, 0.1, 0.03, 0.2, 0.05, -0.057, 0.293, -0.061, 0.061, 0.45,
       0.6},
      {3.13, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.057, 0.293, -0.061, 0.061, 0.8, 0.5},
      {4.0, 2.0, 0.25, 0.0, 1.2, 0.0, 0.1, 0.0, 0.2, 0.0, -0.057, 0.293, -0.061, 0.061, 0.7, 0.4},
      {2.8, 5.0, 0.0, 0.05, 0.1, -0.3, 0.05, -0.05, 0.1, 0.3, -0.05, 0.25, -0.06, 0.06, 0.3, 1.0},
  }};
  int index = 0;
  for (const auto& seed : seeds) {
    const Input in = rawInput(seed, index % 2 == 0 ? 0 : 9);
    std::ofstream file(directory / ("seed-" + std::to_string(index++)), std::ios::binary);
    file.write(reinterpret_cast<const char*>(in.bytes.data()),
               static_cast<std::streamsize>(in.size));
  }
}

}  // namespace

/// Seeds the first corpus directory given on the command line when it holds no input yet.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  for (int i = 1; i < *argc; ++i) {
    const std::string_view arg = (*argv)[i];
    if (arg.empty() || arg.front() == '-') continue;
    std::error_code error;
    const std::filesystem::path directory(arg);
    if (!std::filesystem::is_directory(directory, error)) continue;
    bool has_input = false;
    for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
      has_input = has_input || entry.path().filename() != ".keep";
    }
    if (!has_input) writeSeeds(directory);
    break;
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  Input in;
  in.size = size < kInputSize ? size : kInputSize;
  if (in.size > 0) std::memcpy(in.bytes.data(), bytes, in.size);

  const Fields fields = decode(in);
  const PlannerModel model = modelOf(fields);
  const PlanRequest request = requestOf(fields);
  PlannerData data;
  exorehab::planning::solve(model, request, data);
  check(model, request, data);

  const bool has_plan =
      data.result.status == PlanStatus::granted || data.result.status == PlanStatus::overridden;
  if (has_plan && in.size > kTickOffset) nextTick(in, model, request, data);
  return 0;
}
