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

#include "core/render/colormap.h"
#include "core/render/renderer.h"
#include "core/sim/sim_runner.h"
#include "core/tasks/task_runner.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "datasets/image_io.h"
#include "devices/keyboard_jog.h"
#include "ui/camera_panel.h"
#include "ui/dataset_panel.h"
#include "ui/frame_loop.h"
#include "ui/log_panel.h"
#include "ui/panel_layout.h"
#include "ui/gizmo.h"
#include "ui/gl_texture.h"
#include "ui/prior_panel.h"
#include "ui/plan_panel.h"
#include "ui/posterior_panel.h"
#include "ui/sample_overlay.h"
#include "ui/recording_panel.h"
#include "ui/teleop_input.h"
#include "ui/orbit_camera.h"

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
// The studio's state and panels. GUI thread only; the simulation runs on
// SimRunner's thread and is read through snapshots and driven by intents.
class Studio : public FrameClient {
 public:
  Studio(const StudioOptions& options, std::string gl_description)
      : gl_description_(std::move(gl_description)), stats_every_s_(options.stats_every_s), log_panel_(options.quit_when_logged),
        seed_(static_cast<int>(options.seed)), env_index_(static_cast<int>(options.env)) {
    if (options.task.empty()) {
      sim_ = std::make_unique<SimRunner>(LoadScene(options.scene), !options.start_paused);
      SetScene(sim_->scene());
    } else {
      tasks_ = TaskNames();
      task_options_ = StudioTaskOptions(options);
      first_task_ = options.task;
      task_runner_ = std::make_unique<TaskRunner>(MakeTask(options.task, task_options_), options.seed, options.env);
      task_runner_->Sync(task_snap_);
      SetScene(*task_snap_.scene);
      scene_version_ = task_snap_.scene_version;
      teleop_ = std::make_unique<TeleopInput>(
          options.spacemouse_config.empty() ? SpaceMouseConfig{} : SpaceMouseConfig::Load(options.spacemouse_config),
          options.gfx == GraphicsMode::kWindow, options.key_script);
      recording_ = std::make_unique<RecordingPanel>(options.record);
      dataset_ = std::make_unique<DatasetPanel>(options.dataset_file);
      prior_ = std::make_unique<PriorPanel>(options.prior_folder, task_options_, options.train_prior_folder, options.prior_epochs);
      if (options.evaluate_prior > 0) prior_->EvaluateAtStart(options.evaluate_prior);
      if (options.takeover_at >= 0) prior_->TakeOverAtStart(options.takeover_at, options.retrain_epochs);
      posterior_ = std::make_unique<PosteriorPanel>(options.posterior_folder, task_options_, options.find_hard_begin, options.find_hard_end,
                                                    options.fine_tune_folder, options.nes_envs, options.nes_epochs);
      plan_ = std::make_unique<PlanPanel>(options.plan_target);
      if (options.replay_demo >= 0) dataset_->Replay(*task_runner_, options.replay_demo);
      if (options.run_expert_demo >= 0) {
        demo_ = options.run_expert_demo;
        TaskIntent in;
        in.type = TaskIntent::Type::kRunExpert;
        in.demo = demo_;
        task_runner_->Post(in);
      }
    }
    orbit_.target = task_camera_.X_WC.translation();
    orbit_.target.z() = 0.0;
    if (task_runner_ && task_snap_.has_map) RoomView();
    home_ = orbit_;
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
        if (frame_samples_ && task_snap_.spec.seed == static_cast<std::uint64_t>(seed_) && task_snap_.spec.index == env_index_) {
          FrameSamples();
          frame_samples_ = false;
        }
      }
      recording_->Update(*task_runner_, task_snap_, static_cast<std::uint64_t>(seed_), OptionsFor(task_runner_->task().name()));
      prior_->Update(*task_runner_);
    }
    const PanelLayout l = PanelLayout::For(width, height);
    SimulationPanel(l);
    ViewportPanel(l);
    CameraView camera;
    if (task_runner_) task_camera_ = task_snap_.task_camera;
    camera.camera = task_camera_;
    camera.poses = &snap_.poses;
    camera.options = task_runner_ ? task_snap_.observation_options : RenderOptions{};
    camera.bodies = &visual_bodies_;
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

 private:
  enum class ViewMode { kFree, kFollow, kTop };

  // The Samples view's viewpoint of the environment on screen, the reports'
  // figures' one: close over the mug, above the pushing workspace, over the room.
  void FrameSamples() {
    const Viewpoint v = MakeTask(task_snap_.spec.task)->SamplesView(task_snap_.spec);  // no option changes the views
    const Eigen::Vector3d d = v.eye - v.target;
    orbit_.target = v.target;
    orbit_.distance_m = d.norm();
    orbit_.yaw_rad = std::atan2(d.y(), d.x());
    orbit_.pitch_rad = std::asin(d.z() / d.norm());
    orbit_.fov_y_rad = v.fov_y_rad;
    view_mode_ = ViewMode::kFree;
  }

  // Samples environment (seed_, env_index_) of the task in the runner.
  void OpenEnvironment() {
    TaskIntent in;
    in.type = TaskIntent::Type::kSample;
    in.seed = static_cast<std::uint64_t>(seed_);
    in.index = env_index_;
    task_runner_->Post(in);
  }

  // The whole room from above at an angle (nav).
  void RoomView() {
    orbit_.target = Eigen::Vector3d(-2.2, 0.25, 0.0);
    orbit_.distance_m = 8.5;
    orbit_.pitch_rad = 0.95;
    orbit_.yaw_rad = -1.2;
  }

  // The command line's task options, for the task they were given with
  // (another task in the selector gets its defaults: --objects holds mugs or furniture, not both).
  TaskOptions OptionsFor(const std::string& name) const { return name == first_task_ ? task_options_ : TaskOptions{}; }

  int RobotBody() const {
    for (std::size_t i = 0; i < scene_.bodies.size(); ++i) {
      if (scene_.bodies[i].kinematic) return static_cast<int>(i);
    }
    return -1;
  }

  // Arrow keys drive a task's primitives (nav): forward, backward, turn left,
  // right. Every press and repeat counts, even a tap shorter than a frame.
  void DriveKeys() {
    if (!task_runner_ || !task_snap_.has_map) return;
    for (const int key : pressed_) {
      const int primitive = key == GLFW_KEY_UP ? 0 : key == GLFW_KEY_DOWN ? 1 : key == GLFW_KEY_LEFT ? 2 : key == GLFW_KEY_RIGHT ? 3 : -1;
      if (primitive >= 0) PostPrimitive(primitive);
    }
  }

  void SetScene(const SceneDesc& scene) {
    scene_ = scene;
    visual_bodies_ = SceneVisualBodies(scene_);
    task_camera_ = scene_.GetCamera(kTaskCamera);
    renderer_.SetBodies(visual_bodies_);
  }

  // Play, pause, step, reset and the real-time factor go to whichever runner drives the view.
  void PostPlay(bool play) {
    if (sim_) sim_->Post({play ? SimIntent::Type::kPlay : SimIntent::Type::kPause, 0.0});
    if (task_runner_) task_runner_->Post({play ? TaskIntent::Type::kPlay : TaskIntent::Type::kPause});
  }
  void PostRealTimeFactor(double f) {
    if (sim_) sim_->Post({SimIntent::Type::kSetRealTimeFactor, f});
    if (task_runner_) {
      TaskIntent in;
      in.type = TaskIntent::Type::kSetRealTimeFactor;
      in.value = f;
      task_runner_->Post(in);
    }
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
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false)) PostPlay(!snap_.playing);
    if (sim_ && ImGui::IsKeyPressed(GLFW_KEY_PERIOD, true)) sim_->Post({SimIntent::Type::kStep, 1.0});
    if (sim_ && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Backspace), false)) {
      sim_->Post({SimIntent::Type::kReset, 0.0});
    }
    if (task_runner_ && !task_snap_.busy && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Backspace), false)) {
      task_runner_->Post({TaskIntent::Type::kResetEpisode});
    }
    DriveKeys();
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Home), false)) orbit_ = home_;
    if (std::find(pressed_.begin(), pressed_.end(), GLFW_KEY_H) != pressed_.end()) show_help_ = !show_help_;
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) quit_ = true;
  }

  // Every frame in task mode: the devices' command to the runner, their buttons to their actions.
  void Teleoperate() {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
    const bool keyboard = !ImGui::GetIO().WantTextInput;
    TeleopCommand cmd = teleop_->Poll(keyboard, pressed_, t);
    const bool nav = task_snap_.has_map;
    // Driving is robot-centric; the arm's command is in the world's or the viewer's frame.
    if (!nav && frame_viewport_) cmd = RotateAboutVertical(cmd, ViewHeading());
    cmd.linear += gizmo_twist_;
    gizmo_twist_.setZero();
    last_command_ = cmd;
    task_runner_->SetTwist({cmd.linear, cmd.angular});
    for (const int p : teleop_->scripted_primitives()) PostPrimitive(p);
    if (cmd.toggle_gripper) task_runner_->Post({TaskIntent::Type::kExecute});
    if (cmd.toggle_record) recording_->Toggle(*task_runner_, static_cast<std::uint64_t>(seed_), OptionsFor(task_runner_->task().name()));
  }

  // The viewport camera's heading: where it looks, in the horizontal plane.
  double ViewHeading() const {
    const Eigen::Vector3d forward = orbit_.ToCamera(16, 16).X_WC.linear().col(2);
    return std::atan2(forward.y(), forward.x());
  }

  void PostPrimitive(int primitive) {
    TaskIntent in;
    in.type = TaskIntent::Type::kAct;
    in.action = Eigen::VectorXd::Zero(4);
    in.action[primitive] = 1.0;
    task_runner_->Post(in);
  }

  void TeleopControls() {
    const SpaceMouse& mouse = teleop_->spacemouse();
    ImGui::TextColored(mouse.connected() ? ImVec4(0.4f, 1.0f, 0.5f, 1.0f) : ImVec4(0.7f, 0.7f, 0.7f, 1.0f), "SpaceMouse: %s",
                       mouse.connected() ? "connected" : "not connected");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", mouse.status().c_str());
    ImGui::TextWrapped("%s", mouse.status().c_str());
    ImGui::Text("gamepad: %s", teleop_->gamepad_name().empty() ? "none" : teleop_->gamepad_name().c_str());
    if (!task_snap_.has_map) {
      ImGui::TextUnformatted("frame");
      ImGui::SameLine();
      int f = frame_viewport_ ? 1 : 0;
      ImGui::RadioButton("world", &f, 0);
      ImGui::SameLine();
      ImGui::RadioButton("viewport", &f, 1);
      frame_viewport_ = f == 1;
    }
    const Eigen::Vector3d& v = last_command_.linear;
    ImGui::Text("twist %+.2f %+.2f %+.2f m/s, yaw %+.2f", v.x(), v.y(), v.z(), last_command_.angular.z());
    const Eigen::Vector3d p = task_snap_.end_effector.translation();
    ImGui::Text("%s %.3f %.3f %.3f", task_snap_.has_map ? "base" : "gripper", p.x(), p.y(), p.z());
    if (task_snap_.jog) {
      if (ImGui::Button("Execute grasp (G, button 1)", ImVec2(-1, 0))) task_runner_->Post({TaskIntent::Type::kExecute});
    }
    if (ImGui::Button(show_help_ ? "Hide keys (H)" : "Keys (H)", ImVec2(-1, 0))) show_help_ = !show_help_;
  }

  // Task mode: pick the task and the environment, run the expert live.
  void TaskControls() {
    const std::string current = task_runner_->task().name();
    ImGui::SetNextItemWidth(-1);
    if (ImGui::BeginCombo("##task", ("task: " + current).c_str())) {
      for (const auto& name : tasks_) {
        if (ImGui::Selectable(name.c_str(), name == current) && name != current) {
          task_runner_ = std::make_unique<TaskRunner>(MakeTask(name, OptionsFor(name)), static_cast<std::uint64_t>(seed_), env_index_);
          scene_version_ = 0;  // a new runner counts its scenes from 1 again: upload its bodies next frame
          task_runner_->Sync(task_snap_);
          if (task_snap_.has_map) {
            RoomView();
          } else {
            orbit_ = OrbitCamera{};
            view_mode_ = ViewMode::kFree;
          }
          home_ = orbit_;
        }
      }
      ImGui::EndCombo();
    }
    ImGui::SetNextItemWidth(110);
    ImGui::InputInt("seed", &seed_);
    ImGui::SetNextItemWidth(110);
    ImGui::InputInt("environment", &env_index_);
    seed_ = std::max(seed_, 0);
    env_index_ = std::max(env_index_, 0);
    // An expert, a replay or a grasp holds the controls; a driven decision (0.2 s) does not.
    const bool busy = task_snap_.busy && (task_snap_.demo >= 0 || task_snap_.replay_step >= 0 || task_snap_.jog);
    if (busy) ImGui::BeginDisabled();
    if (ImGui::Button("Sample", ImVec2(70, 0))) OpenEnvironment();
    ImGui::SameLine();
    if (ImGui::Button("Next", ImVec2(60, 0))) {
      ++env_index_;
      OpenEnvironment();
    }
    ImGui::SetNextItemWidth(110);
    ImGui::SliderInt("demo", &demo_, 0, std::max(0, task_snap_.demos_per_env - 1));
    if (ImGui::Button("Run expert", ImVec2(-1, 0))) {
      TaskIntent in;
      in.type = TaskIntent::Type::kRunExpert;
      in.demo = demo_;
      task_runner_->Post(in);
    }
    if (ImGui::Button("Reset episode", ImVec2(-1, 0))) task_runner_->Post({TaskIntent::Type::kResetEpisode});
    if (busy) ImGui::EndDisabled();
    if (task_snap_.has_map) {
      ImGui::TextUnformatted("view");
      ImGui::SameLine();
      int mode = static_cast<int>(view_mode_);
      ImGui::RadioButton("free", &mode, 0);
      ImGui::SameLine();
      ImGui::RadioButton("follow", &mode, 1);
      ImGui::SameLine();
      ImGui::RadioButton("top", &mode, 2);
      view_mode_ = static_cast<ViewMode>(mode);
      ImGui::Text("step %lld of the episode", static_cast<long long>(task_snap_.episode_steps));
      ImGui::TextDisabled("arrows drive, Backspace resets");
    }
    if (task_snap_.replay_step >= 0) {
      ImGui::TextColored(ImVec4(0.5f, 0.8f, 1.0f, 1.0f), "replaying: action %d", task_snap_.replay_step);
    } else if (busy && task_snap_.demo >= 0) {
      ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "expert running (demo %d)...", task_snap_.demo);
    } else if (busy && task_snap_.jog) {
      ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "executing the grasp...");
    } else if (task_snap_.done) {
      const std::string who = task_snap_.demo < 0 ? std::string("by hand") : "demo " + std::to_string(task_snap_.demo);
      ImGui::TextColored(task_snap_.success ? ImVec4(0.4f, 1.0f, 0.5f, 1.0f) : ImVec4(1.0f, 0.45f, 0.4f, 1.0f),
                         "%s: %s, cost %.3f", who.c_str(), task_snap_.success ? "success" : "failure", task_snap_.cost);
    } else {
      ImGui::TextDisabled("environment %lld ready", static_cast<long long>(task_snap_.spec.index));
    }
    ImGui::Separator();
  }

  void SimulationPanel(const PanelLayout& l) {
    BeginPanel("Simulation", l.sim_pos, l.sim_size);
    ImGui::Text("Scene: %s", scene_.name.c_str());
    ImGui::Separator();
    if (task_runner_) {
      TaskControls();
      if (ImGui::CollapsingHeader("Teleoperation", ImGuiTreeNodeFlags_DefaultOpen)) TeleopControls();
      if (ImGui::CollapsingHeader("Recording", ImGuiTreeNodeFlags_DefaultOpen)) {
        recording_->Draw(*task_runner_, task_snap_, static_cast<std::uint64_t>(seed_), OptionsFor(task_runner_->task().name()));
      }
      if (ImGui::CollapsingHeader("Dataset", ImGuiTreeNodeFlags_DefaultOpen)) {
        dataset_->Draw(*task_runner_, task_snap_, recording_->file(), recording_->active(), recording_->file_version());
      }
      if (ImGui::CollapsingHeader("Prior", prior_->open_at_start() ? ImGuiTreeNodeFlags_DefaultOpen : 0)) prior_->Draw(*task_runner_, dataset_->file().empty() ? recording_->file() : dataset_->file());
      if (ImGui::CollapsingHeader("Posterior", posterior_->open_at_start() ? ImGuiTreeNodeFlags_DefaultOpen : 0)) posterior_->Draw(*task_runner_, prior_->folder());
      if (ImGui::CollapsingHeader("Guarantee planner", plan_->open_at_start() ? ImGuiTreeNodeFlags_DefaultOpen : 0)) plan_->Draw(posterior_->folder());
      if (const auto env = posterior_->TakeEnvironmentRequest()) {  // a row of the hard-environment finder
        seed_ = static_cast<int>(kTestStream);
        env_index_ = static_cast<int>(*env);
        OpenEnvironment();
        frame_samples_ = true;  // once the new environment is on screen
      }
      if (!ImGui::CollapsingHeader("Simulation")) {
        ImGui::End();
        return;
      }
    }
    if (ImGui::Button(snap_.playing ? "Pause" : "Play", ImVec2(70, 0))) PostPlay(!snap_.playing);
    if (sim_) {
      ImGui::SameLine();
      if (ImGui::Button("Step", ImVec2(60, 0))) sim_->Post({SimIntent::Type::kStep, 1.0});
      ImGui::SameLine();
      if (ImGui::Button("Reset", ImVec2(60, 0))) sim_->Post({SimIntent::Type::kReset, 0.0});
    }
    ImGui::Spacing();
    ImGui::TextUnformatted("Real-time factor");
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderFloat("##rtf", &rtf_, 0.05f, 10.0f, "x %.2f", ImGuiSliderFlags_Logarithmic)) PostRealTimeFactor(rtf_);
    ImGui::Spacing();
    if (ImGui::BeginTable("simstats", 2, ImGuiTableFlags_SizingStretchProp)) {
      auto row = [](const char* k, const char* fmt, double v) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(k);
        ImGui::TableNextColumn();
        ImGui::Text(fmt, v);
      };
      row("sim time", "%.3f s", snap_.time_s);
      row("steps", "%.0f", static_cast<double>(snap_.steps));
      row("step", "%.2f ms", 1000.0 * scene_.world.time_step_s);
      row("physics", "%.0f Hz", snap_.physics_rate_hz);
      row("real time", "x %.2f", snap_.real_time_factor);
      row("contacts", "%.0f", static_cast<double>(snap_.contacts));
      row("solver iters", "%.0f", static_cast<double>(scene_.world.solver_iterations));
      ImGui::EndTable();
    }
    ImGui::Separator();
    ImGui::TextUnformatted("Bodies");
    if (ImGui::BeginTable("bodies", 2, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) {
      for (std::size_t i = 0; i < scene_.bodies.size() && i < snap_.poses.size(); ++i) {
        if (scene_.bodies[i].mass_kg == 0.0) continue;  // static bodies do not move
        const Eigen::Vector3d p = snap_.poses[i].translation();
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(scene_.bodies[i].name.c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%.3f %.3f %.3f", p.x(), p.y(), p.z());
      }
      ImGui::EndTable();
    }
    for (std::size_t r = 0; r < scene_.robots.size() && r < snap_.joint_positions.size(); ++r) {
      const RobotModel& m = *scene_.robots[r].model;
      const auto actuated = m.ActuatedJoints();
      ImGui::Separator();
      ImGui::Text("Robot %s", scene_.robots[r].name.c_str());
      if (ImGui::BeginTable(("joints" + std::to_string(r)).c_str(), 2, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) {
        for (std::size_t c = 0; c < actuated.size(); ++c) {
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(m.joints[static_cast<std::size_t>(actuated[c])].name.c_str());
          ImGui::TableNextColumn();
          ImGui::Text("%.3f", snap_.joint_positions[r][static_cast<Eigen::Index>(c)]);
        }
        ImGui::EndTable();
      }
    }
    ImGui::Spacing();
    ImGui::TextDisabled("Space play/pause  . step");
    ImGui::TextDisabled("Backspace reset  Home view");
    ImGui::End();
  }

  void ViewportPanel(const PanelLayout& l) {
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    BeginPanel("Viewport", l.view_pos, l.view_size, ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    ImGui::PopStyleVar();
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const int w = std::max(16, static_cast<int>(avail.x));
    const int h = std::max(16, static_cast<int>(avail.y));
    const ImVec2 origin = ImGui::GetCursorScreenPos();

    // Mouse: left drag orbits, right or middle drag pans, the wheel zooms.
    ImGui::InvisibleButton("##viewport", ImVec2(static_cast<float>(w), static_cast<float>(h)),
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                               ImGuiButtonFlags_MouseButtonMiddle);
    const ImGuiIO& io = ImGui::GetIO();
    const Camera view = orbit_.ToCamera(w, h);
    // The end effector's gizmo (arm tasks; push moves in the plane only).
    const bool gizmo = task_runner_ && !task_snap_.has_map;
    const Eigen::Vector3d ee = task_snap_.end_effector.translation();
    const auto handles = GizmoHandles(view, ee, 0.12);
    const Eigen::Vector2d mouse(io.MousePos.x - origin.x, io.MousePos.y - origin.y);
    if (gizmo && ImGui::IsItemActivated() && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      gizmo_axis_ = PickGizmoHandle(handles, mouse, 10.0);
      if (gizmo_axis_ && *gizmo_axis_ == 2 && !task_snap_.jog) gizmo_axis_.reset();  // push: no height
    }
    if (!ImGui::IsItemActive()) gizmo_axis_.reset();
    // Skip the press frame: its delta is wherever the mouse came from.
    if (ImGui::IsItemActive() && !ImGui::IsItemActivated()) {
      if (gizmo_axis_) {
        // Dragging a handle commands the speed of the drag along its axis.
        const double m = GizmoDragMetres(view, ee, *gizmo_axis_, Eigen::Vector2d(io.MouseDelta.x, io.MouseDelta.y));
        gizmo_twist_[*gizmo_axis_] = std::clamp(m / std::max(1e-3f, io.DeltaTime), -0.3, 0.3);
      } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        orbit_.Orbit(io.MouseDelta.x, io.MouseDelta.y);
      }
      if (ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Middle)) {
        orbit_.Pan(io.MouseDelta.x, io.MouseDelta.y, h);
      }
    }
    if (ImGui::IsItemHovered() && io.MouseWheel != 0.0f) orbit_.Zoom(io.MouseWheel);

    const int robot = RobotBody();
    if (view_mode_ == ViewMode::kFollow && robot >= 0 && static_cast<std::size_t>(robot) < snap_.poses.size()) {
      // Behind and above the robot, looking where it looks.
      const Eigen::Isometry3d& X = snap_.poses[static_cast<std::size_t>(robot)];
      orbit_.target = X.translation() + Eigen::Vector3d(0, 0, 0.5);
      orbit_.yaw_rad = std::atan2(X.linear()(1, 0), X.linear()(0, 0)) + 3.14159265358979;
      orbit_.pitch_rad = 0.45;
      orbit_.distance_m = 3.0;
    } else if (view_mode_ == ViewMode::kTop) {
      RoomView();
      orbit_.pitch_rad = 1.5;
      orbit_.yaw_rad = -1.5707963;
      orbit_.distance_m = 9.5;
    }
    RenderOptions opts;
    opts.draw_grid = !task_snap_.has_map;
    opts.grid_z_m = scene_.grid_z_m;
    renderer_.Render(orbit_.ToCamera(w, h), snap_.poses, opts, viewport_target_);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddImage(ToImTexture(viewport_target_.color_texture()), origin,
                   ImVec2(origin.x + static_cast<float>(w), origin.y + static_cast<float>(h)), ImVec2(0, 1),
                   ImVec2(1, 0));
    if (gizmo) {
      static const ImU32 colors[3] = {IM_COL32(230, 70, 60, 255), IM_COL32(80, 200, 90, 255), IM_COL32(70, 130, 240, 255)};
      for (int a = 0; a < (task_snap_.jog ? 3 : 2); ++a) {
        const auto& g = handles[static_cast<std::size_t>(a)];
        if (!g.visible) continue;
        const ImVec2 b(origin.x + static_cast<float>(g.base_px.x()), origin.y + static_cast<float>(g.base_px.y()));
        const ImVec2 t(origin.x + static_cast<float>(g.tip_px.x()), origin.y + static_cast<float>(g.tip_px.y()));
        const bool hot = gizmo_axis_ == a || (!gizmo_axis_ && PickGizmoHandle(handles, mouse, 10.0) == a);
        draw->AddLine(b, t, colors[a], hot ? 4.0f : 2.5f);
        draw->AddCircleFilled(t, hot ? 7.0f : 5.0f, colors[a]);
      }
    }
    // The latent explorer's grasp: two fingers straddling the rim, their bar, and a tail up from the hand.
    // Push and nav: the prior's path from the environment's start, green on success, red on failure.
    ExplorerView ex;
    if (task_runner_ && prior_->exploring()) {
      Observation seen;  // the task camera's depth as last drawn: the policy's view (arm out of it)
      seen.depth = camera_.images().depth;
      ex = prior_->Explore(task_snap_, seen);
    }
    const auto px = [&](const Eigen::Vector3d& q) {
      const Eigen::Vector2d u = view.Project(q);
      return ImVec2(origin.x + static_cast<float>(u.x()), origin.y + static_cast<float>(u.y()));
    };
    DrawPathOverlay(draw, px, ex.path, OutcomeColour(ex.success, ex.rolling ? 120 : 255), 3.0f, true);
    if (ex.grasp) DrawGraspMarker(draw, px, *ex.grasp, IM_COL32(240, 80, 220, 255), 3.0f);
    // The Samples view: K prior policies (thin) and K posterior ones (thick), green on success, red on failure.
    if (task_runner_) DrawSampleDraws(draw, px, posterior_->Samples(task_snap_), posterior_->show_prior(), posterior_->show_posterior());
    // Overlay: reset button, a hint, the keys.
    ImGui::SetCursorScreenPos(ImVec2(origin.x + 8, origin.y + 8));
    if (ImGui::Button("Reset view")) orbit_ = home_;
    if (task_runner_ && posterior_->samples_on()) {
      ImGui::SameLine();
      if (ImGui::Button("Frame samples")) FrameSamples();
    }
    draw->AddText(ImVec2(origin.x + 8, origin.y + static_cast<float>(h) - 20), IM_COL32(220, 220, 220, 200),
                  gizmo ? "drag a gizmo handle: move the gripper   left drag: orbit   right drag: pan   wheel: zoom   H: keys"
                        : "left drag: orbit   right drag: pan   wheel: zoom");
    // Taking over: who drives, in the viewport where the user looks.
    if (task_runner_ && (task_snap_.policy_running || (task_snap_.takeover_step >= 0 && task_snap_.recording))) {
      char b[160];
      if (task_snap_.policy_running) {
        std::snprintf(b, sizeof b, "the prior drives: decision %d   move the SpaceMouse or a jog key to take over", task_snap_.replay_step);
      } else {
        std::snprintf(b, sizeof b, "you drive, from decision %d: a success is saved as a correction", task_snap_.takeover_step);
      }
      draw->AddText(ImGui::GetFont(), ImGui::GetFontSize() * 1.2f, ImVec2(origin.x + 8, origin.y + 36),
                    task_snap_.policy_running ? IM_COL32(255, 210, 90, 255) : IM_COL32(120, 230, 255, 255), b);
    }
    if (show_help_) KeysOverlay(ImVec2(origin.x + 8, origin.y + 40));
    ImGui::End();
  }

  // The keys of the studio and of teleoperation, over the viewport.
  void KeysOverlay(ImVec2 pos) {
    ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.8f);
    ImGui::Begin("Keys", &show_help_, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoMove);
    ImGui::TextUnformatted("Teleoperation (gripper jog, push, drive)");
    for (const auto& line : KeyboardJogHelp()) ImGui::TextUnformatted(line.c_str());
    ImGui::TextUnformatted("G          execute the grasp");
    ImGui::TextUnformatted("Enter      start / stop recording");
    ImGui::TextUnformatted("arrows     nav primitives");
    ImGui::Separator();
    ImGui::TextUnformatted("Space      play / pause");
    ImGui::TextUnformatted("Backspace  reset the episode");
    ImGui::TextUnformatted("Home       reset the view");
    ImGui::TextUnformatted("H          this help   Ctrl+Q quit");
    ImGui::Separator();
    ImGui::TextUnformatted("SpaceMouse: push/pull, twist; button 1 grasp, 2 record");
    ImGui::TextUnformatted("Gamepad: sticks, triggers up/down; A grasp, B record");
    ImGui::End();
  }

  // --stats-every: the frame rate over the last period and the resident
  // memory, as a log line (the soak reads them; docs/PERFORMANCE.md).
  void LogStats() {
    if (stats_every_s_ <= 0.0) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - stats_since_).count();
    if (elapsed < stats_every_s_) return;
    const long long frames = frames_drawn_ - stats_frames_;
    stats_since_ = now;
    stats_frames_ = frames_drawn_;
    long long pages_total = 0, pages_resident = 0;
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(f, "%lld %lld", &pages_total, &pages_resident) != 2) pages_resident = 0;
      std::fclose(f);
    }
    const double resident_mb = static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
    char line[160];
    std::snprintf(line, sizeof line, "studio: %.1f frames/s over the last %.0f s, resident memory %.1f MB", static_cast<double>(frames) / elapsed,
                  elapsed, resident_mb);
    LogInfo(line);
  }

  void StatusBar(const PanelLayout& l) {
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 4));
    BeginPanel("##status", l.status_pos, l.status_size, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
    ImGui::PopStyleVar();
    ImGui::Text("GUI %.1f fps | physics %.0f Hz (x %.2f real time) | %s | t = %.2f s | %s",
                ImGui::GetIO().Framerate, snap_.physics_rate_hz, snap_.real_time_factor,
                snap_.playing ? "playing" : "paused", snap_.time_s, gl_description_.c_str());
    ImGui::End();
  }

  std::string gl_description_;
  std::chrono::steady_clock::time_point start_time_ = std::chrono::steady_clock::now();
  double stats_every_s_ = 0.0;
  LogPanel log_panel_;
  CameraPanel camera_;
  std::chrono::steady_clock::time_point stats_since_ = std::chrono::steady_clock::now();
  long long stats_frames_ = 0;
  // Teleoperation, recording and datasets (task mode).
  std::unique_ptr<TeleopInput> teleop_;
  std::unique_ptr<RecordingPanel> recording_;
  std::unique_ptr<DatasetPanel> dataset_;
  std::unique_ptr<PriorPanel> prior_;
  std::unique_ptr<PosteriorPanel> posterior_;
  std::unique_ptr<PlanPanel> plan_;
  TeleopCommand last_command_;
  Eigen::Vector3d gizmo_twist_ = Eigen::Vector3d::Zero();
  std::optional<int> gizmo_axis_;  // the handle being dragged
  bool frame_viewport_ = false, show_help_ = false;
  std::vector<int> pressed_;  // this frame's key presses (GLFW's queue)
  // Exactly one of the two drives the view: a scene's simulation or a task's environment.
  std::unique_ptr<SimRunner> sim_;
  std::unique_ptr<TaskRunner> task_runner_;
  TaskSnapshot task_snap_;
  std::uint64_t scene_version_ = 0;
  std::vector<std::string> tasks_;
  int seed_ = 0, env_index_ = 0, demo_ = 0;
  bool frame_samples_ = false;  // frame the Samples view once the environment the finder opened is on screen
  SceneDesc scene_;
  std::vector<VisualBody> visual_bodies_;
  Camera task_camera_;
  SimSnapshot snap_;
  Renderer renderer_;
  RenderTarget viewport_target_;
  ViewMode view_mode_ = ViewMode::kFree;
  TaskOptions task_options_;
  std::string first_task_;
  OrbitCamera orbit_, home_;
  float rtf_ = 1.0f;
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
