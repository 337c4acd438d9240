#include "passes/decompose_pass.h"

#include <lightshafts_spv/decompose_comp.h>
#include <lightshafts_spv/hulls_comp.h>
#include <lightshafts_spv/scan_comp.h>

#include "interface.h"

namespace lightshafts::passes {

namespace {
template <size_t N>
std::span<const uint32_t> spirv(const uint32_t (&code)[N]) { return code; }
std::span<const uint32_t> decomposeSpirv(Decomposition d) {
  return d == Decomposition::Volumes ? spirv(kHullsCompSpv) : spirv(kDecomposeCompSpv);
}

constexpr auto kCompute = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
constexpr auto kRead = VK_ACCESS_2_SHADER_STORAGE_READ_BIT;
constexpr auto kWrite = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
constexpr VkShaderStageFlags kStages = VK_SHADER_STAGE_COMPUTE_BIT;
// count + emit (hulls.comp / decompose.comp): frame, surface, counts, vertices; scan: frame, counts, counters.
constexpr BindingUse kBindings[] = {
    {gpu::kBindingFrame, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kStages},
    {gpu::kBindingSurface, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kStages},
    {gpu::kBindingCounts, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kStages},
    {gpu::kBindingVertices, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kStages},
    {gpu::kBindingCounters, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kStages},
    {gpu::kBindingLodVolumes, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kStages},
};
constexpr VkPushConstantRange kBatchRange{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::BatchPush)};
}  // namespace

DecomposePass::DecomposePass(const PassContext& ctx, Decomposition decomposition)
    : ctx_(ctx),
      bindings_(*ctx.dev, kBindings, ctx.slots, kBatchRange),
      count_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), decomposeSpirv(decomposition), {{gpu::kSpecEmit, 0}})),
      scan_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), kScanCompSpv, {})),
      emit_(gpu::createComputePipeline(*ctx.dev, ctx.cache, bindings_.layout(), decomposeSpirv(decomposition), {{gpu::kSpecEmit, 1}})) {}

// One dispatch per group of volumes; the push block is the batch's window of triangle slots (the
// count and scan passes declare it too: {0, 0}).
void DecomposePass::dispatch(VkCommandBuffer cmd, VkPipeline pipeline, const FrameBuffers& fb, uint32_t windowBegin,
                             uint32_t windowEnd) const {
  const auto& fn = *ctx_.dev->fn;
  const gpu::BatchPush window{windowBegin, windowEnd};
  fn.vkCmdPushConstants(cmd, bindings_.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof window, &window);
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
  bindings_.bind(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, fb.slot);
  const uint32_t groups = pipeline == scan_.get() ? 1 : (fb.volumes + gpu::kDecomposeGroupSize - 1) / gpu::kDecomposeGroupSize;
  fn.vkCmdDispatch(cmd, groups, 1, 1);
}

void DecomposePass::recordCountAndScan(VkCommandBuffer cmd, const FrameBuffers& fb) const {
  // The previous frame's scan and emit used the counts, and its draws read the counters' indirect
  // arguments, that this frame's count and scan overwrite.
  const VkBufferMemoryBarrier2 before[2] = {
      gpu::bufferBarrier(fb.counts, kCompute, kWrite, kCompute, kRead | kWrite),
      gpu::bufferBarrier(fb.counters, kCompute | VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT, kWrite, kCompute, kRead | kWrite)};
  gpu::cmdBarriers(*ctx_.dev, cmd, before, 2);
  dispatch(cmd, count_.get(), fb, 0, 0);
  const VkBufferMemoryBarrier2 toScan = gpu::bufferBarrier(fb.counts, kCompute, kWrite, kCompute, kRead | kWrite);
  gpu::cmdBarriers(*ctx_.dev, cmd, &toScan, 1);
  dispatch(cmd, scan_.get(), fb, 0, 0);
  const VkBufferMemoryBarrier2 toEmit[2] = {
      gpu::bufferBarrier(fb.counts, kCompute, kWrite, kCompute, kRead),
      gpu::bufferBarrier(fb.counters, kCompute, kWrite, VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_2_HOST_BIT,
                         VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_2_HOST_READ_BIT)};
  gpu::cmdBarriers(*ctx_.dev, cmd, toEmit, 2);
}

void DecomposePass::recordEmit(VkCommandBuffer cmd, const FrameBuffers& fb, uint32_t batch, uint32_t batchCapacity) const {
  const VkBufferMemoryBarrier2 before = gpu::bufferBarrier(
      fb.vertices, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | kCompute, kWrite, kCompute, kWrite);
  gpu::cmdBarriers(*ctx_.dev, cmd, &before, 1);
  dispatch(cmd, emit_.get(), fb, batch * batchCapacity, (batch + 1) * batchCapacity);
  const VkBufferMemoryBarrier2 toDraw =
      gpu::bufferBarrier(fb.vertices, kCompute, kWrite, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, kRead);
  gpu::cmdBarriers(*ctx_.dev, cmd, &toDraw, 1);
}

}  // namespace lightshafts::passes
