// The replay page's readers of a run folder (viewer::runPageHtml: world.json and
// summary.json as JSON objects, timeseries.csv and uav_truth.tum counted, trajectories.jsonl
// compacted, images.csv and its images inlined): a scratch run folder of fixed valid files,
// of which the input's first byte (mod 7) picks the one that holds the rest of the input,
// the valid file put back afterwards; a page template and script of the scratch folder's.
// Documented error: common::InputError.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "viewer/run_page.hpp"

namespace {

struct RunFile {
  const char* path;
  std::string_view valid;
};

constexpr std::array<RunFile, 7> kFiles = {{
    {"run/world.json", R"({"name":"fuzz","bounds":{"min":[0,0,0],"max":[4,4,3]},"obstacles":[]})"},
    {"run/summary.json", R"({"scenario":"fuzz","duration_s":1.0})"},
    {"run/timeseries.csv", "t,uav_x,uav_y,uav_z\n0,0,0,1\n0.1,0.1,0,1\n"},
    {"run/events.csv", "t,event,detail\n0.5,replan,ok\n"},
    {"run/trajectories.jsonl", "{\"t\":0.0,\"target_path\":[[0,0,0],[1,0,0]],\"duration\":1.25}\n"},
    {"run/uav_truth.tum", "# t x y z qx qy qz qw\n0 0 0 1 0 0 0 1\n0.1 0.1 0 1 0 0 0 1\n"},
    {"run/images.csv", "t,file\n0.5,a.jpg\n"},
}};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const RunFile& file : kFiles) quadtrack::fuzz::writeScratchFile(file.path, file.valid);
  quadtrack::fuzz::writeScratchFile("run/uav_estimate.tum", kFiles[5].valid);
  quadtrack::fuzz::writeScratchFile("run/images/a.jpg", "\xff\xd8\xff\xe0 not really a JPEG");
  quadtrack::fuzz::writeScratchFile("assets/page.html", "<title>{{TITLE}}</title><script>{{RUN}}</script><script>{{VIEWER}}</script>");
  quadtrack::fuzz::writeScratchFile("assets/viewer.js", "console.log('</script>');");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const RunFile& file = kFiles[data[0] % kFiles.size()];
  quadtrack::fuzz::writeScratchFile(file.path, quadtrack::fuzz::asText(data + 1, size - 1));
  const auto& scratch = quadtrack::fuzz::scratchFolder();
  const quadtrack::viewer::ViewerAssets assets{(scratch / "assets/page.html").string(), (scratch / "assets/viewer.js").string()};
  try {
    (void)quadtrack::viewer::runPageHtml((scratch / "run").string(), assets);
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  quadtrack::fuzz::writeScratchFile(file.path, file.valid);
  return 0;
}
