// The device requirements of lightshafts, as a pure function of the queried properties, so that
// the check (and its message) can be tested without a device that lacks anything.
#pragma once

#include <vulkan/vulkan.h>

#include <string>

namespace lightshafts::gpu {

// What the renderer needs from the host's physical device and queue family.
struct DeviceCapabilities {
  uint32_t apiVersion = 0;                       // VkPhysicalDeviceProperties::apiVersion
  VkPhysicalDeviceVulkan13Features features13{}; // from vkGetPhysicalDeviceFeatures2 (only flags read)
  VkFormat colorFormat = VK_FORMAT_UNDEFINED;    // the host's colour target format
  VkFormatFeatureFlags colorFormatFeatures = 0;  // its optimalTilingFeatures
  VkQueueFlags queueFlags = 0;                   // of the queue family given to record()
  uint32_t maxPerStageStorageBuffers = 0;        // VkPhysicalDeviceLimits::maxPerStageDescriptorStorageBuffers
};

// Storage buffers one stage binds at most (the compute passes: frame, surface, counts, vertices,
// counters; interface.h). Vulkan guarantees only 4; every desktop driver has far more.
constexpr uint32_t kStorageBuffersPerStage = 5;

struct Missing {
  std::string what;             // empty: nothing is missing
  VkResult result = VK_SUCCESS; // the VkResult the error carries
  explicit operator bool() const { return !what.empty(); }
};

// The first requirement that does not hold, as one clause naming it, e.g. "lacks the Vulkan 1.3
// feature synchronization2" (callers prefix "device <name> ").
Missing missingRequirement(const DeviceCapabilities& caps);

// The API version and features alone (the headless context checks these before creating a device).
Missing missingDeviceFeature(uint32_t apiVersion, const VkPhysicalDeviceVulkan13Features& features13);

}  // namespace lightshafts::gpu
