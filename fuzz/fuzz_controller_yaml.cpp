// libFuzzer target: the controller YAML (configs/controller.yaml, --config):
// parseControllerConfig accepts or rejects with a message, and what it accepts writes back to
// YAML that reads back to the same configuration.
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_controller_yaml
// fuzz/corpus/controller_yaml.
#include <cstdint>
#include <string>

#include "exorehab/io/controller_config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string text = exorehab::fuzz::textOf(bytes, size);
  exorehab::fuzz::expectAcceptOrReject(text, [&] {
    const auto config = exorehab::io::parseControllerConfig(text);
    exorehab::fuzz::expectReadsBack(
        text, exorehab::io::controllerConfigToYaml(config), [](const std::string& yaml) {
          return exorehab::io::controllerConfigToYaml(exorehab::io::parseControllerConfig(yaml));
        });
  });
  return 0;
}
