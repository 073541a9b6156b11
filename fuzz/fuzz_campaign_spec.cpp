// libFuzzer target: the campaign spec YAML (exorehab campaign SPEC):
// parseCampaignSpec accepts or rejects with a message, and what it accepts writes back to YAML
// that reads back to the same spec.
// Run: make fuzz (every target), or build-fuzz/fuzz/fuzz_campaign_spec fuzz/corpus/campaign_spec.
#include <cstdint>
#include <string>

#include "exorehab/campaign/campaign_spec.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string text = exorehab::fuzz::textOf(bytes, size);
  exorehab::fuzz::expectAcceptOrReject(text, [&] {
    const auto spec = exorehab::campaign::parseCampaignSpec(text);
    exorehab::fuzz::expectReadsBack(text, exorehab::campaign::campaignSpecToYaml(spec),
                                    [](const std::string& yaml) {
                                      return exorehab::campaign::campaignSpecToYaml(
                                          exorehab::campaign::parseCampaignSpec(yaml));
                                    });
  });
  return 0;
}
