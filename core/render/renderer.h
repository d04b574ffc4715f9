#pragma once
// The one renderer: OpenGL 3.3 core (entry points through libepoxy), drawing a
// scene's bodies into an offscreen framebuffer from any Camera. It runs in
// whatever context is current (a GLFW window or an EGL context) and must be
// used on that context's thread only.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/render/image.h"
#include "core/scene/camera.h"
#include "core/scene/scene.h"

namespace pac {

struct RenderOptions {
  bool draw_grid = false;      // the viewport's ground grid (never in task images)
  double grid_z_m = 0.0;
  double grid_half_extent_m = 3.0;
  double grid_spacing_m = 0.25;
  Eigen::Vector3f background = Eigen::Vector3f(0.15f, 0.16f, 0.18f);
  Eigen::Vector3f light_dir_W = Eigen::Vector3f(0.25f, 0.15f, 1.0f).normalized();  // towards the light
  std::vector<bool> hidden;  // per body (index = mask id - 1); missing entries are drawn
  // Which images the render writes (the depth always): an observation that
  // reads depth alone, or no body ids, leaves the others as they were, and
  // the rasteriser skips their work. The written ones do not change.
  bool write_colour = true;  // RenderTarget::ReadRgb
  bool write_ids = true;     // RenderTarget::ReadMask
};

// An offscreen framebuffer: RGBA8 colour (a texture the GUI can show), R32UI
// body ids and a 32-bit float depth buffer.
class RenderTarget {
 public:
  RenderTarget();
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  void Resize(int width, int height);  // No-op when the size is unchanged.
  int width() const { return width_; }
  int height() const { return height_; }
  unsigned color_texture() const { return color_; }  // GL texture name, row 0 at the bottom (GL order)
  unsigned framebuffer() const { return fbo_; }

  // Read back the last render; images come out with row 0 at the top.
  void ReadRgb(RgbImage& out) const;
  // Depth along the optical axis in metres, linearised from the z-buffer with
  // the near and far planes it was rendered with; 0 where nothing was drawn.
  void ReadDepth(double near_m, double far_m, DepthImage& out) const;
  void ReadMask(MaskImage& out) const;

 private:
  int width_ = 0;
  int height_ = 0;
  unsigned fbo_ = 0;
  unsigned color_ = 0;
  unsigned ids_ = 0;
  unsigned depth_ = 0;
  mutable std::vector<float> depth_scratch_;
};

class Renderer {
 public:
  Renderer();  // Needs a current OpenGL 3.3 core context; compiles the shaders in assets/shaders.
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads the meshes of what is drawn, replacing what was there; body i
  // gets mask id i + 1. They become the set that Render without one draws.
  void SetBodies(const std::vector<VisualBody>& bodies);
  // SetBodies(SceneVisualBodies(scene)): the bodies, then the robots' links.
  void SetScene(const SceneDesc& scene);
  // Several environments can share one renderer (a rollout worker advances
  // many in lockstep): each uploads its scene once, as a set of its own, and
  // draws it by its handle. The set added last is also the one Render
  // without a handle draws, until SetBodies or another AddScene.
  using BodySet = std::uint64_t;
  BodySet AddScene(const SceneDesc& scene);
  void RemoveBodies(BodySet set);  // its meshes freed; a handle no longer held is ignored
  // Draws the bodies at poses X_WB (one per body, as World::VisualPoses gives
  // them) as seen by `camera` into `target`, resized to the camera's size:
  // those of `set`, or without one the current set.
  void Render(const Camera& camera, const std::vector<Eigen::Isometry3d>& poses, const RenderOptions& options,
              RenderTarget& target);
  void Render(BodySet set, const Camera& camera, const std::vector<Eigen::Isometry3d>& poses, const RenderOptions& options,
              RenderTarget& target);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Everything a camera sees, read back from one render.
struct CameraImages {
  RgbImage rgb;
  DepthImage depth;
  MaskImage mask;
};

// Renders `camera` and reads back RGB, depth and mask into `out`.
void RenderCameraImages(Renderer& renderer, RenderTarget& target, const Camera& camera,
                        const std::vector<Eigen::Isometry3d>& poses, CameraImages& out,
                        const RenderOptions& options = RenderOptions{});

}  // namespace pac
