#pragma once
// The physics world: Bullet's multibody dynamics world (so that articulated
// robots join it as btMultiBody later) stepped at a fixed rate. One thread
// owns a World; build one per thread from the same SceneDesc.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/scene/scene.h"

class btMultiBodyDynamicsWorld;
class btRigidBody;
class btMultiBody;

namespace pac {

class World {
 public:
  // Builds the bodies of `scene` in their initial poses. Throws UsageError on
  // an invalid scene.
  explicit World(const SceneDesc& scene);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // One fixed step of scene.world.time_step_s (no sub-stepping, no interpolation).
  void Step();
  void Step(int n);

  double time_s() const { return static_cast<double>(steps_) * scene_.world.time_step_s; }
  std::int64_t steps() const { return steps_; }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  const SceneDesc& scene() const { return scene_; }

  // Pose of body i in the world frame (X_WB).
  Eigen::Isometry3d BodyPose(int i) const;
  std::vector<Eigen::Isometry3d> BodyPoses() const;
  void BodyPoses(std::vector<Eigen::Isometry3d>& out) const;  // Reuses out's storage.
  Eigen::Vector3d BodyLinearVelocity(int i) const;  // m/s
  // Moves a kinematic body (BodyDesc::kinematic) to X_WB at once.
  void SetBodyPose(int i, const Eigen::Isometry3d& X_WB);
  // The bodies that body i overlaps by more than min_depth_m, now (a
  // collision query; no step needed). Sorted, without i.
  std::vector<int> Penetrations(int i, double min_depth_m = 1e-4) const;
  // Number of contact points in the last step's manifolds.
  int NumContacts() const;
  // Whether scene body `body` and link `link` of robot r touched in the last
  // step (a contact point no further apart than max_distance_m).
  bool BodyTouchesLink(int body, int r, int link, double max_distance_m = 0.0) const;

  // Poses of everything the renderer draws, in SceneVisualBodies order: the
  // bodies, then every link of every robot (the URDF link frames).
  void VisualPoses(std::vector<Eigen::Isometry3d>& out) const;
  std::vector<Eigen::Isometry3d> VisualPoses() const;

  // Robots: their coordinates are the model's ActuatedJoints() (movable, not
  // mimics), in that order; mimic joints follow through gear constraints.
  int num_robots() const { return static_cast<int>(robots_.size()); }
  const RobotDesc& robot(int r) const;
  Eigen::VectorXd JointPositions(int r) const;   // rad or m
  Eigen::VectorXd JointVelocities(int r) const;  // rad/s or m/s
  // Puts the robot at q with zero velocity (and its mimic joints where they follow).
  void ResetJointPositions(int r, const Eigen::VectorXd& q);
  // Velocity motors, each limited to its joint's URDF effort (N m or N);
  // `max_effort` overrides where positive (e.g. a gripper's grasp force).
  void SetJointVelocityTargets(int r, const Eigen::VectorXd& qdot);
  void SetJointMaxEffort(int r, int coordinate, double max_effort);
  // Pose of URDF link `link` of robot r in the world (the model's kinematics
  // from the base pose and the joint positions).
  Eigen::Isometry3d LinkPose(int r, int link) const;
  // The same as Bullet's multibody has it (its link transform, back in the
  // URDF link frame): for checking that the two agree.
  Eigen::Isometry3d BulletLinkPose(int r, int link) const;

  // For later layers (robots, tasks) that add multibodies and constraints.
  btMultiBodyDynamicsWorld& bullet();

 private:
  struct Impl;
  void AddRobot(const RobotDesc& robot);
  SceneDesc scene_;
  std::unique_ptr<Impl> impl_;
  struct RobotState;
  std::vector<btRigidBody*> bodies_;  // owned by impl_, in scene order
  std::vector<std::unique_ptr<RobotState>> robots_;
  std::int64_t steps_ = 0;
};

}  // namespace pac
