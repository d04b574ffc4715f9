#include "core/tasks/grasp_task.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <vector>

#include "core/render/renderer.h"
#include "core/robot/arm_controller.h"
#include "core/sim/world.h"
#include "core/tasks/mug.h"
#include "core/tasks/nav_task.h"
#include "core/tasks/push_task.h"
#include "core/tasks/tabletop_setup.h"
#include "core/util/assets.h"
#include "core/util/error.h"

namespace pac {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLiftRequired_m = 0.10;  // the paper's (docs/TASKS.md)
constexpr double kLift_m = 0.15;
constexpr double kApproachAbove_m = 0.05;  // the paper's (docs/TASKS.md)
// The overhead view spans 0.58 m of table (4.5 mm a pixel; a mug 19 to 29
// pixels across). The mug, wherever it stands and however the rotation
// augmentation turns it, stays inside the image's inscribed circle.
constexpr double kGraspCameraFov_deg = 45.0;


// Gripper pointing down, fingers closing along the direction at angle yaw + 90 deg... i.e. the hand's
// y axis (the fingers' travel) at angle yaw - 90 deg in the world's xy plane.
Eigen::Isometry3d GraspPose(const Eigen::Vector4d& a) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = a.head<3>();
  X.linear() = (Eigen::AngleAxisd(a[3], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

double WrapHalfPi(double yaw) {
  // The gripper is symmetric under a half turn: yaw in [-pi/2, pi/2).
  while (yaw >= kPi / 2) yaw -= kPi;
  while (yaw < -kPi / 2) yaw += kPi;
  return yaw;
}

class GraspEnvironment : public ArmTaskEnvironment {
 public:
  GraspEnvironment(EnvSpec spec, Renderer* renderer) : ArmTaskEnvironment(std::move(spec), renderer) { Reset(); }

  int action_dim() const override { return 4; }
  bool done() const override { return done_; }
  bool success() const override { return success_; }
  double cost() const override { return done_ && success_ ? 0.0 : 1.0; }

  const RimGeometry& rim() const { return rim_; }
  Eigen::Isometry3d mug_pose() const { return X_WM_; }  // the mug frame M (bottom centre) as sampled

  void Reset() override {
    const auto& pose = spec_.params.at("pose");
    X_WM_ = Eigen::Translation3d(pose.at(0).get<double>(), pose.at(1).get<double>(), 0.0) *
            Eigen::AngleAxisd(pose.at(2).get<double>(), Eigen::Vector3d::UnitZ());
    double mass = 0.0;
    const MugModel model = GraspObjectModel(spec_, &mass);
    rim_ = model.rim;
    mesh_ = std::make_shared<TriangleMesh>(model.mesh);

    scene_ = TabletopTaskScene("grasp", 128, kGraspCameraFov_deg);
    // The mug's body frame is its centre of mass; shapes and the mesh are shifted to it.
    const Eigen::Isometry3d X_MB(Eigen::Translation3d(model.com_M));
    BodyDesc mug;
    mug.name = "mug";
    std::vector<CompoundChild> pieces = model.pieces;
    for (auto& p : pieces) p.X_BC = X_MB.inverse() * p.X_BC;
    mug.shape = Shape::Compound(std::move(pieces));
    mug.visuals.push_back({Shape::Mesh(mesh_), X_MB.inverse(), Eigen::Vector3f(0.25f, 0.55f, 0.85f)});
    mug.X_WB = X_WM_ * X_MB;
    mug.mass_kg = mass;
    mug.inertia_diagonal = model.inertia_diagonal;
    scene_.bodies.push_back(mug);
    mug_body_ = scene_.BodyIndex("mug");
    // The arm starts in the ready pose, gripper open.
    scene_.robots.push_back(ArmAt(ArmReadyPose(), 0.04));
    BuildWorld(ArmController::Config{});
    hand_link_ = world_->robot(0).model->LinkIndex("panda_hand");
    // Let the mug settle on the table.
    Run(0.1);
    z0_ = world_->BodyPose(mug_body_).translation().z();
    done_ = success_ = palm_touched_ = false;
    // The jog setpoint starts where the gripper is, pointing down, at its yaw.
    const Eigen::Isometry3d X = arm_->ToolPose(*world_);
    jog_ << X.translation(), WrapHalfPi(std::atan2(X.linear()(1, 0), X.linear()(0, 0)));
  }

  // Free motion before the grasp: position and yaw (the grasp is top-down;
  // roll and pitch are not the task's), within the workspace above the table.
  bool Jog(const Twist& twist, double dt_s) override {
    if (done_ || dt_s <= 0.0) return true;
    jog_.head<3>() = (jog_.head<3>() + dt_s * twist.linear).cwiseMax(kJogMin).cwiseMin(kJogMax);
    jog_[3] = WrapHalfPi(jog_[3] + dt_s * twist.angular.z());
    arm_->MoveTo(*world_, GraspPose(jog_), dt_s);
    StepArm(std::max(1, StepsFor(dt_s)));
    return true;
  }
  Eigen::VectorXd JogAction() const override { return jog_; }

  // The arm is out of view: only the scene's bodies are drawn, none of the arm's links.
  RenderOptions ObservationRenderOptions() const override {
    RenderOptions options;
    options.hidden.assign(scene_.bodies.size() + scene_.robots.at(0).model->links.size(), true);
    std::fill(options.hidden.begin(), options.hidden.begin() + static_cast<std::ptrdiff_t>(scene_.bodies.size()), false);
    return options;
  }

  const Observation& Observe() override {
    RenderDepthObservation();
    observation_.state.resize(0);
    return observation_;
  }

  void Act(const Eigen::VectorXd& action) override {
    if (action.size() != 4) throw UsageError("grasp actions are (x, y, z, yaw)");
    const Eigen::Isometry3d grasp = GraspPose(action.head<4>());
    const Eigen::Isometry3d above = Eigen::Translation3d(0, 0, kApproachAbove_m) * grasp;
    // Timings (s): approach, descend, close, lift; each move then settles briefly.
    arm_->OpenGripper();
    MoveAndRun(above, 0.6, 0.05);
    MoveAndRun(grasp, 0.4, 0.05);
    // Close until the fingers have stopped (or 0.5 s): under 0.05 mm in 50 ms.
    arm_->CloseGripper();
    const int window = StepsFor(0.05);
    std::vector<double> opening;
    for (int k = 0; k < StepsFor(0.5); ++k) {
      StepArm(1);
      opening.push_back(arm_->GripperOpening(*world_));
      if (k >= StepsFor(0.2) && std::abs(opening[opening.size() - static_cast<std::size_t>(window)] - opening.back()) < 5e-5) break;
    }
    // Lift; success once the centre of mass has stayed 10 cm above its rest
    // height for 0.1 s with the palm never on the mug, failure if the lift
    // ends (plus 0.1 s) without that.
    arm_->MoveTo(*world_, Eigen::Translation3d(0, 0, kLift_m) * grasp, 0.7);
    int held = 0;
    for (int k = 0; k < StepsFor(0.8) && held < StepsFor(0.1) && !palm_touched_; ++k) {
      StepArm(1);
      held = world_->BodyPose(mug_body_).translation().z() - z0_ >= kLiftRequired_m ? held + 1 : 0;
    }
    success_ = held >= StepsFor(0.1) && !palm_touched_;
    done_ = true;
  }

 private:
  void AfterStep() override { palm_touched_ = palm_touched_ || world_->BodyTouchesLink(mug_body_, 0, hand_link_); }

  void MoveAndRun(const Eigen::Isometry3d& X_WT, double duration, double settle) {
    arm_->MoveTo(*world_, X_WT, duration);
    Run(duration + settle);
  }

  int StepsFor(double seconds) const { return static_cast<int>(std::lround(seconds / scene_.world.time_step_s)); }
  void Run(double seconds) { StepArm(StepsFor(seconds)); }

  // The jog workspace (m): over the table in front of the arm, fingers above the top.
  inline static const Eigen::Vector3d kJogMin{0.25, -0.35, 0.005}, kJogMax{0.80, 0.35, 0.55};
  Eigen::Vector4d jog_ = Eigen::Vector4d::Zero();  // x, y, z, yaw of the setpoint
  RimGeometry rim_;
  std::shared_ptr<TriangleMesh> mesh_;
  Eigen::Isometry3d X_WM_;
  int mug_body_ = 0, hand_link_ = 0;
  double z0_ = 0.0;
  bool done_ = false, success_ = false, palm_touched_ = false;
};

// Imported objects are decomposed once per file and scale, for every environment.
MugModel CachedImport(const std::string& file, double scale, double mass) {
  static std::mutex mu;
  static std::map<std::pair<std::string, double>, MugModel> cache;  // guarded by mu; mass 1 kg
  std::unique_lock lock(mu);
  auto it = cache.find({file, scale});
  if (it == cache.end()) it = cache.emplace(std::make_pair(file, scale), ImportMug(file, scale, 1.0)).first;
  MugModel m = it->second;
  m.inertia_diagonal *= mass;
  return m;
}

}  // namespace

MugModel GraspObjectModel(const EnvSpec& spec, double* mass_kg) {
  double mass = 0.0;
  MugModel model;
  if (spec.params.contains("object")) {
    const auto& o = spec.params["object"];
    mass = o.at("mass_kg").get<double>();
    model = CachedImport(o.at("file").get<std::string>(), o.at("scale").get<double>(), mass);
  } else {
    const MugParams mp = MugParams::FromJson(spec.params.at("mug"));
    mass = mp.mass_kg;
    model = BuildMug(mp);
  }
  if (mass_kg != nullptr) *mass_kg = mass;
  return model;
}

GraspTask::GraspTask(const TaskOptions& options) : options_(options) {
  if (options_.objects_dir.empty()) return;
  objects_ = ObjectFiles(options_);
  // Read and decompose every object now, so a bad file is named before any rollout.
  for (const auto& f : objects_) ImportMug(f, options_.object_scale, 1.0);
}

EnvSpec GraspTask::Sample(std::uint64_t seed, std::int64_t index) const {
  Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(index), HashString("grasp")));
  EnvSpec spec;
  spec.task = name();
  spec.seed = seed;
  spec.index = index;
  if (objects_.empty()) {
    spec.params["mug"] = MugParams::Sample(rng).ToJson();
  } else {
    const std::vector<std::string> mine = ObjectFilesForStream(objects_, seed, options_.object_split);
    const int k = rng.UniformInt(0, static_cast<int>(mine.size()) - 1);
    spec.params["object"] = {{"file", mine[static_cast<std::size_t>(k)]}, {"scale", options_.object_scale},
                             {"mass_kg", rng.Uniform(0.1, 0.5)}};
  }
  // SE(2) pose of the mug frame, the paper's ranges (docs/TASKS.md): x in [0.45, 0.55], y in [-0.05, 0.05], yaw in [-pi, pi].
  spec.params["pose"] = {rng.Uniform(0.45, 0.55), rng.Uniform(-0.05, 0.05), rng.Uniform(-kPi, kPi)};
  return spec;
}

std::unique_ptr<Environment> GraspTask::Make(const EnvSpec& spec, Renderer* renderer) const {
  return std::make_unique<GraspEnvironment>(spec, renderer);
}

Eigen::VectorXd GraspTask::ExpertAction(Environment& env, int demo) const {
  auto& g = dynamic_cast<GraspEnvironment&>(env);
  const RimGeometry& rim = g.rim();
  // Five places on the rim, 60 degrees apart, none within 60 degrees of the handle.
  const double phi = rim.handle_angle + kPi / 3.0 * (1 + (demo % 5));
  const Eigen::Vector3d p_M(rim.centre_M.x() + rim.radius_m * std::cos(phi), rim.centre_M.y() + rim.radius_m * std::sin(phi),
                            rim.height_m - 0.02);
  const Eigen::Isometry3d X_WM = g.mug_pose();
  const Eigen::Vector3d p_W = X_WM * p_M;
  const double mug_yaw = std::atan2(X_WM.linear()(1, 0), X_WM.linear()(0, 0));
  // The fingers close radially: their travel (the hand's y axis, at yaw - 90 deg) along the radius.
  const double yaw = WrapHalfPi(mug_yaw + phi + kPi / 2);
  Eigen::VectorXd a(4);
  a << p_W.x(), p_W.y(), p_W.z(), yaw;
  return a;
}

std::unique_ptr<Task> MakeTask(const std::string& name, const TaskOptions& options) {
  if (name == "grasp") return std::make_unique<GraspTask>(options);
  if (name == "nav") return std::make_unique<NavTask>(options);
  if (!options.objects_dir.empty()) throw UsageError("--objects is for the grasp and nav tasks");
  if (name == "push-easy") return std::make_unique<PushTask>(false);
  if (name == "push-hard") return std::make_unique<PushTask>(true);
  std::string known;
  for (const auto& n : TaskNames()) known += (known.empty() ? "" : ", ") + n;
  throw UsageError("unknown task '" + name + "' (tasks: " + known + ")");
}

std::vector<std::string> TaskNames() { return {"grasp", "push-easy", "push-hard", "nav"}; }

std::vector<std::string> PaperTasks() { return {"grasp", "push-easy", "nav"}; }

nlohmann::json GraspTask::prior_architecture() const {
  return {{"latent_dim", 10},
          {"image_size", 128},
          {"action_dim", 4},
          {"net_action_dim", 5},
          {"loss", "l1+0.1l2"},
          {"image_branches", {"1:16x5/2,32x3/2,32x3"}},
          {"decoder_hidden", {128, 128}}};
}

nlohmann::json GraspTask::DescribeSampledActions(const EnvSpec& spec, const std::vector<Eigen::VectorXd>& actions) const {
  if (actions.empty()) return nlohmann::json::object();
  const auto& pose = spec.params.at("pose");
  const Eigen::Vector2d c(pose.at(0).get<double>(), pose.at(1).get<double>());
  double sx = 0, sy = 0;
  std::vector<int> sectors(8, 0);
  for (const auto& a : actions) {
    const double th = std::atan2(a[1] - c.y(), a[0] - c.x());
    sx += std::cos(th);
    sy += std::sin(th);
    ++sectors[static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor((th + std::numbers::pi) / (std::numbers::pi / 4))), 0, 7))];
  }
  const double r = std::hypot(sx, sy) / static_cast<double>(actions.size());
  return {{"rim_angle_circular_std_deg", std::sqrt(-2.0 * std::log(std::max(r, 1e-12))) * 180.0 / std::numbers::pi},
          {"rim_sectors_of_45_deg_hit", std::count_if(sectors.begin(), sectors.end(), [](int n) { return n > 0; })}};
}

Viewpoint GraspTask::SamplesView(const EnvSpec& spec) const {
  const auto& pose = spec.params.at("pose");
  const Eigen::Vector3d mug(pose.at(0).get<double>(), pose.at(1).get<double>(), 0.05);
  return {mug + Eigen::Vector3d(0.28, -0.22, 0.36), mug, 40.0 * std::numbers::pi / 180.0};
}

ScaleBar GraspTask::SamplesScaleBar(const EnvSpec& spec) const {
  const auto& pose = spec.params.at("pose");
  return {Eigen::Vector3d(pose.at(0).get<double>() - 0.02, pose.at(1).get<double>() - 0.14, 0.0), 0.1, "10 cm on the table"};
}

Viewpoint GraspTask::VideoView() const { return TabletopVideoView(); }

}  // namespace pac
