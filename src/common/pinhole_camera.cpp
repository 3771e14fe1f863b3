#include "common/pinhole_camera.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/LU>

#include "common/validation.hpp"

namespace quadtrack::common {
namespace {

// θ_d(θ) = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸) of the equidistant model, and its slope.
struct EquidistantPolynomial {
  double k1, k2, k3, k4;

  double distortedAngle(double theta) const {
    const double t2 = theta * theta;
    return theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
  }
  double slope(double theta) const {
    const double t2 = theta * theta;
    return 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
  }
};

}  // namespace

const char* distortionModelName(DistortionModel model) {
  return model == DistortionModel::kEquidistant ? "equidistant" : "radial-tangential";
}

bool PinholeCamera::isValid(std::string* error) const {
  const Eigen::Matrix<double, 10, 1> values =
      (Eigen::Matrix<double, 10, 1>() << fx, fy, cx, cy, k1, k2, p1, p2, k3, k4).finished();
  if (!values.allFinite()) return reportInvalid(error, "camera intrinsics and distortion must be finite");
  if (!(fx > 0.0) || !(fy > 0.0)) return reportInvalid(error, "camera focal lengths fx, fy must be > 0");
  switch (distortion_model) {
    case DistortionModel::kRadialTangential:
      if (k3 != 0.0 || k4 != 0.0) return reportInvalid(error, "camera k3, k4 must be 0 for the radial-tangential model");
      return true;
    case DistortionModel::kEquidistant:
      if (p1 != 0.0 || p2 != 0.0) return reportInvalid(error, "camera p1, p2 must be 0 for the equidistant model");
      return true;
  }
  return reportInvalid(error, "camera distortion_model is not a known model");
}

bool PinholeCamera::hasDistortion() const {
  if (distortion_model == DistortionModel::kEquidistant) return true;
  return k1 != 0.0 || k2 != 0.0 || p1 != 0.0 || p2 != 0.0;
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xy) const {
  const double x = xy.x();
  const double y = xy.y();
  const double r2 = x * x + y * y;
  if (distortion_model == DistortionModel::kEquidistant) {
    // As OpenCV's fisheye model: θ = atan(r), scale θ_d / r (1 on the optical axis, its limit).
    const double r = std::sqrt(r2);
    const double theta_d = EquidistantPolynomial{k1, k2, k3, k4}.distortedAngle(std::atan(r));
    const double scale = r > 0.0 ? theta_d / r : 1.0;
    return {x * scale, y * scale};
  }
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Matrix2d PinholeCamera::distortJacobian(const Eigen::Vector2d& xy) const {
  const double x = xy.x();
  const double y = xy.y();
  const double r2 = x * x + y * y;
  Eigen::Matrix2d J;
  if (distortion_model == DistortionModel::kEquidistant) {
    // xy_d = s(r) xy with s = θ_d(atan r) / r: J = s I + (ds/dr / r) xy xyᵀ, where
    // ds/dr = (θ_d'(θ) r / (1 + r²) − θ_d) / r². Near the axis s = 1 + O(r²): J → I.
    const double r = std::sqrt(r2);
    if (r < 1e-8) return Eigen::Matrix2d::Identity();
    const EquidistantPolynomial polynomial{k1, k2, k3, k4};
    const double theta = std::atan(r);
    const double theta_d = polynomial.distortedAngle(theta);
    const double s = theta_d / r;
    const double ds_dr = (polynomial.slope(theta) * r / (1.0 + r2) - theta_d) / r2;
    J = s * Eigen::Matrix2d::Identity() + (ds_dr / r) * xy * xy.transpose();
    return J;
  }
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  const double d_radial = 2.0 * k1 + 4.0 * k2 * r2;  // ∂radial/∂x = d_radial·x
  J << radial + d_radial * x * x + 2.0 * p1 * y + 6.0 * p2 * x, d_radial * x * y + 2.0 * p1 * x + 2.0 * p2 * y,
      d_radial * x * y + 2.0 * p1 * x + 2.0 * p2 * y, radial + d_radial * y * y + 6.0 * p1 * y + 2.0 * p2 * x;
  return J;
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p_cam) const {
  if (!(p_cam.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d xy = distort(p_cam.head<2>() / p_cam.z());
  return Eigen::Vector2d(fx * xy.x() + cx, fy * xy.y() + cy);
}

std::optional<Eigen::Vector2d> PinholeCamera::undistortPixel(const Eigen::Vector2d& uv_px, double tolerance) const {
  const Eigen::Vector2d target((uv_px.x() - cx) / fx, (uv_px.y() - cy) / fy);
  if (!target.allFinite()) return std::nullopt;
  if (!hasDistortion()) return target;
  return distortion_model == DistortionModel::kEquidistant ? undistortEquidistant(target, tolerance)
                                                           : undistortRadialTangential(target, tolerance);
}

std::optional<Eigen::Vector2d> PinholeCamera::undistortRadialTangential(const Eigen::Vector2d& target,
                                                                        double tolerance) const {
  // Gauss-Newton on distort(xy) = target, from xy = target; the Jacobian is analytic. The
  // fixed-point iteration often used instead diverges for strong barrel distortion.
  Eigen::Vector2d xy = target;
  constexpr int kMaxIterations = 50;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const Eigen::Vector2d residual = distort(xy) - target;
    if (residual.norm() <= tolerance) return xy;
    const double x = xy.x();
    const double y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
    const double d_radial = 2.0 * k1 + 4.0 * k2 * r2;  // ∂radial/∂x = d_radial·x
    Eigen::Matrix2d J;
    J << radial + d_radial * x * x + 2.0 * p1 * y + 6.0 * p2 * x, d_radial * x * y + 2.0 * p1 * x + 2.0 * p2 * y,
        d_radial * x * y + 2.0 * p1 * x + 2.0 * p2 * y, radial + d_radial * y * y + 6.0 * p1 * y + 2.0 * p2 * x;
    const double determinant = J.determinant();
    if (!(std::abs(determinant) > 1e-12)) return std::nullopt;
    xy -= J.inverse() * residual;
    if (!xy.allFinite()) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> PinholeCamera::undistortEquidistant(const Eigen::Vector2d& target, double tolerance) const {
  // The model is radial: solve θ_d(θ) = |target| for the ray's angle θ in [0, π/2) (a ray
  // at π/2 or beyond is not in front of the camera: no normalised coordinates), then
  // scale the direction by tan θ / θ_d.
  const double theta_d = target.norm();
  if (theta_d == 0.0) return target;
  const EquidistantPolynomial polynomial{k1, k2, k3, k4};
  constexpr double kMaxTheta = std::numbers::pi / 2.0;
  // Safeguarded Newton: the root stays bracketed in [lo, hi] (θ_d(0) − θ_d = −θ_d < 0), and a
  // step that leaves the bracket is replaced by bisection, so a strongly curved polynomial
  // (a coefficient large enough to fold the model over) cannot throw the iterate away.
  double lo = 0.0;
  double hi = kMaxTheta;
  double theta = theta_d < kMaxTheta ? theta_d : 0.5 * (lo + hi);
  constexpr int kMaxIterations = 100;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const double residual = polynomial.distortedAngle(theta) - theta_d;
    if (!std::isfinite(residual)) return std::nullopt;
    if (std::abs(residual) <= tolerance) {
      // Only a root on a rising branch is the image of one ray (where the slope is not
      // positive the model folds over: that pixel has no unique ray).
      if (!(theta >= 0.0 && theta < kMaxTheta) || !(polynomial.slope(theta) > 0.0)) return std::nullopt;
      return Eigen::Vector2d(target * (std::tan(theta) / theta_d));
    }
    (residual < 0.0 ? lo : hi) = theta;
    const double slope = polynomial.slope(theta);
    const double newton = slope > 0.0 ? theta - residual / slope : lo - 1.0;
    theta = newton > lo && newton < hi ? newton : 0.5 * (lo + hi);
    if (hi - lo <= 0.0) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace quadtrack::common
