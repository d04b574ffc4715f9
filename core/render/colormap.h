#pragma once
// Depth images as colours, for the studio and for report figures.
#include "core/render/image.h"

namespace pac {

// A perceptually ordered colour map (dark blue -> teal -> yellow) for t in
// [0, 1]; values outside are clamped.
void ColormapRgb(double t, std::uint8_t rgb[3]);

// Colours `depth` between min_m (dark) and max_m (bright) into RGBA; pixels
// with no surface (0) are black. If min_m >= max_m the range of the valid
// pixels is used and written back.
void ColorizeDepth(const DepthImage& depth, double& min_m, double& max_m, RgbaImage& out);

}  // namespace pac
