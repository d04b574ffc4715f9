#pragma once
// Every input device (SpaceMouse, keyboard, gamepad, viewport gizmo) becomes
// one stream of these: a 6-dof twist plus buttons.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace pac {

struct TeleopCommand {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   // m/s, in the command frame (world or viewport)
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  // rad/s, same frame
  bool toggle_gripper = false;  // edge: pressed this tick
  bool toggle_record = false;   // edge: pressed this tick
  std::uint64_t tick = 0;
};

}  // namespace pac
