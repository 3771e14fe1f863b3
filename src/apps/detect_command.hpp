#pragma once
// `quadtrack detect`: AprilTag detection on one image file, with the tag pose in the camera
// when the intrinsics and the tag size are given.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "target/tag_detector.hpp"
#include "target/tag_pose.hpp"

namespace quadtrack::apps {

/// Command-line values of `quadtrack detect`.
struct DetectCommandOptions {
  std::string image_path;
  target::TagDetectorOptions detector;
  std::string refine_edges = "on";          ///< "on" | "off"
  std::optional<double> tag_size;           ///< m, edge of the black border
  std::optional<std::string> intrinsics;    ///< "fx,fy,cx,cy"
  std::optional<std::string> distortion;    ///< "k1,k2,p1,p2"
  std::optional<std::string> json_path;
  target::TagPoseOptions pose;
};

/// Adds the `detect` subcommand to app; options are written into `options`.
CLI::App* addDetectCommand(CLI::App& app, DetectCommandOptions& options);

/// Runs the command: 0 (also with no tag found). Throws common::InputError for a missing or
/// unreadable image and bad options.
int runDetectCommand(const DetectCommandOptions& options);

}  // namespace quadtrack::apps
