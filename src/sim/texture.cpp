#include "sim/texture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

namespace quadtrack::sim {
namespace {

/// A family's constructor and destructor from the library.
struct FamilyFunctions {
  apriltag_family_t* (*create)() = nullptr;
  void (*destroy)(apriltag_family_t*) = nullptr;
};

/// The square families (the circle and custom ones are not squares with a border).
std::optional<FamilyFunctions> familyFunctions(const std::string& family) {
  if (family == "tag36h11") return FamilyFunctions{tag36h11_create, tag36h11_destroy};
  if (family == "tag25h9") return FamilyFunctions{tag25h9_create, tag25h9_destroy};
  if (family == "tag16h5") return FamilyFunctions{tag16h5_create, tag16h5_destroy};
  if (family == "tagStandard41h12") return FamilyFunctions{tagStandard41h12_create, tagStandard41h12_destroy};
  if (family == "tagStandard52h13") return FamilyFunctions{tagStandard52h13_create, tagStandard52h13_destroy};
  return std::nullopt;
}

using FamilyPtr = std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)>;

/// Creates the family; nullptr inside for an unknown name.
FamilyPtr createFamily(const std::string& family) {
  const std::optional<FamilyFunctions> functions = familyFunctions(family);
  if (!functions) return FamilyPtr(nullptr, [](apriltag_family_t*) {});
  return FamilyPtr(functions->create(), functions->destroy);
}

/// Debian's libapriltag exports apriltag_to_image but not image_u8_destroy, so the image is
/// freed as that function would: the pixel buffer and the struct, both from malloc.
struct CodeImageDeleter {
  void operator()(image_u8_t* image) const {
    if (image == nullptr) return;
    std::free(image->buf);
    std::free(image);
  }
};

}  // namespace

PatternAtlas::PatternAtlas(std::uint64_t world_seed)
    : seed_(common::mixBits(world_seed ^ 0x5851f42d4c957f2dULL)),
      texels_(static_cast<std::size_t>(kTiles) * kTileTexels * kTileTexels, 0) {
  for (int tile = 0; tile < kTiles; ++tile) {
    paintTile(tile, common::mixBits(seed_ + static_cast<std::uint64_t>(tile) + 1));
  }
}

void PatternAtlas::paintTile(int tile, std::uint64_t tile_seed) {
  std::uint8_t* texels = texels_.data() + static_cast<std::size_t>(tile) * kTileTexels * kTileTexels;
  const std::uint64_t coarse_seed = common::mixBits(tile_seed + 1);
  for (int v = 0; v < kTileTexels; ++v) {
    for (int u = 0; u < kTileTexels; ++u) {
      const auto i = static_cast<std::uint64_t>(u / kCoarseCellTexels);
      const auto j = static_cast<std::uint64_t>(v / kCoarseCellTexels);
      const std::uint64_t h = common::mixBits(coarse_seed + i * 0x9e3779b97f4a7c15ULL + j * 0xc2b2ae3d27d4eb4fULL);
      texels[static_cast<std::size_t>(v) * kTileTexels + u] = static_cast<std::uint8_t>(h & 0xffU);
    }
  }
  overlayRectangles(texels, kMediumCellTexels, common::mixBits(tile_seed + 2), 0.55);
  overlayRectangles(texels, kFineCellTexels, common::mixBits(tile_seed + 3), 0.3);
}

void PatternAtlas::overlayRectangles(std::uint8_t* tile, int cell_texels, std::uint64_t level_seed, double probability) {
  const int cells = (kTileTexels + cell_texels - 1) / cell_texels;  // the last one cut by the tile's edge
  for (int j = 0; j < cells; ++j) {
    for (int i = 0; i < cells; ++i) {
      const std::uint64_t h = common::mixBits(level_seed + static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL +
                                      static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4fULL);
      if (byteFraction(h, 0) >= probability) continue;
      // Sides from 5-35 % to 65-95 % of the cell: rectangles of 30-90 % of it per side.
      const auto edge = [&](int start, double fraction) {
        return std::min(kTileTexels, start + static_cast<int>(std::lround(fraction * cell_texels)));
      };
      const int u0 = edge(i * cell_texels, 0.05 + 0.3 * byteFraction(h, 8));
      const int u1 = edge(i * cell_texels, 0.65 + 0.3 * byteFraction(h, 16));
      const int v0 = edge(j * cell_texels, 0.05 + 0.3 * byteFraction(h, 24));
      const int v1 = edge(j * cell_texels, 0.65 + 0.3 * byteFraction(h, 32));
      const auto grey = static_cast<std::uint8_t>((h >> 40) & 0xffU);
      for (int v = v0; v < v1; ++v) std::fill(tile + static_cast<std::size_t>(v) * kTileTexels + u0, tile + static_cast<std::size_t>(v) * kTileTexels + u1, grey);
    }
  }
}

SurfaceTexture PatternAtlas::surface(std::uint64_t surface_key, double albedo_min, double albedo_max) const {
  const std::uint64_t h = common::mixBits(seed_ ^ common::mixBits(surface_key + 0x2545f4914f6cdd1dULL));
  SurfaceTexture texture;
  texture.tile_base = static_cast<std::size_t>(h % kTiles) * kTileTexels * kTileTexels;
  // A random window (whole texels, so that edges stay on the grid) of the tile.
  texture.offset_u_texels = static_cast<double>((h >> 8) & (kTileTexels - 1));
  texture.offset_v_texels = static_cast<double>((h >> 24) & (kTileTexels - 1));
  texture.albedo_min = albedo_min;
  texture.albedo_per_level = (albedo_max - albedo_min) / 255.0;
  return texture;
}

std::optional<int> tagFamilyCodeCount(const std::string& family) {
  const FamilyPtr tf = createFamily(family);
  if (!tf) return std::nullopt;
  return static_cast<int>(tf->ncodes);
}

TagCodeTexture makeTagCodeTexture(const TagAppearance& tag) {
  const FamilyPtr tf = createFamily(tag.family);
  if (!tf) throw std::invalid_argument("tag.family: not a square family the renderer can draw: " + tag.family);
  if (tag.id < 0 || tag.id >= static_cast<int>(tf->ncodes)) {
    throw std::invalid_argument("tag.id: " + std::to_string(tag.id) + " is not a code of " + tag.family);
  }
  const std::unique_ptr<image_u8_t, CodeImageDeleter> code(apriltag_to_image(tf.get(), tag.id));
  // apriltag_to_image draws the white border width_at_border + 2 cells wide for normal
  // families and width_at_border wide for reversed-border ones, centred; outside it the
  // image is 0 but means "not part of the tag", so only the square inside is kept.
  const int white_width = tf->width_at_border + (tf->reversed_border ? 0 : 2);
  const int start = (tf->total_width - white_width) / 2;
  TagCodeTexture texture;
  texture.cells_per_side = white_width;
  texture.cell_m = tag.size_m / tf->width_at_border;
  texture.albedo.resize(static_cast<std::size_t>(white_width) * white_width);
  for (int row = 0; row < white_width; ++row) {
    for (int col = 0; col < white_width; ++col) {
      const double white = code->buf[(start + row) * code->stride + start + col] / 255.0;
      texture.albedo[static_cast<std::size_t>(row) * white_width + col] =
          static_cast<float>(tag.black_albedo + white * (tag.white_albedo - tag.black_albedo));
    }
  }
  return texture;
}

}  // namespace quadtrack::sim
