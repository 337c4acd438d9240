// Decomposition pass (compute): count -> scan -> emit (shaders/decompose.comp, scan.comp).
// Reads: FrameUniforms, surface buffer. Writes: counts (per-volume triangle counts, then offsets),
// counters (indirect draw arguments + totals), vertices (ShaftVertexGpu, 3 per triangle).
#pragma once

#include "passes/pass.h"

namespace lightshafts::passes {

class DecomposePass {
 public:
  explicit DecomposePass(const PassContext& ctx);
  void record(VkCommandBuffer cmd, const FrameBuffers& fb) const;

 private:
  PassContext ctx_;
  gpu::OwnedPipeline count_, scan_, emit_;
};

}  // namespace lightshafts::passes
