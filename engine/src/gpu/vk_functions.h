// Vulkan function tables: the module never uses global function pointers (volk-style globals would
// allow one device per process). Everything is loaded from the host's vkGetInstanceProcAddr.
//
// Each function is named once, in one list: what the renderer calls (VkFunctions), and what a host
// calls besides (HostFunctions: the headless context and lightshafts-view, vk_setup.h).
#pragma once

#include <vulkan/vulkan.h>

namespace lightshafts::gpu {

// ---- the renderer ---------------------------------------------------------------------------------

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
  X(vkCmdCopyBufferToImage)             \
  X(vkCmdUpdateBuffer)

// ---- a host, besides -------------------------------------------------------------------------------

// Loaded with a null instance: the instance does not exist yet.
#define LIGHTSHAFTS_HOST_GLOBAL_FUNCTIONS(X) \
  X(vkCreateInstance)                        \
  X(vkEnumerateInstanceLayerProperties)

#define LIGHTSHAFTS_HOST_INSTANCE_FUNCTIONS(X) \
  X(vkDestroyInstance)                         \
  X(vkEnumeratePhysicalDevices)                \
  X(vkGetPhysicalDeviceProperties2)            \
  X(vkCreateDevice)

// With VK_EXT_debug_utils (validation on).
#define LIGHTSHAFTS_DEBUG_UTILS_FUNCTIONS(X) \
  X(vkCreateDebugUtilsMessengerEXT)          \
  X(vkDestroyDebugUtilsMessengerEXT)

// With VK_KHR_surface (a window).
#define LIGHTSHAFTS_SURFACE_FUNCTIONS(X)       \
  X(vkGetPhysicalDeviceSurfaceSupportKHR)      \
  X(vkGetPhysicalDeviceSurfaceCapabilitiesKHR) \
  X(vkGetPhysicalDeviceSurfaceFormatsKHR)      \
  X(vkDestroySurfaceKHR)

#define LIGHTSHAFTS_HOST_DEVICE_FUNCTIONS(X) \
  X(vkDestroyDevice)                         \
  X(vkDeviceWaitIdle)                        \
  X(vkGetDeviceQueue)                        \
  X(vkCreateCommandPool)                     \
  X(vkDestroyCommandPool)                    \
  X(vkAllocateCommandBuffers)                \
  X(vkResetCommandBuffer)                    \
  X(vkBeginCommandBuffer)                    \
  X(vkEndCommandBuffer)                      \
  X(vkQueueSubmit)                           \
  X(vkCreateFence)                           \
  X(vkDestroyFence)                          \
  X(vkWaitForFences)                         \
  X(vkResetFences)                           \
  X(vkCreateSemaphore)                       \
  X(vkDestroySemaphore)                      \
  X(vkCmdClearColorImage)                    \
  X(vkCmdCopyImageToBuffer)

// With VK_KHR_swapchain (a window).
#define LIGHTSHAFTS_SWAPCHAIN_FUNCTIONS(X) \
  X(vkCreateSwapchainKHR)                  \
  X(vkDestroySwapchainKHR)                 \
  X(vkGetSwapchainImagesKHR)               \
  X(vkAcquireNextImageKHR)                 \
  X(vkQueuePresentKHR)

#define LIGHTSHAFTS_DECLARE_FUNCTION(name) PFN_##name name = nullptr;
// Inside a loader: returns the name of a function that cannot be loaded.
#define LIGHTSHAFTS_LOAD_INSTANCE_FUNCTION(name)                                    \
  name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(instance, #name)); \
  if (!name) return #name;
#define LIGHTSHAFTS_LOAD_DEVICE_FUNCTION(name)                                  \
  name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name)); \
  if (!name) return #name;

struct VkFunctions {
  PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
  LIGHTSHAFTS_INSTANCE_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)
  LIGHTSHAFTS_DEVICE_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)

  // Returns the name of the first function that could not be loaded, or nullptr.
  const char* load(PFN_vkGetInstanceProcAddr getInstanceProcAddr, VkInstance instance, VkDevice device) {
    vkGetInstanceProcAddr = getInstanceProcAddr;
    if (const char* missing = loadInstanceLevel(instance)) return missing;
    return loadDeviceLevel(device);
  }

 protected:
  const char* loadInstanceLevel(VkInstance instance) {
    LIGHTSHAFTS_INSTANCE_FUNCTIONS(LIGHTSHAFTS_LOAD_INSTANCE_FUNCTION)
    return nullptr;
  }
  const char* loadDeviceLevel(VkDevice device) {
    LIGHTSHAFTS_DEVICE_FUNCTIONS(LIGHTSHAFTS_LOAD_DEVICE_FUNCTION)
    return nullptr;
  }
};

// The renderer's table and a host's own functions, loaded in three steps as the host creates its
// instance and device (vk_setup.h does). Each returns the name of the first function that could not
// be loaded, or nullptr; the extension groups are loaded only where the extension is enabled.
struct HostFunctions : VkFunctions {
  LIGHTSHAFTS_HOST_GLOBAL_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)
  LIGHTSHAFTS_HOST_INSTANCE_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)
  LIGHTSHAFTS_DEBUG_UTILS_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)
  LIGHTSHAFTS_SURFACE_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)
  LIGHTSHAFTS_HOST_DEVICE_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)
  LIGHTSHAFTS_SWAPCHAIN_FUNCTIONS(LIGHTSHAFTS_DECLARE_FUNCTION)

  const char* loadGlobal(PFN_vkGetInstanceProcAddr getInstanceProcAddr) {
    vkGetInstanceProcAddr = getInstanceProcAddr;
    const VkInstance instance = VK_NULL_HANDLE;
    LIGHTSHAFTS_HOST_GLOBAL_FUNCTIONS(LIGHTSHAFTS_LOAD_INSTANCE_FUNCTION)
    return nullptr;
  }
  const char* loadInstance(VkInstance instance, bool debugUtils, bool surface) {
    // First: vkDestroyInstance, so that a function missing below still lets the caller clean up.
    LIGHTSHAFTS_HOST_INSTANCE_FUNCTIONS(LIGHTSHAFTS_LOAD_INSTANCE_FUNCTION)
    if (const char* missing = loadInstanceLevel(instance)) return missing;
    if (debugUtils) {
      LIGHTSHAFTS_DEBUG_UTILS_FUNCTIONS(LIGHTSHAFTS_LOAD_INSTANCE_FUNCTION)
    }
    if (surface) {
      LIGHTSHAFTS_SURFACE_FUNCTIONS(LIGHTSHAFTS_LOAD_INSTANCE_FUNCTION)
    }
    return nullptr;
  }
  const char* loadDevice(VkDevice device, bool swapchain) {
    LIGHTSHAFTS_HOST_DEVICE_FUNCTIONS(LIGHTSHAFTS_LOAD_DEVICE_FUNCTION)  // first: vkDestroyDevice, vkDeviceWaitIdle
    if (const char* missing = loadDeviceLevel(device)) return missing;
    if (swapchain) {
      LIGHTSHAFTS_SWAPCHAIN_FUNCTIONS(LIGHTSHAFTS_LOAD_DEVICE_FUNCTION)
    }
    return nullptr;
  }
};

#undef LIGHTSHAFTS_DECLARE_FUNCTION
#undef LIGHTSHAFTS_LOAD_INSTANCE_FUNCTION
#undef LIGHTSHAFTS_LOAD_DEVICE_FUNCTION

}  // namespace lightshafts::gpu
