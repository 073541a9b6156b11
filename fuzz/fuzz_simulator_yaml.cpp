// libFuzzer target: the simulator YAML (configs/simulator.yaml, --sim-config):
// parseSimulatorConfig accepts or rejects with a message, and what it accepts writes back to
// YAML that reads back to the same configuration.
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_simulator_yaml fuzz/corpus/simulator_yaml.
#include <cstdint>
#include <string>

#include "exorehab/io/simulator_config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string text = exorehab::fuzz::textOf(bytes, size);
  exorehab::fuzz::expectAcceptOrReject(text, [&] {
    const auto config = exorehab::io::parseSimulatorConfig(text);
    exorehab::fuzz::expectReadsBack(
        text, exorehab::io::simulatorConfigToYaml(config), [](const std::string& yaml) {
          return exorehab::io::simulatorConfigToYaml(exorehab::io::parseSimulatorConfig(yaml));
        });
  });
  return 0;
}
