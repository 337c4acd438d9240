#include "passes/occluder_tiles_pass.h"

#include <lightshafts_spv/occluder_tiles_comp.h>

#include "interface.h"

namespace lightshafts::passes {

namespace {
constexpr BindingUse kBindings[] = {
    {gpu::kBindingFrame, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingOccluders, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingOccluderTiles, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
};
}  // namespace

OccluderTilesPass::OccluderTilesPass(const PassContext& ctx)
    : ctx_(ctx),
      bindings_(*ctx.dev, kBindings, ctx.slots),
      pipeline_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), kOccluderTilesCompSpv, {})) {}

void OccluderTilesPass::record(VkCommandBuffer cmd, uint32_t slot, VkBuffer buffer, uint32_t tiles) const {
  const auto& fn = *ctx_.dev->fn;
  // The slot's previous frame read the tiles in the shafts' fragments (finished: the slot was idle,
  // the barrier orders it all the same).
  const VkBufferMemoryBarrier2 before = gpu::bufferBarrier(buffer, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_NONE,
                                                           VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &before, 1);
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.get());
  bindings_.bind(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, slot);
  fn.vkCmdDispatch(cmd, (tiles + gpu::kOccluderTilesGroupSize - 1) / gpu::kOccluderTilesGroupSize, 1, 1);
  const VkBufferMemoryBarrier2 after = gpu::bufferBarrier(buffer, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                          VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &after, 1);
}

}  // namespace lightshafts::passes
