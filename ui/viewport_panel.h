#pragma once
// The Viewport (GUI thread): the 3D view of the scene or the task's
// environment, rendered each frame from the snapshot's poses into its own
// target. Mouse: left drag orbits, right or middle drag pans, the wheel
// zooms; in an arm task the end effector's gizmo handles command a twist
// while dragged. Over the picture: the latent explorer's path or grasp, the
// Samples view's draws, who drives during a takeover, and the buttons to
// reset the view and frame the samples. Free, follow (behind the robot) and
// top views (nav).
#include <imgui.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/learn/posterior.h"
#include "core/render/renderer.h"
#include "core/scene/scene.h"
#include "core/sim/sim_runner.h"
#include "core/tasks/task_runner.h"
#include "ui/orbit_camera.h"
#include "ui/redraw_key.h"
#include "ui/prior_panel.h"

namespace pac {

enum class ViewMode { kFree, kFollow, kTop };

// What the viewport draws this frame.
struct ViewportFrame {
  const SceneDesc* scene = nullptr;
  const SimSnapshot* sim = nullptr;
  const TaskSnapshot* task = nullptr;   // task mode; null for a scene
  const ExplorerView* explorer = nullptr;  // the latent explorer's decision (empty when off)
  const std::vector<SampleDraw>* samples = nullptr;  // the Samples view's draws
  bool show_prior = true, show_posterior = true, samples_on = false;
  std::uint64_t bodies_version = 0;  // raised with each new scene the renderer draws
};

class ViewportPanel {
 public:
  // Draws the panel at (pos, size) with `renderer` (whose bodies are the scene's).
  void Draw(ImVec2 pos, ImVec2 size, Renderer& renderer, const ViewportFrame& frame);

  // Frames `v` (the task's Samples viewpoint) in the free view.
  void Frame(const Viewpoint& v);
  // The whole room from above at an angle (nav).
  void RoomView();
  // Looks at `target` from the default orbit (a new arm task).
  void DefaultView();
  // The current view becomes the one Home and "Reset view" return to.
  void SetHome() { home_ = orbit_; }
  void GoHome() { orbit_ = home_; }
  void LookAt(const Eigen::Vector3d& target) { orbit_.target = target; }

  ViewMode& mode() { return mode_; }
  // The twist the gizmo's drag commands this frame (m/s, world frame), then zero.
  Eigen::Vector3d TakeGizmoTwist();
  // Where the view looks, in the horizontal plane (rad from +x): the arm's
  // command in the viewer's frame.
  double Heading() const;
  // "Frame samples" was clicked this frame.
  bool frame_samples_clicked() const { return frame_samples_clicked_; }
  // The picture's top-left corner on screen, last frame (overlays of others).
  ImVec2 origin() const { return origin_; }
  // The last Draw rendered the picture again (a changed texture, which ImGui's draw data does not show).
  bool redrew() const { return redrew_; }

 private:
  int RobotBody(const SceneDesc& scene) const;
  void FollowOrTop(const ViewportFrame& frame);
  void Overlays(ImDrawList* draw, const Camera& view, const ViewportFrame& frame, bool gizmo, float h);

  OrbitCamera orbit_, home_;
  ViewMode mode_ = ViewMode::kFree;
  std::optional<int> gizmo_axis_;  // the handle being dragged
  Eigen::Vector3d gizmo_twist_ = Eigen::Vector3d::Zero();
  RenderTarget target_;
  RedrawKey drawn_;  // what target_ shows
  ImVec2 origin_{0, 0};
  bool frame_samples_clicked_ = false;
  bool redrew_ = false;
};

}  // namespace pac
