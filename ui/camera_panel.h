#pragma once
// The Camera panel (GUI thread): what the policy sees. Each frame it renders
// the task camera's images (colour, depth, mask) from the frame's poses with
// the studio's renderer, and shows RGB and colour-mapped depth with a
// readout under the mouse (depth, body), a nav task's top-down map, and,
// while a demo replays, the observation stored in the file beside the one
// drawn now.
#include <imgui.h>

#include <Eigen/Geometry>
#include <vector>

#include "core/render/image.h"
#include "core/render/renderer.h"
#include "core/scene/camera.h"
#include "core/tasks/episode.h"
#include "ui/gl_texture.h"
#include "ui/redraw_key.h"

namespace pac {

// What the panel draws this frame.
struct CameraView {
  Camera camera;                                  // the task camera now
  const std::vector<Eigen::Isometry3d>* poses = nullptr;  // the bodies' poses of the snapshot
  RenderOptions options;                          // how the observation is drawn (bodies out of view)
  const std::vector<VisualBody>* bodies = nullptr;  // names for the readout (mask ids - 1)
  std::uint64_t bodies_version = 0;               // raised with each new scene the renderer draws
  const RgbImage* map = nullptr;                  // a nav task's map; null for none
  const DemoRecord* replay = nullptr;             // the demo replaying; null for none
  int replay_step = 0;                            // its actions done so far
};

class CameraPanel {
 public:
  void Draw(ImVec2 pos, ImVec2 size, Renderer& renderer, const CameraView& view);
  // The images drawn last frame (the latent explorer decodes their depth).
  const CameraImages& images() const { return images_; }
  // The last Draw rendered the images again (changed textures, which ImGui's draw data does not show).
  bool redrew() const { return redrew_; }

 private:
  RenderTarget target_;
  RedrawKey drawn_;  // what target_ and images_ show
  CameraImages images_;
  RgbaImage depth_rgba_, map_rgba_;
  GlTexture depth_texture_, map_texture_, stored_texture_;
  double depth_min_ = 0.0, depth_max_ = 0.0;
  int hover_u_ = -1, hover_v_ = -1;
  bool replay_compared_logged_ = false;
  bool redrew_ = false;
};

}  // namespace pac
