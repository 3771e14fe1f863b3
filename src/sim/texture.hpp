#pragma once
// Surface appearance for the renderer: a procedural, seed-determined pattern of grey
// rectangles at three scales (sharp-edged, so that it has corners for FAST / Shi-Tomasi
// tracking at any distance, unlike smooth value noise), painted once into periodic tiles,
// and the AprilTag's code cells. The per-sample lookups are inline: they run in the
// renderer's inner loop.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/random_draws.hpp"
#include "sim/lanes.hpp"
#include "sim/render_world.hpp"

namespace quadtrack::sim {

/// floor(x) for |x| < 2³⁰ by one truncation of x shifted positive (where truncation is
/// floor), without the libm call of std::floor. Within 2⁻²² of an integer it may round up
/// to it, which moves a texel edge by < 1e-6 texels.
inline std::int64_t floorSmall(double x) {
  constexpr double kShift = 1073741824.0;  // 2³⁰
  return static_cast<std::int64_t>(x + kShift) - static_cast<std::int64_t>(kShift);
}

/// floorSmall lane by lane, into 32 bits: x + 2³⁰ lies in [0, 2³¹) for |x| < 2³⁰, where the
/// 32-bit truncation is the 64-bit one.
inline void floorSmall(const DoubleLanes& x, Int32Lanes* floor_x) {
  constexpr double kShift = 1073741824.0;  // 2³⁰
  *floor_x = __builtin_convertvector(x + kShift, Int32Lanes) - static_cast<std::int32_t>(kShift);
}

/// Bits [shift, shift + 8) of h as a fraction in [0, 1).
inline double byteFraction(std::uint64_t h, int shift) { return static_cast<double>((h >> shift) & 0xffU) / 256.0; }

/// A surface's pattern: a window of one tile of a PatternAtlas, and its reflectance range.
struct SurfaceTexture {
  std::size_t tile_base = 0;      ///< index of the tile's first texel in the atlas
  double offset_u_texels = 0.0;   ///< where the window starts in the tile, texels
  double offset_v_texels = 0.0;
  double albedo_min = 0.0;
  double albedo_per_level = 1.0 / 255.0;  ///< (albedo_max − albedo_min) / 255
};

/// The rectangle pattern of a world, painted once into a few periodic tiles that all
/// surfaces share (each a different window of one), so that a sample costs one texel read
/// instead of hashing three cell grids. Painter's order: coarse cells of random grey, then
/// random rectangles in a fraction of the medium cells, then of the fine cells. Cell edges
/// (in texels) are mutually incommensurate, so the levels' grids never line up into long
/// straight edges without corners. Nearest-texel sampling is exact: every edge of the
/// pattern lies on the texel grid.
class PatternAtlas {
 public:
  static constexpr int kTileBits = 10;
  static constexpr int kTileTexels = 1 << kTileBits;  ///< per side: a period of 7.68 m
  static constexpr double kTexel_m = 0.0075;
  static constexpr int kTiles = 4;
  static constexpr int kCoarseCellTexels = 73;  ///< 0.55 m: features for views from 10 m
  static constexpr int kMediumCellTexels = 25;  ///< 0.19 m
  static constexpr int kFineCellTexels = 10;    ///< 0.075 m: corners for views from 0.5 m

  /// Paints the tiles of the world whose textures derive from world_seed (a few ms).
  explicit PatternAtlas(std::uint64_t world_seed);

  /// The pattern of surface `surface_key` (any number unique to the surface), with
  /// reflectance in [albedo_min, albedo_max].
  SurfaceTexture surface(std::uint64_t surface_key, double albedo_min, double albedo_max) const;

  /// Reflectance of `surface` at surface coordinates (u, v), m (|u|, |v| below 10⁶ m).
  double albedoAt(const SurfaceTexture& surface, double u_m, double v_m) const {
    constexpr double kTexelsPerM = 1.0 / kTexel_m;
    constexpr std::uint64_t kMask = kTileTexels - 1;
    const auto i = static_cast<std::uint64_t>(floorSmall(u_m * kTexelsPerM + surface.offset_u_texels)) & kMask;
    const auto j = static_cast<std::uint64_t>(floorSmall(v_m * kTexelsPerM + surface.offset_v_texels)) & kMask;
    return surface.albedo_min + surface.albedo_per_level * texels_[surface.tile_base + ((j << kTileBits) | i)];
  }
  /// albedoAt for the points (u_m[l], v_m[l]), lane by lane the same operations.
  void albedoAt(const SurfaceTexture& surface, const DoubleLanes& u_m, const DoubleLanes& v_m,
                DoubleLanes* albedo) const {
    constexpr double kTexelsPerM = 1.0 / kTexel_m;
    constexpr std::int32_t kMask = kTileTexels - 1;
    Int32Lanes i;
    Int32Lanes j;
    floorSmall(u_m * kTexelsPerM + surface.offset_u_texels, &i);
    floorSmall(v_m * kTexelsPerM + surface.offset_v_texels, &j);
    const Int32Lanes texel = ((j & kMask) << kTileBits) | (i & kMask);
    DoubleLanes level;
    for (int l = 0; l < kLanes; ++l) level[l] = texels_[surface.tile_base + static_cast<std::size_t>(texel[l])];
    *albedo = surface.albedo_min + surface.albedo_per_level * level;
  }

 private:
  /// Paints tile `tile` from its seed.
  void paintTile(int tile, std::uint64_t tile_seed);
  /// Overlays rectangles on a fraction `probability` of the cells of edge cell_texels.
  void overlayRectangles(std::uint8_t* tile, int cell_texels, std::uint64_t level_seed, double probability);

  std::uint64_t seed_ = 0;
  std::vector<std::uint8_t> texels_;  ///< kTiles tiles of kTileTexels², row-major (row = v)
};

/// The tag's printed square, as reflectance per code cell: the area inside (and including)
/// the white border, centred on the tag frame's origin, cells of tag_size / width_at_border.
struct TagCodeTexture {
  int cells_per_side = 0;      ///< code cells across the printed square (white border included)
  double cell_m = 0.0;         ///< edge of one code cell, m
  std::vector<float> albedo;   ///< cells_per_side², row-major, row = tag y (down as printed)

  /// Reflectance at tag-plane coordinates (x right, y down, m from the centre); false when
  /// the point lies outside the printed square.
  bool albedoAt(double x_tag_m, double y_tag_m, double* albedo_out) const {
    const double half = 0.5 * cells_per_side;
    const double a = x_tag_m / cell_m + half;
    const double b = y_tag_m / cell_m + half;
    if (!(a >= 0.0 && b >= 0.0 && a < cells_per_side && b < cells_per_side)) return false;
    *albedo_out = albedo[static_cast<std::size_t>(b) * cells_per_side + static_cast<std::size_t>(a)];
    return true;
  }
  /// Half the edge of the printed square, m.
  double halfWidth() const { return 0.5 * cells_per_side * cell_m; }
};

/// Number of codes in a family the renderer can draw; nullopt for an unknown family.
std::optional<int> tagFamilyCodeCount(const std::string& family);

/// The code cells of tag.family / tag.id from apriltag's own rendering of the code;
/// throws std::invalid_argument for an unknown family or an id out of range.
TagCodeTexture makeTagCodeTexture(const TagAppearance& tag);

}  // namespace quadtrack::sim
