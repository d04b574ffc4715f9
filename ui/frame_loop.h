#pragma once
// The studio's frame loop, one for both of its surfaces: a GLFW window
// (input, vsync, at most 60 frames a second) or an EGL context's offscreen framebuffer (no input, a
// frame every 16 ms, for screenshots on machines without a display). Each
// frame: the surface's input and the backends' new frame, the client builds
// the frame's panels, ImGui renders into the surface; the last frame's
// picture is saved as PNG when asked. It stops when the window closes, the
// client asks, after `frames` frames, after `quit_after_s`, or a few frames
// after the client's awaited log lines were seen.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/render/gl_context.h"

namespace pac {

// What the loop drives: the studio (ui/studio.cpp).
class FrameClient {
 public:
  virtual ~FrameClient() = default;
  // Builds one frame's panels (between ImGui::NewFrame and ImGui::Render).
  virtual void Frame(float width, float height) = 0;
  virtual bool quit_requested() const = 0;   // Ctrl+Q
  virtual bool quit_when_ready() const = 0;  // the awaited log lines were seen and drawn
  virtual std::string quit_when_awaited() const = 0;
};

struct FrameLoopOptions {
  GraphicsMode gfx = GraphicsMode::kWindow;
  int width = 1280, height = 800;
  int frames = 0;            // > 0: stop after this many
  double quit_after_s = 0.0; // > 0: stop then (exit 1 when log lines were awaited and not seen)
  bool awaits_log = false;   // the client waits for log lines (--quit-when-logged)
  std::string screenshot;    // non-empty: the last frame as PNG
};

// Creates ImGui and the surface, makes the client with the surface's GL
// description, runs the frames and tears down in order; returns the exit code.
int RunFrameLoop(const FrameLoopOptions& options, const std::function<std::unique_ptr<FrameClient>(const std::string& gl_description)>& make);

// Key presses and repeats as GLFW reports them this frame, in order (GUI
// thread; none offscreen): ImGui sees only each frame's key state and misses
// taps between frames.
std::vector<int>& PressedKeys();

}  // namespace pac
