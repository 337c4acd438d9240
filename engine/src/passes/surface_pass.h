// Surface pass (compute): grid heights, analytic normals, refraction vectors, Fresnel T, flux; then,
// where the level of detail has coarse blocks, their flux scales (lod_flux.comp).
// Reads: FrameUniforms, the level of detail's blocks and volumes. Writes: surface buffer
// (SurfaceVertexGpu[N*N]), the blocks' flux scales.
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
  gpu::OwnedPipeline lodFlux_;
};

}  // namespace lightshafts::passes
