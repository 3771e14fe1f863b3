#pragma once
// Synthetic camera images of an AprilTag for tests and benchmarks: the library's own
// rendering of the code, placed at a known pose and seen through a known camera, so that
// detection and pose can be checked against the truth.

#include <string>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "common/pinhole_camera.hpp"

namespace quadtrack::test {

/// What to render.
struct TagScene {
  std::string family = "tag36h11";
  int id = 0;
  double tag_size = 0.2;                                   ///< m, edge of the black border
  Eigen::Isometry3d T_cam_tag = Eigen::Isometry3d::Identity();
  int width = 640;
  int height = 480;
  std::uint8_t background = 170;
  int supersampling = 4;                                   ///< samples per pixel side (anti-aliasing)
};

/// Renders the scene (8-bit grey): every sample's ray, undistorted with the camera model,
/// is intersected with the tag plane and reads the code's pixel it hits.
cv::Mat renderTagImage(const TagScene& scene, const common::PinholeCamera& camera);

}  // namespace quadtrack::test
