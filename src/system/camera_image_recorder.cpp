#include "system/camera_image_recorder.hpp"

#include <cmath>
#include <filesystem>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/input_error.hpp"
#include "common/validation.hpp"
#include "system/rate_gate.hpp"

namespace quadtrack::system {

namespace fs = std::filesystem;

bool CameraImageRecorderOptions::isValid(std::string* error) const {
  // Bounded: a period beyond ~292 years would overflow the nanosecond clock.
  if (!(rate_hz >= 1e-3 && rate_hz <= 1e3)) return common::reportInvalid(error, "--image-rate: expected a rate in [0.001, 1000] Hz");
  if (!(scale > 0.0 && scale <= 1.0)) return common::reportInvalid(error, "scale must lie in (0, 1]");
  if (jpeg_quality < 1 || jpeg_quality > 100) return common::reportInvalid(error, "jpeg_quality must be within [1, 100]");
  return true;
}

// Only what images.csv lists, and images/ when that leaves it empty: a folder named images
// that a user keeps in --out is not ours to empty.
void removeCameraImages(const std::string& run_folder) {
  const fs::path index = fs::path(run_folder) / "images.csv";
  std::ifstream listed(index);
  if (!listed) return;
  std::string line;
  for (int number = 1; std::getline(listed, line); ++number) {
    const std::size_t comma = line.find(',');
    if (number == 1 || comma == std::string::npos) continue;
    const std::string name = line.substr(comma + 1);
    if (name.find('/') == std::string::npos && name.ends_with(".jpg")) {
      std::error_code ec;
      fs::remove(fs::path(run_folder) / "images" / name, ec);
    }
  }
  listed.close();
  std::error_code ec;
  fs::remove(index, ec);
  if (fs::is_empty(fs::path(run_folder) / "images", ec) && !ec) fs::remove(fs::path(run_folder) / "images", ec);
}

CameraImageRecorder::CameraImageRecorder(const std::string& run_folder, CameraImageRecorderOptions options)
    : images_dir_((fs::path(run_folder) / "images").string()), options_(options) {
  std::string invalid;
  if (!options_.isValid(&invalid)) throw common::InputError(invalid);
  removeCameraImages(run_folder);
  std::error_code ec;
  fs::create_directories(images_dir_, ec);
  if (ec) throw common::InputError(fmt::format("{}: cannot create the folder: {}", images_dir_, ec.message()));
  index_path_ = (fs::path(run_folder) / "images.csv").string();
  index_.open(index_path_);
  if (!index_) throw common::InputError(fmt::format("{}: cannot open for writing", index_path_));
  index_ << "t,file\n" << std::flush;
}

void CameraImageRecorder::onTagImage(std::int64_t t_ns, const common::GrayImage& image) {
  if (!error_.empty() || image.empty()) return;
  if (!started_) next_image_ns_ = t_ns;  // the first image, wherever the clock starts
  started_ = true;
  if (!dueAt(t_ns, options_.rate_hz, &next_image_ns_)) return;
  const cv::Mat view(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data()));
  cv::Mat scaled = view;
  if (options_.scale < 1.0) cv::resize(view, scaled, cv::Size(), options_.scale, options_.scale, cv::INTER_AREA);
  std::vector<std::uint8_t> jpeg;
  if (!cv::imencode(".jpg", scaled, jpeg, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality}) || jpeg.empty()) {
    error_ = fmt::format("{}: could not encode the image at t = {:.3f} s as JPEG", images_dir_, static_cast<double>(t_ns) * 1e-9);
    return;
  }
  // Named by the mission time in ms (floored), 9 digits: unique at the camera's rate; a
  // negative time (a warm-up) has a leading 'm'. images.csv, not the names, gives the order.
  const std::int64_t t_ms = t_ns >= 0 ? t_ns / 1'000'000 : -((-t_ns + 999'999) / 1'000'000);
  const std::string name = fmt::format("{}{:09d}.jpg", t_ms < 0 ? "m" : "", t_ms < 0 ? -t_ms : t_ms);
  const std::string path = (fs::path(images_dir_) / name).string();
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
  out.close();
  if (!out) {
    error_ = fmt::format("{}: cannot write the image", path);
    return;
  }
  index_ << fmt::format("{:.4f},{}\n", static_cast<double>(t_ns) * 1e-9, name) << std::flush;
  if (!index_) {
    error_ = fmt::format("{}: cannot write", index_path_);
    return;
  }
  ++images_written_;
}

}  // namespace quadtrack::system
