// libFuzzer target: the model YAML (configs/model.yaml, --model-config): applyModelYaml
// over the compiled defaults, then model::validate, accept or reject with a message.
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_model_yaml fuzz/corpus/model_yaml.
#include <cstdint>
#include <string>

#include "exorehab/io/model_config.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string text = exorehab::fuzz::textOf(bytes, size);
  exorehab::fuzz::expectAcceptOrReject(text, [&] {
    exorehab::model::ModelParameters parameters;
    exorehab::io::applyModelYaml(text, parameters);
    exorehab::model::validate(parameters);
  });
  return 0;
}
