// lightshafts-compare: measures how far an image A is from a reference B.
//
//   lightshafts-compare proposed.exr reference.exr [--threshold 0.01] [--heatmap err.png] [--json]
//
// It measures and never judges: exit code 0 whatever the errors are (thresholds belong to the
// callers), 2 on bad flags, unreadable files, images of different sizes or a bad heatmap path,
// 1 if writing the heatmap fails.
#include <CLI/CLI.hpp>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/image_io.h"
#include "common/metrics.h"
#include "lightshafts/image.h"

using namespace lightshafts;

namespace {

// False colour of a relative error: <= lo black, then blue, cyan, green, yellow, red, >= hi white,
// on a log scale.
void falseColour(double e, double lo, double hi, unsigned char out[3]) {
  static const double kStops[7][3] = {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {1, 1, 1}};
  double t = e <= lo ? 0.0 : (e >= hi ? 1.0 : std::log(e / lo) / std::log(hi / lo));
  t *= 6.0;
  const int k = std::min(5, int(t));
  const double f = t - k;
  for (int c = 0; c < 3; ++c) out[c] = (unsigned char)std::lround(255.0 * ((1 - f) * kStops[k][c] + f * kStops[k + 1][c]));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "lightshafts-compare: compares image A against the reference image B (any format OpenImageIO\n"
      "reads; the first three channels as linear RGB) and prints error metrics.\n"
      "Metrics are taken over the pixels whose luminance in B (Y = 0.2126 R + 0.7152 G + 0.0722 B)\n"
      "exceeds --threshold times the maximum luminance of B:\n"
      "  relative error of a pixel = |Y(A) - Y(B)| / Y(B)  (on luminance);\n"
      "  relative RMSE = sqrt(sum (A - B)^2 / sum B^2), over the R, G, B values of those pixels;\n"
      "  mean, 99th percentile (nearest rank) and max of the per-pixel relative error.\n"
      "PSNR = 10 log10(peak^2 / MSE) on luminance over ALL pixels, peak = max luminance of B; for the\n"
      "shaft term alone, compare renders without ambient and sky. Pixels where A is not finite are\n"
      "counted (nonFinitePixels) and left out of every metric.\n"
      "Exit codes: 0 whatever the errors (it measures; thresholds belong to the caller), 2 bad flags,\n"
      "unreadable files, mismatched sizes or a bad heatmap path, 1 failure writing the heatmap.",
      "lightshafts-compare"};
  std::string pathA, pathB, heatmap;
  double threshold = 0.01, heatLo = 1e-4, heatHi = 0.1;
  bool json = false;
  uint32_t block = 0;
  app.add_option("A", pathA, "Image to measure")->required();
  app.add_option("B", pathB, "Reference image")->required();
  app.add_option("--threshold", threshold, "Mask: fraction of B's max luminance a pixel must exceed (default 0.01)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--heatmap", heatmap,
                 "Write a false-colour PNG of the per-pixel relative error: log scale from --heatmap-min (black)\n"
                 "through blue, cyan, green, yellow, red to --heatmap-max (white); masked-out pixels grey,\n"
                 "non-finite magenta");
  app.add_option("--heatmap-min", heatLo, "Relative error shown black (default 1e-4)")->check(CLI::PositiveNumber);
  app.add_option("--heatmap-max", heatHi, "Relative error shown white (default 0.1)")->check(CLI::PositiveNumber);
  app.add_option("--block", block, "Also report the relative RMSE of N x N-pixel block means (blockRelativeRmse)")
      ->check(CLI::Range(1u, 4096u));
  app.add_flag("--json", json, "Print the metrics as one JSON object (psnrDb null when the images are identical)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return tools::exitForParseError(app, e);
  }
  if (!(heatHi > heatLo)) {
    std::fprintf(stderr, "lightshafts-compare: --heatmap-max must exceed --heatmap-min (see --help)\n");
    return 2;
  }
  if (!tools::checkOutputPath(heatmap, ".png", "--heatmap")) return 2;

  ImageRgb a, b;
  try {
    a = tools::readImage(pathA);
    b = tools::readImage(pathB);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightshafts-compare: %s\n", e.what());
    return 2;
  }
  if (a.width != b.width || a.height != b.height) {
    std::fprintf(stderr, "lightshafts-compare: size mismatch: %s is %ux%u, %s is %ux%u\n", pathA.c_str(), a.width,
                 a.height, pathB.c_str(), b.width, b.height);
    return 2;
  }

  const tools::ImageMetrics m = tools::compareImages(a, b, threshold);
  const std::vector<double>& rel = m.perPixel;
  // Bit for bit: how many of the R, G, B values differ in their float32 bits (0: identical images,
  // which is what determinism tests ask; -0 and +0 differ, two equal NaN payloads do not).
  size_t differing = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) differing += std::memcmp(&a.rgb[i], &b.rgb[i], sizeof(float)) != 0;

  if (!heatmap.empty()) {
    std::vector<unsigned char> px(m.pixels * 3);
    for (size_t k = 0; k < m.pixels; ++k) {
      unsigned char* o = &px[k * 3];
      if (std::isnan(rel[k])) {
        o[0] = 255, o[1] = 0, o[2] = 255;
      } else if (rel[k] < 0.0) {
        o[0] = o[1] = o[2] = 48;
      } else {
        falseColour(rel[k], heatLo, heatHi, o);
      }
    }
    OIIO::ImageSpec spec(int(b.width), int(b.height), 3, OIIO::TypeDesc::UINT8);
    auto out = OIIO::ImageOutput::create(heatmap);
    if (!out || !out->open(heatmap, spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()) || !out->close()) {
      std::fprintf(stderr, "lightshafts-compare: cannot write %s: %s\n", heatmap.c_str(),
                   out ? out->geterror().c_str() : OIIO::geterror().c_str());
      return 1;
    }
  }

  if (json) {
    nlohmann::json j;
    j["a"] = pathA;
    j["b"] = pathB;
    j["width"] = b.width;
    j["height"] = b.height;
    j["pixels"] = m.pixels;
    j["maskedPixels"] = m.masked;
    j["nonFinitePixels"] = m.nonFinite;
    j["threshold"] = threshold;
    j["maxLuminanceB"] = m.maxLuminanceB;
    j["relativeRmse"] = m.relativeRmse;
    j["meanRelativeError"] = m.meanRelative;
    j["p99RelativeError"] = m.p99Relative;
    j["maxRelativeError"] = m.maxRelative;
    j["maxErrorPixel"] = {m.maxX, m.maxY};
    j["meanA"] = m.meanA;
    j["meanB"] = m.meanB;
    j["differingValues"] = differing;
    j["identical"] = differing == 0;
    if (block) j["blockRelativeRmse"] = tools::blockRelativeRmse(a, b, block), j["block"] = block;
    if (std::isfinite(m.psnr)) j["psnrDb"] = m.psnr; else j["psnrDb"] = nullptr;
    if (!heatmap.empty()) j["heatmap"] = heatmap;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("compared        %zu of %zu pixels (luminance of B above %g x max %.6g)\n", m.masked, m.pixels, threshold,
                m.maxLuminanceB);
    if (m.nonFinite) std::printf("non-finite      %zu pixels (left out)\n", m.nonFinite);
    std::printf("bit for bit     %s (%zu of %zu values differ)\n", differing == 0 ? "identical" : "different", differing, a.rgb.size());
    std::printf("relative RMSE   %.6e\n", m.relativeRmse);
    if (block) std::printf("%ux%u blocks     %.6e (relative RMSE of block means)\n", block, block, tools::blockRelativeRmse(a, b, block));
    std::printf("image means     %.6e / %.6e = %.6f\n", m.meanA, m.meanB, m.meanB > 0 ? m.meanA / m.meanB : 0.0);
    std::printf("mean rel error  %.6e\n", m.meanRelative);
    std::printf("p99 rel error   %.6e\n", m.p99Relative);
    std::printf("max rel error   %.6e at (%u, %u)\n", m.maxRelative, m.maxX, m.maxY);
    if (std::isfinite(m.psnr)) std::printf("PSNR            %.2f dB\n", m.psnr);
    else std::printf("PSNR            inf (identical)\n");
  }
  return 0;
}
