#pragma once
// What the manipulation tasks share: the table on its floor, the arm and its
// ready pose, the overhead task camera (docs/TASKS.md, common setup).
#include <Eigen/Core>
#include <memory>

#include "core/scene/scene.h"

namespace pac {

// The Panda's ready pose, q1..q7 (rad).
Eigen::VectorXd ArmReadyPose();
// Our Panda-like arm, parsed once per process and shared.
std::shared_ptr<const RobotModel> PandaLikeArm();
// A scene with the floor (z = -0.625) and the 1.6 x 1.6 m table top at z = 0,
// and the overhead task camera: size x size pixels, 90 degrees, 0.7 m above (0.5, 0).
SceneDesc TabletopTaskScene(const std::string& name, int camera_size);
// The arm at the origin with joints q (7) and each finger at `finger_m`.
RobotDesc ArmAt(const Eigen::VectorXd& q, double finger_m);

}  // namespace pac
