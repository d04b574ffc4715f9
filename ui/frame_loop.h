#pragma once
// The studio's frame loop, one for both of its surfaces: a GLFW window
// (input, vsync, at most 60 frames a second; 10 while nothing it shows
// changes) or an EGL context's offscreen framebuffer (no input, a frame
// every 16 ms, for screenshots on machines without a display). Each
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
  // The frames must come at the display's rate even when what ImGui draws
  // stays the same: a 3D view was rendered again (a texture changed), a
  // device is read each frame, the client counts frames towards quitting.
  // Otherwise, once the drawing has stayed the same for a few frames, the
  // window waits for input up to kIdleFrameS between frames.
  virtual bool live() const = 0;
};

// A window whose drawing has not changed draws at least this often (s): a
// background job's progress shows within it. Idle, the studio then draws 10
// frames a second instead of 60 (under llvmpipe each costs CPU the jobs need).
inline constexpr double kIdleFrameS = 0.1;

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

// The window's frames so far that waited for input because nothing they
// showed was changing (GUI thread; none offscreen).
long long IdleFrameCount();

}  // namespace pac
