#include "passes/shafts_pass.h"

#include <lightshafts_spv/shafts_frag.h>
#include <lightshafts_spv/shafts_vert.h>
#include <lightshafts_spv/volumes_frag.h>
#include <lightshafts_spv/volumes_vert.h>

#include <cstddef>

#include "interface.h"

namespace lightshafts::passes {

ShaftsPass::ShaftsPass(const PassContext& ctx, VkFormat colorFormat, const ShaftsVariant& variant)
    : ctx_(ctx), variant_(variant) {
  gpu::GraphicsPipelineDesc d;
  const bool volumes = variant.decomposition == 0;
  if (volumes) {
    d.vertexSpirv = kVolumesVertSpv;
    d.fragmentSpirv = kVolumesFragSpv;
  } else {
    d.vertexSpirv = kShaftsVertSpv;
    d.fragmentSpirv = kShaftsFragSpv;
  }
  d.fragmentSpec = {{gpu::kSpecQuadrature, variant.quadrature},
                    {gpu::kSpecPhase, variant.phase},
                    {gpu::kSpecTrivial, variant.shading},
                    {gpu::kSpecHasDepth, variant.depth ? 1u : 0u}};
  d.colorFormat = colorFormat;
  pipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, ctx.layout, d);
}

void ShaftsPass::record(VkCommandBuffer cmd, const FrameBuffers& fb, uint32_t batch) const {
  bindGraphics(ctx_, cmd, pipeline_.get(), fb.set);
  const VkDeviceSize offset = offsetof(gpu::CountersGpu, draws) + VkDeviceSize(batch) * sizeof(gpu::uvec4);
  ctx_.dev->fn->vkCmdDrawIndirect(cmd, fb.counters, offset, 1, sizeof(VkDrawIndirectCommand));
}

}  // namespace lightshafts::passes
