// Per-device Vulkan function table: the module never uses global function pointers (volk-style
// globals would allow one device per process). Loaded from the host's vkGetInstanceProcAddr.
#pragma once

#include <vulkan/vulkan.h>

namespace lightshafts::gpu {

#define LIGHTSHAFTS_INSTANCE_FUNCTIONS(X)    \
  X(vkGetDeviceProcAddr)                     \
  X(vkGetPhysicalDeviceProperties)           \
  X(vkGetPhysicalDeviceMemoryProperties)     \
  X(vkGetPhysicalDeviceFormatProperties)     \
  X(vkGetPhysicalDeviceFeatures2)            \
  X(vkGetPhysicalDeviceQueueFamilyProperties)

#define LIGHTSHAFTS_DEVICE_FUNCTIONS(X) \
  X(vkCreateBuffer)                     \
  X(vkDestroyBuffer)                    \
  X(vkCreateImage)                      \
  X(vkDestroyImage)                     \
  X(vkCreateImageView)                  \
  X(vkDestroyImageView)                 \
  X(vkCreateSampler)                    \
  X(vkDestroySampler)                   \
  X(vkGetBufferMemoryRequirements)      \
  X(vkGetImageMemoryRequirements)       \
  X(vkAllocateMemory)                   \
  X(vkFreeMemory)                       \
  X(vkBindBufferMemory)                 \
  X(vkBindImageMemory)                  \
  X(vkMapMemory)                        \
  X(vkUnmapMemory)                      \
  X(vkCreateShaderModule)               \
  X(vkDestroyShaderModule)              \
  X(vkCreatePipelineLayout)             \
  X(vkDestroyPipelineLayout)            \
  X(vkCreateComputePipelines)           \
  X(vkCreateGraphicsPipelines)          \
  X(vkDestroyPipeline)                  \
  X(vkCreateDescriptorSetLayout)        \
  X(vkDestroyDescriptorSetLayout)       \
  X(vkCreateDescriptorPool)             \
  X(vkDestroyDescriptorPool)            \
  X(vkAllocateDescriptorSets)           \
  X(vkUpdateDescriptorSets)             \
  X(vkCreateQueryPool)                  \
  X(vkDestroyQueryPool)                 \
  X(vkGetQueryPoolResults)              \
  X(vkCmdResetQueryPool)                \
  X(vkCmdWriteTimestamp2)               \
  X(vkCmdBeginQuery)                    \
  X(vkCmdEndQuery)                      \
  X(vkCmdBindPipeline)                  \
  X(vkCmdBindDescriptorSets)            \
  X(vkCmdPushConstants)                 \
  X(vkCmdDispatch)                      \
  X(vkCmdDraw)                          \
  X(vkCmdDrawIndirect)                  \
  X(vkCmdDrawIndexed)                   \
  X(vkCmdBindVertexBuffers)             \
  X(vkCmdBindIndexBuffer)               \
  X(vkCmdPipelineBarrier2)              \
  X(vkCmdBeginRendering)                \
  X(vkCmdEndRendering)                  \
  X(vkCmdSetViewport)                   \
  X(vkCmdSetScissor)                    \
  X(vkCmdFillBuffer)                    \
  X(vkCmdCopyBuffer)                    \
  X(vkCmdUpdateBuffer)

struct VkFunctions {
#define LIGHTSHAFTS_DECLARE(name) PFN_##name name = nullptr;
  LIGHTSHAFTS_INSTANCE_FUNCTIONS(LIGHTSHAFTS_DECLARE)
  LIGHTSHAFTS_DEVICE_FUNCTIONS(LIGHTSHAFTS_DECLARE)
#undef LIGHTSHAFTS_DECLARE

  // Returns the name of the first function that could not be loaded, or nullptr.
  const char* load(PFN_vkGetInstanceProcAddr getInstanceProcAddr, VkInstance instance, VkDevice device) {
#define LIGHTSHAFTS_LOAD_INSTANCE(name)                                                 \
  name = reinterpret_cast<PFN_##name>(getInstanceProcAddr(instance, #name));           \
  if (!name) return #name;
    LIGHTSHAFTS_INSTANCE_FUNCTIONS(LIGHTSHAFTS_LOAD_INSTANCE)
#undef LIGHTSHAFTS_LOAD_INSTANCE
#define LIGHTSHAFTS_LOAD_DEVICE(name)                                        \
  name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name)); \
  if (!name) return #name;
    LIGHTSHAFTS_DEVICE_FUNCTIONS(LIGHTSHAFTS_LOAD_DEVICE)
#undef LIGHTSHAFTS_LOAD_DEVICE
    return nullptr;
  }
};

}  // namespace lightshafts::gpu
