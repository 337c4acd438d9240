// lightshafts-view's window, its Vulkan host and the frame loop.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "lightshafts/scene.h"

namespace lightshafts::view {

struct ViewerOptions {
  Scene scene;                 // the initial scene (camera.width/height: the window size)
  std::string device;          // Vulkan device name substring or index (also LIGHTSHAFTS_DEVICE)
  bool validation = false;     // also LIGHTSHAFTS_VALIDATION=1 (=sync adds synchronization validation)
  bool quiet = false;
  std::string screenshot;      // PNG written after `frames` frames (then the viewer exits)
  uint32_t frames = 0;         // 0: run until the window is closed
  bool paused = false;         // waves start paused
  double exposure = 0;         // 0: automatic (metered from the image, as the tools' PNG output)
  double scale = 1;            // render size / window size, (0, 1]
  double timeStep = 1.0 / 30;  // [s] of wave time per frame in scripted runs (--frames)
  // The interactive budget: while the camera, the sun, the water or the waves move, frames are
  // drawn with the level of detail at movingLodPixels (at least the scene's render.lod_pixels) and
  // movingLodAttenuation (at least the scene's render.lod_attenuation) on a grid of at most
  // movingResolution vertices per side, at movingScale x the render size; the
  // first frame after everything stops is drawn with the scene's own, at the render size
  // (docs/viewer.md).
  double movingLodPixels = 96;
  double movingLodAttenuation = 2;
  uint32_t movingResolution = 64;  // 0: the scene's grid while moving too
  double movingScale = 0.5;        // (0, 1]: 1 keeps the render size while moving
};

// The window system is not available (no display, no Vulkan surface support): exit code 3.
struct NoDisplayError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Runs the viewer. Throws NoDisplayError, or std::runtime_error with one sentence on failure.
void runViewer(const ViewerOptions& options);

// The keys, for --help and the H key.
const char* keyHelp();

}  // namespace lightshafts::view
