#pragma once
// The tag camera's images of a run for its replay page (`quadtrack run --record-images`): JPEG
// files at a reduced rate in the run folder's images/, listed in images.csv (t,file: mission
// time in s, the file's name in images/), which `quadtrack view` inlines into the page.
// A file that cannot be written ends the recording with a message naming it (error()); the
// run and its other files go on.

#include <cstdint>
#include <fstream>
#include <string>

#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// How many images, and how compressed.
struct CameraImageRecorderOptions {
  /// Images per simulated second. 1 Hz at half the resolution keeps a 10-minute run's images
  /// near 10 MB (a 640x480 frame at full size and quality 75 is 36 kB, at half 5-14 kB), and
  /// its replay page loading in under 3 s (2.8-2.9 s measured; at 2 Hz 3.2-3.4 s).
  double rate_hz = 1.0;  ///< in [0.001, 1000]
  double scale = 0.5;     ///< of the camera's resolution, in (0, 1]
  int jpeg_quality = 75;  ///< 1-100

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Removes the images an earlier run left in `run_folder` (those its images.csv lists, then
/// images.csv, then images/ if that left it empty); nothing without an images.csv.
void removeCameraImages(const std::string& run_folder);

/// Writes images/ and images.csv as the loop renders the tag camera.
class CameraImageRecorder : public LoopObserver {
 public:
  /// Creates `run_folder`/images (without an earlier run's images) and images.csv. Throws
  /// common::InputError for invalid options or a folder or file it cannot create.
  explicit CameraImageRecorder(const std::string& run_folder, CameraImageRecorderOptions options = {});

  void onSample(const LoopSample& /*sample*/) override {}
  void onEvent(const LoopEvent& /*event*/) override {}
  void onReplan(const ReplanRecord& /*replan*/) override {}
  void onTagImage(std::int64_t t_ns, const common::GrayImage& image) override;

  /// How many images it has written (and listed in images.csv).
  int imagesWritten() const { return images_written_; }
  /// Empty, or why the recording stopped (the file and the reason).
  const std::string& error() const { return error_; }

 private:
  std::string images_dir_;
  CameraImageRecorderOptions options_;
  std::ofstream index_;
  std::string index_path_;
  std::int64_t next_image_ns_ = 0;
  bool started_ = false;
  int images_written_ = 0;
  std::string error_;
};

}  // namespace quadtrack::system
