// Image error metrics shared by lightshafts-compare and lightshafts-bench (definitions in
// lightshafts-compare --help and docs/accuracy.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "lightshafts/image.h"

namespace lightshafts::tools {

double luminance(const float* rgb);

struct ImageMetrics {
  size_t pixels = 0, masked = 0, nonFinite = 0;
  double maxLuminanceB = 0, cutoff = 0;
  double relativeRmse = 0, meanRelative = 0, p99Relative = 0, maxRelative = 0;
  uint32_t maxX = 0, maxY = 0;
  double psnr = std::numeric_limits<double>::infinity();
  double meanA = 0, meanB = 0;  // means over all finite pixels and channels
  std::vector<double> perPixel;  // relative error per pixel; -1 masked out, NaN where A is not finite
};

// A against the reference B (same size, checked by the caller). Pixels count when the luminance of
// B exceeds threshold x max luminance of B.
ImageMetrics compareImages(const ImageRgb& a, const ImageRgb& b, double threshold);

// Relative RMSE of the n x n-pixel block means of A against B's, over all channels and every whole
// block: sqrt(sum (mean_A - mean_B)^2 / sum mean_B^2). What the eye sees of noise-free structure at
// a coarser scale (an error that alternates pixel by pixel cancels in it).
double blockRelativeRmse(const ImageRgb& a, const ImageRgb& b, uint32_t n);

}  // namespace lightshafts::tools
