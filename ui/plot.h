#pragma once
// Line plots with axes, ticks, axis labels with units, and a legend, drawn
// with Dear ImGui's draw list. The studio's panels draw them live
// (PlotWidget); the reports render the very same plots offscreen into PNG
// files (ui/figures.h).
#include <imgui.h>

#include <optional>
#include <string>
#include <vector>

namespace pac {

struct PlotSeries {
  std::string label;          // in the legend
  std::vector<double> x, y;   // equal sizes; a non-finite y is a gap
  ImU32 colour = IM_COL32(90, 160, 240, 255);
  float thickness = 2.0f;
  bool dashed = false;        // a reference level (a final bound)
  bool markers = false;       // a dot at every point
  bool connect = true;        // false: the dots alone, no line between them (points of categories)
};

struct PlotSpec {
  std::string title;
  std::string x_label, y_label;          // with their units: "NES epoch", "success rate (fraction)"
  std::vector<PlotSeries> series;
  std::optional<double> y_min, y_max;    // default: the data's range, padded
  std::optional<double> x_min, x_max;
  bool integer_x = false;                // ticks only at whole numbers (epochs)
  // Non-empty: x is a category axis, category i at x = i, its tick labelled
  // with the name (lines split at '\n', centred under the tick); x spans
  // -0.5 to K - 0.5 unless x_min and x_max say otherwise.
  std::vector<std::string> x_categories;
};

enum class PlotTheme { kDark, kLight };  // the studio's panels; the reports' white figures

// At most about `target` round tick values (1, 2 or 5 times a power of ten) in [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int target);

// What a plot is drawn with: Dear ImGui's draw list (the studio, the PNG
// figures) or an SVG document (the figures' vector copies). Text is placed
// by its top-left corner and measured with the current ImGui font.
class PlotPainter {
 public:
  virtual ~PlotPainter() = default;
  virtual void RectFilled(ImVec2 min, ImVec2 max, ImU32 colour) = 0;
  virtual void Rect(ImVec2 min, ImVec2 max, ImU32 colour, float thickness) = 0;
  virtual void Line(ImVec2 a, ImVec2 b, ImU32 colour, float thickness) = 0;
  virtual void Polyline(const std::vector<ImVec2>& points, ImU32 colour, float thickness) = 0;
  virtual void CircleFilled(ImVec2 centre, float radius, ImU32 colour) = 0;
  virtual void Text(ImVec2 top_left, ImU32 colour, const std::string& text) = 0;
  virtual void PushClip(ImVec2 min, ImVec2 max) = 0;
  virtual void PopClip() = 0;
};

// Draws the plot into the rectangle [min, max] (frame, grid, ticks, labels,
// the series clipped to the axes, the legend in the corner that hides least).
void DrawPlot(PlotPainter& painter, ImVec2 min, ImVec2 max, const PlotSpec& spec, PlotTheme theme = PlotTheme::kDark);
void DrawPlot(ImDrawList* draw, ImVec2 min, ImVec2 max, const PlotSpec& spec, PlotTheme theme = PlotTheme::kDark);

// Plots side by side, each a `width` x `height` panel inset by `inset`
// pixels, as one SVG document on a white page, drawn by DrawPlot (so it
// matches the PNG the same call draws). Call it inside an ImGui frame whose
// font is the one named: the text is measured with it.
std::string PlotsSvg(const std::vector<PlotSpec>& specs, int width, int height, float inset, PlotTheme theme,
                     const std::string& font_family, float font_pixels);
// Every series' points as CSV, one row each: plot (title, or its index), series (label), x, y; an empty y is a gap.
std::string PlotsCsv(const std::vector<PlotSpec>& specs);

// The current window's full width by `height` pixels; hovering shows each
// series' value at the nearest x.
void PlotWidget(const char* id, const PlotSpec& spec, float height);

// The plot colours the studio and the reports share.
namespace plot_colour {
inline constexpr ImU32 kBlue = IM_COL32(66, 135, 245, 255);
inline constexpr ImU32 kOrange = IM_COL32(245, 145, 40, 255);
inline constexpr ImU32 kGreen = IM_COL32(40, 175, 80, 255);
inline constexpr ImU32 kPurple = IM_COL32(160, 90, 220, 255);
inline constexpr ImU32 kRed = IM_COL32(225, 60, 50, 255);
}  // namespace plot_colour

}  // namespace pac
