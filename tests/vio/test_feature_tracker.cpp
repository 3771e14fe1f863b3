#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <iostream>
#include <stdexcept>

#include <Eigen/SVD>

#include "support/recorded_data.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/feature_tracker.hpp"
#include "vio/stereo_triangulation.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------
// Recorded data: EuRoC V1_01_easy, first 4.7 s, the vehicle on the ground.

struct StereoPair {
  std::int64_t t_ns = 0;
  common::GrayImage left;
  common::GrayImage right;
};

struct RecordedSequence {
  EurocDataset dataset;
  std::vector<StereoPair> pairs;  ///< frames with both images, by equal timestamps
};

// Loaded once for all tests of the suite (190 PNG files).
const RecordedSequence* recordedSequence() {
  static const std::optional<RecordedSequence> sequence = []() -> std::optional<RecordedSequence> {
    const fs::path folder = test::recordedDataFolder() / "euroc_v101_micro";
    if (!fs::is_directory(folder)) return std::nullopt;
    RecordedSequence s;
    s.dataset = readEurocDataset(folder);
    std::map<std::int64_t, const EurocImage*> right_by_time;
    for (const EurocImage& image : s.dataset.images[1]) right_by_time[image.t_ns] = &image;
    for (const EurocImage& image : s.dataset.images[0]) {
      const auto right = right_by_time.find(image.t_ns);
      if (right == right_by_time.end()) continue;
      s.pairs.push_back({image.t_ns, loadEurocImage(image), loadEurocImage(*right->second)});
    }
    return s;
  }();
  return sequence ? &*sequence : nullptr;
}

#define REQUIRE_RECORDED_SEQUENCE(sequence)                                                                  \
  const RecordedSequence* sequence = recordedSequence();                                                      \
  if (sequence == nullptr) {                                                                                  \
    GTEST_SKIP() << "no recorded data at " << test::recordedDataFolder() / "euroc_v101_micro"                 \
                 << " (set QUADTRACK_DATA_DIR)";                                                              \
  }

std::vector<TrackedFrame> trackAll(const RecordedSequence& sequence, const FeatureTrackerOptions& options = {}) {
  FeatureTracker tracker(options, sequence.dataset.cameras[0], sequence.dataset.cameras[1]);
  std::vector<TrackedFrame> frames;
  for (const StereoPair& pair : sequence.pairs) {
    TrackResult result = tracker.track(pair.t_ns, pair.left, pair.right);
    EXPECT_TRUE(result.ok()) << result.message;
    frames.push_back(std::move(result.frame));
  }
  return frames;
}

const std::vector<TrackedFrame>& recordedFrames(const RecordedSequence& sequence) {
  static const std::vector<TrackedFrame> frames = trackAll(sequence);
  return frames;
}

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

TEST(FeatureTrackerEuroc, FirstFrameIsFullSpreadAndStereoMatched) {
  REQUIRE_RECORDED_SEQUENCE(sequence);
  ASSERT_EQ(sequence->pairs.size(), 95u);  // every left image has its right one
  const TrackedFrame& first = recordedFrames(*sequence).front();
  const FeatureTrackerOptions options;
  const int count = static_cast<int>(first.features.size());
  std::cout << "first frame: " << count << " features, " << first.stats.stereo_matched << " stereo matched\n";
  EXPECT_GE(count, static_cast<int>(0.9 * options.max_features));
  EXPECT_LE(count, options.max_features);
  EXPECT_EQ(first.stats.detected, count);
  EXPECT_EQ(first.stats.tracked, 0);
  EXPECT_GE(first.stats.stereo_matched, static_cast<int>(0.6 * count));
  // Spread: every quadrant holds features, and no two are closer than min_distance_px.
  const EurocCamera& camera = sequence->dataset.cameras[0];
  int quadrant_counts[4] = {0, 0, 0, 0};
  std::set<std::int64_t> ids;
  for (const TrackedFeature& f : first.features) {
    ++quadrant_counts[(f.uv_left_px.x() < 0.5 * camera.width ? 0 : 1) + (f.uv_left_px.y() < 0.5 * camera.height ? 0 : 2)];
    ids.insert(f.id);
    EXPECT_EQ(f.track_length, 1);
    for (const TrackedFeature& g : first.features) {
      if (g.id != f.id) {
        EXPECT_GE((f.uv_left_px - g.uv_left_px).norm(), options.min_distance_px - 1e-3);
      }
    }
  }
  EXPECT_EQ(ids.size(), first.features.size());  // unique ids
  for (int quadrant : quadrant_counts) EXPECT_GE(quadrant, count / 10) << "quadrant counts uneven";
}


// The rotation R best mapping the unit bearings `from` onto `to` (least squares, Kabsch).
Eigen::Matrix3d fitRotation(const std::vector<Vector3d>& from, const std::vector<Vector3d>& to) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) M += to[i] * from[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// The vehicle stands on the floor but not perfectly still: its image moves by up to ~3 px
// over the 4.7 s (the ground-truth estimate also shows ~0.2°, though not accurately enough
// to predict the image at 1 px). Tracks must persist, keep their ids and lengths, and move
// as one rigid scene: after the best-fitting camera rotation since the first frame is
// removed, what is left is the parallax of the translation (ground truth: ≤ 2.2 mm, i.e.
// ≤ f·2.2 mm / 1.2 m = 0.8 px at the nearest triangulated point) plus KLT noise.
TEST(FeatureTrackerEuroc, StationaryTracksPersistAndMoveRigidly) {
  REQUIRE_RECORDED_SEQUENCE(sequence);
  const std::vector<TrackedFrame>& frames = recordedFrames(*sequence);
  const EurocCamera& camera = sequence->dataset.cameras[0];
  std::map<std::int64_t, TrackedFeature> first;
  for (const TrackedFeature& f : frames.front().features) first[f.id] = f;
  std::vector<double> residuals_px;
  std::vector<double> raw_motion_px;
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const TrackedFrame& frame = frames[k];
    std::set<std::int64_t> ids;
    std::vector<Vector3d> bearings_first;
    std::vector<Vector3d> bearings_now;
    std::vector<const TrackedFeature*> tracked;
    for (const TrackedFeature& f : frame.features) {
      EXPECT_TRUE(ids.insert(f.id).second) << "duplicate id " << f.id;
      const auto origin = first.find(f.id);
      if (origin == first.end()) continue;
      EXPECT_EQ(f.track_length, static_cast<int>(k) + 1) << "id " << f.id;
      bearings_first.push_back(origin->second.xy_left_norm.homogeneous().normalized());
      bearings_now.push_back(f.xy_left_norm.homogeneous().normalized());
      tracked.push_back(&f);
      raw_motion_px.push_back((f.uv_left_px - origin->second.uv_left_px).norm());
    }
    ASSERT_GE(tracked.size(), 10u);
    const Eigen::Matrix3d R_now_first = fitRotation(bearings_first, bearings_now);
    for (std::size_t i = 0; i < tracked.size(); ++i) {
      const std::optional<Vector2d> uv_rotated_px = camera.intrinsics.project(R_now_first * bearings_first[i]);
      ASSERT_TRUE(uv_rotated_px);
      residuals_px.push_back((tracked[i]->uv_left_px - *uv_rotated_px).norm());
    }
  }
  int survivors = 0;
  for (const TrackedFeature& f : frames.back().features) survivors += first.count(f.id) != 0 ? 1 : 0;
  std::sort(residuals_px.begin(), residuals_px.end());
  const double p95 = residuals_px[residuals_px.size() * 95 / 100];
  std::cout << "first-frame features still tracked at the last frame: " << survivors << " of " << first.size()
            << "; motion since the first frame: median " << median(raw_motion_px) << " px, max "
            << *std::max_element(raw_motion_px.begin(), raw_motion_px.end()) << " px; after the fitted rotation: median "
            << median(residuals_px) << " px, 95 % " << p95 << " px, max " << residuals_px.back() << " px\n";
  EXPECT_GE(survivors, static_cast<int>(0.8 * static_cast<double>(first.size())));
  EXPECT_LT(median(residuals_px), 0.3);
  EXPECT_LT(p95, 1.0);
}

// Every stereo match triangulates in front of the rig at room depths, reprojects onto its
// right pixel, and (the rig standing still) keeps its depth over the sequence to within
// what 0.25 px of disparity noise allows: δZ = Z²/(f·b)·δd.
TEST(FeatureTrackerEuroc, StereoMatchesFitTheCalibratedRig) {
  REQUIRE_RECORDED_SEQUENCE(sequence);
  const std::vector<TrackedFrame>& frames = recordedFrames(*sequence);
  const EurocCamera& right = sequence->dataset.cameras[1];
  const FeatureTracker tracker({}, sequence->dataset.cameras[0], right);
  const Eigen::Isometry3d T_right_left = tracker.T_left_right().inverse();
  const double baseline_m = tracker.T_left_right().translation().norm();
  const double focal_px = right.intrinsics.fx;
  std::map<std::int64_t, std::vector<double>> depths_by_id;
  int matched = 0;
  int triangulated = 0;
  double min_depth_m = 1e9;
  double max_depth_m = 0.0;
  std::vector<double> match_rates;
  for (const TrackedFrame& frame : frames) {
    match_rates.push_back(static_cast<double>(frame.stats.stereo_matched) / static_cast<double>(frame.features.size()));
    for (const TrackedFeature& f : frame.features) {
      if (!f.has_right) continue;
      ++matched;
      const std::optional<Vector3d> p_left = triangulateStereo(f.xy_left_norm, f.xy_right_norm, tracker.T_left_right());
      if (!p_left) continue;
      ++triangulated;
      min_depth_m = std::min(min_depth_m, p_left->z());
      max_depth_m = std::max(max_depth_m, p_left->z());
      EXPECT_GT(p_left->z(), 0.5);
      EXPECT_LT(p_left->z(), 15.0);
      const std::optional<Vector2d> uv_right_px = right.intrinsics.project(T_right_left * *p_left);
      ASSERT_TRUE(uv_right_px);
      EXPECT_LT((*uv_right_px - f.uv_right_px).norm(), FeatureTrackerOptions{}.max_stereo_epipolar_error_px);
      depths_by_id[f.id].push_back(p_left->z());
    }
  }
  int stable = 0;
  int observed = 0;
  for (const auto& [id, depths] : depths_by_id) {
    if (depths.size() < 10) continue;
    ++observed;
    const double z = median(depths);
    const double tolerance_m = z * z / (focal_px * baseline_m) * 0.25;
    int inside = 0;
    for (const double depth : depths) inside += std::abs(depth - z) <= tolerance_m ? 1 : 0;
    stable += inside >= static_cast<int>(0.9 * static_cast<double>(depths.size())) ? 1 : 0;
  }
  std::cout << "stereo: " << matched << " matches, median rate per frame " << median(match_rates) << ", depths "
            << min_depth_m << " .. " << max_depth_m << " m; " << stable << " of " << observed
            << " features keep their depth\n";
  EXPECT_GE(triangulated, static_cast<int>(0.99 * matched));  // near-parallel rays only
  EXPECT_GE(median(match_rates), 0.6);
  EXPECT_GE(stable, static_cast<int>(0.9 * observed));
}

// ---------------------------------------------------------------------------------------
// Synthetic scenes: a textured plane facing the rig, rendered analytically so that a
// sub-pixel shift is exact (no interpolation): I(u, v) = texture(u − shift).

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr double kFocalPx = 400.0;
constexpr double kBaselineM = 0.1;

EurocCamera syntheticCamera(const std::string& name, double x_body_m) {
  EurocCamera camera;
  camera.name = name;
  camera.intrinsics.fx = camera.intrinsics.fy = kFocalPx;
  camera.intrinsics.cx = 0.5 * (kWidth - 1);
  camera.intrinsics.cy = 0.5 * (kHeight - 1);
  camera.width = kWidth;
  camera.height = kHeight;
  camera.rate_hz = 20.0;
  camera.T_body_cam.translation() = Vector3d(x_body_m, 0.0, 0.0);  // identity rotation: a rectified pair
  return camera;
}

// Gaussian blobs of random size, sign and strength over a grey background, covering a
// margin around the image so that shifted content stays textured.
class Texture {
 public:
  explicit Texture(unsigned seed, int count = 1800) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(-40.0, kWidth + 40.0), y(-40.0, kHeight + 40.0), sigma(2.0, 5.0),
        amplitude(40.0, 90.0), sign(0.0, 1.0);
    for (int i = 0; i < count; ++i) blobs_.push_back({x(rng), y(rng), sigma(rng), (sign(rng) < 0.5 ? -1.0 : 1.0) * amplitude(rng)});
  }

  // Accumulates the blobs shifted by shift_px into `canvas` where `region` (in image pixels) is true.
  template <typename Region>
  void render(const Vector2d& shift_px, std::vector<double>* canvas, const Region& region) const {
    for (const Blob& blob : blobs_) {
      const double cx = blob.x + shift_px.x();
      const double cy = blob.y + shift_px.y();
      const int reach = static_cast<int>(std::ceil(4.0 * blob.sigma));
      for (int v = std::max(0, static_cast<int>(cy) - reach); v <= std::min(kHeight - 1, static_cast<int>(cy) + reach); ++v) {
        for (int u = std::max(0, static_cast<int>(cx) - reach); u <= std::min(kWidth - 1, static_cast<int>(cx) + reach); ++u) {
          if (!region(u, v)) continue;
          const double r2 = (u - cx) * (u - cx) + (v - cy) * (v - cy);
          (*canvas)[static_cast<std::size_t>(v * kWidth + u)] += blob.amplitude * std::exp(-0.5 * r2 / (blob.sigma * blob.sigma));
        }
      }
    }
  }

 private:
  struct Blob {
    double x, y, sigma, amplitude;
  };
  std::vector<Blob> blobs_;
};

common::GrayImage toImage(const std::vector<double>& canvas) {
  common::GrayImage image(kWidth, kHeight);
  for (std::size_t i = 0; i < canvas.size(); ++i) {
    image.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(128.0 + canvas[i]), 0L, 255L));
  }
  return image;
}

common::GrayImage renderShifted(const Texture& texture, const Vector2d& shift_px) {
  std::vector<double> canvas(static_cast<std::size_t>(kWidth * kHeight), 0.0);
  texture.render(shift_px, &canvas, [](int, int) { return true; });
  return toImage(canvas);
}

// An axis-aligned image rectangle, shrunk by `margin` px.
struct Box {
  int x0, y0, x1, y1;
  bool contains(const Vector2d& uv, double margin = 0.0) const {
    return uv.x() >= x0 + margin && uv.x() <= x1 - margin && uv.y() >= y0 + margin && uv.y() <= y1 - margin;
  }
  bool contains(int u, int v) const { return u >= x0 && u <= x1 && v >= y0 && v <= y1; }
};

std::map<std::int64_t, TrackedFeature> byId(const TrackedFrame& frame) {
  std::map<std::int64_t, TrackedFeature> features;
  for (const TrackedFeature& f : frame.features) features[f.id] = f;
  return features;
}

// KLT is unbiased on a smooth texture: 8-bit rounding leaves ~0.01 px, far inside 0.1 px.
TEST(FeatureTrackerSynthetic, RecoversASubPixelShiftAndKeepsIds) {
  const Texture texture(7);
  const Vector2d shift_px(2.3, -1.6);
  const common::GrayImage frame0 = renderShifted(texture, Vector2d::Zero());
  const common::GrayImage frame1 = renderShifted(texture, shift_px);
  FeatureTracker tracker({}, syntheticCamera("cam0", 0.0), syntheticCamera("cam1", kBaselineM));
  const TrackResult first = tracker.track(1000, frame0, frame0);
  ASSERT_TRUE(first.ok()) << first.message;
  const TrackResult second = tracker.track(2000, frame1, frame1);
  ASSERT_TRUE(second.ok()) << second.message;
  ASSERT_GE(first.frame.features.size(), 140u);
  const std::map<std::int64_t, TrackedFeature> before = byId(first.frame);
  const std::int64_t max_first_id = before.rbegin()->first;
  EXPECT_GE(second.frame.stats.tracked, static_cast<int>(0.95 * static_cast<double>(before.size())));
  EXPECT_EQ(second.frame.stats.rejected_ransac, 0);
  for (const TrackedFeature& f : second.frame.features) {
    const auto origin = before.find(f.id);
    if (origin == before.end()) {
      EXPECT_GT(f.id, max_first_id);
      EXPECT_EQ(f.track_length, 1);
      continue;
    }
    EXPECT_EQ(f.track_length, 2);
    EXPECT_LT((f.uv_left_px - origin->second.uv_left_px - shift_px).norm(), 0.1) << "id " << f.id << " at " << origin->second.uv_left_px.transpose() << " error " << (f.uv_left_px - origin->second.uv_left_px - shift_px).transpose();
    const Vector2d xy_expected((f.uv_left_px.x() - 0.5 * (kWidth - 1)) / kFocalPx, (f.uv_left_px.y() - 0.5 * (kHeight - 1)) / kFocalPx);
    EXPECT_LT((f.xy_left_norm - xy_expected).norm(), 1e-9);
    // The frames are 1 µs apart: the velocity is the shift (to the KLT's 0.1 px) per µs.
    const Vector2d velocity_expected = shift_px / kFocalPx / 1e-6;
    EXPECT_LT((f.velocity_left_norm_s - velocity_expected).norm(), 0.1 / kFocalPx / 1e-6);
    if (f.has_right && origin->second.has_right) {
      EXPECT_LT((f.velocity_right_norm_s - velocity_expected).norm(), 0.1 / kFocalPx / 1e-6);
    } else {
      EXPECT_EQ(f.velocity_right_norm_s, f.velocity_left_norm_s);
    }
  }
  for (const TrackedFeature& f : first.frame.features) EXPECT_EQ(f.velocity_left_norm_s, Vector2d::Zero());
}

// A plane at depth Z seen by a rectified pair of baseline b: the right image is the left
// one moved by the disparity d = f·b/Z. 0.1 px of disparity error is δZ = Z²/(f·b)·0.1.
// A patch of the right image moved 4 px vertically breaks the epipolar constraint: its
// matches must be rejected.
TEST(FeatureTrackerSynthetic, StereoDepthAndEpipolarRejection) {
  const Texture texture(11);
  const double depth_m = 3.7;
  const double disparity_px = kFocalPx * kBaselineM / depth_m;  // 10.81 px
  const Box off_epipolar{80, 120, 240, 280};
  const common::GrayImage left = renderShifted(texture, Vector2d::Zero());
  std::vector<double> canvas(static_cast<std::size_t>(kWidth * kHeight), 0.0);
  texture.render(Vector2d(-disparity_px, 0.0), &canvas, [&](int u, int v) { return !off_epipolar.contains(u, v); });
  texture.render(Vector2d(-disparity_px, 4.0), &canvas, [&](int u, int v) { return off_epipolar.contains(u, v); });
  const common::GrayImage right = toImage(canvas);

  FeatureTracker tracker({}, syntheticCamera("cam0", 0.0), syntheticCamera("cam1", kBaselineM));
  const TrackResult result = tracker.track(1000, left, right);
  ASSERT_TRUE(result.ok()) << result.message;
  const double depth_tolerance_m = depth_m * depth_m / (kFocalPx * kBaselineM) * 0.1;
  const double half_window_px = 0.5 * FeatureTrackerOptions{}.klt_window_px;
  int matched_outside = 0;
  int outside = 0;
  int inside_patch = 0;
  for (const TrackedFeature& f : result.frame.features) {
    // Left features whose right window straddles the patch edge see a mix of both shifts.
    const Vector2d uv_right_expected = f.uv_left_px - Vector2d(disparity_px, 0.0);
    if (off_epipolar.contains(uv_right_expected, half_window_px + 2.0)) {
      ++inside_patch;
      EXPECT_FALSE(f.has_right) << "id " << f.id << " matched across the broken epipolar line";
      continue;
    }
    if (off_epipolar.contains(uv_right_expected, -(half_window_px + 6.0))) continue;  // near the patch edge
    ++outside;
    if (!f.has_right) continue;
    ++matched_outside;
    EXPECT_LT((f.uv_right_px - uv_right_expected).norm(), 0.1) << "id " << f.id;
    const std::optional<Vector3d> p_left = triangulateStereo(f.xy_left_norm, f.xy_right_norm, tracker.T_left_right());
    ASSERT_TRUE(p_left) << "id " << f.id;
    EXPECT_NEAR(p_left->z(), depth_m, depth_tolerance_m) << "id " << f.id;
  }
  EXPECT_GE(inside_patch, 3);
  EXPECT_GE(matched_outside, static_cast<int>(0.95 * outside));
  EXPECT_GE(result.frame.stats.stereo_rejected, inside_patch);
}

// Two kinds of bad temporal matches. The rig translates parallel to a scene of two planes
// (left half at depth Z, right half at 2Z: image shifts s and s/2, so the fundamental
// matrix is unique; one plane alone would fit a family of them). A patch moves rigidly
// against the scene: KLT tracks it cleanly and only RANSAC can see it, its motion being
// 8.9 px off the epipolar lines (parallel to s). The motions are several times the 1 px
// RANSAC threshold: with motions of about that threshold, an F with a finite epipole
// bends its lines enough to fit the patch as well. Another patch changes its content:
// KLT or the back-track check loses it. No track may survive with a motion other than
// its plane's.
TEST(FeatureTrackerSynthetic, RejectsInconsistentAndChangedPatches) {
  const Texture texture(3);
  const Texture other_texture(4);
  const Vector2d near_shift_px(9.0, -6.0);
  const Vector2d far_shift_px = 0.5 * near_shift_px;
  const Vector2d patch_shift_px(-4.0, -8.0);
  const Box near_half{0, 0, kWidth / 2 - 1, kHeight - 1};
  const Box moving{400, 120, 580, 300};   // in the far half
  const Box changed{60, 280, 240, 440};   // in the near half
  const auto regionShift = [&](const Vector2d& uv) { return near_half.contains(uv) ? near_shift_px : far_shift_px; };
  std::vector<double> canvas(static_cast<std::size_t>(kWidth * kHeight), 0.0);
  texture.render(near_shift_px, &canvas, [&](int u, int v) { return near_half.contains(u, v) && !changed.contains(u, v); });
  texture.render(far_shift_px, &canvas, [&](int u, int v) { return !near_half.contains(u, v) && !moving.contains(u, v); });
  texture.render(patch_shift_px, &canvas, [&](int u, int v) { return moving.contains(u, v); });
  other_texture.render(near_shift_px, &canvas, [&](int u, int v) { return changed.contains(u, v); });
  const common::GrayImage frame0 = renderShifted(texture, Vector2d::Zero());
  const common::GrayImage frame1 = toImage(canvas);

  FeatureTracker tracker({}, syntheticCamera("cam0", 0.0), syntheticCamera("cam1", kBaselineM));
  const TrackResult first = tracker.track(1000, frame0, frame0);
  const TrackResult second = tracker.track(2000, frame1, frame1);
  ASSERT_TRUE(first.ok() && second.ok());
  const std::map<std::int64_t, TrackedFeature> before = byId(first.frame);
  // Windows straddling a boundary see two motions; only features clear of them count.
  const double margin_px = 0.5 * FeatureTrackerOptions{}.klt_window_px + 3.0;
  const auto nearBoundary = [&](const Vector2d& uv) {
    return std::abs(uv.x() - kWidth / 2.0) < margin_px || moving.contains(uv, -margin_px) || changed.contains(uv, -margin_px);
  };
  int moving_interior = 0;
  int consistent = 0;
  for (const auto& [id, f] : before) {
    moving_interior += moving.contains(f.uv_left_px, margin_px) ? 1 : 0;
    consistent += nearBoundary(f.uv_left_px) ? 0 : 1;
  }
  ASSERT_GE(moving_interior, 8);
  int survivors = 0;
  for (const TrackedFeature& f : second.frame.features) {
    const auto origin = before.find(f.id);
    if (origin == before.end()) continue;
    const Vector2d& uv0 = origin->second.uv_left_px;
    EXPECT_FALSE(moving.contains(uv0, margin_px) || changed.contains(uv0, margin_px))
        << "id " << f.id << " from " << uv0.transpose() << " survived inside a bad patch, moved by "
        << (f.uv_left_px - uv0).transpose();
    if (nearBoundary(uv0)) continue;
    ++survivors;
    EXPECT_LT((f.uv_left_px - uv0 - regionShift(uv0)).norm(), 0.1) << "id " << f.id << " from " << uv0.transpose();
  }
  const FrontEndStats& stats = second.frame.stats;
  EXPECT_GE(stats.rejected_ransac, moving_interior);
  EXPECT_GT(stats.lost_back_track + stats.lost_klt, 0);
  EXPECT_GE(survivors, static_cast<int>(0.95 * consistent));
}

TEST(FeatureTrackerOptions, IsValidNamesTheBadField) {
  std::string error;
  EXPECT_TRUE(FeatureTrackerOptions{}.isValid(&error)) << error;
  const std::vector<std::pair<std::string, std::function<void(FeatureTrackerOptions&)>>> cases = {
      {"max_features", [](FeatureTrackerOptions& o) { o.max_features = 0; }},
      {"min_distance_px", [](FeatureTrackerOptions& o) { o.min_distance_px = -1.0; }},
      {"min_distance_px", [](FeatureTrackerOptions& o) { o.min_distance_px = std::nan(""); }},
      {"quality_level", [](FeatureTrackerOptions& o) { o.quality_level = 0.0; }},
      {"quality_level", [](FeatureTrackerOptions& o) { o.quality_level = 1.0; }},
      {"klt_window_px", [](FeatureTrackerOptions& o) { o.klt_window_px = 3; }},
      {"pyramid_levels", [](FeatureTrackerOptions& o) { o.pyramid_levels = -1; }},
      {"pyramid_levels", [](FeatureTrackerOptions& o) { o.pyramid_levels = 9; }},
      {"stereo_pyramid_levels", [](FeatureTrackerOptions& o) { o.stereo_pyramid_levels = 4; }},
      {"klt_max_iterations", [](FeatureTrackerOptions& o) { o.klt_max_iterations = 0; }},
      {"klt_epsilon_px", [](FeatureTrackerOptions& o) { o.klt_epsilon_px = 0.0; }},
      {"max_back_track_error_px", [](FeatureTrackerOptions& o) { o.max_back_track_error_px = 0.0; }},
      {"max_back_track_error_px", [](FeatureTrackerOptions& o) { o.max_back_track_error_px = INFINITY; }},
      {"ransac_threshold_px", [](FeatureTrackerOptions& o) { o.ransac_threshold_px = -0.5; }},
      {"ransac_confidence", [](FeatureTrackerOptions& o) { o.ransac_confidence = 1.0; }},
      {"max_stereo_epipolar_error_px", [](FeatureTrackerOptions& o) { o.max_stereo_epipolar_error_px = std::nan(""); }},
      {"border_px", [](FeatureTrackerOptions& o) { o.border_px = -1; }},
  };
  for (const auto& [field, corrupt] : cases) {
    FeatureTrackerOptions options;
    corrupt(options);
    error.clear();
    EXPECT_FALSE(options.isValid(&error)) << field;
    EXPECT_NE(error.find(field), std::string::npos) << field << ": " << error;
    EXPECT_FALSE(options.isValid(nullptr));
    EXPECT_THROW(FeatureTracker(options, syntheticCamera("cam0", 0.0), syntheticCamera("cam1", kBaselineM)),
                 std::invalid_argument)
        << field;
  }
  EurocCamera bad_camera = syntheticCamera("cam1", kBaselineM);
  bad_camera.intrinsics.fx = 0.0;
  EXPECT_THROW(FeatureTracker({}, syntheticCamera("cam0", 0.0), bad_camera), std::invalid_argument);
}

// Bad frames are reported and leave the tracker as it was: the next good frame tracks on.
TEST(FeatureTrackerInput, BadFramesAreReportedNotThrown) {
  const Texture texture(5);
  const common::GrayImage image = renderShifted(texture, Vector2d::Zero());
  FeatureTracker tracker({}, syntheticCamera("cam0", 0.0), syntheticCamera("cam1", kBaselineM));
  EXPECT_EQ(tracker.track(100, common::GrayImage{}, image).status, TrackStatus::kEmptyImage);
  EXPECT_EQ(tracker.track(100, image, common::GrayImage{}).status, TrackStatus::kEmptyImage);
  const TrackResult wrong_size = tracker.track(100, image, common::GrayImage(kWidth / 2, kHeight));
  EXPECT_EQ(wrong_size.status, TrackStatus::kWrongImageSize);
  EXPECT_NE(wrong_size.message.find("right"), std::string::npos) << wrong_size.message;
  common::GrayImage inconsistent = image;
  inconsistent.pixels.resize(100);  // width × height no longer matches the pixels
  EXPECT_EQ(tracker.track(100, inconsistent, image).status, TrackStatus::kWrongImageSize);

  ASSERT_TRUE(tracker.track(100, image, image).ok());
  const TrackResult repeated = tracker.track(100, image, image);
  EXPECT_EQ(repeated.status, TrackStatus::kNonIncreasingTime);
  EXPECT_STREQ(toString(repeated.status), "non_increasing_time");
  EXPECT_EQ(tracker.track(50, image, image).status, TrackStatus::kNonIncreasingTime);
  EXPECT_EQ(tracker.track(150, image, common::GrayImage(3, 3)).status, TrackStatus::kWrongImageSize);
  const TrackResult next = tracker.track(200, image, image);
  ASSERT_TRUE(next.ok()) << next.message;
  EXPECT_GE(next.frame.stats.tracked, 140);
  EXPECT_EQ(next.frame.stats.detected, FeatureTrackerOptions{}.max_features - next.frame.stats.tracked);

  tracker.reset();  // forgets the features, keeps counting ids up
  const TrackResult after_reset = tracker.track(100, image, image);
  ASSERT_TRUE(after_reset.ok());
  EXPECT_EQ(after_reset.frame.stats.tracked, 0);
  EXPECT_GT(after_reset.frame.features.front().id, next.frame.features.back().id);
}

// ---------------------------------------------------------------------------------------
// Triangulation

Eigen::Isometry3d testRig() {
  Eigen::Isometry3d T_left_right = Eigen::Isometry3d::Identity();
  T_left_right.linear() = Eigen::AngleAxisd(0.05, Vector3d(0.2, 1.0, -0.3).normalized()).toRotationMatrix();
  T_left_right.translation() = Vector3d(0.11, 0.002, -0.001);
  return T_left_right;
}

TEST(StereoTriangulation, RecoversAPointFromExactRays) {
  const Eigen::Isometry3d T_left_right = testRig();
  for (const Vector3d& p_left : {Vector3d(0.3, -0.2, 2.5), Vector3d(-1.0, 0.5, 0.7), Vector3d(0.0, 0.0, 12.0)}) {
    const Vector3d p_right = T_left_right.inverse() * p_left;
    const std::optional<Vector3d> p = triangulateStereo(p_left.head<2>() / p_left.z(), p_right.head<2>() / p_right.z(), T_left_right);
    ASSERT_TRUE(p);
    EXPECT_LT((*p - p_left).norm(), 1e-9) << p_left.transpose();
  }
}

TEST(StereoTriangulation, ParallelRaysGiveNothing) {
  const Eigen::Isometry3d T_left_right = testRig();
  const Vector2d xy_left(0.1, -0.05);
  // The same direction seen from the right camera: a point at infinity.
  const Vector3d ray_right = T_left_right.linear().transpose() * xy_left.homogeneous();
  EXPECT_FALSE(triangulateStereo(xy_left, ray_right.head<2>() / ray_right.z(), T_left_right));
  // 0.05 mrad of parallax (a point ~2 km away) is below the default 1 mrad.
  const Vector3d p_far = 2000.0 * xy_left.homogeneous();
  const Vector3d p_far_right = T_left_right.inverse() * p_far;
  EXPECT_FALSE(triangulateStereo(xy_left, p_far_right.head<2>() / p_far_right.z(), T_left_right));
  EXPECT_TRUE(triangulateStereo(xy_left, p_far_right.head<2>() / p_far_right.z(), T_left_right, 0.0));
}

TEST(StereoTriangulation, PointsBehindTheCamerasGiveNothing) {
  const Eigen::Isometry3d T_left_right = testRig();
  const Vector3d p_behind(0.3, -0.2, -2.0);  // both rays meet 2 m behind the rig
  const Vector3d p_right = T_left_right.inverse() * p_behind;
  EXPECT_FALSE(triangulateStereo(p_behind.head<2>() / p_behind.z(), p_right.head<2>() / p_right.z(), T_left_right));
  // Diverging rays (negative disparity) meet behind as well.
  EXPECT_FALSE(triangulateStereo(Vector2d(0.0, 0.0), Vector2d(0.02, 0.0), Eigen::Isometry3d(Eigen::Translation3d(0.11, 0.0, 0.0))));
}

}  // namespace
}  // namespace quadtrack::vio
