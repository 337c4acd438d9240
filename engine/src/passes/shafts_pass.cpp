#include "passes/shafts_pass.h"

#include <lightshafts_spv/shafts_frag.h>
#include <lightshafts_spv/shafts_vert.h>
#include <lightshafts_spv/volumes_frag.h>
#include <lightshafts_spv/volumes_frag_irradiance.h>
#include <lightshafts_spv/volumes_frag_refine.h>
#include <lightshafts_spv/volumes_vert.h>

#include <cstddef>

#include "interface.h"

namespace lightshafts::passes {

namespace {
// The vertex stage pulls the sub-volume vertices (volumes.vert: also the piece's corners from the
// surface and the level of detail's buffers, handed to the fragments flat); the fragment stage
// reads the frame, the volume's corners (shafts.frag) and the host's depth (depth.glsl).
constexpr BindingUse kBindings[] = {
    {gpu::kBindingFrame, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingSurface, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingVertices, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT},
    {gpu::kBindingDepth, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingLodVolumes, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingLodScale, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingObjectTriangles, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingOccluders, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingOccluderTiles, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingRowTiles, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT},
};
}  // namespace

ShaftsPass::ShaftsPass(const PassContext& ctx, VkFormat colorFormat, const ShaftsVariant& variant)
    : ctx_(ctx), variant_(variant), bindings_(*ctx.dev, kBindings, ctx.slots) {
  gpu::GraphicsPipelineDesc d;
  const bool volumes = variant.decomposition == 0;
  if (volumes) {
    d.vertexSpirv = kVolumesVertSpv;
    if (variant.irradiance) {
      d.fragmentSpirv = kVolumesFragIrradianceSpv;
      d.colorAttachments = 2;
    } else {
      d.fragmentSpirv = kVolumesFragSpv;
    }
  } else {
    d.vertexSpirv = kShaftsVertSpv;
    d.fragmentSpirv = kShaftsFragSpv;
  }
  d.spec = {{gpu::kSpecQuadrature, variant.quadrature},
            {gpu::kSpecPhase, variant.phase},
            {gpu::kSpecTrivial, variant.shading},
            {gpu::kSpecHasDepth, variant.depth ? 1u : 0u},
            {gpu::kSpecHasObjects, variant.objects ? 1u : 0u},
            {gpu::kSpecHasReceivers, variant.receivers ? 1u : 0u},
            {gpu::kSpecHasOccluders, variant.occluders ? 1u : 0u},
            {gpu::kSpecRowRefine, 0u},
            {gpu::kSpecRarePieces, volumes ? 0u : 1u}};
  d.colorFormat = colorFormat;
  pipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, bindings_.layout(), d);
  if (volumes) {
    d.spec.back().value = 1u;
    rarePipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, bindings_.layout(), d);
  }
  if (volumes && variant.rowRefine) {  // the stencil holds the marks (row_refine.comp)
    d.fragmentSpirv = kVolumesFragRefineSpv;
    d.stencilFormat = variant.stencilFormat;
    d.spec[d.spec.size() - 2].value = 1u;
    refineRarePipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, bindings_.layout(), d);
    d.spec.back().value = 0u;
    refinePipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, bindings_.layout(), d);
  }
}

void ShaftsPass::record(VkCommandBuffer cmd, const FrameBuffers& fb, uint32_t batch, bool refine) const {
  const auto& fn = *ctx_.dev->fn;
  const VkDeviceSize offset = offsetof(gpu::CountersGpu, draws) + VkDeviceSize(batch) * sizeof(gpu::uvec4);
  bindings_.bind(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fb.slot);
  for (const gpu::OwnedPipeline* p : {refine ? &refinePipeline_ : &pipeline_, refine ? &refineRarePipeline_ : &rarePipeline_}) {
    if (!p->get()) continue;
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->get());
    fn.vkCmdDrawIndirect(cmd, fb.counters, offset, 1, sizeof(VkDrawIndirectCommand));
  }
}

}  // namespace lightshafts::passes
