#include "image_io.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace lightshafts::tools {

namespace {

// The temporary file being written, for the signal handler (async-signal-safe: a fixed buffer,
// unlink, re-raise). Empty when no write is in progress.
char g_tmpPath[4096] = {0};
volatile std::sig_atomic_t g_tmpActive = 0;

extern "C" void onFatalSignal(int sig) {
  if (g_tmpActive) ::unlink(g_tmpPath);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// Writes to "<dir>/.<name>.tmp<pid>.<ext>" and renames over the target on success.
template <class WriteFn>
void atomicWrite(const std::string& path, WriteFn&& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::string name = ".";
  name.append(target.stem().string()).append(".tmp").append(std::to_string(::getpid())).append(target.extension().string());
  const fs::path tmp = target.parent_path() / name;
  const std::string tmpName = tmp.string();
  const bool tracked = tmpName.size() < sizeof g_tmpPath;
  if (tracked) {
    std::memcpy(g_tmpPath, tmpName.c_str(), tmpName.size() + 1);
    g_tmpActive = 1;
  }
  try {
    write(tmpName);
    fs::rename(tmp, target);
    g_tmpActive = 0;
  } catch (const std::exception& e) {
    g_tmpActive = 0;
    std::error_code ec;
    fs::remove(tmp, ec);
    // Image libraries rarely say why a write failed: name a full file system when that is the cause
    // (free space measured after the partial file is gone).
    const fs::space_info sp = fs::space(target.parent_path().empty() ? fs::path(".") : target.parent_path(), ec);
    if (!ec && sp.available < (1u << 20)) {
      char why[128];
      std::snprintf(why, sizeof why, " (no space left: %llu KiB free of %llu KiB on that file system)",
                    (unsigned long long)(sp.available >> 10), (unsigned long long)(sp.capacity >> 10));
      throw std::runtime_error(e.what() + std::string(why));
    }
    throw;
  } catch (...) {
    g_tmpActive = 0;
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace

void removeTemporaryOutputOnSignal() {
  std::signal(SIGINT, onFatalSignal);
  std::signal(SIGTERM, onFatalSignal);
}

void writeExr(const std::string& path, const ImageRgb& image, const std::string& sceneJson, const ExrMetadata& meta) {
  atomicWrite(path, [&](const std::string& tmp) {
    OIIO::ImageSpec spec(int(image.width), int(image.height), 3, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B"};
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear");
    if (!sceneJson.empty()) spec.attribute("lightshafts:scene", sceneJson);
    for (const auto& [k, v] : meta.strings) spec.attribute(k, v);
    for (const auto& [k, v] : meta.ints) spec.attribute(k, v);
    for (const auto& [k, v] : meta.floats) spec.attribute(k, v);
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) throw std::runtime_error("cannot create EXR writer for " + path + ": " + OIIO::geterror());
    if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data()) || !out->close())
      throw std::runtime_error("cannot write " + path + ": " + out->geterror());
  });
}

double autoExposure(const ImageRgb& image) {
  const size_t n = image.pixelCount();
  if (n == 0) return 1.0;
  std::vector<float> lum(n);
  for (size_t i = 0; i < n; ++i) {
    const float* p = &image.rgb[i * 3];
    lum[i] = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
  }
  const size_t k = std::min(n - 1, size_t(0.995 * double(n)));
  std::nth_element(lum.begin(), lum.begin() + k, lum.end());
  return lum[k] > 0.0f && std::isfinite(lum[k]) ? 1.0 / lum[k] : 1.0;
}

// Reinhard per channel with a white point at 4x the exposure reference, so the 99.5th percentile
// lands near 0.8 of display white before the sRGB curve.
double tonemap(double x) {
  x = std::max(0.0, x);
  if (!std::isfinite(x)) x = kTonemapWhite;
  return std::min(x * (1.0 + x / (kTonemapWhite * kTonemapWhite)) / (1.0 + x), 1.0);
}

void writePng(const std::string& path, const ImageRgb& image, double exposure) {
  const size_t n = image.pixelCount();
  if (exposure <= 0.0) exposure = autoExposure(image);
  OIIO::ImageSpec spec(int(image.width), int(image.height), 3, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf lin(spec);
  std::vector<float> mapped(n * 3);
  for (size_t i = 0; i < n * 3; ++i) mapped[i] = float(tonemap(double(image.rgb[i]) * exposure));
  lin.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, mapped.data());
  OIIO::ImageBuf srgb = OIIO::ImageBufAlgo::colorconvert(lin, "linear", "sRGB");
  if (srgb.has_error()) throw std::runtime_error("sRGB conversion failed: " + srgb.geterror());
  atomicWrite(path, [&](const std::string& tmp) {
    if (!srgb.write(tmp, OIIO::TypeDesc::UINT8)) throw std::runtime_error("cannot write " + path + ": " + srgb.geterror());
  });
}

void writePngRgb8(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb) {
  if (rgb.size() != size_t(width) * height * 3) throw std::runtime_error("writePngRgb8: pixel count does not match " + path);
  atomicWrite(path, [&](const std::string& tmp) {
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) throw std::runtime_error("cannot create PNG writer for " + path + ": " + OIIO::geterror());
    OIIO::ImageSpec spec(int(width), int(height), 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()) || !out->close())
      throw std::runtime_error("cannot write " + path + ": " + out->geterror());
  });
}

ImageRgb readImage(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error("cannot read " + path + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3) throw std::runtime_error(path + ": expected at least 3 channels, found " + std::to_string(spec.nchannels));
  ImageRgb img(uint32_t(spec.width), uint32_t(spec.height));
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, img.rgb.data()))
    throw std::runtime_error("cannot read pixels of " + path + ": " + in->geterror());
  in->close();
  return img;
}

}  // namespace lightshafts::tools
