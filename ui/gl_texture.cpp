#include "ui/gl_texture.h"

#include "core/render/colormap.h"

namespace pac {

RgbaImage ToRgba(const RgbImage& rgb) {
  RgbaImage out;
  out.Resize(rgb.width, rgb.height);
  for (std::size_t i = 0; i < rgb.data.size() / 3; ++i) {
    for (std::size_t k = 0; k < 3; ++k) out.data[4 * i + k] = rgb.data[3 * i + k];
    out.data[4 * i + 3] = 255;
  }
  return out;
}

RgbaImage ToRgba(const DepthImage& depth) {
  RgbaImage out;
  double lo = 0.0, hi = 0.0;
  ColorizeDepth(depth, lo, hi, out);
  return out;
}

}  // namespace pac
