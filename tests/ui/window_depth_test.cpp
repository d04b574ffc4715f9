// A GLFW window's context (GLX under Xvfb) and an EGL context give the same images.
#include <gtest/gtest.h>

#include <thread>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/sim/world.h"
#include "ui/window.h"

namespace pac {
namespace {

CameraImages RenderIn(const SceneDesc& scene, const Camera& camera, const std::vector<Eigen::Isometry3d>& poses) {
  Renderer r;
  r.SetScene(scene);
  RenderTarget t;
  CameraImages im;
  RenderCameraImages(r, t, camera, poses, im);
  return im;
}

TEST(WindowDepthTest, WindowAndEglContextsGiveTheSameDepth) {
  ASSERT_TRUE(DisplayAvailable()) << "run under Xvfb (tests/with_xvfb.sh)";
  SceneDesc scene = LoadScene("tabletop");
  World world(scene);
  world.Step(60);
  const auto poses = world.VisualPoses();
  for (const auto& [w, h] : {std::pair{150, 150}, std::pair{640, 480}}) {
    Camera cam = scene.GetCamera(kTaskCamera);
    cam.width = w;
    cam.height = h;
    CameraImages window_images, egl_images;
    {
      GlfwWindow window(320, 240, "depth test", /*visible=*/false);
      window_images = RenderIn(scene, cam, poses);
    }
    // The EGL context on its own thread, as a rollout worker would make it.
    std::thread([&] {
      EglContext egl;
      egl_images = RenderIn(scene, cam, poses);
    }).join();
    ASSERT_EQ(window_images.depth.data.size(), egl_images.depth.data.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < egl_images.depth.data.size(); ++i) {
      worst = std::max(worst, static_cast<double>(std::abs(window_images.depth.data[i] - egl_images.depth.data[i])));
    }
    EXPECT_LT(worst, 1e-6) << w << " x " << h;
    EXPECT_EQ(window_images.mask.data, egl_images.mask.data) << w << " x " << h;
    EXPECT_GT(egl_images.depth.at(w / 2, h / 2), 0.6f);
  }
}

}  // namespace
}  // namespace pac
