// libFuzzer target: one JSON line of `exorehab plan`: answerPlanLine never throws, and
// its answer is one JSON object whose status is one of the four (a malformed line: invalid).
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_plan_line fuzz/corpus/plan_line.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "exorehab/io/plan_json.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string text = exorehab::fuzz::textOf(bytes, size);
  std::string answer;
  try {
    answer = exorehab::io::answerPlanLine(text);
  } catch (const std::exception& e) {
    exorehab::fuzz::finding(std::string("answerPlanLine threw: ") + e.what(), text);
  }
  const auto json = nlohmann::json::parse(answer, nullptr, /*allow_exceptions=*/false);
  if (!json.is_object() || !json.contains("status") || !json["status"].is_string()) {
    exorehab::fuzz::finding("answer is not an object with a status: " + answer, text);
  }
  const std::string status = json["status"].get<std::string>();
  if (status != "granted" && status != "overridden" && status != "infeasible" &&
      status != "invalid") {
    exorehab::fuzz::finding("status is not one of the four: " + answer, text);
  }
  if (answer.find('\n') != std::string::npos) exorehab::fuzz::finding("answer spans lines", text);
  return 0;
}
