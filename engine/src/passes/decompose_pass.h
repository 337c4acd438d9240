// Decomposition pass (compute): count -> scan -> emit (shaders/decompose.comp, scan.comp).
// Reads: FrameUniforms, surface buffer. Writes: counts (per-volume triangle counts, then offsets),
// counters (indirect draw arguments per batch + totals), vertices (ShaftVertexGpu, 3 per triangle,
// one batch of triangle slots at a time: recordEmit(batch k) writes slots [k C, (k+1) C)).
#pragma once

#include "passes/pass.h"

namespace lightshafts::passes {

class DecomposePass {
 public:
  explicit DecomposePass(const PassContext& ctx);
  void recordCountAndScan(VkCommandBuffer cmd, const FrameBuffers& fb) const;
  void recordEmit(VkCommandBuffer cmd, const FrameBuffers& fb, uint32_t batch, uint32_t batchCapacity) const;

 private:
  PassContext ctx_;
  gpu::OwnedPipeline count_, scan_, emit_;
};

}  // namespace lightshafts::passes
