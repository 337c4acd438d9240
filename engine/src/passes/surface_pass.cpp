#include "passes/surface_pass.h"

#include <lightshafts_spv/surface_comp.h>

#include "interface.h"

namespace lightshafts::passes {

SurfacePass::SurfacePass(const PassContext& ctx)
    : ctx_(ctx), pipeline_(gpu::createComputePipeline(*ctx.dev, ctx.cache, ctx.layout, kSurfaceCompSpv, {})) {}

void SurfacePass::record(VkCommandBuffer cmd, const FrameBuffers& fb) const {
  bindCompute(ctx_, cmd, pipeline_.get(), fb.set);
  ctx_.dev->fn->vkCmdDispatch(cmd, (fb.gridVertices + gpu::kSurfaceGroupSize - 1) / gpu::kSurfaceGroupSize, 1, 1);
  const VkBufferMemoryBarrier2 b = gpu::bufferBarrier(
      fb.surface, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &b, 1);
}

}  // namespace lightshafts::passes
