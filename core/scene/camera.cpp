#include "core/scene/camera.h"

#include <cmath>
#include <string>

#include "core/util/error.h"

namespace pac {

double Camera::fy() const { return 0.5 * height / std::tan(0.5 * fov_y_rad); }

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx(), 0, cx(), 0, fy(), cy(), 0, 0, 1;
  return k;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  return {fx() * p_C.x() / p_C.z() + cx(), fy() * p_C.y() / p_C.z() + cy()};
}

Eigen::Vector3d Camera::Unproject(double u, double v, double depth_m) const {
  const Eigen::Vector3d p_C((u - cx()) / fx() * depth_m, (v - cy()) / fy() * depth_m, depth_m);
  return X_WC * p_C;
}

Eigen::Matrix4f Camera::GlProjection() const {
  // Pixel centre u maps to NDC x = 2 (u + 0.5) / W - 1; row v to NDC y = 1 - 2 (v + 0.5) / H.
  const double w = width, h = height, n = near_m, f = far_m;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * fx() / w;
  p(0, 2) = 2.0 * (cx() + 0.5) / w - 1.0;
  p(1, 1) = -2.0 * fy() / h;
  p(1, 2) = 1.0 - 2.0 * (cy() + 0.5) / h;
  p(2, 2) = (f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = 1.0;
  return p.cast<float>();
}

void Camera::Validate() const {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw UsageError("camera size " + std::to_string(width) + " x " + std::to_string(height) +
                     " is out of range (1 to 16384 pixels)");
  }
  if (!(fov_y_rad > 0.0 && fov_y_rad < 3.1)) throw UsageError("camera vertical field of view must lie in (0, 177) degrees");
  if (!(near_m > 0.0 && far_m > near_m)) throw UsageError("camera clipping range needs 0 < near < far");
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up_W) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d up = up_W - up_W.dot(z) * z;
  if (up.norm() < 1e-9) {
    // Looking along the hint: pick any perpendicular up.
    up = z.unitOrthogonal();
  }
  const Eigen::Vector3d y = -up.normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = eye;
  return X_WC;
}

}  // namespace pac
