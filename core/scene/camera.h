#pragma once
// A pinhole camera as plain data. The camera frame C follows OpenCV: x right,
// y down, z forward (along the optical axis). Pixel (u, v) = (column, row),
// integer coordinates at pixel centres, row 0 at the top of the image.
#include <Eigen/Geometry>

namespace pac {

struct Camera {
  int width = 150;                 // pixels
  int height = 150;                // pixels
  double fov_y_rad = 1.5707963267948966;  // vertical field of view
  double near_m = 0.05;            // near clipping distance along z_C
  double far_m = 5.0;              // far clipping distance along z_C
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // camera pose in the world

  // Intrinsics with square pixels and the principal point at the image centre.
  double fy() const;
  double fx() const { return fy(); }
  double cx() const { return 0.5 * (width - 1); }
  double cy() const { return 0.5 * (height - 1); }
  Eigen::Matrix3d K() const;

  // Pixel coordinates (u, v) of world point p_W; z_C must be positive.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_W) const;
  // The world point seen at pixel (u, v) at depth z_C = depth_m.
  Eigen::Vector3d Unproject(double u, double v, double depth_m) const;

  // OpenGL clip-space projection acting on OpenCV camera coordinates, such
  // that NDC y = +1 is image row 0 (so GL's bottom-up read-back must be flipped).
  Eigen::Matrix4f GlProjection() const;
  // View matrix: world to camera (OpenCV frame).
  Eigen::Matrix4f View() const { return X_WC.inverse().matrix().cast<float>(); }

  void Validate() const;  // Throws UsageError on a non-positive size, fov or clipping range.
};

// Camera pose at `eye` looking at `target`, with image "up" as close to
// `up_W` as possible.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up_W);

}  // namespace pac
