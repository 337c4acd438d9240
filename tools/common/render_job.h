// One render through the chosen method, as every tool does it (the GPU path goes through the
// public Renderer API over the headless context, i.e. the embedding path).
#pragma once

#include <string>

#include "common/cli.h"
#include "lightshafts/image.h"
#include "lightshafts/renderer.h"

namespace lightshafts::tools {

struct RenderResult {
  ImageRgb image;
  FrameStats stats;        // GPU methods
  double wallMs = 0;
  // Wall time of the whole job [ms]: start-up (instance, device, renderer, setScene: pipelines and
  // shader compilation) and the frames rendered (count and total); writing is the caller's.
  double startupMs = 0, framesMs = 0;
  int frames = 0;
  std::string summary;     // one human-readable line: method, device, per-pass times, counters
};

// Throws std::runtime_error on failure (the message is one sentence).
RenderResult renderScene(const Scene& scene, const RenderOptions& opt);

}  // namespace lightshafts::tools
