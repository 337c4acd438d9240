// Image files for the tools, through OpenImageIO. Writes are atomic (temporary file + rename), so a
// failed or interrupted write never leaves a half-written output.
#pragma once

#include <string>

#include "lightshafts/image.h"

namespace lightshafts::tools {

// Linear float EXR with channels R, G, B (zip compression). Extra string attributes are stored
// under the "lightshafts:" namespace. Throws std::runtime_error on failure.
void writeExr(const std::string& path, const ImageRgb& image, const std::string& sceneJson = {});
// Tone-mapped 8-bit sRGB PNG: exposure scales radiance (exposure <= 0: automatic, the 99.5th
// percentile luminance becomes 1), then extended Reinhard x (1 + x/16) / (1 + x) per channel
// (white at 4), then the sRGB curve through OpenImageIO.
void writePng(const std::string& path, const ImageRgb& image, double exposure = 0.0);
// Reads the first three channels of any image OIIO can read, as linear float.
ImageRgb readImage(const std::string& path);

}  // namespace lightshafts::tools
