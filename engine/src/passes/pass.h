// What every pass is given: the device, the pipeline cache, and the frame's shared binding set.
// Each pass owns its pipelines and records its dispatches and draws; the barriers between passes
// are recorded by Renderer::Impl::recordFrame, which orders the whole frame (docs/architecture.md).
#pragma once

#include "gpu/device.h"
#include "gpu/pipelines.h"

namespace lightshafts::passes {

struct PassContext {
  const gpu::DeviceRef* dev = nullptr;
  VkPipelineCache cache = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;  // set 0 = the frame bindings of shaders/shared/interface.h
};

struct FrameBuffers {  // what a frame's passes read and write (owned by the renderer)
  VkDescriptorSet set = VK_NULL_HANDLE;
  VkBuffer surface = VK_NULL_HANDLE;
  VkBuffer counts = VK_NULL_HANDLE;
  VkBuffer vertices = VK_NULL_HANDLE;
  VkBuffer counters = VK_NULL_HANDLE;
  uint32_t gridVertices = 0;
  uint32_t volumes = 0;
};

inline void bindCompute(const PassContext& ctx, VkCommandBuffer cmd, VkPipeline p, VkDescriptorSet set) {
  ctx.dev->fn->vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p);
  ctx.dev->fn->vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, ctx.layout, 0, 1, &set, 0, nullptr);
}

inline void bindGraphics(const PassContext& ctx, VkCommandBuffer cmd, VkPipeline p, VkDescriptorSet set) {
  ctx.dev->fn->vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p);
  ctx.dev->fn->vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ctx.layout, 0, 1, &set, 0, nullptr);
}

}  // namespace lightshafts::passes
