#include "target/tag_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "common/validation.hpp"

namespace quadtrack::target {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

constexpr std::array<FamilyEntry, 9> kFamilies{{
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
}};

const FamilyEntry* findFamily(const std::string& name) {
  const auto it = std::find_if(kFamilies.begin(), kFamilies.end(), [&name](const FamilyEntry& e) { return name == e.name; });
  return it == kFamilies.end() ? nullptr : &*it;
}

// Frees a zarray of detections and the detections in it, however detect() leaves.
struct DetectionsDeleter {
  void operator()(zarray_t* detections) const { apriltag_detections_destroy(detections); }
};

// The order of the reference files of apriltag's own test: by id, then by corners.
bool detectionLess(const TagDetection& a, const TagDetection& b) {
  if (a.id != b.id) return a.id < b.id;
  for (std::size_t k = 0; k < 4; ++k) {
    for (int c = 0; c < 2; ++c) {
      if (a.corners_px[k][c] != b.corners_px[k][c]) return a.corners_px[k][c] < b.corners_px[k][c];
    }
  }
  return false;
}

}  // namespace

bool TagDetectorOptions::isValid(std::string* error) const {
  if (findFamily(family) == nullptr) {
    return common::reportInvalid(error, fmt::format("tag family '{}' is unknown; expected one of {}", family,
                                                    fmt::join(tagFamilyNames(), ", ")));
  }
  if (!(decimate >= 1.0) || !std::isfinite(decimate)) return common::reportInvalid(error, "detector.decimate must be >= 1");
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) return common::reportInvalid(error, "detector.sigma must be >= 0");
  if (!(decode_sharpening >= 0.0) || !std::isfinite(decode_sharpening)) {
    return common::reportInvalid(error, "detector.decode_sharpening must be >= 0");
  }
  if (threads < 1 || threads > 64) return common::reportInvalid(error, "detector.threads must be 1..64");
  if (max_hamming < 0 || max_hamming > 2) return common::reportInvalid(error, "detector.max_hamming must be 0..2");
  return true;
}

std::vector<std::string> tagFamilyNames() {
  std::vector<std::string> names;
  for (const FamilyEntry& entry : kFamilies) names.emplace_back(entry.name);
  return names;
}

void detail::FamilyDeleter::operator()(apriltag_family* family) const {
  if (family != nullptr && destroy != nullptr) destroy(family);
}

void detail::DetectorDeleter::operator()(apriltag_detector* detector) const {
  if (detector != nullptr) apriltag_detector_destroy(detector);
}

TagDetector::TagDetector(const TagDetectorOptions& options) : options_(options) {
  std::string error;
  if (!options_.isValid(&error)) throw std::invalid_argument(error);
  const FamilyEntry* entry = findFamily(options_.family);
  family_ = std::unique_ptr<apriltag_family, detail::FamilyDeleter>(entry->create(), detail::FamilyDeleter{entry->destroy});
  detector_.reset(apriltag_detector_create());
  if (!family_ || !detector_) throw std::runtime_error("apriltag: could not create the detector");
  // The library's bit-correction tables grow steeply with the bits; 2 is its own advice.
  apriltag_detector_add_family_bits(detector_.get(), family_.get(), options_.max_hamming);
  detector_->quad_decimate = static_cast<float>(options_.decimate);
  detector_->quad_sigma = static_cast<float>(options_.sigma);
  detector_->refine_edges = options_.refine_edges;
  detector_->decode_sharpening = options_.decode_sharpening;
  detector_->nthreads = options_.threads;
}

TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

int TagDetector::familySize() const { return static_cast<int>(family_->ncodes); }

TagDetectionResult TagDetector::detect(const cv::Mat& image) const {
  TagDetectionResult result;
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    result.message = "the image must be a non-empty 8-bit grey or BGR image";
    return result;
  }
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  // The library reads the pixels through a non-const pointer but does not write them.
  image_u8_t view{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), grey.data};
  const std::unique_ptr<zarray_t, DetectionsDeleter> detections(apriltag_detector_detect(detector_.get(), &view));
  if (!detections) {
    result.message = "apriltag returned no detection array";
    return result;
  }
  for (int i = 0; i < zarray_size(detections.get()); ++i) {
    apriltag_detection_t* raw = nullptr;
    zarray_get(detections.get(), i, &raw);
    TagDetection detection;
    detection.id = raw->id;
    detection.hamming = raw->hamming;
    detection.decision_margin = raw->decision_margin;
    const Eigen::Vector2d offset = Eigen::Vector2d::Constant(kApriltagPixelOffset);
    for (std::size_t k = 0; k < 4; ++k) detection.corners_px[k] = Eigen::Vector2d(raw->p[k][0], raw->p[k][1]) - offset;
    detection.center_px = Eigen::Vector2d(raw->c[0], raw->c[1]) - offset;
    result.detections.push_back(detection);
  }
  std::sort(result.detections.begin(), result.detections.end(), detectionLess);
  result.ok = true;
  return result;
}

}  // namespace quadtrack::target
