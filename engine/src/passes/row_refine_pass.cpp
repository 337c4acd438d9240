#include "passes/row_refine_pass.h"

#include <lightshafts_spv/row_refine_comp.h>

#include "interface.h"

namespace lightshafts::passes {

namespace {
constexpr BindingUse kBindings[] = {
    {gpu::kBindingFrame, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingShaftRows, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingRowFlags, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingRowTiles, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingRowStencil, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
};
}  // namespace

RowRefinePass::RowRefinePass(const PassContext& ctx)
    : ctx_(ctx),
      bindings_(*ctx.dev, kBindings, ctx.slots),
      markPipeline_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), kRowRefineCompSpv, {{gpu::kSpecRowRefineStage, 0u}})),
      sumPipeline_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), kRowRefineCompSpv, {{gpu::kSpecRowRefineStage, 1u}})) {}

void RowRefinePass::record(VkCommandBuffer cmd, uint32_t slot, VkImage marks, VkBuffer tiles, VkBuffer stencil, uint32_t width,
                           uint32_t height, uint32_t tilesX, uint32_t tilesY) const {
  const auto& fn = *ctx_.dev->fn;
  // The slot's previous frame read both in the shafts' stages and the composite (finished: the slot
  // was idle; the barriers order it all the same). The image is in GENERAL already (recordMarksLayout:
  // before the frame's first draw, whose pipelines declare it); every mark is rewritten, and the
  // tiles' marks are cleared.
  VkBufferMemoryBarrier2 clear[2] = {
      gpu::bufferBarrier(tiles, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                         VK_ACCESS_2_TRANSFER_WRITE_BIT),
      gpu::bufferBarrier(stencil, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                         VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT)};
  const VkImageMemoryBarrier2 toGeneral =
      gpu::imageBarrier(marks, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                        VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, clear, 2, &toGeneral, 1);
  fn.vkCmdFillBuffer(cmd, tiles, 0, VkDeviceSize(tilesX) * tilesY * sizeof(uint32_t), 0u);
  VkBufferMemoryBarrier2 cleared = gpu::bufferBarrier(tiles, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &cleared, 1);
  bindings_.bind(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, slot);
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, markPipeline_.get());
  const uint32_t words = (width + 3) / 4;  // four pixels per invocation
  fn.vkCmdDispatch(cmd, (words + gpu::kRowRefineGroupSize - 1) / gpu::kRowRefineGroupSize,
                   (height + gpu::kRowRefineGroupSize - 1) / gpu::kRowRefineGroupSize, 1);
  VkBufferMemoryBarrier2 marked = gpu::bufferBarrier(tiles, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                     VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                                     VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &marked, 1);
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, sumPipeline_.get());
  fn.vkCmdDispatch(cmd, 1, 1, 1);
  VkBufferMemoryBarrier2 summed = gpu::bufferBarrier(tiles, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                     VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  const VkImageMemoryBarrier2 readable =
      gpu::imageBarrier(marks, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                        VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &summed, 1, &readable, 1);
}

}  // namespace lightshafts::passes
