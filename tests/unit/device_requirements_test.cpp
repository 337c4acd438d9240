// The device requirement check (engine/src/gpu/requirements.h): a device without a needed
// feature is refused with an error naming the feature. Renderer::create and HeadlessContext call
// this function with the structs they query, so these cases stand for devices we do not have.
#include "gpu/requirements.h"

#include <gtest/gtest.h>

namespace lightshafts::gpu {
namespace {

DeviceCapabilities complete() {
  DeviceCapabilities c;
  c.apiVersion = VK_API_VERSION_1_3;
  c.features13 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  c.features13.dynamicRendering = VK_TRUE;
  c.features13.synchronization2 = VK_TRUE;
  c.colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  c.colorFormatFeatures = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT;
  c.queueFlags = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT | VK_QUEUE_TRANSFER_BIT;
  c.maxPerStageStorageBuffers = 4096;
  return c;
}

TEST(DeviceRequirements, CompleteDeviceIsAccepted) {
  EXPECT_FALSE(missingRequirement(complete()));
  EXPECT_EQ(missingRequirement(complete()).what, "");
  DeviceCapabilities newer = complete();
  newer.apiVersion = VK_MAKE_API_VERSION(0, 1, 4, 0);
  EXPECT_FALSE(missingRequirement(newer));
}

TEST(DeviceRequirements, EachMissingFeatureIsNamed) {
  DeviceCapabilities c = complete();
  c.features13.dynamicRendering = VK_FALSE;
  Missing m = missingRequirement(c);
  EXPECT_EQ(m.what, "lacks the Vulkan 1.3 feature dynamicRendering");
  EXPECT_EQ(m.result, VK_ERROR_FEATURE_NOT_PRESENT);

  c = complete();
  c.features13.synchronization2 = VK_FALSE;
  m = missingRequirement(c);
  EXPECT_EQ(m.what, "lacks the Vulkan 1.3 feature synchronization2");
  EXPECT_EQ(m.result, VK_ERROR_FEATURE_NOT_PRESENT);

  c = complete();
  c.apiVersion = VK_MAKE_API_VERSION(0, 1, 2, 198);
  m = missingRequirement(c);
  EXPECT_EQ(m.what, "supports Vulkan 1.2; lightshafts needs 1.3");
  EXPECT_EQ(m.result, VK_ERROR_INCOMPATIBLE_DRIVER);

  c = complete();
  c.colorFormatFeatures = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT;
  m = missingRequirement(c);
  EXPECT_EQ(m.what, "cannot blend into colour format 109 (VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT is missing)");
  EXPECT_EQ(m.result, VK_ERROR_FORMAT_NOT_SUPPORTED);

  c = complete();
  c.queueFlags = VK_QUEUE_COMPUTE_BIT | VK_QUEUE_TRANSFER_BIT;
  m = missingRequirement(c);
  EXPECT_NE(m.what.find("graphics+compute"), std::string::npos) << m.what;
  EXPECT_EQ(m.result, VK_ERROR_INITIALIZATION_FAILED);

  // The frame parameters are a storage buffer too: 5 per stage, one more than Vulkan's minimum.
  c = complete();
  c.maxPerStageStorageBuffers = 4;
  m = missingRequirement(c);
  EXPECT_EQ(m.what, "allows 4 storage buffers per shader stage; lightshafts needs 5 (maxPerStageDescriptorStorageBuffers)");
  EXPECT_EQ(m.result, VK_ERROR_FEATURE_NOT_PRESENT);
  c.maxPerStageStorageBuffers = 5;
  EXPECT_FALSE(missingRequirement(c));
}

// The API version is checked first: a 1.2 device reports no 1.3 features at all, and the message
// must name the version, not a feature it cannot have.
TEST(DeviceRequirements, OldDeviceNamesTheVersionFirst) {
  DeviceCapabilities c{};
  c.apiVersion = VK_MAKE_API_VERSION(0, 1, 1, 0);
  EXPECT_EQ(missingRequirement(c).what, "supports Vulkan 1.1; lightshafts needs 1.3");
  VkPhysicalDeviceVulkan13Features f{};
  f.synchronization2 = VK_TRUE;
  EXPECT_EQ(missingDeviceFeature(VK_API_VERSION_1_3, f).what, "lacks the Vulkan 1.3 feature dynamicRendering");
}

}  // namespace
}  // namespace lightshafts::gpu
