#include "frame/host_images.h"

#include <string>

namespace lightshafts::frame {

namespace {
void checkColor(const FrameTarget& t) {
  if (!t.image || !t.view || t.width == 0 || t.height == 0)
    throw gpu::VulkanError("frame target has no image, view or extent", VK_ERROR_INITIALIZATION_FAILED);
}

// The layout a host depth in `layout` is sampled in (attachment layouts become their read-only
// twins; read-only layouts stay).
VkImageLayout readLayoutOf(const DepthTarget& d, VkFormat depthFormat) {
  if (depthFormat == VK_FORMAT_UNDEFINED)
    throw gpu::VulkanError("frame.depth given but DeviceInfo::depthFormat is VK_FORMAT_UNDEFINED", VK_ERROR_INITIALIZATION_FAILED);
  if (!d.image || !d.view) throw gpu::VulkanError("frame.depth has no image or view", VK_ERROR_INITIALIZATION_FAILED);
  if (!(d.zNear > 0.0f) || !(d.zFar == 0.0f || d.zFar > d.zNear))
    throw gpu::VulkanError("frame.depth: need zNear > 0 and zFar > zNear (or 0 for an infinite far plane)",
                           VK_ERROR_INITIALIZATION_FAILED);
  switch (d.layout) {
    case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL: return VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL;
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL: return VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL: return d.layout;
    default:
      throw gpu::VulkanError("frame.depth.layout " + std::to_string(int(d.layout)) +
                                 " cannot be sampled (renderer.h: DepthTarget lists the layouts)",
                             VK_ERROR_INITIALIZATION_FAILED);
  }
}

bool hasStencil(VkFormat f) {
  return f == VK_FORMAT_D24_UNORM_S8_UINT || f == VK_FORMAT_D32_SFLOAT_S8_UINT || f == VK_FORMAT_D16_UNORM_S8_UINT;
}
}  // namespace

HostImages::HostImages(const FrameTarget& color, const DepthTarget* depth, VkFormat depthFormat)
    : color_(color), depth_(depth) {
  checkColor(color);
  colorIn_.srcStageMask = color.lastStage;
  colorIn_.srcAccessMask = color.lastAccess;
  colorIn_.dstStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  colorIn_.dstAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  colorIn_.oldLayout = color.layout;
  colorIn_.newLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  colorIn_.srcQueueFamilyIndex = colorIn_.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  colorIn_.image = color.image;
  colorIn_.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  if (!depth) return;
  depthReadLayout_ = readLayoutOf(*depth, depthFormat);
  depthIn_.srcStageMask = depth->lastStage;
  depthIn_.srcAccessMask = depth->lastAccess;
  depthIn_.dstStageMask = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
  depthIn_.dstAccessMask = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
  depthIn_.oldLayout = depth->layout;
  depthIn_.newLayout = depthReadLayout_;
  depthIn_.srcQueueFamilyIndex = depthIn_.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  depthIn_.image = depth->image;
  const VkImageAspectFlags aspect = VK_IMAGE_ASPECT_DEPTH_BIT | (hasStencil(depthFormat) ? VK_IMAGE_ASPECT_STENCIL_BIT : 0);
  depthIn_.subresourceRange = {aspect, 0, 1, 0, 1};
}

void HostImages::acquire(const gpu::DeviceRef& dev, VkCommandBuffer cmd) const {
  const VkImageMemoryBarrier2 in[2] = {colorIn_, depthIn_};
  gpu::cmdBarriers(dev, cmd, nullptr, 0, in, depth_ ? 2 : 1);
}

void HostImages::release(const gpu::DeviceRef& dev, VkCommandBuffer cmd) const {
  VkImageMemoryBarrier2 out[2];
  uint32_t count = 0;
  if (color_.layout != VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL && color_.layout != VK_IMAGE_LAYOUT_UNDEFINED) {
    VkImageMemoryBarrier2 back = colorIn_;
    back.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    back.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    back.dstStageMask = color_.lastStage;
    back.dstAccessMask = color_.lastAccess;
    back.oldLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    back.newLayout = color_.layout;
    out[count++] = back;
  }
  if (depth_ && depthReadLayout_ != depth_->layout) {
    VkImageMemoryBarrier2 back = depthIn_;
    back.srcStageMask = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    back.srcAccessMask = VK_ACCESS_2_NONE;  // reads only: an execution dependency suffices
    back.dstStageMask = depth_->lastStage;
    back.dstAccessMask = depth_->lastAccess;
    back.oldLayout = depthReadLayout_;
    back.newLayout = depth_->layout;
    out[count++] = back;
  }
  if (count) gpu::cmdBarriers(dev, cmd, nullptr, 0, out, count);
}

}  // namespace lightshafts::frame
