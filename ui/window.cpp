#include "ui/window.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <mutex>

#include "core/util/error.h"

namespace pac {
namespace {
std::mutex g_error_mu;
std::string g_last_error;  // guarded by g_error_mu

void OnGlfwError(int code, const char* description) {
  std::lock_guard lock(g_error_mu);
  g_last_error = std::string(description) + " (GLFW error " + std::to_string(code) + ")";
}

std::string LastError() {
  std::lock_guard lock(g_error_mu);
  return g_last_error.empty() ? "unknown GLFW error" : g_last_error;
}
}  // namespace

GlfwWindow::GlfwWindow(int width, int height, const std::string& title, bool visible) {
  glfwSetErrorCallback(OnGlfwError);
  if (glfwInit() != GLFW_TRUE) {
    throw GraphicsError("cannot open a window: " + LastError() + "; use --gfx egl to render without a display");
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SAMPLES, 0);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (window_ == nullptr) {
    const std::string err = LastError();
    glfwTerminate();
    throw GraphicsError("cannot open a " + std::to_string(width) + " x " + std::to_string(height) +
                        " OpenGL 3.3 window: " + err + "; use --gfx egl to render without a display");
  }
  MakeCurrent();
}

GlfwWindow::~GlfwWindow() {
  glfwDestroyWindow(window_);
  glfwTerminate();
}

void GlfwWindow::MakeCurrent() { glfwMakeContextCurrent(window_); }

bool GlfwWindow::ShouldClose() const { return glfwWindowShouldClose(window_) == GLFW_TRUE; }

void GlfwWindow::FramebufferSize(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }

}  // namespace pac
