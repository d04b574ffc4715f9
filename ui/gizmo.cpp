#include "ui/gizmo.h"

#include <algorithm>
#include <limits>

namespace pac {
namespace {

bool InFront(const Camera& c, const Eigen::Vector3d& p_W) { return (c.X_WC.inverse() * p_W).z() > c.near_m; }

}  // namespace

std::array<GizmoHandle, 3> GizmoHandles(const Camera& camera, const Eigen::Vector3d& p_W, double length_m) {
  std::array<GizmoHandle, 3> h;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d tip = p_W + length_m * Eigen::Vector3d::Unit(a);
    auto& g = h[static_cast<std::size_t>(a)];
    g.visible = InFront(camera, p_W) && InFront(camera, tip);
    if (!g.visible) continue;
    g.base_px = camera.Project(p_W);
    g.tip_px = camera.Project(tip);
  }
  return h;
}

std::optional<int> PickGizmoHandle(const std::array<GizmoHandle, 3>& handles, const Eigen::Vector2d& m, double radius_px) {
  std::optional<int> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const auto& g = handles[static_cast<std::size_t>(a)];
    if (!g.visible) continue;
    // Distance to the handle's outer half (the inner half is shared by all three near the centre).
    const Eigen::Vector2d from = 0.5 * (g.base_px + g.tip_px), to = g.tip_px;
    const Eigen::Vector2d d = to - from;
    const double t = d.squaredNorm() > 0 ? std::clamp((m - from).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    const double dist = (m - (from + t * d)).norm();
    if (dist <= radius_px && dist < best_d) {
      best_d = dist;
      best = a;
    }
  }
  return best;
}

double GizmoDragMetres(const Camera& camera, const Eigen::Vector3d& p_W, int axis, const Eigen::Vector2d& delta_px) {
  // Pixels per metre along the axis, from a short step projected.
  constexpr double kStep = 0.01;
  if (!InFront(camera, p_W) || !InFront(camera, p_W + kStep * Eigen::Vector3d::Unit(axis))) return 0.0;
  const Eigen::Vector2d dir = (camera.Project(p_W + kStep * Eigen::Vector3d::Unit(axis)) - camera.Project(p_W)) / kStep;
  // An axis seen end-on (under 20 px per metre) does not drag.
  if (dir.norm() < 20.0) return 0.0;
  return delta_px.dot(dir) / dir.squaredNorm();
}

}  // namespace pac
