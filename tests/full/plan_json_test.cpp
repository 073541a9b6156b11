// The JSON lines of `exorehab plan`: every malformed input is named, numbers survive exactly.
#include "exorehab/io/plan_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace exorehab::io {
namespace {

using planning::PlanStatus;

constexpr const char* kValidLine =
    R"({"omega": 3.4, "x0": [0.01, 0.02, 0.3, -0.4], "xf": [0.15, -0.03, 0.2, 0.1],)"
    R"( "polygon": [-0.057, 0.293, -0.061, 0.061], "target_time": 0.8})";

Json validObject() {
  return Json::parse(kValidLine);
}

/// The error of a line that must be rejected; fails the test if it is accepted.
std::string errorOf(const std::string& line) {
  const PlanProblemParse parse = parsePlanLine(line);
  EXPECT_FALSE(parse.ok) << line;
  EXPECT_FALSE(parse.error.empty()) << line;
  return parse.error;
}

std::string errorOfObject(const Json& value) {
  return errorOf(value.dump());
}

TEST(PlanJson, ReadsAValidLine) {
  const PlanProblemParse parse = parsePlanLine(kValidLine);
  ASSERT_TRUE(parse.ok) << parse.error;
  EXPECT_TRUE(parse.error.empty());
  const PlanProblem& p = parse.problem;
  EXPECT_EQ(p.model.omega, 3.4);
  EXPECT_EQ(p.model.horizon, 5.0);  // default T_max
  // [cx, cy, vx, vy] -> per-axis (position, velocity)
  EXPECT_EQ(p.request.start.x.position, 0.01);
  EXPECT_EQ(p.request.start.y.position, 0.02);
  EXPECT_EQ(p.request.start.x.velocity, 0.3);
  EXPECT_EQ(p.request.start.y.velocity, -0.4);
  EXPECT_EQ(p.request.goal.x.position, 0.15);
  EXPECT_EQ(p.request.goal.y.position, -0.03);
  EXPECT_EQ(p.request.goal.x.velocity, 0.2);
  EXPECT_EQ(p.request.goal.y.velocity, 0.1);
  EXPECT_EQ(p.request.polygon.x_min, -0.057);
  EXPECT_EQ(p.request.polygon.x_max, 0.293);
  EXPECT_EQ(p.request.polygon.y_min, -0.061);
  EXPECT_EQ(p.request.polygon.y_max, 0.061);
  EXPECT_EQ(p.request.target_time, 0.8);
  EXPECT_EQ(p.samples, 0);
  EXPECT_FALSE(p.has_remaining_path);
  EXPECT_LE(p.request.remaining_path, 0.0);  // no band asked
}

TEST(PlanJson, ReadsOptionalKeys) {
  Json value = validObject();
  value["horizon"] = 2.5;
  value["samples"] = 11;
  value["remaining_path"] = 0.6;
  const PlanProblemParse parse = parsePlanLine(value.dump());
  ASSERT_TRUE(parse.ok) << parse.error;
  EXPECT_EQ(parse.problem.model.horizon, 2.5);
  EXPECT_EQ(parse.problem.samples, 11);
  EXPECT_TRUE(parse.problem.has_remaining_path);
  EXPECT_EQ(parse.problem.request.remaining_path, 0.6);
}

TEST(PlanJson, AcceptsIntegersWhereNumbersAreExpected) {
  Json value = validObject();
  value["omega"] = 3;
  value["x0"] = {0, 0, 0, 0};
  value["horizon"] = 4;
  const PlanProblemParse parse = parsePlanLine(value.dump());
  ASSERT_TRUE(parse.ok) << parse.error;
  EXPECT_EQ(parse.problem.model.omega, 3.0);
  EXPECT_EQ(parse.problem.model.horizon, 4.0);
}

TEST(PlanJson, LeavesPlannerRangeChecksToThePlanner) {
  // omega <= 0, an inverted polygon and a non-positive target time are the planner's to judge
  // (it answers "invalid" with its own message); the line itself is well formed.
  Json value = validObject();
  value["omega"] = -1.0;
  value["polygon"] = {0.3, -0.05, 0.06, -0.06};
  value["target_time"] = 0.0;
  EXPECT_TRUE(parsePlanLine(value.dump()).ok);
}

TEST(PlanJson, NamesSyntaxErrors) {
  EXPECT_NE(errorOf("").find("not JSON"), std::string::npos);
  EXPECT_NE(errorOf("hello").find("not JSON"), std::string::npos);
  EXPECT_NE(errorOf(R"({"omega": 3.4,)").find("not JSON"), std::string::npos);
  EXPECT_NE(errorOf(std::string(kValidLine) + " {}").find("not JSON"), std::string::npos);
}

TEST(PlanJson, NamesNonFiniteNumbers) {
  std::string line = kValidLine;
  line.replace(line.find("3.4"), 3, "NaN");
  const std::string nan_error = errorOf(line);
  EXPECT_NE(nan_error.find("not JSON"), std::string::npos) << nan_error;
  EXPECT_NE(nan_error.find("NaN"), std::string::npos) << nan_error;

  line = kValidLine;
  line.replace(line.find("0.8"), 3, "Infinity");
  EXPECT_NE(errorOf(line).find("NaN and Infinity"), std::string::npos);

  line = kValidLine;
  line.replace(line.find("0.8"), 3, "1e999");
  const std::string overflow_error = errorOf(line);
  EXPECT_NE(overflow_error.find("not finite"), std::string::npos) << overflow_error;
  EXPECT_NE(overflow_error.find("1e999"), std::string::npos) << overflow_error;

  // Parsed values carrying a non-finite number (only possible through the Json overload).
  Json value = validObject();
  value["x0"][2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(parsePlanProblem(value).error, R"("x0"[2] is not finite)");
  value = validObject();
  value["omega"] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(parsePlanProblem(value).error, R"("omega" is not finite)");
}

TEST(PlanJson, RejectsANonObject) {
  EXPECT_EQ(errorOf("[1, 2]"), "expected a JSON object, got array");
  EXPECT_EQ(errorOf("3.4"), "expected a JSON object, got number");
  EXPECT_EQ(errorOf("null"), "expected a JSON object, got null");
}

TEST(PlanJson, NamesEachMissingKey) {
  for (const char* key : {"omega", "x0", "xf", "polygon", "target_time"}) {
    Json value = validObject();
    value.erase(key);
    EXPECT_EQ(errorOfObject(value), std::string("missing key \"") + key + "\"");
  }
}

TEST(PlanJson, NamesAnUnknownKey) {
  Json value = validObject();
  value["target_tiem"] = 0.8;
  EXPECT_EQ(errorOfObject(value), R"(unknown key "target_tiem")");
}

TEST(PlanJson, NamesWrongTypes) {
  struct Case {
    const char* key;
    Json value;
    const char* error;
  };
  const std::vector<Case> cases = {
      {"omega", "3.4", R"("omega" must be a number, got string)"},
      {"omega", true, R"("omega" must be a number, got boolean)"},
      {"omega", nullptr, R"("omega" must be a number, got null)"},
      {"target_time", Json::array({0.8}), R"("target_time" must be a number, got array)"},
      {"x0", 0.0, R"("x0" must be an array of 4 numbers, got number)"},
      {"xf", Json::object(), R"("xf" must be an array of 4 numbers, got object)"},
      {"polygon", "wide", R"("polygon" must be an array of 4 numbers, got string)"},
      {"x0", {0.0, 1.0, nullptr, 0.0}, R"("x0"[2] must be a number, got null)"},
      {"polygon", {-0.05, 0.3, "y", 0.06}, R"("polygon"[2] must be a number, got string)"},
      {"xf", {0.0, {1.0}, 0.0, 0.0}, R"("xf"[1] must be a number, got array)"},
      {"horizon", "5", R"("horizon" must be a number, got string)"},
      {"remaining_path", false, R"("remaining_path" must be a number, got boolean)"},
  };
  for (const Case& c : cases) {
    Json value = validObject();
    value[c.key] = c.value;
    EXPECT_EQ(errorOfObject(value), c.error) << value.dump();
  }
}

TEST(PlanJson, NamesWrongArrayLengths) {
  Json value = validObject();
  value["x0"] = {0.0, 0.0, 0.0};
  EXPECT_EQ(errorOfObject(value), R"("x0" must be an array of 4 numbers, got 3 elements)");
  value = validObject();
  value["polygon"] = {-0.05, 0.3, -0.06, 0.06, 0.0};
  EXPECT_EQ(errorOfObject(value), R"("polygon" must be an array of 4 numbers, got 5 elements)");
  value = validObject();
  value["xf"] = Json::array();
  EXPECT_EQ(errorOfObject(value), R"("xf" must be an array of 4 numbers, got 0 elements)");
}

TEST(PlanJson, NamesBadSamples) {
  const std::string range = "an integer in [2, " + std::to_string(kMaxPlanSamples) + "]";
  struct Case {
    Json value;
    std::string tail;
  };
  const std::vector<Case> cases = {
      {1, "got 1"},
      {0, "got 0"},
      {-3, "got -3"},
      {kMaxPlanSamples + 1, "got " + std::to_string(kMaxPlanSamples + 1)},
      {std::numeric_limits<std::uint64_t>::max(), "got 18446744073709551615"},
      {2.5, "got a non-integer number"},
      {"10", "got string"},
  };
  for (const Case& c : cases) {
    Json value = validObject();
    value["samples"] = c.value;
    EXPECT_EQ(errorOfObject(value), "\"samples\" must be " + range + ", " + c.tail)
        << c.value.dump();
  }
  Json value = validObject();
  value["samples"] = 2;
  EXPECT_TRUE(parsePlanProblem(value).ok);
}

TEST(PlanJson, NamesANonPositiveHorizon) {
  Json value = validObject();
  value["horizon"] = 0.0;
  EXPECT_EQ(errorOfObject(value), R"("horizon" must be positive, got 0.0)");
  value["horizon"] = -2;
  EXPECT_EQ(errorOfObject(value), R"("horizon" must be positive, got -2)");
}

TEST(PlanJson, ProblemRoundTripsBitExact) {
  PlanProblem problem;
  problem.model.omega = std::sqrt(9.81 / 0.85);
  problem.model.horizon = 1.0 / 3.0;
  problem.request.start = {{0.1 + 0.2, -1e-300}, {5e-324, 0.7}};
  problem.request.goal = {{-0.0, 1.0 / 7.0}, {123456.789e-12, -2.0 / 3.0}};
  problem.request.polygon = {-0.057, 0.293, -0.061, 0.061};
  problem.request.target_time = std::nextafter(0.8, 1.0);
  problem.request.remaining_path = 0.6;
  problem.has_remaining_path = true;
  problem.samples = 7;

  const PlanProblemParse parse = parsePlanLine(toJsonLine(planProblemToJson(problem)));
  ASSERT_TRUE(parse.ok) << parse.error;
  const PlanProblem& back = parse.problem;
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  EXPECT_TRUE(same(back.model.omega, problem.model.omega));
  EXPECT_TRUE(same(back.model.horizon, problem.model.horizon));
  EXPECT_TRUE(same(back.request.start.x.position, problem.request.start.x.position));
  EXPECT_TRUE(same(back.request.start.x.velocity, problem.request.start.x.velocity));
  EXPECT_TRUE(same(back.request.start.y.position, problem.request.start.y.position));
  EXPECT_TRUE(same(back.request.start.y.velocity, problem.request.start.y.velocity));
  EXPECT_TRUE(same(back.request.goal.x.position, problem.request.goal.x.position));
  EXPECT_TRUE(same(back.request.goal.x.velocity, problem.request.goal.x.velocity));
  EXPECT_TRUE(same(back.request.goal.y.position, problem.request.goal.y.position));
  EXPECT_TRUE(same(back.request.goal.y.velocity, problem.request.goal.y.velocity));
  EXPECT_TRUE(same(back.request.target_time, problem.request.target_time));
  EXPECT_TRUE(same(back.request.remaining_path, problem.request.remaining_path));
  EXPECT_EQ(back.samples, 7);
  EXPECT_TRUE(back.has_remaining_path);
}

planning::PlanResult overriddenResult() {
  planning::PlanResult result;
  result.status = PlanStatus::overridden;
  result.time = 0.1 + 0.2;
  result.cost = 1.0 / 3.0;
  result.feasible.interval[0] = {0.2, 0.25};
  result.feasible.interval[1] = {0.3, 1.5};
  result.feasible.count = 2;
  result.band.range[0] = {0.4, 2.0};
  result.band.range[1] = {2.4, 3.0};
  result.band.count = 2;
  std::strcpy(result.message.data(), "target time 0.1 s is not feasible");
  return result;
}

TEST(PlanJson, WritesAResultInTheDocumentedOrder) {
  const Json value = planResultToJson(overriddenResult());
  std::vector<std::string> keys;
  for (const auto& item : value.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"status", "time", "intervals", "cost", "message"}));
  EXPECT_EQ(value["status"], "overridden");
  EXPECT_EQ(value["time"].get<double>(), 0.1 + 0.2);
  EXPECT_EQ(value["cost"].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(value["intervals"], Json::parse("[[0.2, 0.25], [0.3, 1.5]]"));
  EXPECT_EQ(value["message"], "target time 0.1 s is not feasible");
  // Full precision: the line reads back bit-exact.
  const Json back = Json::parse(toJsonLine(value));
  EXPECT_EQ(back["time"].get<double>(), 0.1 + 0.2);
  EXPECT_EQ(back["cost"].get<double>(), 1.0 / 3.0);
}

TEST(PlanJson, WritesSamplesAndBandWhenAsked) {
  PlanSamples samples;
  samples.t = {0.0, 0.15, 0.3};
  samples.u = {{0.01, -0.02}, {0.03, 0.0}, {0.05, 0.02}};
  samples.c = {{0.0, 0.0}, {0.02, -0.01}, {0.1, 0.0}};
  const Json value = planResultToJson(overriddenResult(), &samples, /*with_band=*/true);
  EXPECT_EQ(value["t"], Json::parse("[0.0, 0.15, 0.3]"));
  EXPECT_EQ(value["u"], Json::parse("[[0.01, -0.02], [0.03, 0.0], [0.05, 0.02]]"));
  EXPECT_EQ(value["c"], Json::parse("[[0.0, 0.0], [0.02, -0.01], [0.1, 0.0]]"));
  EXPECT_EQ(value["band"], Json::parse("[[0.4, 2.0], [2.4, 3.0]]"));

  const Json plain = planResultToJson(overriddenResult());
  EXPECT_FALSE(plain.contains("t"));
  EXPECT_FALSE(plain.contains("band"));
}

TEST(PlanJson, WritesAnInvalidAnswerWithTheSameKeys) {
  const Json value = invalidLineToJson(R"(missing key "omega")");
  EXPECT_EQ(value["status"], "invalid");
  EXPECT_EQ(value["time"].get<double>(), 0.0);
  EXPECT_EQ(value["intervals"], Json::array());
  EXPECT_EQ(value["cost"].get<double>(), 0.0);
  EXPECT_EQ(value["message"], R"(missing key "omega")");
}

TEST(PlanJson, WritesInvalidUtf8WithoutThrowing) {
  const std::string line = toJsonLine(invalidLineToJson("bad byte \xff here"));
  Json back;
  EXPECT_NO_THROW(back = Json::parse(line));
  EXPECT_EQ(back["status"], "invalid");
}

TEST(PlanJson, AnswersAMalformedLineWithItsMessage) {
  const Json answer = Json::parse(answerPlanLine(R"({"omega": 3.4})"));
  EXPECT_EQ(answer["status"], "invalid");
  EXPECT_EQ(answer["message"], R"(missing key "x0")");
}

TEST(PlanJson, AnswersAProblemThroughThePlanner) {
  // Standing still at the ankle: staying there with u = 0 is feasible for any duration.
  const std::string line =
      R"({"omega": 3.4, "x0": [0, 0, 0, 0], "xf": [0, 0, 0, 0],)"
      R"( "polygon": [-0.057, 0.293, -0.061, 0.061], "target_time": 0.8, "samples": 5,)"
      R"( "remaining_path": 0.4})";
  const Json answer = Json::parse(answerPlanLine(line));
  ASSERT_EQ(answer["status"], "granted") << answer.dump();
  EXPECT_NEAR(answer["time"].get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(answer["cost"].get<double>(), 0.0, 1e-12);
  ASSERT_EQ(answer["t"].size(), 5u);
  EXPECT_EQ(answer["t"][0].get<double>(), 0.0);
  EXPECT_EQ(answer["t"][4].get<double>(), answer["time"].get<double>());
  ASSERT_EQ(answer["u"].size(), 5u);
  ASSERT_EQ(answer["c"].size(), 5u);
  for (const auto& u : answer["u"]) {
    EXPECT_NEAR(u[0].get<double>(), 0.0, 1e-9);
    EXPECT_NEAR(u[1].get<double>(), 0.0, 1e-9);
  }
  ASSERT_TRUE(answer.contains("band"));
  EXPECT_FALSE(answer["band"].empty());
}

}  // namespace
}  // namespace exorehab::io
