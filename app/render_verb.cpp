#include <cstdio>
#include <memory>

#include <fstream>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/tasks/nav_task.h"
#include "core/tasks/task.h"
#include "core/util/error.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"
#include "core/util/log.h"
#include "datasets/image_io.h"
#ifndef PACSTUDIO_WITH_STUDIO
#define PACSTUDIO_WITH_STUDIO 1
#endif
#if PACSTUDIO_WITH_STUDIO
#include "ui/window.h"  // --gfx window: a hidden GLFW window's context
#endif

namespace pac {

namespace {

// A task's observation of environment `env`, as the policy would see it.
int RenderTaskObservation(const RenderVerbOptions& o) {
  const auto task = MakeTask(o.task, o.task_options);
  if (o.env < 0) throw UsageError("--env must be a non-negative environment index");
  EnsureWritableDir(o.out_dir);
  EglContext context;
  CameraImages images;
  Renderer renderer;
  const EnvSpec spec = task->Sample(o.seed, o.env);
  auto env = task->Make(spec, &renderer);
  env->RenderObservation(images);
  const Camera camera = env->TaskCamera();
  WriteCameraImages(o.out_dir, images, camera, env->scene());
  // Tasks with a map (nav) also write it from above, with the expert's routes.
  if (auto* nav = dynamic_cast<NavEnvironment*>(env.get())) nav->Route(0);
  RgbImage map;
  const bool has_map = env->DrawMap(map);
  if (has_map) WritePng(std::filesystem::path(o.out_dir) / "map.png", map);
  std::ofstream(std::filesystem::path(o.out_dir) / "env.json") << nlohmann::json{{"task", spec.task}, {"seed", spec.seed},
                                                                                {"index", spec.index}, {"params", spec.params}}
                                                                      .dump(2)
                                                               << "\n";
  const std::filesystem::path dir = std::filesystem::absolute(o.out_dir);
  std::printf("rendered task '%s' environment %lld (seed %llu), %d x %d, into %s\n", o.task.c_str(),
              static_cast<long long>(o.env), static_cast<unsigned long long>(o.seed), camera.width, camera.height,
              dir.c_str());
  for (const char* f : {"rgb.png", "depth.tiff", "depth_mm.png", "mask.png", "camera.json", "env.json"}) {
    std::printf("  %s\n", (dir / f).c_str());
  }
  if (has_map) std::printf("  %s\n", (dir / "map.png").c_str());
  return 0;
}

}  // namespace

int RunRenderVerb(const RenderVerbOptions& o) {
  if (!o.task.empty()) return RenderTaskObservation(o);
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
  std::string gl;
#if PACSTUDIO_WITH_STUDIO
  std::unique_ptr<GlfwWindow> window;
  if (o.gfx != GraphicsMode::kEgl) {
    window = std::make_unique<GlfwWindow>(camera.width, camera.height, "pacstudio render", /*visible=*/false);
    gl = "GLFW window: " + CurrentGlDescription();
  }
#endif
  if (gl.empty()) {
    egl = std::make_unique<EglContext>();
    gl = egl->description();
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
