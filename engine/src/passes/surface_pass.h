// Surface pass (compute): grid heights, analytic normals, refraction vectors, Fresnel T, flux.
// Reads: FrameUniforms. Writes: surface buffer (SurfaceVertexGpu[N*N]).
#pragma once

#include "passes/pass.h"

namespace lightshafts::passes {

class SurfacePass {
 public:
  explicit SurfacePass(const PassContext& ctx);
  void updateBindings(uint32_t slot, const FrameResources& res) { bindings_.update(slot, res); }
  void record(VkCommandBuffer cmd, const FrameBuffers& fb) const;

 private:
  PassContext ctx_;
  PassBindings bindings_;
  gpu::OwnedPipeline pipeline_;
};

}  // namespace lightshafts::passes
