// What every pass is given, and what a frame's passes read and write. Each pass owns its pipelines,
// declares the bindings its shaders use (passes/bindings.h: its own set layout, pipeline layout and
// descriptor sets), and records its dispatches and draws with the barriers that order its own
// writes: before them (against the previous frame's uses of the same buffers) and after them (for
// the passes that read them). The renderer orchestrates: it makes the frame's buffers, points every
// pass's descriptors at them, and orders the rendering scopes and the host's images
// (Renderer::Impl::recordFrame, docs/architecture.md).
#pragma once

#include "gpu/device.h"
#include "gpu/pipelines.h"
#include "passes/bindings.h"

namespace lightshafts::passes {

struct PassContext {
  const gpu::DeviceRef* dev = nullptr;
  VkPipelineCache cache = VK_NULL_HANDLE;
  uint32_t slots = 1;  // frames in flight: one descriptor set per slot and pass
};

struct FrameBuffers {  // what a frame's passes read and write (owned by the renderer)
  uint32_t slot = 0;
  VkBuffer surface = VK_NULL_HANDLE;
  VkBuffer counts = VK_NULL_HANDLE;
  VkBuffer vertices = VK_NULL_HANDLE;
  VkBuffer counters = VK_NULL_HANDLE;
  VkBuffer lodScale = VK_NULL_HANDLE;
  uint32_t gridVertices = 0;
  uint32_t volumes = 0;     // drawn: the grid's 2 (N-1)^2, or the level of detail's
  uint32_t lodBlocks = 0;   // coarse blocks of the level of detail (their flux scales)
};

}  // namespace lightshafts::passes
