// libFuzzer target: the pace strings of `exorehab walk --pace` (square:MAGNITUDE,DURATION_MS,
// patient:R1,R2,...) and the rows of a pace CSV file. The first byte picks the reader; the rest
// is its text. parsePace of any other text opens a file of that name, so the fuzzer reaches the
// file format through parsePaceTable instead and never opens files.
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_pace fuzz/corpus/pace.
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "exorehab/sim/walk_runner.hpp"
#include "fuzz_input.hpp"

namespace {

/// What an accepted pace must be: ratios positive and finite, table times increasing.
void checkPace(const exorehab::sim::PaceProfile& pace, const std::string& input) {
  using exorehab::fuzz::finding;
  if (!(pace.magnitude > 0.0) || !std::isfinite(pace.magnitude) || !(pace.duration >= 0.0) ||
      !std::isfinite(pace.duration)) {
    finding("accepted square pace out of range", input);
  }
  for (double r : pace.step_ratios) {
    if (!(r > 0.0) || !std::isfinite(r)) finding("accepted patient ratio not positive", input);
  }
  if (pace.table_time.size() != pace.table_ratio.size()) finding("table columns differ", input);
  for (std::size_t i = 0; i < pace.table_time.size(); ++i) {
    if (!std::isfinite(pace.table_time[i]) || !(pace.table_ratio[i] > 0.0) ||
        !std::isfinite(pace.table_ratio[i]) ||
        (i > 0 && !(pace.table_time[i] > pace.table_time[i - 1]))) {
      finding("accepted table row out of range", input);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size == 0) return 0;
  const std::array<const char*, 3> readers = {"square:", "patient:", ""};  // "": a CSV file
  const std::string prefix = readers[bytes[0] % readers.size()];
  const std::string text = prefix + exorehab::fuzz::textOf(bytes + 1, size - 1);
  exorehab::fuzz::expectAcceptOrReject(text, [&] {
    if (prefix.empty()) {
      std::istringstream rows(text);
      checkPace(exorehab::sim::parsePaceTable(rows, "fuzz.csv"), text);
    } else {
      checkPace(exorehab::sim::parsePace(text), text);
    }
  });
  return 0;
}
