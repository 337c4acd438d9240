#include "passes/surface_pass.h"

#include <lightshafts_spv/lod_flux_comp.h>
#include <lightshafts_spv/surface_comp.h>

#include "interface.h"

namespace lightshafts::passes {

namespace {
constexpr BindingUse kBindings[] = {
    {gpu::kBindingFrame, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingSurface, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingLodVolumes, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingLodBlocks, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {gpu::kBindingLodScale, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
};
}  // namespace

SurfacePass::SurfacePass(const PassContext& ctx)
    : ctx_(ctx),
      bindings_(*ctx.dev, kBindings, ctx.slots),
      pipeline_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), kSurfaceCompSpv, {})),
      lodFlux_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), kLodFluxCompSpv, {})) {}

void SurfacePass::record(VkCommandBuffer cmd, const FrameBuffers& fb) const {
  const auto& fn = *ctx_.dev->fn;
  // The previous frame's decomposition (compute), shafts (vertex: volumes.vert, fragment:
  // shafts.frag) and a host's recordSurfaceCopy (copy) read the surface this dispatch overwrites;
  // its surface pass wrote it.
  constexpr VkPipelineStageFlags2 kShafts = VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
  const VkBufferMemoryBarrier2 before = gpu::bufferBarrier(
      fb.surface, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | kShafts | VK_PIPELINE_STAGE_2_COPY_BIT,
      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &before, 1);
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.get());
  bindings_.bind(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, fb.slot);
  fn.vkCmdDispatch(cmd, (fb.gridVertices + gpu::kSurfaceGroupSize - 1) / gpu::kSurfaceGroupSize, 1, 1);
  const VkBufferMemoryBarrier2 after = gpu::bufferBarrier(
      fb.surface, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | kShafts, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &after, 1);
  if (fb.lodBlocks == 0) return;
  // The flux scales: the previous frame's lod_flux wrote and its shafts (vertex, fragment) read them.
  const VkBufferMemoryBarrier2 scaleBefore = gpu::bufferBarrier(fb.lodScale, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | kShafts, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                                VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &scaleBefore, 1);
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, lodFlux_.get());
  fn.vkCmdDispatch(cmd, (fb.lodBlocks + gpu::kSurfaceGroupSize - 1) / gpu::kSurfaceGroupSize, 1, 1);
  const VkBufferMemoryBarrier2 scaleAfter = gpu::bufferBarrier(fb.lodScale, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                               kShafts, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &scaleAfter, 1);
}

}  // namespace lightshafts::passes
