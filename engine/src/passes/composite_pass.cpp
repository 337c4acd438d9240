#include "passes/composite_pass.h"

#include <lightshafts_spv/composite_frag.h>
#include <lightshafts_spv/composite_vert.h>

#include "interface.h"

namespace lightshafts::passes {

namespace {
constexpr BindingUse kBindings[] = {
    {gpu::kBindingFrame, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingDepth, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingObjectTriangles, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingShaftRows, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
    {gpu::kBindingRowFlags, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
};
}  // namespace

CompositePass::CompositePass(const PassContext& ctx, VkFormat colorFormat, const CompositeVariant& variant)
    : ctx_(ctx), variant_(variant), bindings_(*ctx.dev, kBindings, ctx.slots) {
  gpu::GraphicsPipelineDesc d;
  d.vertexSpirv = kCompositeVertSpv;
  d.fragmentSpirv = kCompositeFragSpv;
  d.spec = {{gpu::kSpecHasSky, variant.surfaceTerm ? 1u : 0u},
                    {gpu::kSpecHasAmbient, variant.ambient ? 1u : 0u},
                    {gpu::kSpecHasDepth, variant.depth ? 1u : 0u},
                    {gpu::kSpecWaveCount, variant.waves},
                    {gpu::kSpecShaftRows, variant.shaftRows ? 1u : 0u},
                    {gpu::kSpecRowRefine, variant.rowRefine ? 1u : 0u}};
  d.colorFormat = colorFormat;
  pipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, bindings_.layout(), d);
}

void CompositePass::record(VkCommandBuffer cmd, const FrameBuffers& fb) const {
  ctx_.dev->fn->vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_.get());
  bindings_.bind(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fb.slot);
  ctx_.dev->fn->vkCmdDraw(cmd, 3, 1, 0, 0);
}

}  // namespace lightshafts::passes
