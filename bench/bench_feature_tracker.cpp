// The VIO front end's time per stereo frame on the recorded EuRoC V1_01 excerpt (752×480,
// 91 stereo pairs): KLT tracking, RANSAC, corner top-up and stereo matching. The VIO's
// budget is 15 ms per stereo frame for front and back end together.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include "support/recorded_data.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/feature_tracker.hpp"

namespace {

using namespace quadtrack;

struct StereoPair {
  std::int64_t t_ns = 0;
  common::GrayImage left;
  common::GrayImage right;
};

struct Sequence {
  std::vector<vio::EurocCamera> cameras;
  std::vector<StereoPair> pairs;
};

std::filesystem::path dataFolder() { return test::recordedDataFolder() / "euroc_v101_micro"; }

// The images decoded once, so that only tracking is timed; pairs by equal timestamps
// (cam1 misses 4 images).
const Sequence* sequence() {
  static const std::optional<Sequence> loaded = []() -> std::optional<Sequence> {
    if (!std::filesystem::is_directory(dataFolder())) return std::nullopt;
    const vio::EurocDataset dataset = vio::readEurocDataset(dataFolder());
    Sequence s{dataset.cameras, {}};
    std::map<std::int64_t, const vio::EurocImage*> right_by_time;
    for (const vio::EurocImage& image : dataset.images[1]) right_by_time[image.t_ns] = &image;
    for (const vio::EurocImage& image : dataset.images[0]) {
      const auto right = right_by_time.find(image.t_ns);
      if (right != right_by_time.end()) {
        s.pairs.push_back({image.t_ns, vio::loadEurocImage(image), vio::loadEurocImage(*right->second)});
      }
    }
    return s;
  }();
  return loaded ? &*loaded : nullptr;
}

// One iteration is one stereo frame; the tracker runs over the sequence and starts over
// (reset, timestamps shifted to keep increasing) at its end.
void BM_FeatureTrackerStereoFrame(benchmark::State& state) {
  const Sequence* s = sequence();
  if (s == nullptr) {
    state.SkipWithError(("no recorded data at " + dataFolder().string()).c_str());
    return;
  }
  vio::FeatureTracker tracker(vio::FeatureTrackerOptions{}, s->cameras[0], s->cameras[1]);
  const std::int64_t sequence_ns = s->pairs.back().t_ns - s->pairs.front().t_ns + 50'000'000;
  std::size_t index = 0;
  std::int64_t offset_ns = 0;
  std::int64_t features = 0;
  std::int64_t stereo = 0;
  for (auto _ : state) {
    const StereoPair& pair = s->pairs[index];
    const vio::TrackResult result = tracker.track(pair.t_ns + offset_ns, pair.left, pair.right);
    benchmark::DoNotOptimize(result);
    features += static_cast<std::int64_t>(result.frame.features.size());
    stereo += result.frame.stats.stereo_matched;
    if (++index == s->pairs.size()) {
      index = 0;
      offset_ns += sequence_ns;
      tracker.reset();
    }
  }
  const double frames = static_cast<double>(state.iterations());
  state.counters["features"] = static_cast<double>(features) / frames;
  state.counters["stereo"] = static_cast<double>(stereo) / frames;
}
BENCHMARK(BM_FeatureTrackerStereoFrame)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
