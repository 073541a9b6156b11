// JSON lines of `exorehab plan`: parsing of problems, writing of answers.
#include "exorehab/io/plan_json.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>

namespace exorehab::io {
namespace {

constexpr std::array<std::string_view, 8> kKnownKeys = {
    "omega", "x0", "xf", "polygon", "target_time", "horizon", "samples", "remaining_path"};
constexpr std::array<std::string_view, 5> kRequiredKeys = {"omega", "x0", "xf", "polygon",
                                                           "target_time"};

std::string inQuotes(std::string_view key) {
  std::string text;
  text.reserve(key.size() + 2);
  text.append(1, '"').append(key).append(1, '"');
  return text;
}

/// Reads obj[key] as a finite number; on failure writes `error` and returns false.
bool readNumber(const Json& object, std::string_view key, double& out, std::string& error) {
  const Json& value = object.at(std::string(key));
  if (!value.is_number()) {
    error = inQuotes(key) + " must be a number, got " + value.type_name();
    return false;
  }
  out = value.get<double>();
  if (!std::isfinite(out)) {
    error = inQuotes(key) + " is not finite";
    return false;
  }
  return true;
}

/// Reads obj[key] as an array of exactly N finite numbers.
template <std::size_t N>
bool readArray(const Json& object, std::string_view key, std::array<double, N>& out,
               std::string& error) {
  const Json& value = object.at(std::string(key));
  const std::string expected = " must be an array of " + std::to_string(N) + " numbers";
  if (!value.is_array()) {
    error = inQuotes(key) + expected + ", got " + value.type_name();
    return false;
  }
  if (value.size() != N) {
    error = inQuotes(key) + expected + ", got " + std::to_string(value.size()) + " elements";
    return false;
  }
  for (std::size_t i = 0; i < N; ++i) {
    const Json& element = value[i];
    const std::string name = inQuotes(key) + "[" + std::to_string(i) + "]";
    if (!element.is_number()) {
      error = name + " must be a number, got " + element.type_name();
      return false;
    }
    out[i] = element.get<double>();
    if (!std::isfinite(out[i])) {
      error = name + " is not finite";
      return false;
    }
  }
  return true;
}

/// [cx, cy, vx, vy] -> per-axis (position, velocity).
lip::PlanarState stateFromArray(const std::array<double, 4>& a) {
  lip::PlanarState state;
  state.x = {a[0], a[2]};
  state.y = {a[1], a[3]};
  return state;
}

bool readSamples(const Json& value, int& out, std::string& error) {
  const std::string range = "an integer in [2, " + std::to_string(kMaxPlanSamples) + "]";
  if (!value.is_number_integer()) {
    error = "\"samples\" must be " + range + ", got " +
            (value.is_number_float() ? std::string("a non-integer number") : value.type_name());
    return false;
  }
  // Non-negative integers are stored unsigned, negative ones signed.
  const bool in_range = value.is_number_unsigned()
                            ? value.get<std::uint64_t>() >= 2 &&
                                  value.get<std::uint64_t>() <= std::uint64_t{kMaxPlanSamples}
                            : value.get<std::int64_t>() >= 2 &&
                                  value.get<std::int64_t>() <= std::int64_t{kMaxPlanSamples};
  if (!in_range) {
    error = "\"samples\" must be " + range + ", got " + value.dump();
    return false;
  }
  out = static_cast<int>(value.get<std::int64_t>());
  return true;
}

PlanProblemParse failure(std::string message) {
  PlanProblemParse parse;
  parse.error = std::move(message);
  return parse;
}

/// The message of a parse error without nlohmann's "[json.exception.parse_error.101] " tag.
std::string withoutExceptionTag(const char* what) {
  std::string message(what);
  if (!message.empty() && message.front() == '[') {
    const std::size_t end = message.find("] ");
    if (end != std::string::npos) message.erase(0, end + 2);
  }
  return message;
}

/// Whether the text holds a NaN or Infinity literal that a non-strict writer may have produced.
bool mentionsNonFiniteLiteral(std::string_view text) {
  for (std::string_view token : {"NaN", "nan", "Infinity", "inf"}) {
    for (std::size_t at = text.find(token); at != std::string_view::npos;
         at = text.find(token, at + 1)) {
      const char before = at == 0 ? ' ' : text[at - 1];
      const std::size_t end = at + token.size();
      const char after = end < text.size() ? text[end] : ' ';
      // A bare token, not part of a word or of a quoted string.
      if (!std::isalpha(static_cast<unsigned char>(before)) && before != '"' &&
          !std::isalpha(static_cast<unsigned char>(after)) && after != '"') {
        return true;
      }
    }
  }
  return false;
}

Json pairs(const std::vector<std::array<double, 2>>& values) {
  Json array = Json::array();
  for (const auto& v : values) array.push_back({v[0], v[1]});
  return array;
}

}  // namespace

PlanProblemParse parsePlanLine(std::string_view line) {
  Json value;
  try {
    value = Json::parse(line.begin(), line.end());
  } catch (const Json::parse_error& e) {
    std::string message = "not JSON: " + withoutExceptionTag(e.what());
    if (mentionsNonFiniteLiteral(line)) message += " (NaN and Infinity are not JSON numbers)";
    return failure(std::move(message));
  } catch (const Json::out_of_range& e) {
    return failure("not finite: " + withoutExceptionTag(e.what()));
  } catch (const std::exception& e) {
    return failure("not JSON: " + withoutExceptionTag(e.what()));
  }
  return parsePlanProblem(value);
}

PlanProblemParse parsePlanProblem(const Json& value) {
  if (!value.is_object()) {
    return failure(std::string("expected a JSON object, got ") + value.type_name());
  }
  for (const auto& item : value.items()) {
    if (std::find(kKnownKeys.begin(), kKnownKeys.end(), item.key()) == kKnownKeys.end()) {
      return failure("unknown key " + inQuotes(item.key()));
    }
  }
  for (std::string_view key : kRequiredKeys) {
    if (!value.contains(std::string(key))) return failure("missing key " + inQuotes(key));
  }

  PlanProblemParse parse;
  PlanProblem& problem = parse.problem;
  std::string& error = parse.error;
  try {
    std::array<double, 4> x0{};
    std::array<double, 4> xf{};
    std::array<double, 4> polygon{};
    if (!readNumber(value, "omega", problem.model.omega, error) ||
        !readArray(value, "x0", x0, error) || !readArray(value, "xf", xf, error) ||
        !readArray(value, "polygon", polygon, error) ||
        !readNumber(value, "target_time", problem.request.target_time, error)) {
      return parse;
    }
    problem.request.start = stateFromArray(x0);
    problem.request.goal = stateFromArray(xf);
    problem.request.polygon = {polygon[0], polygon[1], polygon[2], polygon[3]};

    if (value.contains("horizon")) {
      if (!readNumber(value, "horizon", problem.model.horizon, error)) return parse;
      if (problem.model.horizon <= 0.0) {
        error = "\"horizon\" must be positive, got " + value.at("horizon").dump();
        return parse;
      }
    }
    if (value.contains("samples") && !readSamples(value.at("samples"), problem.samples, error)) {
      return parse;
    }
    if (value.contains("remaining_path")) {
      if (!readNumber(value, "remaining_path", problem.request.remaining_path, error)) {
        return parse;
      }
      problem.has_remaining_path = true;
    }
  } catch (const std::exception& e) {
    // Not expected (every access is checked above); keeps the stream alive regardless.
    error = std::string("cannot read the problem: ") + e.what();
    return parse;
  }
  parse.ok = true;
  return parse;
}

Json planProblemToJson(const PlanProblem& problem) {
  const planning::PlanRequest& r = problem.request;
  Json value;
  value["omega"] = problem.model.omega;
  value["x0"] = {r.start.x.position, r.start.y.position, r.start.x.velocity, r.start.y.velocity};
  value["xf"] = {r.goal.x.position, r.goal.y.position, r.goal.x.velocity, r.goal.y.velocity};
  value["polygon"] = {r.polygon.x_min, r.polygon.x_max, r.polygon.y_min, r.polygon.y_max};
  value["target_time"] = r.target_time;
  value["horizon"] = problem.model.horizon;
  if (problem.samples > 0) value["samples"] = problem.samples;
  if (problem.has_remaining_path) value["remaining_path"] = r.remaining_path;
  return value;
}

PlanSamples samplePlanEvenly(const planning::PlannerData& data, double duration, int count) {
  PlanSamples samples;
  if (count < 2) return samples;
  const auto n = static_cast<std::size_t>(count);
  samples.t.reserve(n);
  samples.u.reserve(n);
  samples.c.reserve(n);
  for (int i = 0; i < count; ++i) {
    // The last time is exactly T_opt, not a rounded i * T / (N - 1).
    const double t = i + 1 == count ? duration : duration * static_cast<double>(i) / (count - 1.0);
    const planning::PlanSample s = planning::samplePlan(data, t);
    samples.t.push_back(t);
    samples.u.push_back({s.x.cop, s.y.cop});
    samples.c.push_back({s.x.com, s.y.com});
  }
  return samples;
}

Json planResultToJson(const planning::PlanResult& result, const PlanSamples* samples,
                      bool with_band) {
  Json value;
  value["status"] = planning::toString(result.status);
  value["time"] = result.time;
  Json intervals = Json::array();
  const int interval_count =
      std::clamp(result.feasible.count, 0, planning::TimeIntervals::kCapacity);
  for (int i = 0; i < interval_count; ++i) {
    const planning::TimeInterval& interval = result.feasible.interval[static_cast<std::size_t>(i)];
    intervals.push_back({interval.lower, interval.upper});
  }
  value["intervals"] = std::move(intervals);
  value["cost"] = result.cost;
  value["message"] =
      std::string(result.message.data(), strnlen(result.message.data(), result.message.size()));
  if (samples != nullptr) {
    value["t"] = samples->t;
    value["u"] = pairs(samples->u);
    value["c"] = pairs(samples->c);
  }
  if (with_band) {
    Json band = Json::array();
    const int band_count = std::clamp(result.band.count, 0, planning::VelocityBand::kCapacity);
    for (int i = 0; i < band_count; ++i) {
      const planning::VelocityBand::Range& range = result.band.range[static_cast<std::size_t>(i)];
      band.push_back({range.lower, range.upper});
    }
    value["band"] = std::move(band);
  }
  return value;
}

Json invalidLineToJson(std::string_view message) {
  Json value;
  value["status"] = planning::toString(planning::PlanStatus::invalid);
  value["time"] = 0.0;
  value["intervals"] = Json::array();
  value["cost"] = 0.0;
  value["message"] = std::string(message);
  return value;
}

std::string toJsonLine(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string answerPlanLine(std::string_view line) {
  const PlanProblemParse parse = parsePlanLine(line);
  if (!parse.ok) return toJsonLine(invalidLineToJson(parse.error));
  const PlanProblem& problem = parse.problem;

  planning::PlannerData data;  // fresh per line: the answer depends on this line only
  const planning::PlanStatus status = planning::solve(problem.model, problem.request, data);
  const bool has_plan =
      status == planning::PlanStatus::granted || status == planning::PlanStatus::overridden;

  PlanSamples samples;
  if (problem.samples >= 2 && has_plan) {
    samples = samplePlanEvenly(data, data.result.time, problem.samples);
  }
  return toJsonLine(planResultToJson(data.result, problem.samples >= 2 ? &samples : nullptr,
                                     problem.has_remaining_path));
}

}  // namespace exorehab::io
