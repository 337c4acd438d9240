// The host's images around the renderer's rendering scopes (renderer.h: FrameTarget, DepthTarget,
// OccluderDepth; the occluder depth is handled like the depth):
// the colour target goes to COLOR_ATTACHMENT_OPTIMAL, the depth (if given) to a read-only layout the
// fragment stages sample, each after the host's last use of it (the stages and accesses it named);
// release() gives both back in the layouts the host gave them, before the host's next use.
#pragma once

#include "gpu/device.h"
#include "lightshafts/renderer.h"

namespace lightshafts::frame {

class HostImages {
 public:
  // Checks the targets (and the depth against DeviceInfo::depthFormat); throws gpu::VulkanError
  // naming what is wrong.
  HostImages(const FrameTarget& color, const DepthTarget* depth, VkFormat depthFormat, const OccluderDepth* occluders = nullptr,
             const IrradianceTarget* irradiance = nullptr);
  // The layouts the depth and the occluder depth are sampled in during the frame.
  VkImageLayout depthReadLayout() const { return depthReadLayout_; }
  VkImageLayout occludersReadLayout() const { return occludersReadLayout_; }
  void acquire(const gpu::DeviceRef& dev, VkCommandBuffer cmd) const;
  void release(const gpu::DeviceRef& dev, VkCommandBuffer cmd) const;

 private:
  const FrameTarget& color_;
  const DepthTarget* depth_;
  const OccluderDepth* occluders_;
  const IrradianceTarget* irradiance_;
  VkImageLayout depthReadLayout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImageLayout occludersReadLayout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImageMemoryBarrier2 colorIn_{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  VkImageMemoryBarrier2 depthIn_{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  VkImageMemoryBarrier2 occludersIn_{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  VkImageMemoryBarrier2 irradianceIn_{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
};

}  // namespace lightshafts::frame
