#include "apps/detect_command.hpp"

#include <chrono>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/cli_parsing.hpp"
#include "common/file_io.hpp"
#include "common/input_error.hpp"

namespace quadtrack::apps {
namespace {

using Clock = std::chrono::steady_clock;

std::optional<common::PinholeCamera> cameraFrom(const DetectCommandOptions& options) {
  if (!options.intrinsics) {
    if (options.distortion) throw common::InputError("--distortion needs --intrinsics");
    return std::nullopt;
  }
  const std::vector<double> k = parseNumberList(*options.intrinsics, 4, "--intrinsics", "fx,fy,cx,cy");
  common::PinholeCamera camera{k[0], k[1], k[2], k[3]};
  if (options.distortion) {
    const std::vector<double> d = parseNumberList(*options.distortion, 4, "--distortion", "k1,k2,p1,p2");
    camera.k1 = d[0], camera.k2 = d[1], camera.p1 = d[2], camera.p2 = d[3];
  }
  std::string error;
  if (!camera.isValid(&error)) throw common::InputError("--intrinsics: " + error);
  return camera;
}

cv::Mat readGreyImage(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw common::InputError(fmt::format("{}: no such image file", path));
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw common::InputError(fmt::format("{}: not an image OpenCV can read (PNG, JPEG, PGM, ...)", path));
  return image;
}

nlohmann::json poseToJson(const target::TagPose& pose) {
  nlohmann::json json = {{"status", target::toString(pose.status)}};
  if (!pose.ok()) {
    json["message"] = pose.message;
    return json;
  }
  const Eigen::Vector3d t = pose.T_cam_tag.translation();
  const Eigen::Quaterniond q(pose.T_cam_tag.linear());
  json["t_cam_tag"] = {t.x(), t.y(), t.z()};
  json["q_cam_tag"] = {q.w(), q.x(), q.y(), q.z()};
  json["reprojection_error_px"] = pose.reprojection_error_px;
  return json;
}

}  // namespace

CLI::App* addDetectCommand(CLI::App& app, DetectCommandOptions& options) {
  CLI::App* command = app.add_subcommand("detect", "Detect AprilTags in an image file, with their poses in the camera");
  command->footer(
      "Corners are in pixels with pixel centres at integer coordinates (OpenCV's convention; apriltag's raw output is "
      "0.5 px larger), in apriltag's order. Poses need --tag-size and --intrinsics; the tag frame has x right, y down "
      "as printed and z into the tag. Exit codes: 0 ran (also with no tag), 2 bad input.");
  command->add_option("image", options.image_path, "Image file (PNG, JPEG, PGM, ...)")->required();
  command->add_option("--family", options.detector.family, "Tag family")->capture_default_str();
  command->add_option("--decimate", options.detector.decimate, "Quad decimation (>= 1)")->capture_default_str();
  command->add_option("--sigma", options.detector.sigma, "Gaussian blur before quad detection, px")->capture_default_str();
  command->add_option("--threads", options.detector.threads, "Detector threads")->capture_default_str();
  command->add_option("--refine-edges", options.refine_edges, "Refine quad edges: on|off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  command->add_option("--tag-size", options.tag_size, "Edge of the tag's black border, m (for the pose)");
  command->add_option("--intrinsics", options.intrinsics, "Camera fx,fy,cx,cy in px (for the pose)");
  command->add_option("--distortion", options.distortion, "Radial-tangential k1,k2,p1,p2 (default none)");
  command->add_option("--json", options.json_path, "Write the detections, poses and timing to this file");
  return command;
}

int runDetectCommand(const DetectCommandOptions& options) {
  target::TagDetectorOptions detector_options = options.detector;
  detector_options.refine_edges = options.refine_edges == "on";
  std::string error;
  if (!detector_options.isValid(&error)) throw common::InputError(error);
  const std::optional<common::PinholeCamera> camera = cameraFrom(options);
  if (options.tag_size && !(*options.tag_size > 0.0 && std::isfinite(*options.tag_size))) {
    throw common::InputError("--tag-size: expected a size > 0 in m");
  }
  const cv::Mat image = readGreyImage(options.image_path);

  const target::TagDetector detector(detector_options);
  const Clock::time_point start = Clock::now();
  const target::TagDetectionResult result = detector.detect(image);
  const double detect_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (!result.ok) throw common::InputError(fmt::format("{}: {}", options.image_path, result.message));

  fmt::print("{}: {} × {} px, {} tag(s) of {} in {:.2f} ms\n", options.image_path, image.cols, image.rows,
             result.detections.size(), detector_options.family, detect_ms);
  nlohmann::json detections = nlohmann::json::array();
  for (const target::TagDetection& detection : result.detections) {
    nlohmann::json corners = nlohmann::json::array();
    for (const Eigen::Vector2d& c : detection.corners_px) corners.push_back({c.x(), c.y()});
    nlohmann::json entry = {{"id", detection.id},
                            {"hamming", detection.hamming},
                            {"decision_margin", detection.decision_margin},
                            {"center", {detection.center_px.x(), detection.center_px.y()}},
                            {"corners", corners}};
    std::string pose_text;
    if (camera && options.tag_size) {
      const target::TagPose pose = target::estimateTagPose(detection.corners_px, *camera, *options.tag_size, options.pose);
      entry["pose"] = poseToJson(pose);
      const Eigen::Vector3d t = pose.T_cam_tag.translation();
      pose_text = pose.ok() ? fmt::format(", t_cam_tag ({:.3f}, {:.3f}, {:.3f}) m, reprojection {:.2f} px", t.x(), t.y(),
                                          t.z(), pose.reprojection_error_px)
                            : fmt::format(", pose {}", target::toString(pose.status));
    }
    fmt::print("  id {:4d}  centre ({:7.2f}, {:7.2f})  hamming {}  margin {:6.1f}{}\n", detection.id,
               detection.center_px.x(), detection.center_px.y(), detection.hamming, detection.decision_margin, pose_text);
    detections.push_back(entry);
  }
  if (options.json_path) {
    const nlohmann::json document = {{"image", options.image_path},
                                     {"family", detector_options.family},
                                     {"detections", detections},
                                     {"timing_ms", detect_ms}};
    common::writeFileAtomic(*options.json_path, document.dump(2) + "\n");
  }
  return 0;
}

}  // namespace quadtrack::apps
