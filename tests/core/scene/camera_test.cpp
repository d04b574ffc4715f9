#include "core/scene/camera.h"

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace pac {
namespace {

Camera DownCamera() {
  Camera c;
  c.width = 150;
  c.height = 150;
  c.fov_y_rad = M_PI / 2;
  c.X_WC = LookAt({0.5, 0.0, 0.7}, {0.5, 0.0, 0.0}, {1, 0, 0});
  return c;
}

TEST(CameraTest, IntrinsicsFollowFieldOfView) {
  const Camera c = DownCamera();
  EXPECT_NEAR(c.fy(), 75.0, 1e-9);  // tan(45 deg) = 1: f = H / 2
  EXPECT_DOUBLE_EQ(c.fx(), c.fy());
  EXPECT_DOUBLE_EQ(c.cx(), 74.5);
  EXPECT_DOUBLE_EQ(c.cy(), 74.5);
}

TEST(CameraTest, LookAtGivesOpenCvFrame) {
  const Camera c = DownCamera();
  const Eigen::Matrix3d R = c.X_WC.linear();
  EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d(0, 0, -1)));  // looking down
  EXPECT_TRUE(R.col(1).isApprox(Eigen::Vector3d(-1, 0, 0)));  // image down = towards the robot
}

TEST(CameraTest, ProjectAndUnprojectAreInverse) {
  const Camera c = DownCamera();
  const Eigen::Vector3d p(0.6, -0.2, 0.05);
  const Eigen::Vector2d uv = c.Project(p);
  const double depth = (c.X_WC.inverse() * p).z();
  EXPECT_NEAR(depth, 0.65, 1e-12);
  EXPECT_TRUE(c.Unproject(uv.x(), uv.y(), depth).isApprox(p, 1e-12));
  // The point under the camera projects to the principal point.
  EXPECT_TRUE(c.Project({0.5, 0.0, 0.0}).isApprox(Eigen::Vector2d(74.5, 74.5)));
}

TEST(CameraTest, GlProjectionAgreesWithPinhole) {
  Camera c = DownCamera();
  c.width = 640;
  c.height = 480;
  const Eigen::Vector3d p(0.7, 0.1, 0.02);
  const Eigen::Vector2d uv = c.Project(p);
  const Eigen::Vector4f clip = c.GlProjection() * c.View() * Eigen::Vector4f(0.7f, 0.1f, 0.02f, 1.0f);
  const double x_ndc = clip.x() / clip.w(), y_ndc = clip.y() / clip.w(), z_ndc = clip.z() / clip.w();
  EXPECT_NEAR((x_ndc + 1.0) * 0.5 * c.width - 0.5, uv.x(), 1e-3);
  EXPECT_NEAR((1.0 - y_ndc) * 0.5 * c.height - 0.5, uv.y(), 1e-3);
  EXPECT_GT(z_ndc, -1.0);
  EXPECT_LT(z_ndc, 1.0);
}

TEST(CameraTest, ValidateRejectsBadValues) {
  Camera c = DownCamera();
  c.width = 0;
  EXPECT_THROW(c.Validate(), UsageError);
  c = DownCamera();
  c.near_m = 1.0;
  c.far_m = 0.5;
  EXPECT_THROW(c.Validate(), UsageError);
}

}  // namespace
}  // namespace pac
