#pragma once
// Figures drawn offscreen and saved as PNG: one EGL context and one Dear
// ImGui context of its own, the studio's plotting and overlay code, a white
// theme and a larger font. The reports (ui/report.h) draw with it; any
// thread may own one, on machines with no display.
#include <imgui.h>

#include <filesystem>
#include <functional>
#include <memory>

#include "ui/plot.h"

namespace pac {

class Renderer;
class RenderTarget;

// ImGui's rendered frame drawn into `target`'s colour attachment over a
// clear of (r, g, b), its framebuffer left bound (to read back): the
// figures and the offscreen studio's frames (ui/frame_loop.h).
void RenderImGuiInto(const RenderTarget& target, float r, float g, float b);

class FigureCanvas {
 public:
  FigureCanvas();  // Throws GraphicsError when no EGL context can be made.
  ~FigureCanvas();
  FigureCanvas(const FigureCanvas&) = delete;
  FigureCanvas& operator=(const FigureCanvas&) = delete;

  // One frame of width x height pixels: `draw` fills it through the draw list
  // (white background, origin top left); then it is written to `png`, and
  // beside it NAME.svg, the PNG embedded (a picture has no vectors).
  void Save(const std::filesystem::path& png, int width, int height, const std::function<void(ImDrawList*, ImVec2)>& draw);
  // A plot alone, in the light theme.
  void SavePlot(const std::filesystem::path& png, int width, int height, const PlotSpec& spec);
  // Plots side by side, each a `width` x `height` panel; beside the PNG,
  // NAME.svg (the same plots as vectors) and NAME.csv (every curve's points:
  // plot, series, x, y) for redrawing them elsewhere.
  void SavePlots(const std::filesystem::path& png, int width, int height, const std::vector<PlotSpec>& specs);
  // A renderer in this canvas's context (scene images to draw into figures).
  Renderer& renderer();

 private:
  void Draw(const std::filesystem::path& png, int width, int height, const std::function<void(ImDrawList*, ImVec2)>& draw);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pac
