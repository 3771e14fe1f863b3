#include "support/tag_image.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>


namespace quadtrack::test {
namespace {

struct Pattern {
  cv::Mat pixels;          // total_width × total_width, the code with its borders
  int width_at_border = 0; // the detected square, in code pixels
};

// Debian's libapriltag exports apriltag_to_image but not image_u8_destroy, so free the image
// as that function does: the pixel buffer and the struct, both from malloc.
struct CodeImageDeleter {
  void operator()(image_u8_t* image) const {
    if (image == nullptr) return;
    std::free(image->buf);
    std::free(image);
  }
};

Pattern codePattern(const std::string& family, int id) {
  apriltag_family_t* (*create)() = nullptr;
  void (*destroy)(apriltag_family_t*) = nullptr;
  if (family == "tag36h11") create = tag36h11_create, destroy = tag36h11_destroy;
  if (family == "tag16h5") create = tag16h5_create, destroy = tag16h5_destroy;
  if (family == "tagStandard41h12") create = tagStandard41h12_create, destroy = tagStandard41h12_destroy;
  if (create == nullptr) throw std::invalid_argument("renderTagImage: family not available to the renderer: " + family);
  const std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> tf(create(), destroy);
  const std::unique_ptr<image_u8_t, CodeImageDeleter> code(apriltag_to_image(tf.get(), id));
  Pattern pattern;
  pattern.pixels = cv::Mat(code->height, code->width, CV_8UC1);
  for (int r = 0; r < code->height; ++r) {
    for (int c = 0; c < code->width; ++c) pattern.pixels.at<std::uint8_t>(r, c) = code->buf[r * code->stride + c];
  }
  pattern.width_at_border = tf->width_at_border;
  return pattern;
}

}  // namespace

cv::Mat renderTagImage(const TagScene& scene, const common::PinholeCamera& camera) {
  const Pattern pattern = codePattern(scene.family, scene.id);
  const double total = pattern.pixels.cols;
  const double code_pixel = scene.tag_size / pattern.width_at_border;  // m per code pixel
  const Eigen::Matrix3d R = scene.T_cam_tag.linear();
  const Eigen::Vector3d t = scene.T_cam_tag.translation();
  const Eigen::Vector3d normal = R.col(2);
  cv::Mat image(scene.height, scene.width, CV_8UC1, cv::Scalar(scene.background));

  // Only pixels near the projected code are sampled; the rest is background.
  double u_min = scene.width, v_min = scene.height, u_max = 0.0, v_max = 0.0;
  const double half = 0.5 * total * code_pixel;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-half, -half), Eigen::Vector2d(half, -half),
                                        Eigen::Vector2d(half, half), Eigen::Vector2d(-half, half)}) {
    const std::optional<Eigen::Vector2d> uv = camera.project(scene.T_cam_tag * Eigen::Vector3d(corner.x(), corner.y(), 0.0));
    if (!uv) throw std::invalid_argument("renderTagImage: the tag must lie in front of the camera");
    u_min = std::min(u_min, uv->x()), u_max = std::max(u_max, uv->x());
    v_min = std::min(v_min, uv->y()), v_max = std::max(v_max, uv->y());
  }
  const int c0 = std::max(0, static_cast<int>(std::floor(u_min)) - 3);
  const int c1 = std::min(scene.width - 1, static_cast<int>(std::ceil(u_max)) + 3);
  const int r0 = std::max(0, static_cast<int>(std::floor(v_min)) - 3);
  const int r1 = std::min(scene.height - 1, static_cast<int>(std::ceil(v_max)) + 3);
  const int n = scene.supersampling;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      double sum = 0.0;
      for (int sr = 0; sr < n; ++sr) {
        for (int sc = 0; sc < n; ++sc) {
          // Pixel centres at integer coordinates, as apriltag and OpenCV assume.
          const Eigen::Vector2d uv(c - 0.5 + (sc + 0.5) / n, r - 0.5 + (sr + 0.5) / n);
          const std::optional<Eigen::Vector2d> xy = camera.undistortPixel(uv, 1e-10);
          double value = scene.background;
          if (xy) {
            const Eigen::Vector3d ray(xy->x(), xy->y(), 1.0);
            const double depth = normal.dot(t) / normal.dot(ray);
            if (depth > 0.0) {
              const Eigen::Vector3d p_tag = R.transpose() * (depth * ray - t);
              const double a = p_tag.x() / code_pixel + 0.5 * total;
              const double b = p_tag.y() / code_pixel + 0.5 * total;
              if (a >= 0.0 && b >= 0.0 && a < total && b < total) {
                value = pattern.pixels.at<std::uint8_t>(static_cast<int>(b), static_cast<int>(a));
              }
            }
          }
          sum += value;
        }
      }
      image.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(std::lround(sum / (n * n)));
    }
  }
  return image;
}

}  // namespace quadtrack::test
