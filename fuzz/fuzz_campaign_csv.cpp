// The campaign page's reader of campaign.csv: viewer::csvRows on the text, then
// campaignIndexHtml on a scratch campaign folder whose campaign.csv is the input (its runs/
// empty). Documented error: common::InputError (campaignIndexHtml; csvRows throws nothing).
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "viewer/campaign_page.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(quadtrack::fuzz::asText(data, size));
  (void)quadtrack::viewer::csvRows(text);
  const auto csv = quadtrack::fuzz::writeScratchFile("campaign/campaign.csv", text);
  std::filesystem::create_directories(csv.parent_path() / "runs");
  try {
    (void)quadtrack::viewer::campaignIndexHtml(
        csv.parent_path().string(), [](const std::string& id) { return "runs/" + id + "/replay.html"; },
        [](const std::string& id, const std::string& file) { return "runs/" + id + "/" + file; });
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
