// lightshafts: a linear float RGB image (radiance, W m^-2 sr^-1 per channel).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lightshafts {

struct ImageRgb {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<float> rgb;  // row-major, row 0 at the top, 3 floats per pixel

  ImageRgb() = default;
  ImageRgb(uint32_t w, uint32_t h) : width(w), height(h), rgb(size_t(w) * h * 3, 0.0f) {}
  float* at(uint32_t x, uint32_t y) { return &rgb[(size_t(y) * width + x) * 3]; }
  const float* at(uint32_t x, uint32_t y) const { return &rgb[(size_t(y) * width + x) * 3]; }
  size_t pixelCount() const { return size_t(width) * height; }
};

}  // namespace lightshafts
