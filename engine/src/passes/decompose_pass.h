// Decomposition pass (compute): count -> scan -> emit. The count and emit shader is hulls.comp for
// render.decomposition = volumes (HullVertexGpu: one hull fan per volume piece) or decompose.comp
// for tetrahedra (ShaftVertexGpu: regions of projected tetrahedra); the scan is scan.comp.
// Reads: FrameUniforms, surface buffer. Writes: counts (per-volume triangle counts, then offsets),
// counters (indirect draw arguments per batch + totals), vertices (3 per triangle, one batch of
// triangle slots at a time: recordEmit(batch k) writes slots [k C, (k+1) C)).
#pragma once

#include "lightshafts/scene.h"
#include "passes/pass.h"

namespace lightshafts::passes {

class DecomposePass {
 public:
  DecomposePass(const PassContext& ctx, Decomposition decomposition);
  void updateBindings(uint32_t slot, const FrameResources& res) { bindings_.update(slot, res); }
  void recordCountAndScan(VkCommandBuffer cmd, const FrameBuffers& fb) const;
  // Waits for the previous draw's reads of the vertex buffer (the previous batch's, or the previous
  // frame's), then writes batch `batch` into it.
  void recordEmit(VkCommandBuffer cmd, const FrameBuffers& fb, uint32_t batch, uint32_t batchCapacity) const;

 private:
  void dispatch(VkCommandBuffer cmd, VkPipeline pipeline, const FrameBuffers& fb, uint32_t windowBegin, uint32_t windowEnd) const;
  PassContext ctx_;
  PassBindings bindings_;
  gpu::OwnedPipeline count_, scan_, emit_;
};

}  // namespace lightshafts::passes
