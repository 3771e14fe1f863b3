#pragma once
// A CPU ray caster for the simulator's cameras: per pixel sample, the ray through the
// (undistorted) pixel is intersected with the room's inside faces, the obstacle boxes and
// the UGV's body, the nearest hit is shaded by its surface's procedural texture and a
// Lambertian factor, and the AprilTag on the UGV is drawn from its real code bits. Pixel
// centres are at integer coordinates (OpenCV's and apriltag-after-offset convention). A
// sample whose pixel the distortion model cannot undistort (far outside its valid field)
// counts as black.
//
// Deterministic: every pixel depends only on the world, the poses, the options and the
// frame index (sensor noise is a counter-based hash of (noise_seed, frame, pixel)), so the
// number of threads never changes a single grey level.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/gray_image.hpp"
#include "common/pinhole_camera.hpp"
#include "sim/render_world.hpp"

namespace quadtrack::sim {

using common::GrayImage;

/// A camera: intrinsics with radial-tangential or equidistant (fisheye) distortion and the image size.
struct CameraSpec {
  common::PinholeCamera intrinsics;
  int width = 640;   ///< px
  int height = 480;  ///< px

  /// False, with a message naming the key, for bad intrinsics or a size outside [1, 16384].
  bool isValid(std::string* error) const;
};

/// How Renderer::renderBlurred integrates the image over the exposure.
enum class MotionBlurModel {
  /// Rays cast at motion_blur_samples poses along the exposure and averaged: exact (but for
  /// the UGV, held still), and that many times the cost of a sharp frame.
  kSubFrames,
  /// One sharp frame at the mid-exposure pose, each pixel then averaged along its own image
  /// motion over the exposure (from its depth and the two poses): the cost of one frame and
  /// a few bilinear lookups per pixel; approximate where depth jumps (occlusion edges).
  kImageSpace,
};

/// How a frame is exposed and computed.
struct RenderOptions {
  double gain = 1.0;             ///< exposure × gain: grey = 255 · gain · albedo · shading, then clipped
  double noise_sigma = 2.0;      ///< additive sensor noise, grey levels (std. dev.; 0 for none)
  std::uint64_t noise_seed = 0;  ///< with the frame index, determines every pixel's noise
  /// Camera poses averaged over the exposure when the shutter-open and -close poses differ
  /// (Renderer::renderBlurred); 1 renders the mid-exposure pose only.
  int motion_blur_samples = 1;
  /// How renderBlurred integrates the exposure; with kImageSpace, motion_blur_samples caps
  /// the lookups per pixel (one per pixel of image motion, plus one).
  MotionBlurModel motion_blur_model = MotionBlurModel::kSubFrames;
  int threads = 1;               ///< rows are shared among this many threads (the caller included)
  int supersampling = 1;         ///< n: n × n samples per pixel (2 for sub-pixel edges)
  /// Shortcuts proven for a whole tile of pixels, without a lens distortion: a tile whose
  /// rays all meet one face first skips every other test, and a row segment whose image
  /// motion stays under half a pixel skips the per-pixel flows. False takes none of them
  /// (the reference the tests compare with: the same images, to the bit).
  bool tile_shortcuts = true;

  /// False, with a message naming the option, for a value out of range.
  bool isValid(std::string* error) const;
};

/// Surface ids of the id buffer (RenderBuffers::surface_id). Faces are named by the axis
/// (0 x, 1 y, 2 z) their normal lies along and whether they are the box's max or min side.
inline constexpr std::uint32_t kSurfaceNone = 0;     ///< the ray hit nothing (camera outside the room)
inline constexpr std::uint32_t kSurfaceUgvBody = 7;  ///< any face of the UGV's body
inline constexpr std::uint32_t kSurfaceTag = 8;      ///< the tag's printed square (white border included)
/// A room face: 1..6 (the floor is roomSurfaceId(2, false) = 5, the ceiling 6).
constexpr std::uint32_t roomSurfaceId(int axis, bool max_side) {
  return 1U + 2U * static_cast<std::uint32_t>(axis) + (max_side ? 1U : 0U);
}
/// Face of obstacle `index` (in RenderWorld::obstacles): 16 + 6·index + 2·axis + max_side.
constexpr std::uint32_t obstacleSurfaceId(std::size_t index, int axis, bool max_side) {
  return 16U + 6U * static_cast<std::uint32_t>(index) + 2U * static_cast<std::uint32_t>(axis) + (max_side ? 1U : 0U);
}

/// An image with what its pixel centres see: the ray of each pixel centre at the middle
/// of the exposure, its depth and the surface it hit, row-major like the image.
struct RenderBuffers {
  GrayImage image;
  std::vector<float> depth_m;            ///< z of the hit in the camera frame, m; 0 where nothing was hit
  std::vector<std::uint32_t> surface_id; ///< see kSurfaceNone, roomSurfaceId, obstacleSurfaceId

  /// Depth at pixel (x, y), m (unchecked).
  float depthAt(int x, int y) const { return depth_m[index(x, y)]; }
  /// Surface id at pixel (x, y) (unchecked).
  std::uint32_t surfaceAt(int x, int y) const { return surface_id[index(x, y)]; }

 private:
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x);
  }
};

namespace detail {
struct RendererState;
}  // namespace detail

/// A world and a camera prepared for rendering many frames: textures, the tag's code and the
/// rays of every pixel sample are computed once. Immutable; render() may be called from
/// several threads at once. Copies share the prepared state.
class Renderer {
 public:
  /// Throws std::invalid_argument, with the isValid() message naming the key, for an
  /// invalid world, camera or options.
  Renderer(const RenderWorld& world, const CameraSpec& camera, const RenderOptions& options);

  /// The image seen from T_world_cam (camera optical frame) with the UGV at T_world_ugv.
  /// Throws std::invalid_argument for a pose that is not a finite rigid transform.
  GrayImage render(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam,
                   std::uint64_t frame_index) const;
  /// As render(), with the depth and surface id of every pixel centre.
  RenderBuffers renderWithDepth(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam,
                                std::uint64_t frame_index) const;
  /// Motion blur: the average of options.motion_blur_samples images at poses interpolated
  /// (slerp, lerp) at the midpoints of equal parts of the exposure between the camera's pose
  /// when the shutter opens and when it closes; the UGV is held at T_world_ugv.
  RenderBuffers renderBlurred(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam_open,
                              const Eigen::Isometry3d& T_world_cam_close, std::uint64_t frame_index) const;
  /// A frame as a camera takes it: exposed while it moves from T_world_cam_open to
  /// T_world_cam_close (blurred as options.motion_blur_model says; sharp when they are
  /// equal), at options.gain × gain_factor (an exposure or gain change of this frame), with
  /// the sensor noise added after the blur. Throws std::invalid_argument for a non-positive
  /// or non-finite gain_factor or a pose that is not a finite rigid transform.
  GrayImage renderExposure(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam_open,
                           const Eigen::Isometry3d& T_world_cam_close, double gain_factor,
                           std::uint64_t frame_index) const;

  /// The camera this renderer was prepared for.
  const CameraSpec& camera() const;
  /// The options it renders with.
  const RenderOptions& options() const;

 private:
  /// The one rendering routine behind the three entry points.
  RenderBuffers renderFrame(const Eigen::Isometry3d& T_world_ugv, const Eigen::Isometry3d& T_world_cam_open,
                            const Eigen::Isometry3d& T_world_cam_close, double gain_factor,
                            std::uint64_t frame_index, bool with_buffers) const;

  std::shared_ptr<const detail::RendererState> state_;
};

/// One frame without keeping a Renderer (prepares the world and camera each call); throws
/// std::invalid_argument as Renderer's constructor and render() do.
GrayImage renderView(const RenderWorld& world, const Eigen::Isometry3d& T_world_ugv,
                     const Eigen::Isometry3d& T_world_cam, const CameraSpec& camera, const RenderOptions& options,
                     std::uint64_t frame_index);

/// As renderView, with the depth and surface-id buffers.
RenderBuffers renderViewWithDepth(const RenderWorld& world, const Eigen::Isometry3d& T_world_ugv,
                                  const Eigen::Isometry3d& T_world_cam, const CameraSpec& camera,
                                  const RenderOptions& options, std::uint64_t frame_index);

}  // namespace quadtrack::sim
