#include "passes/composite_pass.h"

#include <lightshafts_spv/composite_frag.h>
#include <lightshafts_spv/composite_vert.h>

#include "interface.h"

namespace lightshafts::passes {

CompositePass::CompositePass(const PassContext& ctx, VkFormat colorFormat, const CompositeVariant& variant)
    : ctx_(ctx), variant_(variant) {
  gpu::GraphicsPipelineDesc d;
  d.vertexSpirv = kCompositeVertSpv;
  d.fragmentSpirv = kCompositeFragSpv;
  d.fragmentSpec = {{gpu::kSpecHasSky, variant.surfaceTerm ? 1u : 0u},
                    {gpu::kSpecHasAmbient, variant.ambient ? 1u : 0u},
                    {gpu::kSpecHasDepth, variant.depth ? 1u : 0u}};
  d.colorFormat = colorFormat;
  pipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, ctx.layout, d);
}

void CompositePass::record(VkCommandBuffer cmd, const FrameBuffers& fb) const {
  bindGraphics(ctx_, cmd, pipeline_.get(), fb.set);
  ctx_.dev->fn->vkCmdDraw(cmd, 3, 1, 0, 0);
}

}  // namespace lightshafts::passes
