#pragma once
// The viewport's end-effector gizmo: three axis handles drawn at the end
// effector; dragging one moves the setpoint along that world axis by the
// mouse motion's share along the handle's on-screen direction.
#include <Eigen/Core>
#include <array>
#include <optional>

#include "core/scene/camera.h"

namespace pac {

struct GizmoHandle {
  Eigen::Vector2d base_px, tip_px;  // the axis from the end effector, on screen
  bool visible = false;             // both ends in front of the camera
};

// Handles for world x, y, z, each `length_m` long, from p_W.
std::array<GizmoHandle, 3> GizmoHandles(const Camera& camera, const Eigen::Vector3d& p_W, double length_m);
// The handle whose tip (or shaft) is within `radius_px` of the mouse, nearest first.
std::optional<int> PickGizmoHandle(const std::array<GizmoHandle, 3>& handles, const Eigen::Vector2d& mouse_px, double radius_px);
// Metres along world axis `axis` for a mouse move of `delta_px` while dragging its handle.
double GizmoDragMetres(const Camera& camera, const Eigen::Vector3d& p_W, int axis, const Eigen::Vector2d& delta_px);

}  // namespace pac
