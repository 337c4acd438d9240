#include "common/metrics.h"

#include <algorithm>
#include <cmath>

namespace lightshafts::tools {

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

ImageMetrics compareImages(const ImageRgb& a, const ImageRgb& b, double threshold) {
  ImageMetrics m;
  m.pixels = b.pixelCount();
  for (size_t k = 0; k < m.pixels; ++k) {
    const double y = luminance(&b.rgb[k * 3]);
    if (std::isfinite(y)) m.maxLuminanceB = std::max(m.maxLuminanceB, y);
  }
  m.cutoff = threshold * m.maxLuminanceB;
  m.perPixel.assign(m.pixels, -1.0);
  std::vector<double> inMask;
  double sumSq = 0, sumRef = 0, sumRel = 0, lumSq = 0, sumA = 0, sumB = 0;
  size_t lumCount = 0;
  for (uint32_t y = 0; y < b.height; ++y) {
    for (uint32_t x = 0; x < b.width; ++x) {
      const size_t k = size_t(y) * b.width + x;
      const float* pa = &a.rgb[k * 3];
      const float* pb = &b.rgb[k * 3];
      const double ya = luminance(pa), yb = luminance(pb);
      if (!std::isfinite(ya) || !std::isfinite(yb)) {
        ++m.nonFinite;
        m.perPixel[k] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      for (int c = 0; c < 3; ++c) sumA += pa[c], sumB += pb[c];
      lumSq += (ya - yb) * (ya - yb);
      ++lumCount;
      if (!(yb > m.cutoff) || !(yb > 0.0)) continue;
      const double e = std::abs(ya - yb) / yb;
      m.perPixel[k] = e;
      inMask.push_back(e);
      sumRel += e;
      for (int c = 0; c < 3; ++c) {
        sumSq += (double(pa[c]) - pb[c]) * (double(pa[c]) - pb[c]);
        sumRef += double(pb[c]) * pb[c];
      }
      if (e > m.maxRelative || m.masked == 0) {
        m.maxRelative = e;
        m.maxX = x;
        m.maxY = y;
      }
      ++m.masked;
    }
  }
  if (lumCount > 0) {
    m.meanA = sumA / (3.0 * double(lumCount));
    m.meanB = sumB / (3.0 * double(lumCount));
  }
  if (m.masked > 0) {
    m.relativeRmse = sumRef > 0.0 ? std::sqrt(sumSq / sumRef) : 0.0;
    m.meanRelative = sumRel / double(m.masked);
    std::sort(inMask.begin(), inMask.end());
    const size_t rank = size_t(std::ceil(0.99 * double(inMask.size())));
    m.p99Relative = inMask[std::max<size_t>(rank, 1) - 1];
  }
  if (lumCount > 0 && lumSq > 0.0) m.psnr = 10.0 * std::log10(m.maxLuminanceB * m.maxLuminanceB / (lumSq / lumCount));
  return m;
}

double blockRelativeRmse(const ImageRgb& a, const ImageRgb& b, uint32_t n) {
  double num = 0, den = 0;
  for (uint32_t by = 0; by + n <= b.height; by += n)
    for (uint32_t bx = 0; bx + n <= b.width; bx += n)
      for (int c = 0; c < 3; ++c) {
        double sa = 0, sb = 0;
        for (uint32_t y = by; y < by + n; ++y)
          for (uint32_t x = bx; x < bx + n; ++x) {
            const size_t i = (size_t(y) * b.width + x) * 3 + c;
            sa += std::isfinite(a.rgb[i]) ? a.rgb[i] : 0.0;
            sb += b.rgb[i];
          }
        num += (sa - sb) * (sa - sb);
        den += sb * sb;
      }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

}  // namespace lightshafts::tools
