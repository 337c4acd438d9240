// One render through the chosen method, as every tool does it (the GPU path goes through the
// public Renderer API over the headless context, i.e. the embedding path).
#pragma once

#include <memory>
#include <string>

#include "common/cli.h"
#include "common/image_io.h"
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

// Renders scenes one after another through one context and one renderer (an animated shot: the
// instance, device, pipelines and buffers are made once, by the first render()). Each render()
// takes the whole scene (setScene: cheap while the grid and the shading stay the same).
class RenderSession {
 public:
  explicit RenderSession(const RenderOptions& opt);
  ~RenderSession();
  RenderSession(const RenderSession&) = delete;
  RenderSession& operator=(const RenderSession&) = delete;
  // Throws std::runtime_error on failure (the message is one sentence).
  RenderResult render(const Scene& scene);
  const std::string& deviceName() const;  // empty before the first GPU render

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One scene through a fresh session. Throws std::runtime_error on failure (one sentence).
RenderResult renderScene(const Scene& scene, const RenderOptions& opt);

// What an EXR of this render carries (image_io.h: ExrMetadata): the method, the device, the
// per-pass GPU times of the last frame, the tool's version.
void addRenderMetadata(const Scene& scene, const RenderResult& r, const std::string& device, ExrMetadata& meta);

}  // namespace lightshafts::tools
