#pragma once
// Images as plain data: row-major, row 0 at the top, channels interleaved.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace pac {

template <typename T, int kChannels>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;  // width * height * kChannels values

  static constexpr int channels = kChannels;
  void Resize(int w, int h) {
    width = w;
    height = h;
    data.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * kChannels);
  }
  T& at(int u, int v, int c = 0) { return data[(static_cast<std::size_t>(v) * width + u) * kChannels + c]; }
  const T& at(int u, int v, int c = 0) const {
    return data[(static_cast<std::size_t>(v) * width + u) * kChannels + c];
  }
};

// Reverses the order of the rows of a row-major buffer (OpenGL reads images
// bottom row first; ours have row 0 at the top).
template <typename T>
void FlipRows(std::vector<T>& data, std::size_t row_values, int height) {
  for (int v = 0; v < height / 2; ++v) {
    auto top = data.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(v) * row_values);
    auto bottom = data.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(height - 1 - v) * row_values);
    std::swap_ranges(top, top + static_cast<std::ptrdiff_t>(row_values), bottom);
  }
}

using RgbImage = Image<std::uint8_t, 3>;
using RgbaImage = Image<std::uint8_t, 4>;
using DepthImage = Image<float, 1>;        // metres along the optical axis; 0 = no surface
using MaskImage = Image<std::uint32_t, 1>;  // body id (scene body index + 1); 0 = no body

}  // namespace pac
