#include "ui/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pac {
namespace {

struct Theme {
  ImU32 background, frame, grid, text, legend_bg;
};

Theme ThemeColours(PlotTheme t) {
  if (t == PlotTheme::kLight) {
    return {IM_COL32(255, 255, 255, 255), IM_COL32(60, 60, 60, 255), IM_COL32(225, 225, 225, 255), IM_COL32(20, 20, 20, 255),
            IM_COL32(255, 255, 255, 230)};
  }
  return {IM_COL32(28, 30, 34, 255), IM_COL32(150, 150, 155, 255), IM_COL32(55, 58, 64, 255), IM_COL32(220, 220, 220, 255),
          IM_COL32(28, 30, 34, 220)};
}

// The label of a tick: as few decimals as the step needs.
std::string TickLabel(double v, double step) {
  const int decimals = step >= 1.0 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return b;
}

// A category's label, line by line.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out(1);
  for (const char ch : text) {
    if (ch == '\n') {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  return out;
}

std::size_t MostLines(const PlotSpec& s) {
  std::size_t most = 1;
  for (const auto& c : s.x_categories) most = std::max(most, Lines(c).size());
  return most;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

// The data's ranges, with the spec's limits and a margin where the data sets them.
void Ranges(const PlotSpec& s, Range& x, Range& y) {
  for (const auto& series : s.series) {
    for (std::size_t i = 0; i < std::min(series.x.size(), series.y.size()); ++i) {
      if (!std::isfinite(series.y[i])) continue;
      x.Add(series.x[i]);
      y.Add(series.y[i]);
    }
  }
  if (!s.x_categories.empty()) x = {-0.5, static_cast<double>(s.x_categories.size()) - 0.5};
  if (x.empty()) x = {0.0, 1.0};
  if (y.empty()) y = {0.0, 1.0};
  if (x.hi - x.lo < 1e-12) {
    x.lo -= 0.5;
    x.hi += 0.5;
  }
  // A margin on the sides the spec leaves to the data.
  const double lo = s.y_min ? *s.y_min : y.lo, hi = s.y_max ? *s.y_max : y.hi;
  const double pad = hi - lo < 1e-12 ? std::max(0.5 * std::abs(lo), 0.05) : 0.06 * (hi - lo);
  y.lo = lo - (s.y_min ? 0.0 : pad);
  y.hi = hi + (s.y_max ? 0.0 : pad);
  if (s.x_min) x.lo = *s.x_min;
  if (s.x_max) x.hi = *s.x_max;
  if (s.y_min) y.lo = *s.y_min;
  if (s.y_max) y.hi = *s.y_max;
  if (x.hi <= x.lo) x.hi = x.lo + 1.0;
  if (y.hi <= y.lo) y.hi = y.lo + 1.0;
}

struct Axes {
  ImVec2 min, max;  // the plotting area
  Range x, y;
  bool legend_below = false;  // the legend is too wide for the axes' corner: rows under the x label
  float legend_top = 0.0f;
  ImVec2 At(double xv, double yv) const {
    return ImVec2(min.x + static_cast<float>((xv - x.lo) / (x.hi - x.lo)) * (max.x - min.x),
                  max.y - static_cast<float>((yv - y.lo) / (y.hi - y.lo)) * (max.y - min.y));
  }
};

Axes Layout(const PlotSpec& s, ImVec2 min, ImVec2 max, std::vector<double>& xt, std::vector<double>& yt) {
  Axes a;
  Ranges(s, a.x, a.y);
  const float fs = ImGui::GetFontSize();
  yt = NiceTicks(a.y.lo, a.y.hi, std::max(2, static_cast<int>((max.y - min.y) / (3.0f * fs))));
  float label_w = 0.0f;
  const double ystep = yt.size() >= 2 ? yt[1] - yt[0] : 1.0;
  for (const double v : yt) label_w = std::max(label_w, ImGui::CalcTextSize(TickLabel(v, ystep).c_str()).x);
  const float top = (s.title.empty() ? 0.0f : fs + 4.0f) + (s.y_label.empty() ? 0.0f : fs + 2.0f) + fs * 0.5f;
  float bottom = static_cast<float>(MostLines(s)) * (fs + 1.0f) + 5.0f + (s.x_label.empty() ? 0.0f : fs + 2.0f);
  // The legend goes in the axes' top-right corner when it takes at most half their width, else in rows below.
  float legend_w = 0.0f, flow = 0.0f;
  int rows = 1;
  const float entry_gap = 3.0f * fs, avail = max.x - min.x - label_w - 8.0f;
  for (const auto& series : s.series) {
    if (series.label.empty()) continue;
    const float w = ImGui::CalcTextSize(series.label.c_str()).x + 2.0f * fs + 8.0f;
    legend_w = std::max(legend_w, w);
    if (flow > 0.0f && flow + w > avail) {
      ++rows;
      flow = 0.0f;
    }
    flow += w + entry_gap;
  }
  a.legend_below = legend_w > 0.45f * avail;
  if (a.legend_below) {
    a.legend_top = max.y - static_cast<float>(rows) * (fs + 3.0f);
    bottom += static_cast<float>(rows) * (fs + 3.0f) + 2.0f;
  }
  a.min = ImVec2(min.x + label_w + 8.0f, min.y + top);
  a.max = ImVec2(max.x - 0.75f * fs, max.y - bottom);
  if (a.max.x < a.min.x + 10.0f) a.max.x = a.min.x + 10.0f;
  if (a.max.y < a.min.y + 10.0f) a.max.y = a.min.y + 10.0f;
  xt = NiceTicks(a.x.lo, a.x.hi, std::max(2, static_cast<int>((a.max.x - a.min.x) / (4.0f * fs))));
  if (!s.x_categories.empty()) {
    xt.clear();
    for (std::size_t i = 0; i < s.x_categories.size(); ++i) xt.push_back(static_cast<double>(i));
  } else if (s.integer_x) {
    xt.erase(std::remove_if(xt.begin(), xt.end(), [](double v) { return std::abs(v - std::round(v)) > 1e-9; }), xt.end());
  }
  return a;
}

void DashedLine(PlotPainter& d, ImVec2 p, ImVec2 q, ImU32 c, float w) {
  const float len = std::hypot(q.x - p.x, q.y - p.y);
  const float dash = 7.0f, gap = 5.0f;
  for (float t = 0.0f; t < len; t += dash + gap) {
    const float e = std::min(len, t + dash);
    d.Line(ImVec2(p.x + (q.x - p.x) * t / len, p.y + (q.y - p.y) * t / len),
           ImVec2(p.x + (q.x - p.x) * e / len, p.y + (q.y - p.y) * e / len), c, w);
  }
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  target = std::max(1, target);
  // Of 1, 2 or 5 times a power of ten near the range over `target`, the step whose tick count is closest to it.
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  long best = -1;
  for (const double m : {0.5, 1.0, 2.0, 5.0, 10.0}) {
    const double st = m * mag;
    const long count = static_cast<long>(std::floor(hi / st + 1e-9) - std::ceil(lo / st - 1e-9)) + 1;
    const long miss = std::abs(count - target);
    if (best < 0 || miss <= best) {
      best = miss;
      step = st;
    }
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) ticks.push_back(v);
  return ticks;
}

void DrawPlot(PlotPainter& draw, ImVec2 min, ImVec2 max, const PlotSpec& s, PlotTheme theme) {
  const Theme c = ThemeColours(theme);
  const float fs = ImGui::GetFontSize();
  std::vector<double> xt, yt;
  const Axes a = Layout(s, min, max, xt, yt);
  draw.RectFilled(min, max, c.background);
  float row = min.y + 2.0f;
  if (!s.title.empty()) {
    const float w = ImGui::CalcTextSize(s.title.c_str()).x;
    draw.Text(ImVec2(0.5f * (a.min.x + a.max.x - w), row), c.text, s.title);
    row += fs + 4.0f;
  }
  if (!s.y_label.empty()) draw.Text(ImVec2(min.x + 4.0f, row), c.text, s.y_label);
  // Grid and ticks.
  const double ystep = yt.size() >= 2 ? yt[1] - yt[0] : 1.0, xstep = xt.size() >= 2 ? xt[1] - xt[0] : 1.0;
  for (const double v : yt) {
    const ImVec2 p = a.At(a.x.lo, v);
    draw.Line(ImVec2(a.min.x, p.y), ImVec2(a.max.x, p.y), c.grid, 1.0f);
    draw.Line(ImVec2(a.min.x - 4.0f, p.y), ImVec2(a.min.x, p.y), c.frame, 1.0f);
    const std::string t = TickLabel(v, ystep);
    draw.Text(ImVec2(a.min.x - 6.0f - ImGui::CalcTextSize(t.c_str()).x, p.y - 0.5f * fs), c.text, t);
  }
  for (const double v : xt) {
    const ImVec2 p = a.At(v, a.y.lo);
    draw.Line(ImVec2(p.x, a.min.y), ImVec2(p.x, a.max.y), c.grid, 1.0f);
    draw.Line(ImVec2(p.x, a.max.y), ImVec2(p.x, a.max.y + 4.0f), c.frame, 1.0f);
    const std::size_t category = static_cast<std::size_t>(std::lround(v));
    const std::vector<std::string> lines =
        s.x_categories.empty() ? std::vector<std::string>{TickLabel(v, s.integer_x ? std::max(1.0, xstep) : xstep)} : Lines(s.x_categories[category]);
    for (std::size_t l = 0; l < lines.size(); ++l) {
      draw.Text(ImVec2(p.x - 0.5f * ImGui::CalcTextSize(lines[l].c_str()).x, a.max.y + 5.0f + static_cast<float>(l) * (fs + 1.0f)), c.text, lines[l]);
    }
  }
  if (!s.x_label.empty()) {
    const float w = ImGui::CalcTextSize(s.x_label.c_str()).x;
    draw.Text(ImVec2(0.5f * (a.min.x + a.max.x - w), a.max.y + static_cast<float>(MostLines(s)) * (fs + 1.0f) + 5.0f), c.text, s.x_label);
  }
  // The series, clipped to the axes.
  draw.PushClip(a.min, a.max);
  for (const auto& series : s.series) {
    std::vector<ImVec2> run;
    const auto flush = [&] {
      if (run.size() >= 2 && series.connect) {
        if (series.dashed) {
          for (std::size_t i = 1; i < run.size(); ++i) DashedLine(draw, run[i - 1], run[i], series.colour, series.thickness);
        } else {
          draw.Polyline(run, series.colour, series.thickness);
        }
      }
      run.clear();
    };
    const std::size_t n = std::min(series.x.size(), series.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(series.y[i])) {
        flush();
        continue;
      }
      const ImVec2 p = a.At(series.x[i], series.y[i]);
      run.push_back(p);
      if (series.markers || !series.connect || n == 1) draw.CircleFilled(p, series.thickness + 1.5f, series.colour);
    }
    flush();
  }
  draw.PopClip();
  draw.Rect(a.min, a.max, c.frame, 1.0f);
  // Legend: top right inside the axes, or in rows below them.
  const float sample = 2.0f * fs, pad = 4.0f;
  const auto entry = [&](const PlotSeries& series, ImVec2 at) {
    const ImVec2 p(at.x, at.y + 0.5f * fs), q(at.x + sample, at.y + 0.5f * fs);
    if (!series.connect) {
      draw.CircleFilled(ImVec2(0.5f * (p.x + q.x), p.y), series.thickness + 1.5f, series.colour);
    } else if (series.dashed) {
      DashedLine(draw, p, q, series.colour, series.thickness);
    } else {
      draw.Line(p, q, series.colour, series.thickness);
    }
    draw.Text(ImVec2(q.x + 2.0f * pad, at.y), c.text, series.label);
  };
  if (a.legend_below) {
    ImVec2 at(a.min.x, a.legend_top);
    for (const auto& series : s.series) {
      if (series.label.empty()) continue;
      const float w = ImGui::CalcTextSize(series.label.c_str()).x + sample + 2.0f * pad;
      if (at.x > a.min.x && at.x + w > max.x) at = ImVec2(a.min.x, at.y + fs + 3.0f);
      entry(series, at);
      at.x += w + 3.0f * fs;
    }
    return;
  }
  float legend_w = 0.0f;
  int entries = 0;
  for (const auto& series : s.series) {
    if (series.label.empty()) continue;
    legend_w = std::max(legend_w, ImGui::CalcTextSize(series.label.c_str()).x);
    ++entries;
  }
  if (entries == 0) return;
  // The corner of the axes that hides the least of the curves: their points, and points along their
  // segments every eighth (a box in a corner is small: a segment can cross it between two midpoints),
  // with a margin for the markers' radius.
  const float bw = legend_w + sample + 4.0f * pad, bh = static_cast<float>(entries) * (fs + 2.0f) + pad;
  ImVec2 lmin, lmax;
  int least = -1;
  for (const ImVec2 corner : {ImVec2(a.max.x - pad - bw, a.min.y + pad), ImVec2(a.max.x - pad - bw, a.max.y - pad - bh),
                              ImVec2(a.min.x + pad, a.min.y + pad), ImVec2(a.min.x + pad, a.max.y - pad - bh)}) {
    int hidden = 0;
    for (const auto& series : s.series) {
      const std::size_t n = std::min(series.x.size(), series.y.size());
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(series.y[i])) continue;
        const bool segment = i + 1 < n && std::isfinite(series.y[i + 1]);
        for (int k = 0; k < (segment ? 8 : 1); ++k) {
          const double f = k / 8.0;
          const double xv = segment ? series.x[i] + f * (series.x[i + 1] - series.x[i]) : series.x[i];
          const double yv = segment ? series.y[i] + f * (series.y[i + 1] - series.y[i]) : series.y[i];
          const ImVec2 p = a.At(xv, yv);
          const float m = series.thickness + 2.0f;
          hidden += p.x >= corner.x - m && p.x <= corner.x + bw + m && p.y >= corner.y - m && p.y <= corner.y + bh + m ? 1 : 0;
        }
      }
    }
    if (least < 0 || hidden < least) {
      least = hidden;
      lmin = corner;
      lmax = ImVec2(corner.x + bw, corner.y + bh);
    }
  }
  draw.RectFilled(lmin, lmax, c.legend_bg);
  draw.Rect(lmin, lmax, c.grid, 1.0f);
  float y = lmin.y + pad;
  for (const auto& series : s.series) {
    if (series.label.empty()) continue;
    entry(series, ImVec2(lmin.x + pad, y));
    y += fs + 2.0f;
  }
}

namespace {
// Dear ImGui's draw list.
class DrawListPainter : public PlotPainter {
 public:
  explicit DrawListPainter(ImDrawList* d) : d_(d) {}
  void RectFilled(ImVec2 a, ImVec2 b, ImU32 c) override { d_->AddRectFilled(a, b, c); }
  void Rect(ImVec2 a, ImVec2 b, ImU32 c, float w) override { d_->AddRect(a, b, c, 0.0f, 0, w); }
  void Line(ImVec2 a, ImVec2 b, ImU32 c, float w) override { d_->AddLine(a, b, c, w); }
  void Polyline(const std::vector<ImVec2>& p, ImU32 c, float w) override {
    d_->AddPolyline(p.data(), static_cast<int>(p.size()), c, ImDrawFlags_None, w);
  }
  void CircleFilled(ImVec2 p, float r, ImU32 c) override { d_->AddCircleFilled(p, r, c); }
  void Text(ImVec2 at, ImU32 c, const std::string& t) override { d_->AddText(at, c, t.c_str()); }
  void PushClip(ImVec2 a, ImVec2 b) override { d_->PushClipRect(a, b, true); }
  void PopClip() override { d_->PopClipRect(); }

 private:
  ImDrawList* d_;
};

std::string Escape(const std::string& t) {
  std::string out;
  for (const char ch : t) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

// An SVG document's elements, in the draw list's pixels.
class SvgPainter : public PlotPainter {
 public:
  SvgPainter(std::string& out, std::string font_family, float font_pixels) : out_(out), font_(std::move(font_family)), px_(font_pixels) {}
  void RectFilled(ImVec2 a, ImVec2 b, ImU32 c) override {
    Add("<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" %s/>", a.x, a.y, b.x - a.x, b.y - a.y, Fill(c).c_str());
  }
  void Rect(ImVec2 a, ImVec2 b, ImU32 c, float w) override {
    Add("<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" %s/>", a.x + 0.5f, a.y + 0.5f, b.x - a.x - 1.0f,
        b.y - a.y - 1.0f, Stroke(c, w).c_str());
  }
  void Line(ImVec2 a, ImVec2 b, ImU32 c, float w) override {
    Add("<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" %s/>", a.x, a.y, b.x, b.y, Stroke(c, w).c_str());
  }
  void Polyline(const std::vector<ImVec2>& p, ImU32 c, float w) override {
    std::string pts;
    char b[48];
    for (const ImVec2& q : p) {
      std::snprintf(b, sizeof b, "%.2f,%.2f ", q.x, q.y);
      pts += b;
    }
    out_ += "<polyline points=\"" + pts + "\" fill=\"none\" stroke-linejoin=\"round\" " + Stroke(c, w) + "/>\n";
  }
  void CircleFilled(ImVec2 p, float r, ImU32 c) override { Add("<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" %s/>", p.x, p.y, r, Fill(c).c_str()); }
  void Text(ImVec2 at, ImU32 c, const std::string& t) override {
    // ImGui places text by its top; SVG by its baseline: the font's ascent below the top.
    const float ascent = ImGui::GetFont() ? ImGui::GetFont()->Ascent : 0.8f * px_;
    char b[160];
    std::snprintf(b, sizeof b, "<text x=\"%.2f\" y=\"%.2f\" font-family=\"%s\" font-size=\"%.1f\" %s>", at.x, at.y + ascent,
                  font_.c_str(), px_, Fill(c).c_str());
    out_ += b + Escape(t) + "</text>\n";
  }
  void PushClip(ImVec2 a, ImVec2 b) override {
    const int id = ++clips_;
    Add("<clipPath id=\"clip%d\"><rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\"/></clipPath>", id, a.x, a.y, b.x - a.x, b.y - a.y);
    Add("<g clip-path=\"url(#clip%d)\">", id);
  }
  void PopClip() override { out_ += "</g>\n"; }

 private:
  template <typename... A>
  void Add(const char* format, A... args) {
    char b[512];
    std::snprintf(b, sizeof b, format, args...);
    out_ += b;
    out_ += "\n";
  }
  static std::string Colour(ImU32 c, const char* what) {
    char b[96];
    const unsigned r = c & 0xFF, g = (c >> 8) & 0xFF, bl = (c >> 16) & 0xFF, a = (c >> 24) & 0xFF;
    std::snprintf(b, sizeof b, "%s=\"#%02x%02x%02x\"", what, r, g, bl);
    std::string s = b;
    if (a < 255) {
      std::snprintf(b, sizeof b, " %s-opacity=\"%.3f\"", what, a / 255.0);
      s += b;
    }
    return s;
  }
  static std::string Fill(ImU32 c) { return Colour(c, "fill"); }
  static std::string Stroke(ImU32 c, float w) {
    char b[48];
    std::snprintf(b, sizeof b, " stroke-width=\"%.2f\"", w);
    return Colour(c, "stroke") + b;
  }
  std::string& out_;
  std::string font_;
  float px_;
  int clips_ = 0;
};
}  // namespace

void DrawPlot(ImDrawList* draw, ImVec2 min, ImVec2 max, const PlotSpec& s, PlotTheme theme) {
  DrawListPainter p(draw);
  DrawPlot(p, min, max, s, theme);
}

std::string PlotsSvg(const std::vector<PlotSpec>& specs, int width, int height, float inset, PlotTheme theme, const std::string& font_family,
                     float font_pixels) {
  const int total = width * std::max(1, static_cast<int>(specs.size()));
  std::string out;
  char b[256];
  std::snprintf(b, sizeof b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\">\n",
                total, height, total, height);
  out += b;
  SvgPainter painter(out, font_family, font_pixels);
  painter.RectFilled(ImVec2(0, 0), ImVec2(static_cast<float>(total), static_cast<float>(height)), IM_COL32(255, 255, 255, 255));
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const float x0 = static_cast<float>(k) * static_cast<float>(width);
    DrawPlot(painter, ImVec2(x0 + inset, inset), ImVec2(x0 + static_cast<float>(width) - inset, static_cast<float>(height) - inset), specs[k], theme);
  }
  out += "</svg>\n";
  return out;
}

std::string PlotsCsv(const std::vector<PlotSpec>& specs) {
  const auto field = [](const std::string& t) {
    std::string q = "\"";
    for (const char ch : t) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  std::string out = "plot,series,x,y\n";
  char b[96];
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const std::string plot = field(specs[k].title.empty() ? std::to_string(k + 1) : specs[k].title);
    for (const auto& series : specs[k].series) {
      for (std::size_t i = 0; i < std::min(series.x.size(), series.y.size()); ++i) {
        if (std::isfinite(series.y[i])) {
          std::snprintf(b, sizeof b, ",%.17g,%.17g\n", series.x[i], series.y[i]);
        } else {
          std::snprintf(b, sizeof b, ",%.17g,\n", series.x[i]);
        }
        out += plot + "," + field(series.label) + b;
      }
    }
  }
  return out;
}

void PlotWidget(const char* id, const PlotSpec& spec, float height) {
  const ImVec2 min = ImGui::GetCursorScreenPos();
  const float width = std::max(50.0f, ImGui::GetContentRegionAvail().x);
  ImGui::InvisibleButton(id, ImVec2(width, height));
  const ImVec2 max(min.x + width, min.y + height);
  DrawPlot(ImGui::GetWindowDrawList(), min, max, spec);
  if (!ImGui::IsItemHovered()) return;
  // The values at the nearest x of the first series.
  std::vector<double> xt, yt;
  const Axes a = Layout(spec, min, max, xt, yt);
  const float mx = ImGui::GetIO().MousePos.x;
  const double xv = a.x.lo + (mx - a.min.x) / std::max(1.0f, a.max.x - a.min.x) * (a.x.hi - a.x.lo);
  std::string text;
  for (const auto& series : spec.series) {
    std::size_t best = series.x.size();
    for (std::size_t i = 0; i < std::min(series.x.size(), series.y.size()); ++i) {
      if (best == series.x.size() || std::abs(series.x[i] - xv) < std::abs(series.x[best] - xv)) best = i;
    }
    if (best == series.x.size() || !std::isfinite(series.y[best])) continue;
    char line[160];
    std::snprintf(line, sizeof line, "%s%s: %.4g at %s %.4g", text.empty() ? "" : "\n", series.label.c_str(), series.y[best],
                  spec.x_label.c_str(), series.x[best]);
    text += line;
  }
  if (!text.empty()) ImGui::SetTooltip("%s", text.c_str());
}

}  // namespace pac
