// Relative-error statistics between an image and its expected values (luminance-free: per channel).
#pragma once

#include <string>

#include "lightshafts/image.h"

namespace lightshafts::testing {

struct ErrorStats {
  double median = 0, p99 = 0, max = 0, relRmse = 0;
  size_t pixels = 0;        // pixels above the threshold
  size_t worstX = 0, worstY = 0;
  double meanA = 0, meanB = 0;  // image means over all pixels and channels
  std::string describe() const;
};

// Per-pixel relative error = max over channels of |a - b| / b for channels with b above
// threshold * max(b); pixels whose every channel is below that are skipped.
ErrorStats compareImages(const ImageRgb& a, const ImageRgb& expected, double threshold = 0.01);
bool allFinite(const ImageRgb& img);
bool allNonNegative(const ImageRgb& img);
double imageMean(const ImageRgb& img);

}  // namespace lightshafts::testing
