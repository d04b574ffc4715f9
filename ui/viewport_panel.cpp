#include "ui/viewport_panel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "ui/gizmo.h"
#include "ui/gl_texture.h"
#include "ui/panel_layout.h"
#include "ui/sample_overlay.h"

namespace pac {

void ViewportPanel::Frame(const Viewpoint& v) {
  const Eigen::Vector3d d = v.eye - v.target;
  orbit_.target = v.target;
  orbit_.distance_m = d.norm();
  orbit_.yaw_rad = std::atan2(d.y(), d.x());
  orbit_.pitch_rad = std::asin(d.z() / d.norm());
  orbit_.fov_y_rad = v.fov_y_rad;
  mode_ = ViewMode::kFree;
}

void ViewportPanel::RoomView() {
  orbit_.target = Eigen::Vector3d(-2.2, 0.25, 0.0);
  orbit_.distance_m = 8.5;
  orbit_.pitch_rad = 0.95;
  orbit_.yaw_rad = -1.2;
}

void ViewportPanel::DefaultView() {
  orbit_ = OrbitCamera{};
  mode_ = ViewMode::kFree;
}

Eigen::Vector3d ViewportPanel::TakeGizmoTwist() {
  const Eigen::Vector3d t = gizmo_twist_;
  gizmo_twist_.setZero();
  return t;
}

double ViewportPanel::Heading() const {
  const Eigen::Vector3d forward = orbit_.ToCamera(16, 16).X_WC.linear().col(2);
  return std::atan2(forward.y(), forward.x());
}

int ViewportPanel::RobotBody(const SceneDesc& scene) const {
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    if (scene.bodies[i].kinematic) return static_cast<int>(i);
  }
  return -1;
}

void ViewportPanel::FollowOrTop(const ViewportFrame& f) {
  const int robot = RobotBody(*f.scene);
  if (mode_ == ViewMode::kFollow && robot >= 0 && static_cast<std::size_t>(robot) < f.sim->poses.size()) {
    // Behind and above the robot, looking where it looks.
    const Eigen::Isometry3d& X = f.sim->poses[static_cast<std::size_t>(robot)];
    orbit_.target = X.translation() + Eigen::Vector3d(0, 0, 0.5);
    orbit_.yaw_rad = std::atan2(X.linear()(1, 0), X.linear()(0, 0)) + std::numbers::pi;
    orbit_.pitch_rad = 0.45;
    orbit_.distance_m = 3.0;
  } else if (mode_ == ViewMode::kTop) {
    RoomView();
    orbit_.pitch_rad = 1.5;
    orbit_.yaw_rad = -std::numbers::pi / 2.0;
    orbit_.distance_m = 9.5;
  }
}

void ViewportPanel::Draw(ImVec2 pos, ImVec2 size, Renderer& renderer, const ViewportFrame& f) {
  frame_samples_clicked_ = false;
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  BeginPanel("Viewport", pos, size, ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::PopStyleVar();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const int w = std::max(16, static_cast<int>(avail.x));
  const int h = std::max(16, static_cast<int>(avail.y));
  origin_ = ImGui::GetCursorScreenPos();
  const ImVec2 origin = origin_;

  // Mouse: left drag orbits, right or middle drag pans, the wheel zooms.
  ImGui::InvisibleButton("##viewport", ImVec2(static_cast<float>(w), static_cast<float>(h)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight | ImGuiButtonFlags_MouseButtonMiddle);
  const ImGuiIO& io = ImGui::GetIO();
  const Camera view = orbit_.ToCamera(w, h);
  // The end effector's gizmo (arm tasks; push moves in the plane only).
  const bool gizmo = f.task != nullptr && !f.task->has_map;
  const bool jog = f.task != nullptr && f.task->jog;
  const Eigen::Vector3d ee = f.task != nullptr ? Eigen::Vector3d(f.task->end_effector.translation()) : Eigen::Vector3d::Zero();
  const auto handles = GizmoHandles(view, ee, 0.12);
  const Eigen::Vector2d mouse(io.MousePos.x - origin.x, io.MousePos.y - origin.y);
  if (gizmo && ImGui::IsItemActivated() && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    gizmo_axis_ = PickGizmoHandle(handles, mouse, 10.0);
    if (gizmo_axis_ && *gizmo_axis_ == 2 && !jog) gizmo_axis_.reset();  // push: no height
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
  FollowOrTop(f);

  RenderOptions opts;
  opts.draw_grid = f.task == nullptr || !f.task->has_map;
  opts.grid_z_m = f.scene->grid_z_m;
  const Camera camera = orbit_.ToCamera(w, h);
  redrew_ = drawn_.Changed(camera, f.sim->poses, opts, f.bodies_version);
  if (redrew_) renderer.Render(camera, f.sim->poses, opts, target_);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddImage(ToImTexture(target_.color_texture()), origin, ImVec2(origin.x + static_cast<float>(w), origin.y + static_cast<float>(h)),
                 ImVec2(0, 1), ImVec2(1, 0));
  if (gizmo) {
    static const ImU32 colors[3] = {IM_COL32(230, 70, 60, 255), IM_COL32(80, 200, 90, 255), IM_COL32(70, 130, 240, 255)};
    for (int a = 0; a < (jog ? 3 : 2); ++a) {
      const auto& g = handles[static_cast<std::size_t>(a)];
      if (!g.visible) continue;
      const ImVec2 b(origin.x + static_cast<float>(g.base_px.x()), origin.y + static_cast<float>(g.base_px.y()));
      const ImVec2 t(origin.x + static_cast<float>(g.tip_px.x()), origin.y + static_cast<float>(g.tip_px.y()));
      const bool hot = gizmo_axis_ == a || (!gizmo_axis_ && PickGizmoHandle(handles, mouse, 10.0) == a);
      draw->AddLine(b, t, colors[a], hot ? 4.0f : 2.5f);
      draw->AddCircleFilled(t, hot ? 7.0f : 5.0f, colors[a]);
    }
  }
  Overlays(draw, view, f, gizmo, static_cast<float>(h));
  ImGui::End();
}

void ViewportPanel::Overlays(ImDrawList* draw, const Camera& view, const ViewportFrame& f, bool gizmo, float h) {
  const ImVec2 origin = origin_;
  const auto px = [&](const Eigen::Vector3d& q) {
    const Eigen::Vector2d u = view.Project(q);
    return ImVec2(origin.x + static_cast<float>(u.x()), origin.y + static_cast<float>(u.y()));
  };
  // The latent explorer's grasp: two fingers straddling the rim, their bar, and a tail up from the hand.
  // Push and nav: the prior's path from the environment's start, green on success, red on failure.
  if (f.explorer != nullptr) {
    const ExplorerView& ex = *f.explorer;
    DrawPathOverlay(draw, px, ex.path, OutcomeColour(ex.success, ex.rolling ? 120 : 255), 3.0f, true);
    if (ex.grasp) DrawGraspMarker(draw, px, *ex.grasp, IM_COL32(240, 80, 220, 255), 3.0f);
  }
  // The Samples view: K prior policies (thin) and K posterior ones (thick), green on success, red on failure.
  if (f.samples != nullptr) DrawSampleDraws(draw, px, *f.samples, f.show_prior, f.show_posterior);
  // Reset view, frame samples, and a hint.
  ImGui::SetCursorScreenPos(ImVec2(origin.x + 8, origin.y + 8));
  if (ImGui::Button("Reset view")) GoHome();
  if (f.samples_on) {
    ImGui::SameLine();
    frame_samples_clicked_ = ImGui::Button("Frame samples");
  }
  draw->AddText(ImVec2(origin.x + 8, origin.y + h - 20), IM_COL32(220, 220, 220, 200),
                gizmo ? "drag a gizmo handle: move the gripper   left drag: orbit   right drag: pan   wheel: zoom   H: keys"
                      : "left drag: orbit   right drag: pan   wheel: zoom");
  // Taking over: who drives, in the viewport where the user looks.
  const TaskSnapshot* t = f.task;
  if (t != nullptr && (t->policy_running || (t->takeover_step >= 0 && t->recording))) {
    char b[160];
    if (t->policy_running) {
      std::snprintf(b, sizeof b, "the %s drives: decision %d   move the SpaceMouse or a jog key to take over", t->policy_kind.c_str(), t->replay_step);
    } else {
      std::snprintf(b, sizeof b, "you drive, from decision %d: a success is saved as a correction", t->takeover_step);
    }
    draw->AddText(ImGui::GetFont(), ImGui::GetFontSize() * 1.2f, ImVec2(origin.x + 8, origin.y + 36),
                  t->policy_running ? IM_COL32(255, 210, 90, 255) : IM_COL32(120, 230, 255, 255), b);
  }
}

}  // namespace pac
