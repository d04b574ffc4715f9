#include "core/tasks/tabletop_setup.h"

#include <numbers>
#include <stdexcept>

#include "core/sim/world.h"
#include "core/util/assets.h"

namespace pac {

Eigen::VectorXd ArmReadyPose() {
  Eigen::VectorXd q(7);
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  return q;
}

std::shared_ptr<const RobotModel> PandaLikeArm() {
  static const auto model = std::make_shared<const RobotModel>(LoadUrdf(AssetPath("robots/panda_like/panda_like.urdf")));
  return model;
}

SceneDesc TabletopTaskScene(const std::string& name, int camera_size, double fov_deg) {
  SceneDesc scene;
  scene.name = name;
  scene.grid_z_m = -0.625;
  BodyDesc floor;
  floor.name = "floor";
  floor.shape = Shape::Plane();
  floor.X_WB.translation().z() = -0.625;
  floor.color = Eigen::Vector3f(0.42f, 0.43f, 0.46f);
  scene.bodies.push_back(floor);
  BodyDesc table;
  table.name = "table";
  table.shape = Shape::Box(1.6, 1.6, 0.04);
  table.X_WB.translation() = Eigen::Vector3d(0.5, 0.0, -0.02);
  table.color = Eigen::Vector3f(0.62f, 0.47f, 0.32f);
  scene.bodies.push_back(table);
  Camera cam;
  cam.width = cam.height = camera_size;
  cam.fov_y_rad = fov_deg * std::numbers::pi / 180.0;
  cam.near_m = 0.05;
  cam.far_m = 3.0;
  cam.X_WC = LookAt({kTaskCameraAxisX, kTaskCameraAxisY, 0.7}, {kTaskCameraAxisX, kTaskCameraAxisY, 0.0}, {1, 0, 0});
  scene.cameras[kTaskCamera] = cam;
  return scene;
}

RobotDesc ArmAt(const Eigen::VectorXd& q, double finger_m) {
  RobotDesc arm;
  arm.name = "arm";
  arm.model = PandaLikeArm();
  for (int i = 0; i < 7; ++i) arm.initial_q["panda_joint" + std::to_string(i + 1)] = q[i];
  arm.initial_q["panda_finger_joint1"] = finger_m;
  return arm;
}

ArmTaskEnvironment::ArmTaskEnvironment(EnvSpec spec, Renderer* renderer)
    : spec_(std::move(spec)), renderer_(renderer) {}

ArmTaskEnvironment::~ArmTaskEnvironment() {
  if (renderer_ != nullptr) renderer_->RemoveBodies(bodies_);
}

Eigen::Isometry3d ArmTaskEnvironment::EndEffectorPose() const { return arm_->ToolPose(*world_); }

std::int64_t ArmTaskEnvironment::steps() const { return world_->steps(); }

void ArmTaskEnvironment::BuildWorld(const ArmController::Config& config) {
  world_ = std::make_unique<World>(scene_);
  arm_ = std::make_unique<ArmController>(*world_, config);
  if (renderer_ != nullptr) {
    renderer_->RemoveBodies(bodies_);
    bodies_ = renderer_->AddScene(scene_);
  }
}

void ArmTaskEnvironment::RenderTaskCamera(bool depth_only) {
  if (renderer_ == nullptr) throw std::logic_error(spec_.task + ": observations need a renderer");
  world_->VisualPoses(poses_);
  RenderOptions options = ObservationRenderOptions();
  options.write_colour = options.write_ids = !depth_only;
  renderer_->Render(bodies_, scene_.GetCamera(kTaskCamera), poses_, options, target_);
}

void ArmTaskEnvironment::RenderDepthObservation() {
  RenderTaskCamera(true);
  const Camera& cam = scene_.GetCamera(kTaskCamera);
  target_.ReadDepth(cam.near_m, cam.far_m, observation_.depth);
}

void ArmTaskEnvironment::RenderObservation(CameraImages& out) {
  RenderTaskCamera(false);
  const Camera& cam = scene_.GetCamera(kTaskCamera);
  target_.ReadRgb(out.rgb);
  target_.ReadDepth(cam.near_m, cam.far_m, out.depth);
  target_.ReadMask(out.mask);
}

void ArmTaskEnvironment::StepArm(int n) {
  for (int k = 0; k < n; ++k) {
    arm_->Update(*world_);
    world_->Step();
    AfterStep();
    NotifyStep();
  }
}

Viewpoint TabletopVideoView() {
  return {Eigen::Vector3d(1.55, -1.25, 1.05), Eigen::Vector3d(0.35, 0.0, 0.25), 50.0 * std::numbers::pi / 180.0};
}

}  // namespace pac
