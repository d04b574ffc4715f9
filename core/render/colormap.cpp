#include "core/render/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pac {

void ColormapRgb(double t, std::uint8_t rgb[3]) {
  // Control points sampled by eye along a viridis-like ramp.
  static constexpr std::array<std::array<double, 3>, 6> kStops{{{0.27, 0.00, 0.33},
                                                                {0.23, 0.32, 0.55},
                                                                {0.13, 0.57, 0.55},
                                                                {0.37, 0.79, 0.38},
                                                                {0.80, 0.88, 0.15},
                                                                {0.99, 0.91, 0.14}}};
  t = std::clamp(t, 0.0, 1.0) * (kStops.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  for (int c = 0; c < 3; ++c) {
    const double v = (1.0 - f) * kStops[i][static_cast<std::size_t>(c)] + f * kStops[i + 1][static_cast<std::size_t>(c)];
    rgb[c] = static_cast<std::uint8_t>(std::lround(255.0 * v));
  }
}

void ColorizeDepth(const DepthImage& depth, double& min_m, double& max_m, RgbaImage& out) {
  if (!(min_m < max_m)) {
    min_m = std::numeric_limits<double>::infinity();
    max_m = -std::numeric_limits<double>::infinity();
    for (const float d : depth.data) {
      if (d > 0.0f) {
        min_m = std::min(min_m, static_cast<double>(d));
        max_m = std::max(max_m, static_cast<double>(d));
      }
    }
    if (!(min_m < max_m)) {
      min_m = std::isfinite(min_m) ? min_m : 0.0;
      max_m = min_m + 1e-3;
    }
  }
  out.Resize(depth.width, depth.height);
  for (std::size_t i = 0; i < depth.data.size(); ++i) {
    std::uint8_t* px = &out.data[4 * i];
    const float d = depth.data[i];
    if (d <= 0.0f) {
      px[0] = px[1] = px[2] = 0;
    } else {
      // Near is bright, far is dark, as depth cameras are usually shown.
      ColormapRgb(1.0 - (d - min_m) / (max_m - min_m), px);
    }
    px[3] = 255;
  }
}

}  // namespace pac
