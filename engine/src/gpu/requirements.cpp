#include "gpu/requirements.h"

namespace lightshafts::gpu {

Missing missingDeviceFeature(uint32_t apiVersion, const VkPhysicalDeviceVulkan13Features& f13) {
  if (apiVersion < VK_API_VERSION_1_3) {
    return {"supports Vulkan " + std::to_string(VK_API_VERSION_MAJOR(apiVersion)) + "." +
                std::to_string(VK_API_VERSION_MINOR(apiVersion)) + "; lightshafts needs 1.3",
            VK_ERROR_INCOMPATIBLE_DRIVER};
  }
  if (!f13.dynamicRendering) return {"lacks the Vulkan 1.3 feature dynamicRendering", VK_ERROR_FEATURE_NOT_PRESENT};
  if (!f13.synchronization2) return {"lacks the Vulkan 1.3 feature synchronization2", VK_ERROR_FEATURE_NOT_PRESENT};
  return {};
}

Missing missingRequirement(const DeviceCapabilities& caps) {
  if (Missing m = missingDeviceFeature(caps.apiVersion, caps.features13)) return m;
  if (!(caps.colorFormatFeatures & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT)) {
    return {"cannot blend into colour format " + std::to_string(int(caps.colorFormat)) +
                " (VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT is missing)",
            VK_ERROR_FORMAT_NOT_SUPPORTED};
  }
  const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
  if ((caps.queueFlags & need) != need) {
    return {"has no graphics+compute support in the given queue family (queueFlags " + std::to_string(caps.queueFlags) + ")",
            VK_ERROR_INITIALIZATION_FAILED};
  }
  if (caps.maxPerStageStorageBuffers < kStorageBuffersPerStage) {
    return {"allows " + std::to_string(caps.maxPerStageStorageBuffers) + " storage buffers per shader stage; lightshafts needs " +
                std::to_string(kStorageBuffersPerStage) + " (maxPerStageDescriptorStorageBuffers)",
            VK_ERROR_FEATURE_NOT_PRESENT};
  }
  return {};
}

}  // namespace lightshafts::gpu
