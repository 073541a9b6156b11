// libFuzzer target: the `--set key=value` overrides of `exorehab model`, `walk`, `campaign`
// (model keys) and `exorehab gait` (gait keys). The first byte picks the table; the rest is the
// assignment, applied over the defaults and validated, accepted or rejected with a message.
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_set fuzz/corpus/set.
#include <cstdint>
#include <string>

#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/io/model_config.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size == 0) return 0;
  const bool gait_keys = bytes[0] % 2 == 1;
  const std::string text = exorehab::fuzz::textOf(bytes + 1, size - 1);
  exorehab::fuzz::expectAcceptOrReject(text, [&] {
    if (gait_keys) {
      exorehab::gait::GaitParameters parameters;
      exorehab::gait::applyGaitOverride(text, parameters);
      exorehab::gait::validate(parameters);
    } else {
      exorehab::model::ModelParameters parameters;
      exorehab::io::applyParameterOverride(text, parameters);
      exorehab::model::validate(parameters);
    }
  });
  return 0;
}
