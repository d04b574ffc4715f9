#pragma once
// Graphics contexts. The renderer runs in whatever OpenGL 3.3 core context is
// current: a GLFW window's (ui/) or an EGL context with no display (here).
#include <memory>
#include <string>

namespace pac {

// How the program gets its OpenGL context; parsed once from --gfx.
enum class GraphicsMode { kWindow, kEgl };

GraphicsMode ParseGraphicsMode(const std::string& s);  // "window" | "egl"; throws UsageError
const char* GraphicsModeName(GraphicsMode mode);
// True when an X11 or Wayland display is named in the environment.
bool DisplayAvailable();
// kWindow when a display is available, else kEgl.
GraphicsMode DefaultGraphicsMode();

// An OpenGL 3.3 core context with no window, made current on the creating
// thread. Platform: the EGL device PACSTUDIO_EGL_DEVICE (an index) names if set,
// else an NVIDIA GPU's EGL device (EGL_NV_device_cuda) if one initialises,
// else Mesa's surfaceless platform, else the first EGL device. Any thread may
// create its own. Throws GraphicsError with a remedy if no context can be made.
class EglContext {
 public:
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void MakeCurrent();
  void ReleaseCurrent();
  // "EGL <platform>: <GL vendor> <GL renderer>, OpenGL <version>".
  const std::string& description() const { return description_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string description_;
};

// "<vendor> <renderer>, OpenGL <version>" of the current context.
std::string CurrentGlDescription();

}  // namespace pac
