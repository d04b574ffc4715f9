#include "ui/studio.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <unistd.h>

#include "core/render/renderer.h"
#include "core/sim/sim_runner.h"
#include "core/tasks/task_runner.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "ui/camera_panel.h"
#include "ui/dataset_panel.h"
#include "ui/frame_loop.h"
#include "ui/log_panel.h"
#include "ui/panel_layout.h"
#include "ui/plan_panel.h"
#include "ui/posterior_panel.h"
#include "ui/prior_panel.h"
#include "ui/recording_panel.h"
#include "ui/simulation_panel.h"
#include "ui/task_panel.h"
#include "ui/teleop_panel.h"
#include "ui/viewport_panel.h"

namespace pac {
namespace {

// The studio follows the rollouts' rule (RolloutTaskOptions): with a prior or
// a posterior opened and no options of the user's, its environments are
// those the prior's demonstrations were recorded in (their meshes, their
// room). A folder that does not read leaves the user's options; its panel
// says what is wrong with it.
TaskOptions StudioTaskOptions(const StudioOptions& o) {
  std::string prior = o.prior_folder;
  try {
    if (prior.empty() && !o.posterior_folder.empty()) prior = NesTrainer::Read(o.posterior_folder).at("metadata").at("prior").get<std::string>();
    if (!prior.empty()) return RolloutTaskOptions(ReadPriorTaskOptions(prior), o.task_options);
  } catch (const std::exception&) {
  }
  return o.task_options;
}

}  // namespace
// The studio's state and the wiring of its panels. GUI thread only; the
// simulation runs on SimRunner's or TaskRunner's thread and is read through
// snapshots and driven by intents. Each panel is a class in its own file.
class Studio : public FrameClient {
 public:
  Studio(const StudioOptions& options, std::string gl_description)
      : gl_description_(std::move(gl_description)), stats_every_s_(options.stats_every_s), log_panel_(options.quit_when_logged) {
    if (options.task.empty()) {
      sim_ = std::make_unique<SimRunner>(LoadScene(options.scene), !options.start_paused);
      SetScene(sim_->scene());
    } else {
      const TaskOptions task_options = StudioTaskOptions(options);
      task_ = std::make_unique<TaskPanel>(options.task, task_options, options.seed, options.env);
      task_runner_ = std::make_unique<TaskRunner>(MakeTask(options.task, task_options), options.seed, options.env);
      task_runner_->Sync(task_snap_);
      SetScene(*task_snap_.scene);
      scene_version_ = task_snap_.scene_version;
      teleop_ = std::make_unique<TeleopPanel>(
          options.spacemouse_config.empty() ? SpaceMouseConfig{} : SpaceMouseConfig::Load(options.spacemouse_config),
          options.gfx == GraphicsMode::kWindow, options.key_script);
      recording_ = std::make_unique<RecordingPanel>(options.record);
      dataset_ = std::make_unique<DatasetPanel>(options.dataset_file);
      prior_ = std::make_unique<PriorPanel>(options.prior_folder, task_options, options.train_prior_folder, options.prior_epochs);
      if (options.evaluate_prior > 0) prior_->EvaluateAtStart(options.evaluate_prior);
      if (options.takeover_at >= 0 && !options.prior_folder.empty()) prior_->TakeOverAtStart(options.takeover_at, options.retrain_epochs);
      posterior_ = std::make_unique<PosteriorPanel>(options.posterior_folder, task_options, options.find_hard_begin, options.find_hard_end,
                                                    options.fine_tune_folder, options.nes_envs, options.nes_epochs);
      if (options.takeover_at >= 0 && options.prior_folder.empty()) posterior_->TakeOverAtStart(options.takeover_at);
      plan_ = std::make_unique<PlanPanel>(options.plan_target);
      if (options.replay_demo >= 0) dataset_->Replay(*task_runner_, options.replay_demo);
      if (options.run_expert_demo >= 0) task_->RunExpert(*task_runner_, options.run_expert_demo);
    }
    Eigen::Vector3d target = task_camera_.X_WC.translation();
    target.z() = 0.0;
    viewport_.LookAt(target);
    if (task_runner_ && task_snap_.has_map) viewport_.RoomView();
    viewport_.SetHome();
    if (task_runner_ && !options.posterior_folder.empty()) FrameSamples();  // opened for its Samples view
    LogInfo("studio: scene '" + scene_.name + "' with " + std::to_string(scene_.bodies.size()) + " bodies; " +
            gl_description_);
  }

  // Builds one frame's panels (between ImGui::NewFrame and ImGui::Render) and
  // renders the 3D views they show into their offscreen targets.
  void Frame(float width, float height) override {
    if (sim_) {
      sim_->Sync(snap_);
    } else {
      task_runner_->Sync(task_snap_);
      snap_ = task_snap_.sim;
      if (task_snap_.scene_version != scene_version_) {
        // A new environment: new bodies to draw (a new mug).
        SetScene(*task_snap_.scene);
        scene_version_ = task_snap_.scene_version;
        if (frame_samples_ && task_snap_.spec.seed == task_->seed() && task_snap_.spec.index == task_->env()) {
          FrameSamples();
          frame_samples_ = false;
        }
      }
      recording_->Update(*task_runner_, task_snap_, task_->seed(), task_->OptionsFor(task_runner_->task().name()));
      prior_->Update(*task_runner_, DatasetFile());
      posterior_->Update(*task_runner_);
    }
    const PanelLayout l = PanelLayout::For(width, height);
    LeftColumn(l);
    Viewport(l);
    CameraView camera;
    if (task_runner_) task_camera_ = task_snap_.task_camera;
    camera.camera = task_camera_;
    camera.poses = &snap_.poses;
    camera.options = task_runner_ ? task_snap_.observation_options : RenderOptions{};
    camera.bodies = &visual_bodies_;
    camera.bodies_version = bodies_version_;
    camera.map = task_runner_ && task_snap_.has_map ? &task_snap_.map : nullptr;
    camera.replay = task_runner_ ? dataset_->replaying(task_snap_) : nullptr;
    camera.replay_step = task_snap_.replay_step;
    camera_.Draw(l.cam_pos, l.cam_size, renderer_, camera);
    log_panel_.Draw(l.log_pos, l.log_size, frames_drawn_);
    StatusBar(l);
    ++frames_drawn_;
    LogStats();
    Shortcuts();
    if (task_runner_) Teleoperate();
  }

  bool quit_requested() const override { return quit_; }
  // --quit-when-logged: its line was logged, and the frames since have drawn what it says.
  bool quit_when_ready() const override { return log_panel_.quit_when_ready(frames_drawn_, kFramesAfterQuitWhen); }
  std::string quit_when_awaited() const override { return log_panel_.quit_when_awaited(); }
  bool live() const override {
    return viewport_.redrew() || camera_.redrew() || (teleop_ && teleop_->live()) || log_panel_.quit_when_seen();
  }

 private:
  // The Samples view's viewpoint of the environment on screen, the reports'
  // figures' one: close over the mug, above the pushing workspace, over the room.
  void FrameSamples() { viewport_.Frame(MakeTask(task_snap_.spec.task)->SamplesView(task_snap_.spec)); }  // no option changes the views

  void SetScene(const SceneDesc& scene) {
    scene_ = scene;
    visual_bodies_ = SceneVisualBodies(scene_);
    task_camera_ = scene_.GetCamera(kTaskCamera);
    renderer_.SetBodies(visual_bodies_);
    ++bodies_version_;
  }

  // The file the Prior section trains on and saves corrections into, unless its field says otherwise.
  std::string DatasetFile() const { return dataset_->file().empty() ? recording_->file() : dataset_->file(); }

  // Another task picked in the task section: its runner, its view.
  void SwapRunner(std::unique_ptr<TaskRunner> runner) {
    task_runner_ = std::move(runner);
    scene_version_ = 0;  // a new runner counts its scenes from 1 again: upload its bodies next frame
    task_runner_->Sync(task_snap_);
    if (task_snap_.has_map) {
      viewport_.RoomView();
    } else {
      viewport_.DefaultView();
    }
    viewport_.SetHome();
  }

  // Keys are GLFW key codes (ImGui 1.86's user key indices); none arrive offscreen.
  void Shortcuts() {
    const ImGuiIO& io = ImGui::GetIO();
    pressed_.clear();
    pressed_.swap(PressedKeys());
    if (io.WantTextInput) {
      pressed_.clear();  // typed into a field, not meant for the robot
      return;
    }
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false)) PostPlay(sim_.get(), task_runner_.get(), !snap_.playing);
    if (sim_ && ImGui::IsKeyPressed(GLFW_KEY_PERIOD, true)) sim_->Post({SimIntent::Type::kStep, 1.0});
    if (sim_ && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Backspace), false)) {
      sim_->Post({SimIntent::Type::kReset, 0.0});
    }
    if (task_runner_ && !task_snap_.busy && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Backspace), false)) {
      task_runner_->Post({TaskIntent::Type::kResetEpisode});
    }
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Home), false)) viewport_.GoHome();
    if (std::find(pressed_.begin(), pressed_.end(), GLFW_KEY_H) != pressed_.end()) show_keys_ = !show_keys_;
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) quit_ = true;
  }

  // Every frame in task mode: the devices' command to the runner, their buttons to their actions.
  void Teleoperate() {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
    const bool keyboard = !ImGui::GetIO().WantTextInput;
    if (teleop_->Poll(*task_runner_, task_snap_, pressed_, keyboard, t, viewport_.Heading(), viewport_.TakeGizmoTwist())) {
      recording_->Toggle(*task_runner_, task_->seed(), task_->OptionsFor(task_runner_->task().name()));
    }
  }

  // The left column: the task's sections (task mode), then the simulation's.
  void LeftColumn(const PanelLayout& l) {
    BeginPanel("Simulation", l.sim_pos, l.sim_size);
    ImGui::Text("Scene: %s", scene_.name.c_str());
    ImGui::Separator();
    if (task_runner_) {
      if (auto swapped = task_->Draw(*task_runner_, task_snap_, viewport_.mode())) SwapRunner(std::move(swapped));
      const TaskOptions options = task_->OptionsFor(task_runner_->task().name());
      if (ImGui::CollapsingHeader("Teleoperation", ImGuiTreeNodeFlags_DefaultOpen)) teleop_->Draw(*task_runner_, task_snap_, show_keys_);
      if (ImGui::CollapsingHeader("Recording", ImGuiTreeNodeFlags_DefaultOpen)) recording_->Draw(*task_runner_, task_snap_, task_->seed(), options);
      if (ImGui::CollapsingHeader("Dataset", ImGuiTreeNodeFlags_DefaultOpen)) {
        dataset_->Draw(*task_runner_, task_snap_, recording_->file(), recording_->active(), recording_->file_version());
      }
      if (ImGui::CollapsingHeader("Prior", prior_->open_at_start() ? ImGuiTreeNodeFlags_DefaultOpen : 0)) prior_->Draw(*task_runner_, DatasetFile());
      if (ImGui::CollapsingHeader("Posterior", posterior_->open_at_start() ? ImGuiTreeNodeFlags_DefaultOpen : 0)) posterior_->Draw(*task_runner_, prior_->folder());
      if (ImGui::CollapsingHeader("Guarantee planner", plan_->open_at_start() ? ImGuiTreeNodeFlags_DefaultOpen : 0)) plan_->Draw(posterior_->folder());
      if (const auto env = posterior_->TakeEnvironmentRequest()) {  // a row of the hard-environment finder
        task_->OpenTest(*task_runner_, *env);
        frame_samples_ = true;  // once the new environment is on screen
      }
      if (!ImGui::CollapsingHeader("Simulation")) {
        ImGui::End();
        return;
      }
    }
    simulation_.Draw(scene_, snap_, sim_.get(), task_runner_.get());
    ImGui::End();
  }

  void Viewport(const PanelLayout& l) {
    ViewportFrame f;
    f.scene = &scene_;
    f.sim = &snap_;
    f.bodies_version = bodies_version_;
    ExplorerView explorer;
    std::vector<SampleDraw> samples;
    if (task_runner_) {
      f.task = &task_snap_;
      if (prior_->exploring()) {
        Observation seen;  // the task camera's depth as last drawn: the policy's view (arm out of it)
        seen.depth = camera_.images().depth;
        explorer = prior_->Explore(task_snap_, seen);
        f.explorer = &explorer;
      }
      samples = posterior_->Samples(task_snap_);
      f.samples = &samples;
      f.show_prior = posterior_->show_prior();
      f.show_posterior = posterior_->show_posterior();
      f.samples_on = posterior_->samples_on();
    }
    viewport_.Draw(l.view_pos, l.view_size, renderer_, f);
    if (viewport_.frame_samples_clicked()) FrameSamples();
    if (show_keys_) DrawKeysOverlay(ImVec2(viewport_.origin().x + 8, viewport_.origin().y + 40), &show_keys_);
  }

  // --stats-every: the frame rate over the last period and the resident
  // memory, as a log line (the soak reads them; docs/PERFORMANCE.md).
  void LogStats() {
    if (stats_every_s_ <= 0.0) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - stats_since_).count();
    if (elapsed < stats_every_s_) return;
    const long long frames = frames_drawn_ - stats_frames_, idle = IdleFrameCount() - stats_idle_frames_;
    stats_since_ = now;
    stats_frames_ = frames_drawn_;
    stats_idle_frames_ = IdleFrameCount();
    long long pages_total = 0, pages_resident = 0;
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(f, "%lld %lld", &pages_total, &pages_resident) != 2) pages_resident = 0;
      std::fclose(f);
    }
    const double resident_mb = static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
    char line[200];
    std::snprintf(line, sizeof line, "studio: %.1f frames/s over the last %.0f s, resident memory %.1f MB, %lld of %lld frames idle",
                  static_cast<double>(frames) / elapsed, elapsed, resident_mb, idle, frames);
    LogInfo(line);
  }

  void StatusBar(const PanelLayout& l) {
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 4));
    BeginPanel("##status", l.status_pos, l.status_size, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
    ImGui::PopStyleVar();
    // The frame rate over the last second, not ImGui's average of the last
    // frames: text that changed every frame would keep an idle window drawing.
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - fps_since_).count();
    if (since >= 1.0) {
      fps_shown_ = static_cast<double>(frames_drawn_ - fps_frames_) / since;
      fps_since_ = now;
      fps_frames_ = frames_drawn_;
    }
    ImGui::Text("GUI %.0f fps | physics %.0f Hz (x %.2f real time) | %s | t = %.2f s | %s",
                fps_shown_, snap_.physics_rate_hz, snap_.real_time_factor,
                snap_.playing ? "playing" : "paused", snap_.time_s, gl_description_.c_str());
    ImGui::End();
  }

  std::string gl_description_;
  std::chrono::steady_clock::time_point start_time_ = std::chrono::steady_clock::now();
  double stats_every_s_ = 0.0;
  std::chrono::steady_clock::time_point stats_since_ = std::chrono::steady_clock::now();
  long long stats_frames_ = 0, stats_idle_frames_ = 0;
  double fps_shown_ = 0.0;  // the status bar's
  std::chrono::steady_clock::time_point fps_since_ = std::chrono::steady_clock::now();
  long long fps_frames_ = 0;
  // The panels. Task mode has the task's sections (null for a scene).
  LogPanel log_panel_;
  CameraPanel camera_;
  ViewportPanel viewport_;
  SimulationPanel simulation_;
  std::unique_ptr<TaskPanel> task_;
  std::unique_ptr<TeleopPanel> teleop_;
  std::unique_ptr<RecordingPanel> recording_;
  std::unique_ptr<DatasetPanel> dataset_;
  std::unique_ptr<PriorPanel> prior_;
  std::unique_ptr<PosteriorPanel> posterior_;
  std::unique_ptr<PlanPanel> plan_;
  bool show_keys_ = false;
  std::vector<int> pressed_;  // this frame's key presses (GLFW's queue)
  // Exactly one of the two drives the view: a scene's simulation or a task's environment.
  std::unique_ptr<SimRunner> sim_;
  std::unique_ptr<TaskRunner> task_runner_;
  TaskSnapshot task_snap_;
  std::uint64_t scene_version_ = 0;
  bool frame_samples_ = false;  // frame the Samples view once the environment the finder opened is on screen
  SceneDesc scene_;
  std::vector<VisualBody> visual_bodies_;
  std::uint64_t bodies_version_ = 0;  // raised by SetScene: the 3D views draw the new bodies
  Camera task_camera_;
  SimSnapshot snap_;
  Renderer renderer_;
  bool quit_ = false;
  static constexpr int kFramesAfterQuitWhen = 20;
  int frames_drawn_ = 0;
};

int RunStudio(const StudioOptions& options) {
  if (options.gfx != GraphicsMode::kWindow && options.frames <= 0) {
    throw UsageError(
        "no display for the studio (DISPLAY is not set): run it where a display exists, or headless use "
        "'pacstudio render --out DIR', or 'pacstudio gui --gfx egl --frames N --screenshot FILE.png'");
  }
  FrameLoopOptions loop;
  loop.gfx = options.gfx;
  loop.width = options.width;
  loop.height = options.height;
  loop.frames = options.frames;
  loop.quit_after_s = options.quit_after_s;
  loop.awaits_log = !options.quit_when_logged.empty();
  loop.screenshot = options.screenshot;
  return RunFrameLoop(loop, [&](const std::string& gl) { return std::make_unique<Studio>(options, gl); });
}

}  // namespace pac
