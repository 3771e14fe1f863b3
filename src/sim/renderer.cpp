#include "sim/renderer.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "common/rotation.hpp"
#include "common/validation.hpp"
#include "sim/texture.hpp"

namespace quadtrack::sim {

using common::reportInvalid;

bool CameraSpec::isValid(std::string* error) const {
  std::string why;
  if (!intrinsics.isValid(&why)) return reportInvalid(error, "camera.intrinsics: " + why);
  constexpr int kMaxSide = 16384;  // beyond any simulated sensor; guards size_t products
  if (width < 1 || width > kMaxSide) return reportInvalid(error, "camera.width must be in [1, 16384] px");
  if (height < 1 || height > kMaxSide) return reportInvalid(error, "camera.height must be in [1, 16384] px");
  return true;
}

bool RenderOptions::isValid(std::string* error) const {
  if (!std::isfinite(gain) || !(gain > 0.0)) return reportInvalid(error, "render.gain must be finite and > 0");
  if (!std::isfinite(noise_sigma) || !(noise_sigma >= 0.0)) return reportInvalid(error, "render.noise_sigma must be >= 0");
  if (motion_blur_samples < 1 || motion_blur_samples > 64) {
    return reportInvalid(error, "render.motion_blur_samples must be in [1, 64]");
  }
  if (threads < 1 || threads > 256) return reportInvalid(error, "render.threads must be in [1, 256]");
  if (supersampling < 1 || supersampling > 8) return reportInvalid(error, "render.supersampling must be in [1, 8]");
  return true;
}

namespace detail {

/// A rectangle of normalised image coordinates (x/z, y/z): the rays (x, y, 1) through it
/// form a convex pyramid from the camera centre.
struct ImageRect {
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
};

/// Normalised image coordinates (x/z, y/z) of every pixel sample, computed once per camera.
/// Without distortion they are separable (x from the column, y from the row); with it,
/// one undistorted pair per sample, NaN where undistortion did not converge.
struct RayTable {
  int samples_per_side = 1;
  int width_samples = 0;           ///< width · n
  bool separable = true;
  std::vector<double> x_of_column; ///< width · n, separable only
  std::vector<double> y_of_row;    ///< height · n, separable only
  std::vector<double> centre_x_of_column;  ///< width, the pixel centres' x, separable only
  std::vector<double> centre_y_of_row;     ///< height, their y, separable only
  std::vector<float> xy;           ///< 2 per sample, row-major over (height·n) × (width·n)
  std::vector<float> centre_xy;    ///< 2 per pixel centre, when distorted and n > 1
  ImageRect field_of_view;         ///< holds every ray's (x/z, y/z)

  /// The ray of sample (sc, sr) of pixel (col, row); false where it does not exist.
  bool sample(int col, int row, int sc, int sr, double* x, double* y) const {
    const int i = col * samples_per_side + sc;
    const int j = row * samples_per_side + sr;
    if (separable) {
      *x = x_of_column[i];
      *y = y_of_row[j];
      return true;
    }
    const std::size_t k = 2 * (static_cast<std::size_t>(j) * width_samples + i);
    *x = xy[k];
    *y = xy[k + 1];
    return std::isfinite(*x);
  }
};

/// The midpoints (k + 0.5) / n of the n equal parts of [0, 1] for every n up to a maximum:
/// where the samples of a motion-blurred pixel lie along its motion, without a division each.
class SampleFractions {
 public:
  explicit SampleFractions(int max_samples) {
    for (int n = 1; n <= max_samples; ++n) {
      for (int k = 0; k < n; ++k) values_.push_back((k + 0.5) / n);
    }
  }
  /// The n fractions for n samples, 1 <= n <= max_samples.
  const double* of(int n) const { return values_.data() + static_cast<std::size_t>(n) * (n - 1) / 2; }

 private:
  std::vector<double> values_;  ///< row n (n values) starts at n(n − 1)/2
};

/// A sharp frame before exposure: radiance (albedo × shading, the mean over the pixel's
/// samples), depth and surface of every pixel, row-major.
struct SharpFrame {
  std::vector<float> radiance;
  std::vector<float> depth_m;
  std::vector<std::uint32_t> surface;  ///< empty when the caller wants no id buffer
  /// Per pixel, how many pixels to each side along its row have the same radiance (at most
  /// kMaxFlatRadius; fewer at the image's edge): with the rows above and below, where the
  /// blur may skip its lookups (flatAround).
  std::vector<std::uint8_t> flat_run;
  /// Per segment of kSegmentColumns pixels of a row, row by row, the largest inverse depth
  /// 1/z of its pixels (0 when none hit anything).
  std::vector<double> max_inv_depth_of_segment;
};

/// Columns per segment of SharpFrame::max_inv_depth_of_segment.
constexpr int kSegmentColumns = 16;

/// Segments per row of an image `width` pixels wide.
constexpr int segmentsPerRow(int width) { return (width + kSegmentColumns - 1) / kSegmentColumns; }

/// Sharp frames of earlier exposures, kept for the next ones: a frame's buffers are
/// megabytes, and allocating them afresh for every frame costs a page fault per 4 KiB and
/// the zero-filling. Thread-safe; keeps at most kMaxKept frames.
class SharpFramePool {
 public:
  /// A frame of `pixels` pixels in `segments` row segments (an id buffer only when
  /// with_surface), its contents stale.
  SharpFrame take(std::size_t pixels, std::size_t segments, bool with_surface) {
    SharpFrame frame;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!frames_.empty()) {
        frame = std::move(frames_.back());
        frames_.pop_back();
      }
    }
    frame.radiance.resize(pixels);
    frame.depth_m.resize(pixels);
    frame.surface.resize(with_surface ? pixels : 0);
    frame.flat_run.resize(pixels);
    frame.max_inv_depth_of_segment.resize(segments);
    return frame;
  }
  /// Keeps the frame's buffers for a later take().
  void give(SharpFrame frame) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (frames_.size() < kMaxKept) frames_.push_back(std::move(frame));
  }

 private:
  static constexpr std::size_t kMaxKept = 4;  ///< frames rendered at once by one renderer's users
  std::mutex mutex_;
  std::vector<SharpFrame> frames_;
};

/// Everything the renderer computes once per world and camera.
struct RendererState {
  /// Copies the inputs and paints the world's texture tiles; the rest is filled in later.
  RendererState(const RenderWorld& world_in, const CameraSpec& camera_in, const RenderOptions& options_in)
      : world(world_in),
        camera(camera_in),
        options(options_in),
        atlas(world_in.texture_seed),
        sample_fractions(options_in.motion_blur_samples) {}

  RenderWorld world;
  CameraSpec camera;
  RenderOptions options;
  PatternAtlas atlas;
  RayTable rays;
  Eigen::Vector3d light_world = Eigen::Vector3d::UnitZ();  ///< unit, towards the light
  std::array<double, 6> world_shade{};                      ///< shading of normal ±e_k, index 2k + (positive)
  std::array<SurfaceTexture, 6> room_textures{};            ///< index 2·axis + max_side
  std::vector<SurfaceTexture> obstacle_textures;            ///< 6 per obstacle
  std::array<SurfaceTexture, 6> ugv_textures{};
  TagCodeTexture tag_code;
  SampleFractions sample_fractions;  ///< for up to options.motion_blur_samples samples
  /// The one part that changes after construction (the state is otherwise immutable).
  mutable SharpFramePool sharp_frames;
};

}  // namespace detail

namespace {

using detail::ImageRect;
using detail::RayTable;
using detail::RendererState;
using detail::SharpFrame;
using detail::kSegmentColumns;
using detail::segmentsPerRow;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kUAxis[3] = {1, 2, 0};  // texture coordinates of a face normal to axis k
constexpr int kVAxis[3] = {2, 0, 1};
/// The tag is drawn as a sticker this thick (m) over the body's top face it is coplanar
/// with: far above the rounding difference of the two intersections (~1e-16 relative), far
/// below a pixel's footprint (≥ 1e-4 m at any sensible range), so nothing else changes.
constexpr double kTagThickness_m = 1e-6;

/// Lambertian shading of a face with unit normal n: ambient plus the rest times cos(n, light).
double shadeOf(const Eigen::Vector3d& normal, const Eigen::Vector3d& light_world, double ambient) {
  return ambient + (1.0 - ambient) * std::max(0.0, normal.dot(light_world));
}

/// Rows [begin, end) of `rows` shared among `threads` threads (the caller included) in
/// blocks taken in turn: which thread computes a row never changes its result.
template <typename Body>
void forEachRowBlock(int rows, int threads, const Body& body) {
  constexpr int kBlockRows = 8;  // small enough to balance, large enough to amortise the atomic
  const int blocks = (rows + kBlockRows - 1) / kBlockRows;
  std::atomic<int> next_block{0};
  const auto worker = [&]() {
    for (int block = next_block++; block < blocks; block = next_block++) {
      body(block * kBlockRows, std::min(rows, (block + 1) * kBlockRows));
    }
  };
  std::vector<std::thread> helpers;
  const int helper_count = std::min(threads, blocks) - 1;
  helpers.reserve(static_cast<std::size_t>(std::max(0, helper_count)));
  for (int t = 0; t < helper_count; ++t) helpers.emplace_back(worker);
  worker();
  for (std::thread& helper : helpers) helper.join();
}

/// Offset of sample s of n from the pixel centre, px: the centres of n equal sub-intervals.
double sampleOffset(int s, int n) { return (s + 0.5) / n - 0.5; }

/// Sets the table's field of view from its rays (the pixel-centre rays included); with no
/// ray at all it is empty (lo = +∞, hi = −∞).
void setFieldOfView(RayTable* table) {
  if (table->separable) {
    const auto [x_lo, x_hi] = std::minmax_element(table->x_of_column.begin(), table->x_of_column.end());
    const auto [y_lo, y_hi] = std::minmax_element(table->y_of_row.begin(), table->y_of_row.end());
    table->field_of_view = {*x_lo, *x_hi, *y_lo, *y_hi};
    return;
  }
  ImageRect& fov = table->field_of_view;
  fov.x_lo = fov.y_lo = kInfinity;
  fov.x_hi = fov.y_hi = -kInfinity;
  for (const std::vector<float>* xy : {&table->xy, &table->centre_xy}) {
    for (std::size_t k = 0; k + 1 < xy->size(); k += 2) {
      const double x = (*xy)[k];
      const double y = (*xy)[k + 1];
      if (!std::isfinite(x)) continue;  // a ray that does not exist
      fov.x_lo = std::min(fov.x_lo, x), fov.x_hi = std::max(fov.x_hi, x);
      fov.y_lo = std::min(fov.y_lo, y), fov.y_hi = std::max(fov.y_hi, y);
    }
  }
}

/// The rays of every sample of the camera (see RayTable).
RayTable makeRayTable(const CameraSpec& camera, int n, int threads) {
  const common::PinholeCamera& K = camera.intrinsics;
  RayTable table;
  table.samples_per_side = n;
  table.width_samples = camera.width * n;
  table.separable = !K.hasDistortion();
  if (table.separable) {
    for (int i = 0; i < camera.width * n; ++i) table.x_of_column.push_back((i / n + sampleOffset(i % n, n) - K.cx) / K.fx);
    for (int j = 0; j < camera.height * n; ++j) table.y_of_row.push_back((j / n + sampleOffset(j % n, n) - K.cy) / K.fy);
    for (int col = 0; col < camera.width; ++col) table.centre_x_of_column.push_back((col - K.cx) / K.fx);
    for (int row = 0; row < camera.height; ++row) table.centre_y_of_row.push_back((row - K.cy) / K.fy);
    setFieldOfView(&table);
    return table;
  }
  // 1e-10 in normalised units is < 1e-7 px for any focal length below 1000 px.
  constexpr double kUndistortTolerance = 1e-10;
  const auto undistortInto = [&](std::vector<float>& out, int per_side, int rows_total, int cols_total) {
    out.assign(2 * static_cast<std::size_t>(rows_total) * cols_total, 0.0F);
    forEachRowBlock(rows_total, threads, [&](int begin, int end) {
      for (int j = begin; j < end; ++j) {
        for (int i = 0; i < cols_total; ++i) {
          const Eigen::Vector2d uv(i / per_side + sampleOffset(i % per_side, per_side),
                                   j / per_side + sampleOffset(j % per_side, per_side));
          const std::optional<Eigen::Vector2d> xy = K.undistortPixel(uv, kUndistortTolerance);
          const std::size_t k = 2 * (static_cast<std::size_t>(j) * cols_total + i);
          out[k] = xy ? static_cast<float>(xy->x()) : std::numeric_limits<float>::quiet_NaN();
          out[k + 1] = xy ? static_cast<float>(xy->y()) : std::numeric_limits<float>::quiet_NaN();
        }
      }
    });
  };
  undistortInto(table.xy, n, camera.height * n, camera.width * n);
  if (n > 1) undistortInto(table.centre_xy, 1, camera.height, camera.width);
  setFieldOfView(&table);
  return table;
}

/// Textures and shading that do not change from frame to frame.
void prepareAppearance(RendererState& s) {
  const RenderWorld& w = s.world;
  s.light_world = w.light_direction_world.normalized();
  for (int k = 0; k < 3; ++k) {
    s.world_shade[2 * k] = shadeOf(-Eigen::Vector3d::Unit(k), s.light_world, w.ambient);
    s.world_shade[2 * k + 1] = shadeOf(Eigen::Vector3d::Unit(k), s.light_world, w.ambient);
  }
  // Surface keys: the surface ids, and 1000 + face for the UGV's faces. A plain surface is
  // a pattern whose albedo range is one value.
  const auto worldSurface = [&](std::uint32_t id) {
    const bool plain = std::find(w.plain_surfaces.begin(), w.plain_surfaces.end(), id) != w.plain_surfaces.end();
    return plain ? s.atlas.surface(id, w.plain_albedo, w.plain_albedo) : s.atlas.surface(id, w.albedo_min, w.albedo_max);
  };
  for (int f = 0; f < 6; ++f) {
    s.room_textures[f] = worldSurface(roomSurfaceId(f / 2, f % 2 == 1));
    s.ugv_textures[f] = s.atlas.surface(1000 + f, w.ugv.albedo_min, w.ugv.albedo_max);
  }
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    for (int f = 0; f < 6; ++f) s.obstacle_textures.push_back(worldSurface(obstacleSurfaceId(i, f / 2, f % 2 == 1)));
  }
  if (w.ugv_present) s.tag_code = makeTagCodeTexture(w.tag);
}

/// A box's corners relative to a ray origin, for the slab test, and the rectangle of
/// normalised image coordinates (x/z, y/z) outside which no ray of the camera can hit it.
struct RelativeBox {
  double lo[3];
  double hi[3];
  double x_min = -kInfinity, x_max = kInfinity;  ///< unbounded when the box is not wholly in front
  double y_min = -kInfinity, y_max = kInfinity;
};

/// True when the ray (x, y, 1) may hit the box: it lies inside the box's image rectangle.
inline bool mayHit(const RelativeBox& box, double x, double y) {
  return x >= box.x_min && x <= box.x_max && y >= box.y_min && y <= box.y_max;
}

/// Sets the box's image rectangle: a ray hitting a convex box passes inside the convex hull
/// of its projected corners, when all of them lie in front of the camera (else the
/// rectangle stays unbounded). The relative margin of 1e-9 covers rounding, so that the
/// cull never rejects a ray that the slab test would accept.
void boundInImage(RelativeBox& box, const Eigen::Matrix3d& R_cam_world) {
  constexpr double kMinDepth_m = 1e-6;
  constexpr double kMargin = 1e-9;
  double x_min = kInfinity, x_max = -kInfinity, y_min = kInfinity, y_max = -kInfinity;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p_rel((corner & 1) ? box.hi[0] : box.lo[0], (corner & 2) ? box.hi[1] : box.lo[1],
                                (corner & 4) ? box.hi[2] : box.lo[2]);
    const Eigen::Vector3d p_cam = R_cam_world * p_rel;
    if (!(p_cam.z() > kMinDepth_m)) return;
    x_min = std::min(x_min, p_cam.x() / p_cam.z()), x_max = std::max(x_max, p_cam.x() / p_cam.z());
    y_min = std::min(y_min, p_cam.y() / p_cam.z()), y_max = std::max(y_max, p_cam.y() / p_cam.z());
  }
  const double margin = kMargin * (1.0 + std::max({std::abs(x_min), std::abs(x_max), std::abs(y_min), std::abs(y_max)}));
  box.x_min = x_min - margin, box.x_max = x_max + margin;
  box.y_min = y_min - margin, box.y_max = y_max + margin;
}

/// True when no ray through `view` can reach the box: all its corners lie beyond one plane of
/// the rays' pyramid (behind the camera, or past a side), by a margin of 1e-9 relative that
/// covers rounding, so that the cull never drops a box the slab test would hit. The plane
/// x = x_hi z, say, bounds the points t (x, y, 1) of every ray from the right.
bool outsideView(const RelativeBox& box, const Eigen::Matrix3d& R_cam_world, const ImageRect& view) {
  constexpr double kMargin = 1e-9;
  const double widest = std::max({std::abs(view.x_lo), std::abs(view.x_hi), std::abs(view.y_lo), std::abs(view.y_hi)});
  // Corners past each plane: behind, left, right, above, below.
  std::array<int, 5> beyond{};
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p_rel((corner & 1) ? box.hi[0] : box.lo[0], (corner & 2) ? box.hi[1] : box.lo[1],
                                (corner & 4) ? box.hi[2] : box.lo[2]);
    const Eigen::Vector3d p_cam = R_cam_world * p_rel;
    const double margin = kMargin * (1.0 + p_cam.cwiseAbs().sum() * (1.0 + widest));
    beyond[0] += p_cam.z() < -margin;
    beyond[1] += p_cam.x() < view.x_lo * p_cam.z() - margin;
    beyond[2] += p_cam.x() > view.x_hi * p_cam.z() + margin;
    beyond[3] += p_cam.y() < view.y_lo * p_cam.z() - margin;
    beyond[4] += p_cam.y() > view.y_hi * p_cam.z() + margin;
  }
  return std::find(beyond.begin(), beyond.end(), 8) != beyond.end();
}

/// Empties the box's image rectangle: no ray passes mayHit.
void cullFromImage(RelativeBox& box) {
  box.x_min = box.y_min = kInfinity;
  box.x_max = box.y_max = -kInfinity;
}

/// True when no ray through `view` can reach the sphere (centre c_cam in the camera frame,
/// radius r): it lies wholly beyond one plane of the rays' pyramid, by the margin of
/// outsideView. Then passesSphere fails for each of those rays, whose closest point to the
/// centre lies in the pyramid.
bool sphereOutsideView(const Eigen::Vector3d& c_cam, double radius, const ImageRect& view) {
  const double reach = radius + 1e-9 * (1.0 + c_cam.cwiseAbs().sum() + radius);
  // Signed distance beyond the plane through the origin with normal (a, b, c), outwards.
  const auto beyond = [&](double a, double b, double c) {
    return (a * c_cam.x() + b * c_cam.y() + c * c_cam.z()) / std::sqrt(a * a + b * b + c * c) > reach;
  };
  return beyond(0.0, 0.0, -1.0) || beyond(-1.0, 0.0, view.x_lo) || beyond(1.0, 0.0, -view.x_hi) ||
         beyond(0.0, -1.0, view.y_lo) || beyond(0.0, 1.0, -view.y_hi);
}

/// box − origin.
RelativeBox relativeBox(const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max, const Eigen::Vector3d& origin) {
  RelativeBox r{};
  for (int k = 0; k < 3; ++k) {
    r.lo[k] = box_min[k] - origin[k];
    r.hi[k] = box_max[k] - origin[k];
  }
  return r;
}

/// What one camera pose of the exposure needs per ray, in world and UGV coordinates.
/// Rays are d_cam = (x, y, 1), not normalised, so that a hit distance t is the hit's depth.
struct PoseGeometry {
  Eigen::Matrix3d R_world_cam;
  Eigen::Vector3d p_world_cam;  ///< ray origin, world
  RelativeBox room;
  bool camera_in_room = false;  ///< strictly inside the room box
  std::vector<RelativeBox> obstacles;
  bool ugv = false;
  Eigen::Vector3d ugv_centre_from_camera_world;  ///< centre of the UGV's bounding sphere − ray origin
  Eigen::Vector3d ugv_centre_cam;                ///< the same, camera frame
  double ugv_radius = 0.0;                       ///< radius of a sphere holding body and tag
  double ugv_radius_sq = 0.0;                    ///< and its square
  Eigen::Matrix3d R_ugv_cam;
  Eigen::Vector3d p_ugv_cam;    ///< ray origin, UGV frame
  RelativeBox ugv_box;
  RelativeBox ugv_bounds;       ///< around the body and the tag, with its image rectangle
  bool tag_faces_camera = false;
  Eigen::Vector3d tag_x_ugv, tag_y_ugv, tag_z_ugv;  ///< tag axes in the UGV frame
  Eigen::Vector3d tag_centre_from_camera_ugv;       ///< tag centre − ray origin, UGV frame
};

/// The frame's poses and the shading of the UGV's faces in its current orientation.
struct FrameGeometry {
  std::vector<PoseGeometry> exposure;  ///< one per motion-blur sample
  PoseGeometry centre;                 ///< mid-exposure, for the depth and id buffers
  std::array<double, 6> ugv_shade{};   ///< index 2·axis + max_side, UGV-frame faces
  double tag_shade = 1.0;
};

/// The UGV's part of a pose's geometry: the camera in the UGV frame, the body box, the
/// tag's plane and a bounding sphere (world) that lets most rays skip both.
void addUgvGeometry(const RendererState& s, const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam,
                    PoseGeometry& g) {
  const RenderWorld& w = s.world;
  const Eigen::Isometry3d T_ugv_cam = T_world_ugv.inverse(Eigen::Isometry) * T_world_cam;
  g.R_ugv_cam = T_ugv_cam.linear();
  g.p_ugv_cam = T_ugv_cam.translation();
  const Eigen::Vector3d body_min(-0.5 * w.ugv.body_size_m.x(), -0.5 * w.ugv.body_size_m.y(), 0.0);
  const Eigen::Vector3d body_max = body_min.cwiseAbs() + Eigen::Vector3d(0.0, 0.0, w.ugv.body_size_m.z());
  g.ugv_box = relativeBox(body_min, body_max, g.p_ugv_cam);
  const Eigen::Vector3d centre_ugv(0.0, 0.0, 0.5 * w.ugv.body_size_m.z());
  g.ugv_centre_from_camera_world = T_world_ugv * centre_ugv - g.p_world_cam;
  // The sphere holds the body (half-diagonal) and the tag's printed square (its farthest
  // corner); 1e-9 of margin covers rounding.
  const double tag_reach = (w.tag.T_ugv_tag.translation() - centre_ugv).norm() + std::sqrt(2.0) * s.tag_code.halfWidth();
  const double body_reach = 0.5 * w.ugv.body_size_m.norm();
  g.ugv_radius = std::max(tag_reach, body_reach) * (1.0 + 1e-9);
  g.ugv_radius_sq = g.ugv_radius * g.ugv_radius;
  const Eigen::Matrix3d R_ugv_tag = w.tag.T_ugv_tag.linear();
  g.tag_x_ugv = R_ugv_tag.col(0);
  g.tag_y_ugv = R_ugv_tag.col(1);
  g.tag_z_ugv = R_ugv_tag.col(2);
  g.tag_centre_from_camera_ugv = w.tag.T_ugv_tag.translation() - g.p_ugv_cam;
  // The printed side faces −z_tag: visible when the camera lies at negative tag z.
  g.tag_faces_camera = g.tag_z_ugv.dot(g.tag_centre_from_camera_ugv) > 0.0;
  // A box around the body and the tag's square, and its image rectangle.
  Eigen::Vector3d bounds_min = body_min;
  Eigen::Vector3d bounds_max = body_max;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const Eigen::Vector3d corner = w.tag.T_ugv_tag.translation() +
                                     s.tag_code.halfWidth() * (sx * g.tag_x_ugv + sy * g.tag_y_ugv);
      bounds_min = bounds_min.cwiseMin(corner);
      bounds_max = bounds_max.cwiseMax(corner);
    }
  }
  g.ugv_bounds = relativeBox(bounds_min, bounds_max, g.p_ugv_cam);
  boundInImage(g.ugv_bounds, g.R_ugv_cam.transpose());
  // Out of view, no ray needs the UGV's tests.
  g.ugv_centre_cam = T_world_cam.linear().transpose() * g.ugv_centre_from_camera_world;
  g.ugv = !sphereOutsideView(g.ugv_centre_cam, g.ugv_radius, s.rays.field_of_view);
}

/// Precomputes the ray-independent parts of every intersection for one camera pose.
PoseGeometry poseGeometry(const RendererState& s, const Eigen::Isometry3d& T_world_ugv,
                          const Eigen::Isometry3d& T_world_cam) {
  const RenderWorld& w = s.world;
  PoseGeometry g;
  g.R_world_cam = T_world_cam.linear();
  g.p_world_cam = T_world_cam.translation();
  g.room = relativeBox(w.bounds.min, w.bounds.max, g.p_world_cam);
  g.camera_in_room = (w.bounds.min.array() < g.p_world_cam.array()).all() &&
                     (g.p_world_cam.array() < w.bounds.max.array()).all();
  const Eigen::Matrix3d R_cam_world = g.R_world_cam.transpose();
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    g.obstacles.push_back(relativeBox(w.obstacles[i].min, w.obstacles[i].max, g.p_world_cam));
    boundInImage(g.obstacles.back(), R_cam_world);
    if (outsideView(g.obstacles.back(), R_cam_world, s.rays.field_of_view)) cullFromImage(g.obstacles.back());
  }
  g.ugv = w.ugv_present;
  if (g.ugv) addUgvGeometry(s, T_world_ugv, T_world_cam, g);
  return g;
}

/// Pose at fraction tau of the way from a to b: slerp of the rotation, lerp of the position.
Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tau) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qa.slerp(tau, qb).normalized().toRotationMatrix();
  T.translation() = (1.0 - tau) * a.translation() + tau * b.translation();
  return T;
}

/// The frame's exposure poses (one when the camera does not move) and the UGV's shading.
FrameGeometry frameGeometry(const RendererState& s, const Eigen::Isometry3d& T_world_ugv,
                            const Eigen::Isometry3d& T_world_cam_open, const Eigen::Isometry3d& T_world_cam_close) {
  FrameGeometry f;
  if (T_world_cam_open.matrix() == T_world_cam_close.matrix()) {
    f.centre = poseGeometry(s, T_world_ugv, T_world_cam_open);
    f.exposure.push_back(f.centre);
  } else {
    const int samples = s.options.motion_blur_samples;
    for (int k = 0; k < samples; ++k) {
      const double tau = (k + 0.5) / samples;
      f.exposure.push_back(poseGeometry(s, T_world_ugv, interpolatePose(T_world_cam_open, T_world_cam_close, tau)));
    }
    f.centre = poseGeometry(s, T_world_ugv, interpolatePose(T_world_cam_open, T_world_cam_close, 0.5));
  }
  const Eigen::Matrix3d& R_world_ugv = T_world_ugv.linear();
  for (int k = 0; k < 3; ++k) {
    f.ugv_shade[2 * k] = shadeOf(-R_world_ugv.col(k), s.light_world, s.world.ambient);
    f.ugv_shade[2 * k + 1] = shadeOf(R_world_ugv.col(k), s.light_world, s.world.ambient);
  }
  f.tag_shade = shadeOf(-(R_world_ugv * s.world.tag.T_ugv_tag.linear().col(2)), s.light_world, s.world.ambient);
  return f;
}

/// 1/d, with d = ±0 replaced by a tiny positive number so that the slab products stay
/// finite (0 × ∞ would be NaN for a camera exactly on a face's plane).
inline double safeInverse(double d) { return 1.0 / (d != 0.0 ? d : 1e-300); }

/// Distance at which the ray leaves the room box from inside, and the face it leaves by.
[[gnu::always_inline]] inline double roomExit(const RelativeBox& room, const double inv[3], int* axis, bool* max_side) {
  double best = kInfinity;
  for (int k = 0; k < 3; ++k) {
    const bool towards_max = inv[k] > 0.0;
    const double t = (towards_max ? room.hi[k] : room.lo[k]) * inv[k];
    if (t < best) best = t, *axis = k, *max_side = towards_max;
  }
  return best;
}

/// Slab test: true when the ray enters the box at a distance in (0, t_limit), which it then
/// stores with the entered face. A box around the ray origin is not hit (seen from inside).
/// Branch-free up to the final, rarely taken test: the ray's entry and exit per axis by
/// min/max, the entered face found only for a hit.
[[gnu::always_inline]] inline bool slabEntry(const RelativeBox& box, const double inv[3], double t_limit, double* t_out, int* axis,
                      bool* max_side) {
  double t_enter[3];
  double t_far = kInfinity;
  for (int k = 0; k < 3; ++k) {
    const double t0 = box.lo[k] * inv[k];
    const double t1 = box.hi[k] * inv[k];
    t_enter[k] = std::min(t0, t1);
    t_far = std::min(t_far, std::max(t0, t1));
  }
  const double t_near = std::max(t_enter[0], std::max(t_enter[1], t_enter[2]));
  if (!(t_near <= t_far && t_near > 0.0 && t_near < t_limit)) return false;
  const int near_axis = t_near == t_enter[0] ? 0 : (t_near == t_enter[1] ? 1 : 2);
  *t_out = t_near;
  *axis = near_axis;
  *max_side = inv[near_axis] < 0.0;  // travelling towards −axis, the ray enters by the max face
  return true;
}

/// The nearest hit of one ray: distance (= depth), surface and reflected radiance.
struct Hit {
  double t = 0.0;
  std::uint32_t surface = kSurfaceNone;
  double radiance = 0.0;
};

/// Which kind of surface the nearest hit so far lies on.
enum class HitKind { kRoom, kObstacle, kUgv, kTag };

/// Draws the tag when the ray meets its printed square no farther than t_best (plus the
/// sticker thickness); stores the tag-plane point's albedo.
inline bool tagHit(const RendererState& s, const PoseGeometry& g, const Eigen::Vector3d& d_ugv, double t_best,
                   double* t_out, double* albedo) {
  const double along_normal = g.tag_z_ugv.dot(d_ugv);
  if (!(along_normal > 0.0)) return false;
  const double t = g.tag_z_ugv.dot(g.tag_centre_from_camera_ugv) / along_normal;
  if (!(t > 0.0 && t <= t_best + kTagThickness_m)) return false;
  const Eigen::Vector3d from_centre = t * d_ugv - g.tag_centre_from_camera_ugv;
  if (!s.tag_code.albedoAt(g.tag_x_ugv.dot(from_centre), g.tag_y_ugv.dot(from_centre), albedo)) return false;
  *t_out = t;
  return true;
}

/// True when the ray from the origin along d passes within the sphere (centre c relative to
/// the origin, squared radius r²) ahead of the origin, or starts inside it: the squared
/// distance of c from the ray's line, |c|² − (c·d)²/|d|², compared without a division.
inline bool passesSphere(const Eigen::Vector3d& c, double radius_sq, const Eigen::Vector3d& d) {
  const double cc = c.squaredNorm();
  const double cd = c.dot(d);
  if (!(cd > 0.0 || cc <= radius_sq)) return false;
  const double dd = d.squaredNorm();
  return cc * dd - cd * cd <= radius_sq * dd;
}

/// The nearest intersection of a ray, before shading.
struct Intersection {
  double t = 0.0;                 ///< along (x, y, 1): the hit's depth
  HitKind kind = HitKind::kRoom;
  int axis = 0;                   ///< the face hit: its normal's axis and side (box frame)
  bool max_side = false;
  std::size_t obstacle = 0;       ///< for kObstacle
  double tag_albedo = 0.0;        ///< for kTag
  Eigen::Vector3d d_world;        ///< the ray's direction, world
  Eigen::Vector3d d_ugv;          ///< and UGV frame (set when the UGV was tested)
};

/// The direction (world) of the ray (x, y, 1), not normalised: its hit distances are depths.
inline Eigen::Vector3d rayDirection(const PoseGeometry& g, double x, double y) {
  return g.R_world_cam.col(0) * x + g.R_world_cam.col(1) * y + g.R_world_cam.col(2);
}

/// The UGV's part of nearestIntersection, for a ray whose nearest hit so far is *hit and
/// which passes the UGV's bounding sphere: its body box and the tag on it.
inline void ugvIntersection(const RendererState& s, const PoseGeometry& g, double x, double y, Intersection* hit) {
  hit->d_ugv = g.R_ugv_cam.col(0) * x + g.R_ugv_cam.col(1) * y + g.R_ugv_cam.col(2);
  const double inv_ugv[3] = {safeInverse(hit->d_ugv.x()), safeInverse(hit->d_ugv.y()), safeInverse(hit->d_ugv.z())};
  if (slabEntry(g.ugv_box, inv_ugv, hit->t, &hit->t, &hit->axis, &hit->max_side)) hit->kind = HitKind::kUgv;
  if (g.tag_faces_camera && tagHit(s, g, hit->d_ugv, hit->t, &hit->t, &hit->tag_albedo)) hit->kind = HitKind::kTag;
}

/// Intersects the ray (x, y, 1) of the camera at pose g with the room, the obstacles, the
/// UGV and its tag; false when it leaves nothing behind it (camera outside the room).
inline bool nearestIntersection(const RendererState& s, const PoseGeometry& g, double x, double y, Intersection* hit) {
  hit->d_world = rayDirection(g, x, y);
  const double inv[3] = {safeInverse(hit->d_world.x()), safeInverse(hit->d_world.y()), safeInverse(hit->d_world.z())};
  hit->t = roomExit(g.room, inv, &hit->axis, &hit->max_side);
  if (!(hit->t > 0.0 && hit->t < kInfinity)) return false;
  for (std::size_t i = 0; i < g.obstacles.size(); ++i) {
    if (mayHit(g.obstacles[i], x, y) && slabEntry(g.obstacles[i], inv, hit->t, &hit->t, &hit->axis, &hit->max_side)) {
      hit->kind = HitKind::kObstacle, hit->obstacle = i;
    }
  }
  if (g.ugv && passesSphere(g.ugv_centre_from_camera_world, g.ugv_radius_sq, hit->d_world)) {
    ugvIntersection(s, g, x, y, hit);
  }
  return true;
}

/// The surface id and radiance of a room face's point at distance t along d_world.
inline Hit shadeRoom(const RendererState& s, const PoseGeometry& g, int axis, bool max_side, double t,
                     const Eigen::Vector3d& d_world) {
  const int face = 2 * axis + (max_side ? 1 : 0);
  const Eigen::Vector3d p = g.p_world_cam + t * d_world;
  // The room is seen from inside: its max face's normal points towards −axis.
  const double albedo = s.atlas.albedoAt(s.room_textures[face], p[kUAxis[axis]], p[kVAxis[axis]]);
  return {t, roomSurfaceId(axis, max_side), albedo * s.world_shade[face ^ 1]};
}

/// The same for a face of obstacle `obstacle`.
inline Hit shadeObstacle(const RendererState& s, const PoseGeometry& g, std::size_t obstacle, int axis, bool max_side,
                         double t, const Eigen::Vector3d& d_world) {
  const int face = 2 * axis + (max_side ? 1 : 0);
  const Eigen::Vector3d p = g.p_world_cam + t * d_world;
  const double albedo = s.atlas.albedoAt(s.obstacle_textures[6 * obstacle + face], p[kUAxis[axis]], p[kVAxis[axis]]);
  return {t, obstacleSurfaceId(obstacle, axis, max_side), albedo * s.world_shade[face]};
}

/// The surface id and radiance (albedo × shading) of an intersection.
inline Hit shade(const RendererState& s, const FrameGeometry& f, const PoseGeometry& g, const Intersection& i) {
  const int face = 2 * i.axis + (i.max_side ? 1 : 0);
  switch (i.kind) {
    case HitKind::kRoom:
      return shadeRoom(s, g, i.axis, i.max_side, i.t, i.d_world);
    case HitKind::kObstacle:
      return shadeObstacle(s, g, i.obstacle, i.axis, i.max_side, i.t, i.d_world);
    case HitKind::kUgv: {
      const Eigen::Vector3d p = g.p_ugv_cam + i.t * i.d_ugv;
      const double albedo = s.atlas.albedoAt(s.ugv_textures[face], p[kUAxis[i.axis]], p[kVAxis[i.axis]]);
      return {i.t, kSurfaceUgvBody, albedo * f.ugv_shade[face]};
    }
    case HitKind::kTag:
      return {i.t, kSurfaceTag, i.tag_albedo * f.tag_shade};
  }
  return Hit{};
}

/// Casts the ray (x, y, 1) of the camera at pose g and shades its nearest hit.
inline Hit castRay(const RendererState& s, const FrameGeometry& f, const PoseGeometry& g, double x, double y) {
  Intersection intersection;
  return nearestIntersection(s, g, x, y, &intersection) ? shade(s, f, g, intersection) : Hit{};
}

/// The face that every ray of a tile meets first: a room face (the rays leave the room by it)
/// or an obstacle's.
struct TileFace {
  HitKind kind = HitKind::kRoom;  ///< kRoom or kObstacle
  std::size_t obstacle = 0;       ///< for kObstacle
  int axis = 0;                   ///< its normal's axis and side
  bool max_side = false;
};

/// The relative margin of the tile tests, far above the rounding of a ray's arithmetic
/// (~1e-16 relative) and far below anything a pixel resolves.
constexpr double kTileMargin = 1e-9;

/// True when the image rectangle of the box (see boundInImage) meets the tile: otherwise
/// mayHit fails for each of its rays.
bool overlaps(const RelativeBox& box, const ImageRect& tile) {
  return box.x_min <= tile.x_hi && box.x_max >= tile.x_lo && box.y_min <= tile.y_hi && box.y_max >= tile.y_lo;
}

/// The face by which the ray (x, y, 1) leaves the room, as roomExit finds it, when it lies
/// nearer than the other axes' faces by the margin.
std::optional<TileFace> clearRoomExit(const PoseGeometry& g, double x, double y) {
  const Eigen::Vector3d d_world = rayDirection(g, x, y);
  const double inv[3] = {safeInverse(d_world.x()), safeInverse(d_world.y()), safeInverse(d_world.z())};
  TileFace face;
  const double t = roomExit(g.room, inv, &face.axis, &face.max_side);
  if (!(t > 0.0 && t < kInfinity)) return std::nullopt;
  for (int k = 0; k < 3; ++k) {
    const double t_k = (inv[k] > 0.0 ? g.room.hi[k] : g.room.lo[k]) * inv[k];
    if (k != face.axis && !(t <= (1.0 - kTileMargin) * t_k)) return std::nullopt;
  }
  return face;
}

/// The corners of a tile, as rays (x, y).
std::array<Eigen::Vector2d, 4> cornersOf(const ImageRect& tile) {
  return {Eigen::Vector2d(tile.x_lo, tile.y_lo), Eigen::Vector2d(tile.x_hi, tile.y_lo),
          Eigen::Vector2d(tile.x_lo, tile.y_hi), Eigen::Vector2d(tile.x_hi, tile.y_hi)};
}

/// The room face by which every ray through the tile leaves the room, when no obstacle can
/// be in their way (none meets the tile). One face: from inside a box, the rays that leave
/// by a face beating every other by the margin form a convex cone (in the image plane, each
/// "face F before face G" is a half-plane), which then holds the tile's rays when it holds
/// its corners'.
std::optional<TileFace> clearRoomFace(const PoseGeometry& g, const ImageRect& tile) {
  std::optional<TileFace> face;
  for (const Eigen::Vector2d& corner : cornersOf(tile)) {
    const std::optional<TileFace> exit = clearRoomExit(g, corner.x(), corner.y());
    if (!exit || (face && (exit->axis != face->axis || exit->max_side != face->max_side))) return std::nullopt;
    face = exit;
  }
  return face;
}

/// True when a ray that meets `face` of `box` (at plane coordinate `plane`, inside the face
/// shrunk by the margin) meets `other` only later: `other` lies beyond the face's plane by the
/// margin, or it touches the plane from beyond but not the face (a neighbour in a wall of
/// boxes): the ray crosses the plane off `other`, whose slab test then finds the plane's
/// distance on axis k and a larger one on another axis.
bool beyondFace(const RelativeBox& other, const RelativeBox& box, const TileFace& face, double plane, double margin) {
  const int k = face.axis;
  const double near_side = face.max_side ? -other.hi[k] : other.lo[k];  // towards the far side: positive
  const double face_side = face.max_side ? -plane : plane;
  if (near_side > face_side + margin) return true;
  if (near_side < face_side) return false;
  const int a = (k + 1) % 3;
  const int b = (k + 2) % 3;
  return other.hi[a] <= box.lo[a] || other.lo[a] >= box.hi[a] || other.hi[b] <= box.lo[b] || other.lo[b] >= box.hi[b];
}

/// True when every ray through the tile enters obstacle `face.obstacle` by `face` before it
/// can meet the room's faces or another obstacle. The rays that meet the face (shrunk by the
/// margin) ahead of the camera form a convex cone (they project the convex part of it in
/// front of the camera), which holds the tile's rays when it holds its corners'; with the
/// camera outside the face's plane, such a ray enters the box there, by its slab test too.
/// The face lies inside the room and off its faces, so the ray has not left the room; every
/// other obstacle that may meet the tile lies beyond the face (beyondFace), so the ray meets
/// it later.
bool clearObstacleFace(const PoseGeometry& g, const ImageRect& tile, const TileFace& face) {
  const RelativeBox& box = g.obstacles[face.obstacle];
  const int k = face.axis;
  const double plane = face.max_side ? box.hi[k] : box.lo[k];
  const int a = (k + 1) % 3;
  const int b = (k + 2) % 3;
  const auto margin = [](double lo, double hi) { return kTileMargin * (1.0 + std::abs(lo) + std::abs(hi)); };
  const double margin_a = margin(box.lo[a], box.hi[a]);
  const double margin_b = margin(box.lo[b], box.hi[b]);
  const double margin_k = margin(plane, 0.0);
  const RelativeBox& room = g.room;
  if (!(plane > room.lo[k] + margin_k && plane < room.hi[k] - margin_k)) return false;
  if (!(box.lo[a] >= room.lo[a] && box.hi[a] <= room.hi[a] && box.lo[b] >= room.lo[b] && box.hi[b] <= room.hi[b])) {
    return false;
  }
  for (const Eigen::Vector2d& corner : cornersOf(tile)) {
    const Eigen::Vector3d d_world = rayDirection(g, corner.x(), corner.y());
    const double t = plane * safeInverse(d_world[k]);
    if (!(t > 0.0)) return false;
    const double q_a = t * d_world[a];
    const double q_b = t * d_world[b];
    if (!(q_a > box.lo[a] + margin_a && q_a < box.hi[a] - margin_a)) return false;
    if (!(q_b > box.lo[b] + margin_b && q_b < box.hi[b] - margin_b)) return false;
  }
  for (std::size_t j = 0; j < g.obstacles.size(); ++j) {
    if (j == face.obstacle || !overlaps(g.obstacles[j], tile)) continue;
    if (!(beyondFace(g.obstacles[j], box, face, plane, margin_k))) return false;
  }
  return true;
}

/// The face that every ray through the tile meets first, when one provably is (else
/// nullopt): the rays miss the UGV, and either no obstacle meets
/// the tile and the rays leave the room by one face, or they all enter one face of an
/// obstacle that meets it (clearObstacleFace).
std::optional<TileFace> clearTileFace(const PoseGeometry& g, const ImageRect& tile) {
  if (!g.camera_in_room) return std::nullopt;
  // The UGV's body and tag lie in the box ugv_bounds, which the rays miss outside its image
  // rectangle, and in its sphere.
  if (g.ugv && overlaps(g.ugv_bounds, tile) && !sphereOutsideView(g.ugv_centre_cam, g.ugv_radius, tile)) {
    return std::nullopt;
  }
  bool any_obstacle = false;
  for (std::size_t i = 0; i < g.obstacles.size(); ++i) {
    const RelativeBox& box = g.obstacles[i];
    if (!overlaps(box, tile)) continue;
    any_obstacle = true;
    for (int k = 0; k < 3; ++k) {
      // The face on the camera's side, when the camera lies outside the box's slab k.
      if (!(box.hi[k] < 0.0 || box.lo[k] > 0.0)) continue;
      const TileFace face{HitKind::kObstacle, i, k, box.hi[k] < 0.0};
      if (clearObstacleFace(g, tile, face)) return face;
    }
  }
  return any_obstacle ? std::nullopt : clearRoomFace(g, tile);
}

/// castRay for the four rays (x[l], y, 1) whose nearest hit is `face` (clearTileFace): the same
/// operations, on the face's axis only, lane by lane (lanes.hpp).
void castFaceRays(const RendererState& s, const PoseGeometry& g, const TileFace& face, const double* x, double y,
                  Hit* hits) {
  DoubleLanes x_lanes;
  loadLanes(x, &x_lanes);
  const Eigen::Matrix3d& R = g.R_world_cam;
  const int k = face.axis;
  const int u_axis = kUAxis[k];
  const int v_axis = kVAxis[k];
  // rayDirection and safeInverse: (R(i,0) x + R(i,1) y) + R(i,2), 1 / (d ≠ 0 ? d : 1e-300).
  const DoubleLanes zero{};
  const DoubleLanes d_k = (R(k, 0) * x_lanes + R(k, 1) * y) + R(k, 2);
  const DoubleLanes d_u = (R(u_axis, 0) * x_lanes + R(u_axis, 1) * y) + R(u_axis, 2);
  const DoubleLanes d_v = (R(v_axis, 0) * x_lanes + R(v_axis, 1) * y) + R(v_axis, 2);
  const RelativeBox& box = face.kind == HitKind::kRoom ? g.room : g.obstacles[face.obstacle];
  const DoubleLanes t = (face.max_side ? box.hi[k] : box.lo[k]) * (1.0 / (d_k != zero ? d_k : zero + 1e-300));
  // shadeRoom and shadeObstacle: p = p_camera + t d on the face's texture axes.
  const DoubleLanes p_u = g.p_world_cam[u_axis] + t * d_u;
  const DoubleLanes p_v = g.p_world_cam[v_axis] + t * d_v;
  const int face_index = 2 * k + (face.max_side ? 1 : 0);
  const bool room = face.kind == HitKind::kRoom;
  const SurfaceTexture& texture = room ? s.room_textures[face_index] : s.obstacle_textures[6 * face.obstacle + face_index];
  // The room is seen from inside: its max face's normal points towards −axis.
  const double shading = room ? s.world_shade[face_index ^ 1] : s.world_shade[face_index];
  const std::uint32_t surface =
      room ? roomSurfaceId(k, face.max_side) : obstacleSurfaceId(face.obstacle, k, face.max_side);
  DoubleLanes albedo;
  s.atlas.albedoAt(texture, p_u, p_v, &albedo);
  const DoubleLanes radiance = albedo * shading;
  for (int l = 0; l < kLanes; ++l) hits[l] = Hit{t[l], surface, radiance[l]};
}

/// True when the tile shortcuts (castTiledRays, exposeRows' sharp segments) may be taken:
/// the options allow them and the rays are separable (no distortion).
inline bool tiled(const RendererState& s) { return s.options.tile_shortcuts && s.rays.separable; }

/// Columns per tile of castTiledRays; its rows are the row block's (forEachRowBlock's 8).
constexpr int kTileColumns = 16;

/// castRay for every pixel of rows [row_begin, row_end) at pose g, for a camera with one
/// sample per pixel and no distortion, tile by tile: a tile whose rays all meet one face
/// first (clearTileFace: most of a room's view) skips the other faces, the obstacles and the
/// UGV. emit(pixel, hit) receives each pixel's hit.
template <typename Emit>
void castTiledRays(const RendererState& s, const FrameGeometry& f, const PoseGeometry& g, int row_begin, int row_end,
                   const Emit& emit) {
  const RayTable& rays = s.rays;
  const int width = s.camera.width;
  const auto [y_lo, y_hi] = std::minmax(rays.y_of_row[row_begin], rays.y_of_row[row_end - 1]);
  for (int col_begin = 0; col_begin < width; col_begin += kTileColumns) {
    const int col_end = std::min(width, col_begin + kTileColumns);
    const auto [x_lo, x_hi] = std::minmax(rays.x_of_column[col_begin], rays.x_of_column[col_end - 1]);
    const std::optional<TileFace> face = clearTileFace(g, ImageRect{x_lo, x_hi, y_lo, y_hi});
    for (int row = row_begin; row < row_end; ++row) {
      const double y = rays.y_of_row[row];
      const std::size_t row_start = static_cast<std::size_t>(row) * width;
      int col = col_begin;
      for (; face && col + kLanes <= col_end; col += kLanes) {
        Hit hits[kLanes];
        castFaceRays(s, g, *face, rays.x_of_column.data() + col, y, hits);
        for (int l = 0; l < kLanes; ++l) emit(row_start + col + l, hits[l]);
      }
      for (; col < col_end; ++col) {
        const double x = rays.x_of_column[col];
        emit(row_start + col, castRay(s, f, g, x, y));  // the tile's last columns: too few for lanes
      }
    }
  }
}

/// Approximately standard-normal noise of pixel `pixel` in the frame keyed `frame_key`: the
/// sum of four independent 16-bit uniforms (Irwin-Hall), centred and scaled to unit
/// variance; bounded at ±2√3 σ, which a sensor's clipped noise is too.
inline double pixelNoise(std::uint64_t frame_key, std::uint64_t pixel) {
  const std::uint64_t h = common::mixBits(frame_key + pixel * 0x9e3779b97f4a7c15ULL);
  const double sum = static_cast<double>((h & 0xffffU) + ((h >> 16) & 0xffffU) + ((h >> 32) & 0xffffU) + (h >> 48));
  // Each uniform on {0..65535} has mean 32767.5 and variance (65536² − 1) / 12.
  constexpr double kMean = 4 * 32767.5;
  const double inv_std = 1.0 / std::sqrt(4.0 * (65536.0 * 65536.0 - 1.0) / 12.0);
  return (sum - kMean) * inv_std;
}

/// Grey level of a value, rounded to nearest and clipped to [0, 255] (min/max before the
/// conversion, so that it is always defined; 255.49 truncates to 255).
inline std::uint8_t quantise(double grey) {
  return static_cast<std::uint8_t>(static_cast<int>(std::min(std::max(grey + 0.5, 0.0), 255.49)));
}

/// The output arrays of one frame (buffers may be null).
struct FrameOutput {
  std::uint8_t* image;
  float* depth_m;
  std::uint32_t* surface;
};

/// Sum of the radiance over the pixel's samples and exposure poses.
inline double pixelRadianceSum(const RendererState& s, const FrameGeometry& f, int col, int row) {
  const int n = s.rays.samples_per_side;
  double sum = 0.0;
  for (const PoseGeometry& g : f.exposure) {
    for (int sr = 0; sr < n; ++sr) {
      for (int sc = 0; sc < n; ++sc) {
        double x = 0.0;
        double y = 0.0;
        if (s.rays.sample(col, row, sc, sr, &x, &y)) sum += castRay(s, f, g, x, y).radiance;
      }
    }
  }
  return sum;
}

/// The ray through the pixel centre; false where it does not exist. With one sample per
/// pixel it is that sample's ray, so that the buffers describe exactly what was shaded.
inline bool centreRay(const RendererState& s, int col, int row, double* x, double* y) {
  const RayTable& rays = s.rays;
  if (rays.samples_per_side == 1) return rays.sample(col, row, 0, 0, x, y);
  if (rays.separable) {
    *x = rays.centre_x_of_column[col];
    *y = rays.centre_y_of_row[row];
    return true;
  }
  const std::size_t k = 2 * (static_cast<std::size_t>(row) * s.camera.width + col);
  *x = rays.centre_xy[k];
  *y = rays.centre_xy[k + 1];
  return std::isfinite(*x);
}

/// Renders rows [begin, end) of the frame into out; `scale` is grey levels per unit radiance.
void renderRows(const RendererState& s, const FrameGeometry& f, std::uint64_t frame_key, double scale, int begin,
                int end, const FrameOutput& out) {
  const int width = s.camera.width;
  const int n = s.rays.samples_per_side;
  // The sum over samples becomes their mean.
  const double sample_scale = scale / static_cast<double>(f.exposure.size() * n * n);
  const double sigma = s.options.noise_sigma;
  // The common case, one ray per pixel at one pose: no sample loops, and that ray is also
  // the buffers' pixel-centre ray (f.centre is then exposure[0]).
  const bool single_ray = n == 1 && f.exposure.size() == 1;
  const auto store = [&](std::size_t pixel, const Hit& centre, double radiance_sum) {
    double grey = sample_scale * radiance_sum;
    if (sigma > 0.0) grey += sigma * pixelNoise(frame_key, pixel);
    out.image[pixel] = quantise(grey);
    if (out.depth_m == nullptr) return;
    out.depth_m[pixel] = static_cast<float>(centre.t);
    out.surface[pixel] = centre.surface;
  };
  if (single_ray && tiled(s)) {
    castTiledRays(s, f, f.centre, begin, end, [&](std::size_t pixel, const Hit& hit) { store(pixel, hit, hit.radiance); });
    return;
  }
  for (int row = begin; row < end; ++row) {
    for (int col = 0; col < width; ++col) {
      double x = 0.0;
      double y = 0.0;
      Hit centre;
      const bool wants_centre = single_ray || out.depth_m != nullptr;
      if (wants_centre && centreRay(s, col, row, &x, &y)) centre = castRay(s, f, f.centre, x, y);
      store(static_cast<std::size_t>(row) * width + col, centre,
            single_ray ? centre.radiance : pixelRadianceSum(s, f, col, row));
    }
  }
}

/// The largest motion footprint (px from the pixel) for which the blur checks flatness.
constexpr int kMaxFlatRadius = 4;

/// Sets sharp->flat_run for one row from its radiance.
void setFlatRuns(int row, int width, SharpFrame* sharp) {
  const std::size_t start = static_cast<std::size_t>(row) * width;
  const float* radiance = sharp->radiance.data() + start;
  std::uint8_t* run = sharp->flat_run.data() + start;
  // Equal neighbours to the left, then the smaller of that and those to the right.
  int left = 0;
  for (int col = 0; col < width; ++col) {
    left = col > 0 && radiance[col] == radiance[col - 1] ? std::min(left + 1, kMaxFlatRadius) : 0;
    run[col] = static_cast<std::uint8_t>(left);
  }
  int right = 0;
  for (int col = width - 1; col >= 0; --col) {
    right = col + 1 < width && radiance[col] == radiance[col + 1] ? std::min(right + 1, kMaxFlatRadius) : 0;
    run[col] = static_cast<std::uint8_t>(std::min<int>(run[col], right));
  }
}

/// True when every pixel that the blur's bilinear lookups along the motion from (col, row) +
/// open to + close can touch has the pixel's own radiance: the square of radius r around it,
/// r the farthest such pixel, lies in the image and is flat. The mean is then the pixel's
/// value (to the last bit of the interpolation's rounding), and the lookups can be skipped.
bool flatAround(const SharpFrame& sharp, int width, int height, int col, int row, const Eigen::Vector2d& open,
                const Eigen::Vector2d& close) {
  // Lookups at offsets between open and close read pixels floor(offset) and floor(offset) + 1.
  const Eigen::Vector2d low = open.cwiseMin(close);
  const Eigen::Vector2d high = open.cwiseMax(close);
  const double reach = std::max({-std::floor(low.x()), std::floor(high.x()) + 1.0, -std::floor(low.y()),
                                 std::floor(high.y()) + 1.0});
  if (!(reach <= kMaxFlatRadius)) return false;
  const int r = static_cast<int>(reach);
  if (row < r || row + r >= height) return false;
  const float value = sharp.radiance[static_cast<std::size_t>(row) * width + col];
  for (int y = row - r; y <= row + r; ++y) {
    const std::size_t at = static_cast<std::size_t>(y) * width + col;
    if (sharp.radiance[at] != value || sharp.flat_run[at] < r) return false;
  }
  return true;
}

/// The largest 1/z over n depths (0 for none above 0), as exposeRows computes 1/z: the
/// division is monotone, so it is that of the smallest depth above 0.
double maxInverseDepth(const float* depth_m, int n) {
  float nearest = std::numeric_limits<float>::infinity();
  for (int k = 0; k < n; ++k) {
    if (depth_m[k] > 0.0F) nearest = std::min(nearest, depth_m[k]);
  }
  return std::isfinite(nearest) ? 1.0 / static_cast<double>(nearest) : 0.0;
}

/// Rows [begin, end) of the sharp frame at f's single pose.
void renderSharpRows(const RendererState& s, const FrameGeometry& f, int begin, int end, SharpFrame* out) {
  const int width = s.camera.width;
  const int n = s.rays.samples_per_side;
  const double mean = 1.0 / static_cast<double>(n * n);
  const auto store = [&](std::size_t pixel, const Hit& centre, double radiance) {
    out->radiance[pixel] = static_cast<float>(radiance);
    out->depth_m[pixel] = static_cast<float>(centre.t);
    if (!out->surface.empty()) out->surface[pixel] = centre.surface;
  };
  if (n == 1 && tiled(s)) {
    castTiledRays(s, f, f.centre, begin, end, [&](std::size_t pixel, const Hit& hit) { store(pixel, hit, hit.radiance); });
  } else {
    for (int row = begin; row < end; ++row) {
      for (int col = 0; col < width; ++col) {
        double x = 0.0;
        double y = 0.0;
        const Hit centre = centreRay(s, col, row, &x, &y) ? castRay(s, f, f.centre, x, y) : Hit{};
        store(static_cast<std::size_t>(row) * width + col, centre,
              n == 1 ? centre.radiance : mean * pixelRadianceSum(s, f, col, row));
      }
    }
  }
  for (int row = begin; row < end; ++row) {
    setFlatRuns(row, width, out);
    const float* depth_m = out->depth_m.data() + static_cast<std::size_t>(row) * width;
    double* max_inv_depth = out->max_inv_depth_of_segment.data() + static_cast<std::size_t>(row) * segmentsPerRow(width);
    for (int col = 0; col < width; col += kSegmentColumns) {
      *max_inv_depth++ = maxInverseDepth(depth_m + col, std::min(kSegmentColumns, width - col));
    }
  }
}

/// The camera at the shutter's opening (or closing) relative to the mid-exposure camera the
/// sharp frame was rendered from, p_moved = Exp(φ) p_mid + t, as the image flow it causes:
/// to first order in (φ, t), which over an exposure of a few ms are a few mrad and mm (the
/// second-order terms are below 0.02 px), a point on the ray (x, y, 1) at depth z moves by
///   δu = f_x (φ_y − φ_z y − x (φ_x y − φ_y x) + (t_x − x t_z)/z),
///   δv = f_y (φ_z x − φ_x − y (φ_x y − φ_y x) + (t_y − y t_z)/z),
/// the rotation's part independent of depth, the translation's in 1/z (0 at infinity).
struct ShutterFlow {
  Eigen::Vector3d phi;  ///< rad
  Eigen::Vector3d t;    ///< m

  /// The pixel offset of the point on the ray (x, y, 1) at inverse depth inv_z (0: at infinity).
  Eigen::Vector2d offset(const common::PinholeCamera& K, double x, double y, double inv_z) const {
    const double along_z = phi.x() * y - phi.y() * x;
    return Eigen::Vector2d(K.fx * (phi.y() - phi.z() * y - x * along_z + (t.x() - x * t.z()) * inv_z),
                           K.fy * (phi.z() * x - phi.x() - y * along_z + (t.y() - y * t.z()) * inv_z));
  }
  /// offset() through the lens: the normalised motion mapped by the distortion's Jacobian J
  /// at the ray. A fisheye's image moves far less at its rim than a pinhole's would (at 60°
  /// off the axis an equidistant lens's radial scale is cos²60° = 1/4 of the pinhole's).
  Eigen::Vector2d offsetThroughLens(const common::PinholeCamera& K, const Eigen::Matrix2d& J, double x, double y,
                                    double inv_z) const {
    const double along_z = phi.x() * y - phi.y() * x;
    const Eigen::Vector2d normalised(phi.y() - phi.z() * y - x * along_z + (t.x() - x * t.z()) * inv_z,
                                     phi.z() * x - phi.x() - y * along_z + (t.y() - y * t.z()) * inv_z);
    const Eigen::Vector2d distorted = J * normalised;
    return Eigen::Vector2d(K.fx * distorted.x(), K.fy * distorted.y());
  }
};

/// The flows of the shutter's opening and closing.
struct ExposureMotion {
  ShutterFlow open, close;
};

/// Bilinear interpolation of the four texels around a point at fractions (a, b) from f00.
inline double interpolate(double f00, double f10, double f01, double f11, double a, double b) {
  return (1.0 - b) * ((1.0 - a) * f00 + a * f10) + b * ((1.0 - a) * f01 + a * f11);
}

/// Bilinear lookup of a row-major float image at (u, v), clamped to its border.
inline double bilinear(const float* image, int width, int height, double u, double v) {
  u = std::clamp(u, 0.0, static_cast<double>(width - 1));
  v = std::clamp(v, 0.0, static_cast<double>(height - 1));
  const int u0 = std::min(static_cast<int>(u), std::max(0, width - 2));
  const int v0 = std::min(static_cast<int>(v), std::max(0, height - 2));
  const int u1 = std::min(u0 + 1, width - 1);
  const int v1 = std::min(v0 + 1, height - 1);
  const auto at = [&](int uu, int vv) { return static_cast<double>(image[static_cast<std::size_t>(vv) * width + uu]); };
  return interpolate(at(u0, v0), at(u1, v0), at(u0, v1), at(u1, v1), u - u0, v - v0);
}

/// bilinear() where (u, v) lies in [0, width − 2] × [0, height − 2], where its clamps do
/// nothing: the same value, without them.
inline double bilinearInterior(const float* image, int width, double u, double v) {
  const int u0 = static_cast<int>(u);
  const int v0 = static_cast<int>(v);
  const float* p = image + static_cast<std::size_t>(v0) * width + u0;
  return interpolate(p[0], p[1], p[width], p[width + 1], u - u0, v - v0);
}

/// Mean of the sharp radiance at `samples` points spaced evenly along the segment from
/// (u, v) + open to (u, v) + close (the midpoints of equal parts, `fractions` of the way).
inline double meanAlongMotion(const std::vector<float>& radiance, int width, int height, double u, double v,
                              const Eigen::Vector2d& open, const Eigen::Vector2d& close, const double* fractions,
                              int samples) {
  const Eigen::Vector2d motion = close - open;
  const auto inside = [&](const Eigen::Vector2d& offset) {
    return u + offset.x() >= 0.0 && u + offset.x() <= width - 2 && v + offset.y() >= 0.0 &&
           v + offset.y() <= height - 2;
  };
  // A segment whose ends lie inside the interior lies inside it (it is convex): most do.
  const bool interior = inside(open) && inside(close);
  double sum = 0.0;
  for (int k = 0; k < samples; ++k) {
    const Eigen::Vector2d offset = open + fractions[k] * motion;
    sum += interior ? bilinearInterior(radiance.data(), width, u + offset.x(), v + offset.y())
                    : bilinear(radiance.data(), width, height, u + offset.x(), v + offset.y());
  }
  return sum / samples;
}

/// Upper bounds on the image motion that exposeRows computes for a pixel of an undistorted
/// camera, from bounds on its ray and inverse depth. The motion, offset(close) −
/// offset(open), is linear in the poses' difference (Δφ, Δt): each term is bounded.
class MotionBound {
 public:
  MotionBound(const common::PinholeCamera& K, const ExposureMotion& motion)
      : fx_(K.fx), fy_(K.fy), dphi_((motion.close.phi - motion.open.phi).cwiseAbs()),
        dt_((motion.close.t - motion.open.t).cwiseAbs()) {}
  /// The bound (px²) of the squared motion of the rays (x, y, 1) with |x| ≤ x_max, |y| ≤
  /// y_max, at inverse depths up to inv_z_max.
  double squared(double x_max, double y_max, double inv_z_max) const {
    const double cross = dphi_.x() * y_max + dphi_.y() * x_max;  // bounds |φ_x y − φ_y x|
    const double du = fx_ * (dphi_.y() + dphi_.z() * y_max + x_max * cross + (dt_.x() + x_max * dt_.z()) * inv_z_max);
    const double dv = fy_ * (dphi_.z() * x_max + dphi_.x() + y_max * cross + (dt_.y() + y_max * dt_.z()) * inv_z_max);
    return du * du + dv * dv;
  }

 private:
  double fx_, fy_;
  Eigen::Vector3d dphi_, dt_;
};

/// Rows [begin, end) of the exposed image: each pixel the mean of the sharp radiance along
/// its image motion from the shutter's opening to its closing (one lookup per pixel of
/// motion, plus one, at most options.motion_blur_samples), then gain, noise and rounding.
void exposeRows(const RendererState& s, const SharpFrame& sharp, const ExposureMotion& motion,
                std::uint64_t frame_key, double scale, int begin, int end, std::uint8_t* image) {
  const int width = s.camera.width;
  const int height = s.camera.height;
  const common::PinholeCamera& K = s.camera.intrinsics;
  const double sigma = s.options.noise_sigma;
  const int max_samples = s.options.motion_blur_samples;
  const auto expose = [&](std::size_t pixel, double radiance) {
    double grey = scale * radiance;
    if (sigma > 0.0) grey += sigma * pixelNoise(frame_key, pixel);
    image[pixel] = quantise(grey);
  };
  const MotionBound bound(K, motion);
  const bool fisheye = K.distortion_model == common::DistortionModel::kEquidistant;
  const int segments = segmentsPerRow(width);
  for (int row = begin; row < end; ++row) {
    for (int segment = 0; segment < segments; ++segment) {
      const int col_begin = segment * kSegmentColumns;
      const int col_end = std::min(width, col_begin + kSegmentColumns);
      // A segment that moves under half a pixel everywhere, with a margin far above the
      // rounding of the per-pixel motion, stays sharp: its flows need not be computed.
      constexpr double kSharpBoundSq = 0.25 * (1.0 - 1e-6);
      if (tiled(s)) {
        const RayTable& rays = s.rays;
        const double x_max =
            std::max(std::abs(rays.centre_x_of_column[col_begin]), std::abs(rays.centre_x_of_column[col_end - 1]));
        const double inv_z_max = sharp.max_inv_depth_of_segment[static_cast<std::size_t>(row) * segments + segment];
        if (bound.squared(x_max, std::abs(rays.centre_y_of_row[row]), inv_z_max) < kSharpBoundSq) {
          for (int col = col_begin; col < col_end; ++col) {
            const std::size_t pixel = static_cast<std::size_t>(row) * width + col;
            expose(pixel, sharp.radiance[pixel]);
          }
          continue;
        }
      }
      for (int col = col_begin; col < col_end; ++col) {
        const std::size_t pixel = static_cast<std::size_t>(row) * width + col;
        double x = 0.0;
        double y = 0.0;
        double radiance = sharp.radiance[pixel];
        if (centreRay(s, col, row, &x, &y)) {
          const double depth = sharp.depth_m[pixel];
          const double inv_z = depth > 0.0 ? 1.0 / depth : 0.0;
          // The radial-tangential lenses the renderer drew before keep the pinhole's flow
          // (their images unchanged, to the bit); a fisheye's needs its lens's Jacobian.
          Eigen::Vector2d open, close;
          if (fisheye) {
            const Eigen::Matrix2d J = K.distortJacobian(Eigen::Vector2d(x, y));
            open = motion.open.offsetThroughLens(K, J, x, y, inv_z);
            close = motion.close.offsetThroughLens(K, J, x, y, inv_z);
          } else {
            open = motion.open.offset(K, x, y, inv_z);
            close = motion.close.offset(K, x, y, inv_z);
          }
          const double length_sq = (close - open).squaredNorm();
          // Under half a pixel of motion the pixel stays sharp (a bilinear lookup would
          // soften it); the test on the square spares most pixels the square root.
          if (length_sq >= 0.25 && max_samples > 1 && !flatAround(sharp, width, height, col, row, open, close)) {
            const int samples = std::min(max_samples, 1 + static_cast<int>(std::ceil(std::sqrt(length_sq))));
            radiance = meanAlongMotion(sharp.radiance, width, height, col, row, open, close,
                                       s.sample_fractions.of(samples), samples);
          }
        }
        expose(pixel, radiance);
      }
    }
  }
}

/// The image-space motion blur (MotionBlurModel::kImageSpace): the sharp frame at the
/// mid-exposure pose, then exposeRows; the buffers are the sharp frame's.
RenderBuffers renderImageSpaceBlur(const RendererState& s, const Eigen::Isometry3d& T_world_ugv,
                                   const Eigen::Isometry3d& T_world_cam_open, const Eigen::Isometry3d& T_world_cam_close,
                                   std::uint64_t frame_key, double scale, bool with_buffers) {
  const Eigen::Isometry3d T_world_cam_mid = interpolatePose(T_world_cam_open, T_world_cam_close, 0.5);
  const FrameGeometry frame = frameGeometry(s, T_world_ugv, T_world_cam_mid, T_world_cam_mid);
  const std::size_t pixels = static_cast<std::size_t>(s.camera.width) * static_cast<std::size_t>(s.camera.height);
  const auto segments = static_cast<std::size_t>(s.camera.height) * segmentsPerRow(s.camera.width);
  SharpFrame sharp = s.sharp_frames.take(pixels, segments, with_buffers);
  forEachRowBlock(s.camera.height, s.options.threads,
                  [&](int begin, int end) { renderSharpRows(s, frame, begin, end, &sharp); });
  const Eigen::Isometry3d T_open_mid = T_world_cam_open.inverse(Eigen::Isometry) * T_world_cam_mid;
  const Eigen::Isometry3d T_close_mid = T_world_cam_close.inverse(Eigen::Isometry) * T_world_cam_mid;
  const ExposureMotion motion{{common::logSO3(T_open_mid.linear()), T_open_mid.translation()},
                              {common::logSO3(T_close_mid.linear()), T_close_mid.translation()}};
  RenderBuffers buffers;
  buffers.image = GrayImage(s.camera.width, s.camera.height);
  forEachRowBlock(s.camera.height, s.options.threads, [&](int begin, int end) {
    exposeRows(s, sharp, motion, frame_key, scale, begin, end, buffers.image.data());
  });
  if (with_buffers) {
    buffers.depth_m = std::move(sharp.depth_m);
    buffers.surface_id = std::move(sharp.surface);
  }
  s.sharp_frames.give(std::move(sharp));
  return buffers;
}

/// Throws std::invalid_argument naming `what` unless T is a finite rigid transform.
void requireRigid(const Eigen::Isometry3d& T, const char* what) {
  if (!isRigidTransform(T)) throw std::invalid_argument(std::string(what) + " must be a finite rigid transform");
}

}  // namespace

Renderer::Renderer(const RenderWorld& world, const CameraSpec& camera, const RenderOptions& options) {
  std::string error;
  if (!world.isValid(&error)) throw std::invalid_argument("render world: " + error);
  if (!camera.isValid(&error)) throw std::invalid_argument(error);
  if (!options.isValid(&error)) throw std::invalid_argument(error);
  auto state = std::make_shared<RendererState>(world, camera, options);
  state->rays = makeRayTable(camera, options.supersampling, options.threads);
  prepareAppearance(*state);
  state_ = std::move(state);
}

const CameraSpec& Renderer::camera() const { return state_->camera; }
const RenderOptions& Renderer::options() const { return state_->options; }

GrayImage Renderer::render(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam,
                           std::uint64_t frame_index) const {
  return renderFrame(T_world_ugv, T_world_cam, T_world_cam, 1.0, frame_index, false).image;
}

RenderBuffers Renderer::renderWithDepth(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam,
                                        std::uint64_t frame_index) const {
  return renderFrame(T_world_ugv, T_world_cam, T_world_cam, 1.0, frame_index, true);
}

RenderBuffers Renderer::renderBlurred(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam_open,
                                      const Eigen::Isometry3d& T_world_cam_close, std::uint64_t frame_index) const {
  return renderFrame(T_world_ugv, T_world_cam_open, T_world_cam_close, 1.0, frame_index, true);
}

GrayImage Renderer::renderExposure(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam_open,
                                   const Eigen::Isometry3d& T_world_cam_close, double gain_factor,
                                   std::uint64_t frame_index) const {
  if (!std::isfinite(gain_factor) || !(gain_factor > 0.0)) {
    throw std::invalid_argument("gain_factor must be finite and > 0");
  }
  return renderFrame(T_world_ugv, T_world_cam_open, T_world_cam_close, gain_factor, frame_index, false).image;
}

RenderBuffers Renderer::renderFrame(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam_open,
                                    const Eigen::Isometry3d& T_world_cam_close, double gain_factor,
                                    std::uint64_t frame_index, bool with_buffers) const {
  const RendererState& s = *state_;
  requireRigid(T_world_cam_open, "T_world_cam");
  requireRigid(T_world_cam_close, "T_world_cam (shutter close)");
  if (s.world.ugv_present) requireRigid(T_world_ugv, "T_world_ugv");
  const bool moving = T_world_cam_open.matrix() != T_world_cam_close.matrix();
  const std::uint64_t frame_key =
      common::mixBits(s.options.noise_seed ^ common::mixBits(frame_index + 0x2545f4914f6cdd1dULL));
  const double scale = 255.0 * s.options.gain * gain_factor;
  if (moving && s.options.motion_blur_model == MotionBlurModel::kImageSpace) {
    return renderImageSpaceBlur(s, T_world_ugv, T_world_cam_open, T_world_cam_close, frame_key, scale, with_buffers);
  }
  const FrameGeometry frame = frameGeometry(s, T_world_ugv, T_world_cam_open, T_world_cam_close);
  RenderBuffers buffers;
  buffers.image = GrayImage(s.camera.width, s.camera.height);
  const std::size_t pixels = buffers.image.pixels.size();
  if (with_buffers) {
    buffers.depth_m.assign(pixels, 0.0F);
    buffers.surface_id.assign(pixels, kSurfaceNone);
  }
  const FrameOutput out{buffers.image.data(), with_buffers ? buffers.depth_m.data() : nullptr,
                        with_buffers ? buffers.surface_id.data() : nullptr};
  forEachRowBlock(s.camera.height, s.options.threads,
                  [&](int begin, int end) { renderRows(s, frame, frame_key, scale, begin, end, out); });
  return buffers;
}

GrayImage renderView(const RenderWorld& world, const Eigen::Isometry3d& T_world_ugv,
                     const Eigen::Isometry3d& T_world_cam, const CameraSpec& camera, const RenderOptions& options,
                     std::uint64_t frame_index) {
  return Renderer(world, camera, options).render(T_world_ugv, T_world_cam, frame_index);
}

RenderBuffers renderViewWithDepth(const RenderWorld& world, const Eigen::Isometry3d& T_world_ugv,
                                  const Eigen::Isometry3d& T_world_cam, const CameraSpec& camera,
                                  const RenderOptions& options, std::uint64_t frame_index) {
  return Renderer(world, camera, options).renderWithDepth(T_world_ugv, T_world_cam, frame_index);
}

}  // namespace quadtrack::sim
