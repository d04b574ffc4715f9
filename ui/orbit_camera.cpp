#include "ui/orbit_camera.h"

#include <algorithm>
#include <cmath>

namespace pac {

void OrbitCamera::Orbit(double dx_px, double dy_px) {
  yaw_rad -= 0.008 * dx_px;
  pitch_rad = std::clamp(pitch_rad + 0.008 * dy_px, -0.5, 1.55);
}

void OrbitCamera::Pan(double dx_px, double dy_px, int viewport_height_px) {
  // Move the target in the image plane so the point under the mouse follows it.
  const Camera c = ToCamera(viewport_height_px, viewport_height_px);
  const double metres_per_px = distance_m / c.fy();
  target += metres_per_px * (-dx_px * c.X_WC.linear().col(0) - dy_px * c.X_WC.linear().col(1));
}

void OrbitCamera::Zoom(double wheel_steps) { distance_m = std::clamp(distance_m * std::exp(-0.12 * wheel_steps), 0.05, 50.0); }

Eigen::Vector3d OrbitCamera::Eye() const {
  return target + distance_m * Eigen::Vector3d(std::cos(pitch_rad) * std::cos(yaw_rad),
                                               std::cos(pitch_rad) * std::sin(yaw_rad), std::sin(pitch_rad));
}

Camera OrbitCamera::ToCamera(int width, int height) const {
  Camera c;
  c.width = width;
  c.height = height;
  c.fov_y_rad = fov_y_rad;
  c.near_m = 0.01;
  c.far_m = 60.0;
  c.X_WC = LookAt(Eye(), target, Eigen::Vector3d::UnitZ());
  return c;
}

}  // namespace pac
