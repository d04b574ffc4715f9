#include <cstdio>
#include <memory>

#include "app/verbs.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"
#include "core/util/log.h"
#include "datasets/image_io.h"
#include "ui/window.h"

namespace pac {

int RunRenderVerb(const RenderVerbOptions& o) {
  SceneDesc scene = LoadScene(o.scene);
  Camera camera = scene.GetCamera(o.camera);
  if (o.width) camera.width = *o.width;
  if (o.height) camera.height = *o.height;
  camera.Validate();
  // Check the output folder before any work, so a bad path fails at once.
  EnsureWritableDir(o.out_dir);

  World world(scene);
  world.Step(o.steps);
  const auto poses = world.VisualPoses();

  // The context lives for the whole render; the window one stays hidden.
  std::unique_ptr<EglContext> egl;
  std::unique_ptr<GlfwWindow> window;
  std::string gl;
  if (o.gfx == GraphicsMode::kEgl) {
    egl = std::make_unique<EglContext>();
    gl = egl->description();
  } else {
    window = std::make_unique<GlfwWindow>(camera.width, camera.height, "pacstudio render", /*visible=*/false);
    gl = "GLFW window: " + CurrentGlDescription();
  }
  LogInfo("rendering '" + scene.name + "' camera '" + o.camera + "' with " + gl);
  CameraImages images;
  {
    Renderer renderer;
    renderer.SetScene(scene);
    RenderTarget target;
    RenderCameraImages(renderer, target, camera, poses, images);
  }
  WriteCameraImages(o.out_dir, images, camera, scene);
  const std::filesystem::path dir = std::filesystem::absolute(o.out_dir);
  std::printf("rendered scene '%s', camera '%s' (%d x %d) at t = %.4f s into %s\n", scene.name.c_str(),
              o.camera.c_str(), camera.width, camera.height, world.time_s(), dir.c_str());
  for (const char* f : {"rgb.png", "depth.tiff", "depth_mm.png", "mask.png", "camera.json"}) {
    std::printf("  %s\n", (dir / f).c_str());
  }
  return 0;
}

}  // namespace pac
