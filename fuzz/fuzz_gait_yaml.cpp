// libFuzzer target: the gait YAML (configs/gait.yaml, --gait-config):
// parseGaitParameters (which validates) accepts or rejects with a message.
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_gait_yaml fuzz/corpus/gait_yaml.
#include <cstdint>
#include <string>

#include "exorehab/gait/gait_parameters.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string text = exorehab::fuzz::textOf(bytes, size);
  exorehab::fuzz::expectAcceptOrReject(text, [&] {
    const auto parameters = exorehab::gait::parseGaitParameters(text);
    exorehab::gait::validate(parameters);
  });
  return 0;
}
