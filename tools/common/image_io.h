// Image files for the tools, through OpenImageIO. Writes are atomic (temporary file + rename), so a
// failed or interrupted write never leaves a half-written output.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lightshafts/image.h"

namespace lightshafts::tools {

// Attributes an EXR carries (OpenImageIO attributes; `oiiotool --info -v` lists them). Names are
// written as given, e.g. "lightshafts:frame".
struct ExrMetadata {
  std::vector<std::pair<std::string, std::string>> strings;
  std::vector<std::pair<std::string, int>> ints;
  std::vector<std::pair<std::string, float>> floats;
};

// Linear float EXR with channels R, G, B (zip compression); the scene as JSON in
// "lightshafts:scene" and `meta`'s attributes. Throws std::runtime_error on failure.
void writeExr(const std::string& path, const ImageRgb& image, const std::string& sceneJson = {}, const ExrMetadata& meta = {});

// SIGINT and SIGTERM while an output is being written remove its temporary file before the process
// dies of the signal (the tools call this once at start; a write in progress is the only state).
void removeTemporaryOutputOnSignal();
// Tone-mapped 8-bit sRGB PNG: exposure scales radiance (exposure <= 0: automatic, the 99.5th
// percentile luminance becomes 1), then extended Reinhard x (1 + x/16) / (1 + x) per channel
// (white at 4), then the sRGB curve through OpenImageIO.
void writePng(const std::string& path, const ImageRgb& image, double exposure = 0.0);
// Writes already tone-mapped 8-bit sRGB pixels (3 bytes per pixel, row 0 at the top) as a PNG.
void writePngRgb8(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb);

// The PNG tone map, in pieces, so lightshafts-view's tonemap shader (tools/view/tonemap.frag) can
// apply the same one on the GPU. Automatic exposure: 1 / the 99.5th percentile luminance of the
// image (1 where that is zero or not finite).
double autoExposure(const ImageRgb& image);
constexpr double kTonemapWhite = 4.0;  // extended Reinhard white point (in exposed radiance)
// x = radiance * exposure -> display-linear [0, 1] (before the sRGB curve).
double tonemap(double x);

// Reads the first three channels of any image OIIO can read, as linear float.
ImageRgb readImage(const std::string& path);

}  // namespace lightshafts::tools
