#pragma once
// Reads and writes PCD (Point Cloud Library) files: v0.6/v0.7 headers with ascii, binary or
// binary_compressed (LZF) data, keeping only x, y, z. Written from the format; PCL is not used.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace quadtrack::map {

/// Points read from a PCD file (x, y, z only; other fields are skipped).
struct PointCloud {
  std::vector<Eigen::Vector3d> points;  ///< finite points, in file order
  std::size_t skipped_non_finite = 0;   ///< NaN/Inf points dropped (organized clouds)
};

/// How a PCD file's DATA section is encoded.
enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// Parses PCD bytes (header v0.6/v0.7: VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA).
/// `source` names the input in errors. Throws common::InputError on any malformed input.
///
/// Fields may have SIZE 1/2/4/8, TYPE I/U/F (F only with SIZE 4 or 8) and COUNT >= 1; x, y and z must each appear
/// once with COUNT 1. VIEWPOINT is checked (7 finite numbers) but not applied: the points stay in the sensor frame
/// they were stored in, which is also what PCL's own reader returns.
PointCloud parsePcd(std::string_view bytes, const std::string& source);

/// Reads a PCD file; throws common::InputError naming the file.
PointCloud readPcdFile(const std::string& path);

/// Writes points as a PCD v0.7 file with float32 x y z fields. Throws common::OutputError when the file cannot be
/// written. Coordinates are rounded to float32; values beyond float32's range become infinite (skipped on reading).
void writePcdFile(const std::string& path, const std::vector<Eigen::Vector3d>& points, PcdEncoding encoding);

}  // namespace quadtrack::map
