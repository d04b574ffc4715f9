#pragma once
// The viewport's orbit camera: yaw and pitch about a target point.
#include <Eigen/Core>

#include "core/scene/camera.h"

namespace pac {

struct OrbitCamera {
  Eigen::Vector3d target = Eigen::Vector3d(0.5, 0.0, 0.0);  // m
  double distance_m = 2.4;
  double yaw_rad = -2.6;    // about world z, from +x
  double pitch_rad = 0.55;   // elevation above the xy plane
  double fov_y_rad = 0.87;

  void Orbit(double dx_px, double dy_px);  // mouse drag in pixels
  void Pan(double dx_px, double dy_px, int viewport_height_px);
  void Zoom(double wheel_steps);
  Eigen::Vector3d Eye() const;
  Camera ToCamera(int width, int height) const;
};

}  // namespace pac
