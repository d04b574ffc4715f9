#pragma once
// A GLFW window with an OpenGL 3.3 core context, current on the creating
// thread (the GUI thread). RAII: the window and GLFW go when it does.
#include <string>

struct GLFWwindow;

namespace pac {

class GlfwWindow {
 public:
  // Throws GraphicsError (with the suggestion of --gfx egl) when no window
  // can be opened, e.g. without a display.
  GlfwWindow(int width, int height, const std::string& title, bool visible);
  ~GlfwWindow();
  GlfwWindow(const GlfwWindow&) = delete;
  GlfwWindow& operator=(const GlfwWindow&) = delete;

  GLFWwindow* get() const { return window_; }
  void MakeCurrent();
  bool ShouldClose() const;
  void FramebufferSize(int& width, int& height) const;

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace pac
