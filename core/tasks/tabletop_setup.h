#pragma once
// What the manipulation tasks share: the table on its floor, the arm and its
// ready pose, the overhead task camera (docs/TASKS.md, common setup).
#include <Eigen/Core>
#include <memory>

#include "core/render/renderer.h"
#include "core/robot/arm_controller.h"
#include "core/scene/scene.h"
#include "core/tasks/task.h"

namespace pac {

// The Panda's ready pose, q1..q7 (rad).
Eigen::VectorXd ArmReadyPose();
// Our Panda-like arm, parsed once per process and shared.
std::shared_ptr<const RobotModel> PandaLikeArm();
// Where the overhead task camera's optical axis meets the table (m): it looks
// straight down, image right along -y and image down along -x.
inline constexpr double kTaskCameraAxisX = 0.5, kTaskCameraAxisY = 0.0;
// A scene with the floor (z = -0.625) and the 1.6 x 1.6 m table top at z = 0,
// and the overhead task camera: size x size pixels, fov_deg (vertical and
// horizontal), 0.7 m above the axis.
SceneDesc TabletopTaskScene(const std::string& name, int camera_size, double fov_deg);
// The arm's workspace from the front left: the arm tasks' video view.
Viewpoint TabletopVideoView();
// The arm at the origin with joints q (7) and each finger at `finger_m`.
RobotDesc ArmAt(const Eigen::VectorXd& q, double finger_m);

// What every arm task's environment holds and does alike: its spec, scene,
// world and arm controller, the task camera's rendering, and physics steps
// under the controller. Tasks fill scene_ in Reset and call BuildWorld.
class ArmTaskEnvironment : public Environment {
 public:
  ~ArmTaskEnvironment() override;
  const EnvSpec& spec() const override { return spec_; }
  const World& world() const override { return *world_; }
  const SceneDesc& scene() const override { return scene_; }
  std::int64_t steps() const override;
  void RenderObservation(CameraImages& out) override;
  Eigen::Isometry3d EndEffectorPose() const override;

 protected:
  ArmTaskEnvironment(EnvSpec spec, Renderer* renderer);
  // Builds world_ and arm_ from scene_ and gives the renderer the new bodies.
  void BuildWorld(const ArmController::Config& config);
  // Renders the task camera as ObservationRenderOptions says; depth into observation_.depth.
  void RenderDepthObservation();
  // n physics steps, the arm controller updated before each; after each, AfterStep and the step observer.
  void StepArm(int n);
  virtual void AfterStep() {}

  EnvSpec spec_;
  SceneDesc scene_;
  std::unique_ptr<World> world_;
  std::unique_ptr<ArmController> arm_;
  Observation observation_;

 private:
  void RenderTaskCamera(bool depth_only);
  Renderer* renderer_;  // may be null: no observations
  Renderer::BodySet bodies_ = 0;  // this environment's meshes in the renderer (shared by a worker's lockstep batch)
  RenderTarget target_;
  std::vector<Eigen::Isometry3d> poses_;
};

}  // namespace pac
