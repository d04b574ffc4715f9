#pragma once
// One interface for every task (grasp, push, nav): a task samples an
// environment's parameters from (seed, index) as plain data; an environment
// is rebuilt from that data alone, gives observations, takes actions and
// reports done, success and a cost in [0, 1]. Each environment owns its World;
// observations render with a Renderer the caller owns (one per thread, in that
// thread's GL context).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/render/image.h"
#include "core/render/renderer.h"
#include "core/scene/scene.h"

namespace pac {

class World;
class OperatorIntent;  // core/tasks/operator.h

struct EnvSpec {
  std::string task;
  std::uint64_t seed = 0;
  std::int64_t index = 0;
  nlohmann::json params;  // object shape, mass, pose...: everything the environment is built from
};

struct Observation {
  DepthImage depth;       // metres, the task camera's
  RgbImage rgb;           // the task camera's colour image, where the task observes it (nav)
  Eigen::VectorXd state;  // task-specific low-dimensional state (e.g. the end effector's x, y)
};

// A teleoperation command in the world frame: m/s and rad/s (docs/TELEOP.md).
struct Twist {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
};

class Environment {
 public:
  virtual ~Environment() = default;
  virtual const EnvSpec& spec() const = 0;
  virtual void Reset() = 0;                      // back to the state the spec describes
  virtual const Observation& Observe() = 0;      // renders with the environment's renderer
  // The task camera's images as the observation sees them (RGB and mask too).
  virtual void RenderObservation(CameraImages& out) = 0;
  virtual void Act(const Eigen::VectorXd& action) = 0;  // one decision; physics runs inside
  virtual bool done() const = 0;
  virtual bool success() const = 0;
  virtual double cost() const = 0;               // in [0, 1]; 0 is success
  virtual int action_dim() const = 0;
  virtual const World& world() const = 0;
  virtual const SceneDesc& scene() const = 0;
  // Physics steps taken since Reset (for benchmarks and progress).
  virtual std::int64_t steps() const = 0;
  // How the observation is drawn (e.g. which bodies are out of view).
  virtual RenderOptions ObservationRenderOptions() const { return {}; }
  // Task-specific facts about the episode for result files (nav: the routes).
  virtual nlohmann::json Info() const { return nlohmann::json::object(); }
  // The task camera now (nav: it rides on the robot).
  virtual Camera TaskCamera() const { return scene().GetCamera(kTaskCamera); }
  // The episode's clock: simulated seconds (nav: 0.25 s per primitive).
  virtual double time_s() const;
  // A top-down map of the environment with the episode's trajectory, where
  // the task has one (nav); false otherwise.
  virtual bool DrawMap(RgbImage& /*out*/) const { return false; }
  // Teleoperation (docs/TELEOP.md). Tasks with free motion before their
  // decision (grasp) move the end effector's setpoint by the twist for dt
  // seconds of simulated time, within the task's workspace, and run the
  // physics; false where the task has none (its decisions are the motion).
  virtual bool Jog(const Twist& /*twist*/, double /*dt_s*/) { return false; }
  // The action the jogged setpoint stands for (grasp: x, y, z, yaw); empty if none.
  virtual Eigen::VectorXd JogAction() const { return {}; }
  // The decision a twist held for one decision period stands for (push: dx,
  // dy; nav: a primitive); empty where it is too small to move (no decision).
  virtual Eigen::VectorXd TwistAction(const Twist& /*twist*/) const { return {}; }
  // Simulated seconds between decisions (push 0.2, nav 0.25; grasp: one decision).
  virtual double decision_period_s() const { return 0.0; }
  // The end effector in the world (nav: the base).
  virtual Eigen::Isometry3d EndEffectorPose() const { return Eigen::Isometry3d::Identity(); }
  // Called after every physics step inside Act (the studio uses it to watch
  // an episode live, pace it and pause it). It may throw to abandon the episode.
  void SetStepObserver(std::function<void()> observer) { step_observer_ = std::move(observer); }

 protected:
  void NotifyStep() const {
    if (step_observer_) step_observer_();
  }

 private:
  std::function<void()> step_observer_;
};

// Where an environment is looked at from outside (world, m): the studio's
// Samples view, the reports' figures, the rollout videos.
struct Viewpoint {
  Eigen::Vector3d eye = Eigen::Vector3d(1, 0, 1), target = Eigen::Vector3d::Zero();
  double fov_y_rad = 0.8;
};

// A scale bar drawn on the ground of a figure: where it starts (world, m),
// its length along the image's horizontal, and its caption.
struct ScaleBar {
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  double length_m = 0.1;
  std::string label;
};

// How a learned policy's network codes the task's actions (docs/LEARNING.md),
// so that core/learn needs no task's name. The network's action is either
// scores over `categorical` choices (the environment's action is the scores,
// the environment acts on the largest), or continuous: the first `scaled`
// components normalised by the demonstrations' mean and standard deviation,
// then, with `half_turn_yaw`, the yaw action[scaled] coded as (sin 2 yaw,
// cos 2 yaw), continuous for a gripper symmetric under a half turn.
struct ActionCoding {
  int categorical = 0;
  int scaled = 0;
  bool half_turn_yaw = false;
  int net_dim() const { return categorical > 0 ? categorical : scaled + (half_turn_yaw ? 2 : 0); }
  int env_dim() const { return categorical > 0 ? categorical : scaled + (half_turn_yaw ? 1 : 0); }
};

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string name() const = 0;
  // The environment of `index` in stream `seed`: the same arguments give the same spec.
  virtual EnvSpec Sample(std::uint64_t seed, std::int64_t index) const = 0;
  // Builds it; `renderer` (may be null: no observations) must outlive it and
  // belong to the calling thread's GL context.
  virtual std::unique_ptr<Environment> Make(const EnvSpec& spec, Renderer* renderer) const = 0;
  // The scripted expert's next action for demonstration `demo` (the experts are
  // multi-modal: different demos take different ways).
  virtual Eigen::VectorXd ExpertAction(Environment& env, int demo) const = 0;
  virtual int demos_per_env() const = 0;
  // Bumped when the expert's behaviour changes, so that demos recorded by an
  // older expert are told apart (datasets name it, collect --resume does not
  // mix versions, the pipeline redoes them). 1 for all until nav's routes
  // began to keep their distance (nav: 2).
  virtual int expert_version() const { return 1; }
  // Whether an episode's cost is its failure indicator 1 - success, 0 or 1
  // (grasp, nav); false where a failure can cost less than 1 (push: the
  // box's distance short of the target). Bounds on the two then differ.
  virtual bool cost_is_failure() const { return true; }

  // What a learned policy needs to know of the task.
  virtual ActionCoding action_coding() const = 0;
  // The cVAE prior's architecture for it (docs/LEARNING.md), as PriorArch's
  // JSON without the task and the coding.
  virtual nlohmann::json prior_architecture() const = 0;
  // Whether a scene turned about the task camera's vertical axis, with the
  // action turned with it, is another valid example (grasp: the camera looks
  // straight down): prior training may then augment by turning.
  virtual bool rotation_symmetric() const { return false; }
  // Whether an episode is one decision (grasp: open loop, the decoded grasp
  // is shown as a marker) rather than a path of them (push, nav).
  virtual bool one_decision() const { return false; }
  // Facts about a prior's sampled actions in one environment for
  // `sample-prior` (grasp: how spread around the rim); empty by default.
  virtual nlohmann::json DescribeSampledActions(const EnvSpec& /*spec*/, const std::vector<Eigen::VectorXd>& /*actions*/) const {
    return nlohmann::json::object();
  }

  // Where the studio's Samples view and the reports look at environment
  // `spec` from (close over grasp's mug, above push's workspace, high over
  // the nav room), and the scale bar their figures draw.
  virtual Viewpoint SamplesView(const EnvSpec& spec) const = 0;
  virtual ScaleBar SamplesScaleBar(const EnvSpec& spec) const = 0;
  // A wide view of the whole episode, for videos.
  virtual Viewpoint VideoView() const = 0;
  // The simulated person's intent (operator.h) for `collect --operator`: what
  // they watch and where they aim; null where the task has no operator model.
  virtual std::unique_ptr<OperatorIntent> MakeOperatorIntent() const;
};

// Environment streams (docs/LEARNING.md): an environment is (seed, index) and
// each seed its own stream. Demonstrations come from stream 0, the PAC-Bayes
// training environments from 1, held-out tests from 2.
// Choices a person or a preset makes (prior settings, lambda, epochs, the
// test of a setting) are made on stream 3, validation, never on the test
// stream. A prior whose demonstrations came from the training or the test
// stream is refused by every verb that fine-tunes, bounds or tests it.
inline constexpr std::uint64_t kDemoStream = 0, kTrainStream = 1, kTestStream = 2, kValidStream = 3;
// "demonstrations", "training", "test", "validation", or "stream S".
std::string StreamName(std::uint64_t stream);

// One episode of a policy, start to end: the end effector's path (its
// position before the first decision and after each one; nav: the base),
// the outcome, and whether it ran to the end.
struct EpisodeTrace {
  std::vector<Eigen::Vector3d> path;
  std::vector<Eigen::VectorXd> actions;  // the policy's decisions, in order (grasp: the one grasp)
  bool finished = false;  // false: `stop` ended it early
  bool success = false;
  double cost = 1.0;
  int decisions = 0;
  std::int64_t physics_steps = 0;              // Environment::steps at the end
  nlohmann::json info = nlohmann::json::object();  // Environment::Info at the end (nav: the routes)
};
// The bookkeeping of one episode, decision by decision: RunEpisode and the
// rollout pool's lockstep batches (which decide for many environments at
// once) share it, so an episode's trace is the same either way.
class EpisodeStepper {
 public:
  explicit EpisodeStepper(Environment& env);  // records where the end effector starts
  bool done() const { return env_.done(); }
  Environment& env() { return env_; }
  // One decision: the action applied, the path extended.
  void Apply(const Eigen::VectorXd& action);
  // The trace of the episode run to its end (finished, its outcome), or cut
  // short (not finished).
  EpisodeTrace Finish();
  EpisodeTrace Abandon() { return std::move(trace_); }

 private:
  Environment& env_;
  EpisodeTrace trace_;
};

// Runs `policy` in `env` until the episode ends or `stop` (checked before each
// decision) says so: one episode on this thread (the studio's live views,
// the tests). The rollout pool (core/learn/rollout_pool.h) runs many.
EpisodeTrace RunEpisode(Environment& env, const std::function<Eigen::VectorXd(const Observation&)>& policy,
                        const std::function<bool()>& stop = {});

// Task options that come from the command line.
struct TaskOptions {
  std::string objects_dir;   // grasp: mesh files instead of procedural mugs; nav: furniture meshes
  double object_scale = 1.0; // scale applied to them (e.g. 0.001 for millimetres)
  std::string config_file;   // nav: a room JSON instead of assets/tasks/nav_room.json
  // The meshes dealt to the streams (the paper split its mugs in three):
  // false, every stream draws from all of them, so training and test
  // environments come from one distribution, as the guarantee assumes; true,
  // see ObjectFilesForStream.
  bool object_split = false;
};

// Whether the options name anything (a mesh folder or a room file) rather
// than leave the task's defaults.
bool NamesAnything(const TaskOptions& options);
// The one rule for the environments a learned policy runs in (every verb,
// the pool and the studio follow it): where its demonstrations were recorded
// (`recorded`: their imported meshes, their room file), unless the user names
// other options (`given` names anything).
TaskOptions RolloutTaskOptions(const TaskOptions& recorded, const TaskOptions& given);

// As datasets' env_args (task_config) and priors record them: {"objects",
// "object_scale", "config_file"}; missing keys read as the defaults.
nlohmann::json TaskOptionsJson(const TaskOptions& options);
TaskOptions TaskOptionsFromJson(const nlohmann::json& j);
// The hash a certificate records of the environments' options: their JSON,
// the room file's bytes and every mesh file's name and bytes, so that an
// edited room or a mesh swapped under the same folder name is told apart.
std::uint64_t TaskOptionsHash(const TaskOptions& options);

// The mesh files in options.objects_dir (any format assimp reads), sorted;
// throws UsageError naming a missing or empty folder or a bad scale (or
// fewer than three files for a split).
std::vector<std::string> ObjectFiles(const TaskOptions& options);
// The meshes environments of `stream` draw from. Without a split, all. With
// one, the sorted files are dealt in turn to three disjoint parts: the
// demonstrations' (stream 0; files 0, 3, 6, ...), the training stream's
// (1; files 1, 4, ...; the validation stream 3 draws from these too) and the
// test stream's (2; files 2, 5, ...). Other streams draw from all. The test
// then measures generalisation to meshes never seen in training: a harder
// test than the guarantee promises, which is of environments like the
// training ones.
std::vector<std::string> ObjectFilesForStream(const std::vector<std::string>& files, std::uint64_t stream, bool split);

// The task camera's intrinsics, as datasets and priors record what their
// observations were seen through: {"width", "height", "fov_y_deg"}. The same
// for every option of a task; computed once per process and task.
nlohmann::json ObservationCameraJson(const Task& task);
// Empty when `recorded` (a dataset's or prior's observation_camera; null for
// files from before they named it) is the task's camera now, else what
// differs, e.g. "seen through a camera of 128 x 128 px, 90 degrees; the
// grasp task's has 128 x 128 px, 45 degrees".
std::string ObservationCameraMismatch(const Task& task, const nlohmann::json& recorded);

// grasp, push-easy, push-hard, nav; throws UsageError listing the tasks.
std::unique_ptr<Task> MakeTask(const std::string& name, const TaskOptions& options = {});
std::vector<std::string> TaskNames();
// The paper's three tasks, in its order: grasp, push-easy, nav (what
// `pipeline --task all` runs and the bench suite measures).
std::vector<std::string> PaperTasks();

}  // namespace pac
