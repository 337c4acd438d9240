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
}  // namespace

DecomposePass::DecomposePass(const PassContext& ctx, Decomposition decomposition)
    : ctx_(ctx),
      count_(gpu::createComputePipeline(*ctx.dev, ctx.cache, ctx.layout, decomposeSpirv(decomposition), {{gpu::kSpecEmit, 0}})),
      scan_(gpu::createComputePipeline(*ctx.dev, ctx.cache, ctx.layout, kScanCompSpv, {})),
      emit_(gpu::createComputePipeline(*ctx.dev, ctx.cache, ctx.layout, decomposeSpirv(decomposition), {{gpu::kSpecEmit, 1}})) {}

namespace {
constexpr auto kCompute = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
constexpr auto kRW = VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
}  // namespace

void DecomposePass::recordCountAndScan(VkCommandBuffer cmd, const FrameBuffers& fb) const {
  const auto& fn = *ctx_.dev->fn;
  const uint32_t groups = (fb.volumes + gpu::kDecomposeGroupSize - 1) / gpu::kDecomposeGroupSize;
  const gpu::BatchPush none{0, 0};  // the count pass declares the block too
  fn.vkCmdPushConstants(cmd, ctx_.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof none, &none);
  bindCompute(ctx_, cmd, count_.get(), fb.set);
  fn.vkCmdDispatch(cmd, groups, 1, 1);
  VkBufferMemoryBarrier2 toScan = gpu::bufferBarrier(fb.counts, kCompute, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, kCompute, kRW);
  gpu::cmdBarriers(*ctx_.dev, cmd, &toScan, 1);

  bindCompute(ctx_, cmd, scan_.get(), fb.set);
  fn.vkCmdDispatch(cmd, 1, 1, 1);
  VkBufferMemoryBarrier2 toEmit[2] = {
      gpu::bufferBarrier(fb.counts, kCompute, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, kCompute, VK_ACCESS_2_SHADER_STORAGE_READ_BIT),
      gpu::bufferBarrier(fb.counters, kCompute, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                         VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_2_HOST_BIT,
                         VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_2_HOST_READ_BIT)};
  gpu::cmdBarriers(*ctx_.dev, cmd, toEmit, 2);
}

void DecomposePass::recordEmit(VkCommandBuffer cmd, const FrameBuffers& fb, uint32_t batch, uint32_t batchCapacity) const {
  const auto& fn = *ctx_.dev->fn;
  const uint32_t groups = (fb.volumes + gpu::kDecomposeGroupSize - 1) / gpu::kDecomposeGroupSize;
  const gpu::BatchPush window{batch * batchCapacity, (batch + 1) * batchCapacity};
  fn.vkCmdPushConstants(cmd, ctx_.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof window, &window);
  bindCompute(ctx_, cmd, emit_.get(), fb.set);
  fn.vkCmdDispatch(cmd, groups, 1, 1);
  VkBufferMemoryBarrier2 toDraw = gpu::bufferBarrier(fb.vertices, kCompute, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                     VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  gpu::cmdBarriers(*ctx_.dev, cmd, &toDraw, 1);
}

}  // namespace lightshafts::passes
