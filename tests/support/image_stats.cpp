#include "image_stats.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace lightshafts::testing {

std::string ErrorStats::describe() const {
  std::ostringstream s;
  s << "pixels " << pixels << ", median " << median << ", p99 " << p99 << ", max " << max << " at (" << worstX << ", "
    << worstY << "), rel. RMSE " << relRmse << ", means " << meanA << " vs " << meanB;
  return s.str();
}

ErrorStats compareImages(const ImageRgb& a, const ImageRgb& b, double threshold) {
  ErrorStats st;
  float peak = 0;
  for (float v : b.rgb) peak = std::max(peak, v);
  const double cut = threshold * peak;
  std::vector<double> errs;
  double num = 0, den = 0;
  for (uint32_t y = 0; y < b.height; ++y)
    for (uint32_t x = 0; x < b.width; ++x) {
      const float* pa = a.at(x, y);
      const float* pb = b.at(x, y);
      double e = -1;
      for (int c = 0; c < 3; ++c) {
        if (pb[c] > cut) {
          e = std::max(e, std::abs(double(pa[c]) - pb[c]) / pb[c]);
          num += (double(pa[c]) - pb[c]) * (double(pa[c]) - pb[c]);
          den += double(pb[c]) * pb[c];
        }
      }
      if (e >= 0) {
        if (e > st.max) {
          st.max = e;
          st.worstX = x;
          st.worstY = y;
        }
        errs.push_back(e);
      }
    }
  st.pixels = errs.size();
  if (!errs.empty()) {
    std::sort(errs.begin(), errs.end());
    st.median = errs[errs.size() / 2];
    st.p99 = errs[std::min(errs.size() - 1, size_t(0.99 * double(errs.size())))];
  }
  st.relRmse = den > 0 ? std::sqrt(num / den) : 0;
  st.meanA = imageMean(a);
  st.meanB = imageMean(b);
  return st;
}

bool allFinite(const ImageRgb& img) {
  return std::all_of(img.rgb.begin(), img.rgb.end(), [](float v) { return std::isfinite(v); });
}
bool allNonNegative(const ImageRgb& img) {
  return std::all_of(img.rgb.begin(), img.rgb.end(), [](float v) { return v >= 0.0f; });
}
double imageMean(const ImageRgb& img) {
  double s = 0;
  for (float v : img.rgb) s += v;
  return img.rgb.empty() ? 0 : s / double(img.rgb.size());
}

}  // namespace lightshafts::testing
