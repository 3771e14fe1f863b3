#pragma once
// AprilTag 3 detection (the Debian apriltag library) behind an RAII wrapper: the family and
// the detector are owned here and freed in the right order, detections are copied into
// plain values and the library's arrays freed before detect() returns.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

struct apriltag_detector;
struct apriltag_family;

namespace quadtrack::target {

/// The detector's settings (apriltag's names in brackets).
struct TagDetectorOptions {
  std::string family = "tag36h11";
  double decimate = 2.0;           ///< [quad_decimate] >= 1; quads are found on a 1/decimate image
  double sigma = 0.0;              ///< [quad_sigma] Gaussian blur, px; 0 none
  bool refine_edges = true;        ///< [refine_edges] snap edges to strong gradients
  double decode_sharpening = 0.25; ///< [decode_sharpening]
  int threads = 1;                 ///< [nthreads]; results do not depend on it
  int max_hamming = 2;             ///< corrected bits accepted, 0..2 (the library's limit)

  /// False, with a message naming the option, for an unknown family or a value out of range.
  bool isValid(std::string* error) const;
};

/// Names of the families the library provides ("tag36h11", "tag16h5", ...).
std::vector<std::string> tagFamilyNames();

/// apriltag reports pixel coordinates with pixel centres at +0.5 (pixel i covers [i, i+1));
/// TagDetection uses integer centres, as OpenCV and camera calibrations do. Measured on
/// rendered tags: without the shift the corners sit +0.5 px off in both axes.
inline constexpr double kApriltagPixelOffset = 0.5;

/// One detected tag, in pixels of the input image (pixel centres at integer coordinates).
struct TagDetection {
  int id = -1;
  int hamming = 0;               ///< bits corrected
  double decision_margin = 0.0;  ///< decoding quality, higher is better
  /// Outer corners of the black border in apriltag's order: counter-clockwise in the
  /// image, starting at the tag's bottom-left as printed (tag frame (-s/2, +s/2)).
  std::array<Eigen::Vector2d, 4> corners_px;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
};

/// Outcome of one detect() call.
struct TagDetectionResult {
  bool ok = false;
  std::string message;                  ///< why not ok
  std::vector<TagDetection> detections; ///< sorted by id, then by first corner
};

namespace detail {
/// Frees a family with its family-specific destroy function.
struct FamilyDeleter {
  void (*destroy)(apriltag_family*) = nullptr;
  void operator()(apriltag_family* family) const;
};
/// Frees a detector.
struct DetectorDeleter {
  void operator()(apriltag_detector* detector) const;
};
}  // namespace detail

/// One apriltag detector with one family; not copyable, movable, not thread-safe.
class TagDetector {
 public:
  /// Throws std::invalid_argument with the isValid() message for bad options.
  explicit TagDetector(const TagDetectorOptions& options);
  ~TagDetector();
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  /// Detects tags in an 8-bit grey (CV_8UC1) or BGR (CV_8UC3) image; other types are
  /// reported as not ok.
  TagDetectionResult detect(const cv::Mat& image) const;

  /// Codes in the family: valid ids are 0 .. familySize() - 1.
  int familySize() const;
  const TagDetectorOptions& options() const { return options_; }

 private:
  TagDetectorOptions options_;
  // Declared first, destroyed last: the detector keeps a pointer to the family.
  std::unique_ptr<apriltag_family, detail::FamilyDeleter> family_;
  std::unique_ptr<apriltag_detector, detail::DetectorDeleter> detector_;
};

}  // namespace quadtrack::target
