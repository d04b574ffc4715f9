#include "ui/frame_loop.h"
#include "ui/figures.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "core/render/renderer.h"
#include "core/util/log.h"
#include "datasets/image_io.h"
#include "ui/drawn_frame.h"
#include "ui/window.h"

namespace pac {

namespace {
long long idle_frames = 0;  // IdleFrameCount
}  // namespace

long long IdleFrameCount() { return idle_frames; }

std::vector<int>& PressedKeys() {
  static std::vector<int> keys;
  return keys;
}

namespace {

void QueueKey(GLFWwindow* /*window*/, int key, int /*scancode*/, int action, int /*mods*/) {
  if (action == GLFW_PRESS || action == GLFW_REPEAT) PressedKeys().push_back(key);
}

// Reads the bound framebuffer (colour attachment 0 or the back buffer) into a PNG, row 0 at the top.
void SaveFramebufferPng(int width, int height, const std::string& path) {
  RgbaImage image;
  image.Resize(width, height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.data.data());
  FlipRows(image.data, static_cast<std::size_t>(width) * 4, height);
  for (std::size_t i = 3; i < image.data.size(); i += 4) image.data[i] = 255;
  const std::filesystem::path p(path);
  if (p.has_parent_path()) EnsureWritableDir(p.parent_path());
  WritePng(p, image);
  LogInfo("screenshot saved to " + p.string());
}

void SetupImGuiStyle() {
  ImGui::StyleColorsDark();
  ImGuiStyle& s = ImGui::GetStyle();
  s.WindowRounding = 0.0f;
  s.FrameRounding = 3.0f;
  s.WindowBorderSize = 1.0f;
  // One title colour for every panel, focused or not: the studio is tiled.
  const ImVec4 title(0.16f, 0.29f, 0.48f, 1.0f);
  s.Colors[ImGuiCol_TitleBg] = title;
  s.Colors[ImGuiCol_TitleBgActive] = title;
  s.Colors[ImGuiCol_TitleBgCollapsed] = title;
}

// Where the frames go. Made after ImGui's context, gone before it.
class Surface {
 public:
  virtual ~Surface() = default;
  virtual std::string description() const = 0;
  virtual bool closed() const = 0;
  // Input and the backends' new frame; ImGui's display size set. `idle`:
  // nothing shown has changed lately, so the frame may wait for input (up
  // to kIdleFrameS).
  virtual void BeginFrame(bool idle) = 0;
  // Draws ImGui's data into the surface; `screenshot` non-empty: saves it as PNG.
  virtual void EndFrame(const std::string& screenshot) = 0;
};

class WindowSurface : public Surface {
 public:
  WindowSurface(int width, int height) : window_(width, height, "pacstudio", /*visible=*/true) {
    glfwSwapInterval(1);
    glfwSetKeyCallback(window_.get(), QueueKey);  // ImGui's callback (installed next) calls it too
    ImGui_ImplGlfw_InitForOpenGL(window_.get(), true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    description_ = "GLFW window: " + CurrentGlDescription();
  }
  ~WindowSurface() override {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
  }
  std::string description() const override { return description_; }
  bool closed() const override { return window_.ShouldClose(); }
  void BeginFrame(bool idle) override {
    if (idle) {
      ++idle_frames;
      glfwWaitEventsTimeout(kIdleFrameS);
    } else {
      glfwPollEvents();
    }
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
  }
  void EndFrame(const std::string& screenshot) override {
    int fb_w = 0, fb_h = 0;
    window_.FramebufferSize(fb_w, fb_h);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fb_w, fb_h);
    glClearColor(0.1f, 0.1f, 0.11f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!screenshot.empty()) {
      glReadBuffer(GL_BACK);
      SaveFramebufferPng(fb_w, fb_h, screenshot);
    }
    glfwSwapBuffers(window_.get());
    PaceFrame();
  }

 private:
  // At most 60 frames a second. With vsync, the swap has already waited for
  // the display and this waits no more; where a driver does not honour the
  // swap interval, frames would come as fast as the CPU draws them and take
  // the cores the simulation, the training and the rollouts run on.
  void PaceFrame() {
    constexpr auto kFrame = std::chrono::microseconds(16667);
    const auto now = std::chrono::steady_clock::now();
    if (next_frame_ > now) std::this_thread::sleep_until(next_frame_);
    // A frame that took longer than its share does not make the next ones hurry.
    next_frame_ = std::max(next_frame_, now) + kFrame;
  }

  GlfwWindow window_;
  std::string description_;
  std::chrono::steady_clock::time_point next_frame_{};
};

class OffscreenSurface : public Surface {
 public:
  OffscreenSurface(int width, int height) : width_(width), height_(height) {
    ImGui::GetIO().DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
    ImGui_ImplOpenGL3_Init("#version 330 core");
    screen_.Resize(width, height);
  }
  ~OffscreenSurface() override { ImGui_ImplOpenGL3_Shutdown(); }
  std::string description() const override { return context_.description(); }
  bool closed() const override { return false; }
  void BeginFrame(bool /*idle*/) override {
    // Let the simulation thread advance between frames as it would at 60 Hz.
    if (started_) std::this_thread::sleep_for(std::chrono::milliseconds(16));
    started_ = true;
    ImGui::GetIO().DeltaTime = 1.0f / 60.0f;
    ImGui_ImplOpenGL3_NewFrame();
  }
  void EndFrame(const std::string& screenshot) override {
    RenderImGuiInto(screen_, 0.1f, 0.1f, 0.11f);
    if (!screenshot.empty()) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, screen_.framebuffer());
      glReadBuffer(GL_COLOR_ATTACHMENT0);
      SaveFramebufferPng(width_, height_, screenshot);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

 private:
  EglContext context_;  // first: the backend and the target need it current
  int width_, height_;
  RenderTarget screen_;
  bool started_ = false;
};

// Frames drawn the same before the window waits for input: ImGui settles
// what an event changed (hover, a released button) over a frame or two.
constexpr int kSameFramesBeforeIdle = 3;

}  // namespace

int RunFrameLoop(const FrameLoopOptions& o, const std::function<std::unique_ptr<FrameClient>(const std::string&)>& make) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  SetupImGuiStyle();
  int exit_code = 0;
  try {
    std::unique_ptr<Surface> surface;
    if (o.gfx == GraphicsMode::kWindow) {
      surface = std::make_unique<WindowSurface>(o.width, o.height);
    } else {
      surface = std::make_unique<OffscreenSurface>(o.width, o.height);
    }
    {
      const std::unique_ptr<FrameClient> client = make(surface->description());
      const auto t0 = std::chrono::steady_clock::now();
      DrawnFrame drawn;
      int same_frames = 0;
      for (int frame = 1; !surface->closed() && !client->quit_requested(); ++frame) {
        surface->BeginFrame(same_frames >= kSameFramesBeforeIdle && !client->live());
        ImGui::NewFrame();
        const ImVec2 display = ImGui::GetIO().DisplaySize;
        client->Frame(display.x, display.y);
        ImGui::Render();
        same_frames = drawn.Same(*ImGui::GetDrawData()) ? same_frames + 1 : 0;
        const bool out_of_time = o.quit_after_s > 0 && std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(o.quit_after_s);
        if (out_of_time && o.awaits_log && !client->quit_when_ready()) {
          std::fprintf(stderr, "pacstudio: error: gui: '%s' was not logged within --quit-after %g s\n", client->quit_when_awaited().c_str(), o.quit_after_s);
          exit_code = 1;
        }
        const bool last = (o.frames > 0 && frame >= o.frames) || out_of_time || client->quit_when_ready();
        surface->EndFrame(last ? o.screenshot : std::string());
        if (last) break;
      }
    }  // the client's GL resources go while the context is current
  } catch (...) {
    ImGui::DestroyContext();
    throw;
  }
  ImGui::DestroyContext();
  return exit_code;
}

}  // namespace pac
