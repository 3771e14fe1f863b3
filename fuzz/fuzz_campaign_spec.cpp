// campaign::parseCampaignSpec on a campaign file, its relative paths (scenario files, fault
// set files, binaries) taken from an empty scratch folder; then planRuns on what it read,
// when the runs number at most 100 000 (the product of the axes is not bounded by the
// parser). Documented error: common::InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "campaign/campaign_spec.hpp"
#include "common/input_error.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string base_dir = [] {
    const auto folder = quadtrack::fuzz::scratchFolder() / "empty";
    std::filesystem::create_directories(folder);
    return folder.string();
  }();
  try {
    const quadtrack::campaign::CampaignSpec spec =
        quadtrack::campaign::parseCampaignSpec(std::string(quadtrack::fuzz::asText(data, size)), "fuzz.yaml", base_dir);
    double runs = static_cast<double>(spec.worlds.size()) * static_cast<double>(spec.variants.size());
    runs *= static_cast<double>(spec.fault_sets.empty() ? 1 : spec.fault_sets.size());
    runs *= static_cast<double>(spec.seeds.empty() ? 1 : spec.seeds.size());
    if (runs <= 1e5) (void)quadtrack::campaign::planRuns(spec);
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
