// The viewport gizmo's geometry: handles where the camera sees the axes, the
// nearest picked, a drag along a handle giving the metres it covers on screen.
#include "ui/gizmo.h"

#include <gtest/gtest.h>

namespace pac {
namespace {

Camera Oblique() {
  Camera c;
  c.width = 800;
  c.height = 600;
  c.fov_y_rad = 0.9;
  c.X_WC = LookAt(Eigen::Vector3d(-0.6, -0.8, 0.9), Eigen::Vector3d(0.5, 0, 0.1), Eigen::Vector3d::UnitZ());
  return c;
}

TEST(GizmoTest, DraggingAHandleByItsOwnScreenLengthMovesItsLength) {
  const Camera c = Oblique();
  const Eigen::Vector3d p(0.5, 0.0, 0.1);
  const auto handles = GizmoHandles(c, p, 0.12);
  for (int a = 0; a < 3; ++a) {
    const auto& h = handles[static_cast<std::size_t>(a)];
    ASSERT_TRUE(h.visible);
    EXPECT_TRUE(h.base_px.isApprox(c.Project(p)));
    // The mouse moved from the base to the tip: the handle's 0.12 m (to the projection's curvature).
    EXPECT_NEAR(GizmoDragMetres(c, p, a, h.tip_px - h.base_px), 0.12, 0.01) << "axis " << a;
    // Across the handle: nothing.
    const Eigen::Vector2d d = h.tip_px - h.base_px;
    EXPECT_NEAR(GizmoDragMetres(c, p, a, Eigen::Vector2d(-d.y(), d.x())), 0.0, 1e-9);
    // The tip picks its handle; far away picks none.
    EXPECT_EQ(PickGizmoHandle(handles, h.tip_px, 10.0), a);
  }
  EXPECT_FALSE(PickGizmoHandle(handles, c.Project(p) + Eigen::Vector2d(300, 300), 10.0).has_value());
}

TEST(GizmoTest, AnAxisSeenEndOnDoesNotDrag) {
  Camera top = Oblique();
  top.X_WC = LookAt(Eigen::Vector3d(0.5, 0.0, 1.0), Eigen::Vector3d(0.5, 0, 0.1), Eigen::Vector3d::UnitY());
  EXPECT_EQ(GizmoDragMetres(top, Eigen::Vector3d(0.5, 0, 0.1), 2, Eigen::Vector2d(0, 50)), 0.0);
  EXPECT_GT(std::abs(GizmoDragMetres(top, Eigen::Vector3d(0.5, 0, 0.1), 0, Eigen::Vector2d(50, 0))), 0.01);
}

}  // namespace
}  // namespace pac
