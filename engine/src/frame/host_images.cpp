#include "frame/host_images.h"

#include <cmath>
#include <string>

namespace lightshafts::frame {

namespace {
void checkColor(const FrameTarget& t) {
  if (!t.image || !t.view || t.width == 0 || t.height == 0)
    throw gpu::VulkanError("frame target has no image, view or extent", VK_ERROR_INITIALIZATION_FAILED);
}

// The layout a host depth image in `layout` is sampled in (attachment layouts become their read-only
// twins; read-only layouts stay).
VkImageLayout sampledLayoutOf(VkImageLayout layout, const char* what) {
  switch (layout) {
    case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL: return VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL;
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL: return VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL: return layout;
    default:
      throw gpu::VulkanError(std::string(what) + ".layout " + std::to_string(int(layout)) +
                                 " cannot be sampled (renderer.h: DepthTarget lists the layouts)",
                             VK_ERROR_INITIALIZATION_FAILED);
  }
}

VkImageLayout readLayoutOf(const DepthTarget& d, VkFormat depthFormat) {
  if (depthFormat == VK_FORMAT_UNDEFINED)
    throw gpu::VulkanError("frame.depth given but DeviceInfo::depthFormat is VK_FORMAT_UNDEFINED", VK_ERROR_INITIALIZATION_FAILED);
  if (!d.image || !d.view) throw gpu::VulkanError("frame.depth has no image or view", VK_ERROR_INITIALIZATION_FAILED);
  if (!(d.zNear > 0.0f) || !(d.zFar == 0.0f || d.zFar > d.zNear))
    throw gpu::VulkanError("frame.depth: need zNear > 0 and zFar > zNear (or 0 for an infinite far plane)",
                           VK_ERROR_INITIALIZATION_FAILED);
  return sampledLayoutOf(d.layout, "frame.depth");
}

bool isDepthFormat(VkFormat f) {
  switch (f) {
    case VK_FORMAT_D16_UNORM:
    case VK_FORMAT_X8_D24_UNORM_PACK32:
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_D16_UNORM_S8_UINT:
    case VK_FORMAT_D24_UNORM_S8_UINT:
    case VK_FORMAT_D32_SFLOAT_S8_UINT: return true;
    default: return false;
  }
}

void checkOccluders(const OccluderDepth& o) {
  if (!o.image || !o.view || o.width == 0 || o.height == 0)
    throw gpu::VulkanError("frame.occluders has no image, view or extent", VK_ERROR_INITIALIZATION_FAILED);
  if (!isDepthFormat(o.format))
    throw gpu::VulkanError("frame.occluders.format " + std::to_string(int(o.format)) + " is not a depth format", VK_ERROR_INITIALIZATION_FAILED);
  for (const float m : o.worldToClip)
    if (!std::isfinite(m)) throw gpu::VulkanError("frame.occluders.worldToClip is not finite", VK_ERROR_INITIALIZATION_FAILED);
  if (o.worldToClip[15] != 1.0f || o.worldToClip[3] != 0.0f || o.worldToClip[7] != 0.0f || o.worldToClip[11] != 0.0f)
    throw gpu::VulkanError("frame.occluders.worldToClip is not orthographic (use Renderer::occluderProjection())",
                           VK_ERROR_INITIALIZATION_FAILED);
}

bool hasStencil(VkFormat f) {
  return f == VK_FORMAT_D24_UNORM_S8_UINT || f == VK_FORMAT_D32_SFLOAT_S8_UINT || f == VK_FORMAT_D16_UNORM_S8_UINT;
}

// A sampled depth image's barrier from the host's last use to the readers' (fragment stages).
VkImageMemoryBarrier2 sampledIn(VkImage image, VkFormat format, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 lastStage,
                                VkAccessFlags2 lastAccess, VkPipelineStageFlags2 readers = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT) {
  const VkImageAspectFlags aspect = VK_IMAGE_ASPECT_DEPTH_BIT | (hasStencil(format) ? VK_IMAGE_ASPECT_STENCIL_BIT : 0);
  return gpu::imageBarrier(image, aspect, from, to, lastStage, lastAccess, readers, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}

// Its way back: reads only, so an execution dependency suffices.
VkImageMemoryBarrier2 sampledOut(const VkImageMemoryBarrier2& in, VkPipelineStageFlags2 lastStage, VkAccessFlags2 lastAccess) {
  VkImageMemoryBarrier2 back = in;
  back.srcStageMask = in.dstStageMask;
  back.srcAccessMask = VK_ACCESS_2_NONE;
  back.dstStageMask = lastStage;
  back.dstAccessMask = lastAccess;
  back.oldLayout = in.newLayout;
  back.newLayout = in.oldLayout;
  return back;
}

// A colour attachment's barrier from the host's last use to the renderer's blends.
VkImageMemoryBarrier2 attachmentIn(VkImage image, VkImageLayout from, VkPipelineStageFlags2 lastStage, VkAccessFlags2 lastAccess) {
  return gpu::imageBarrier(image, VK_IMAGE_ASPECT_COLOR_BIT, from, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, lastStage, lastAccess,
                           VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                           VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
}

// Its way back to the host's layout (none where it stays in COLOR_ATTACHMENT_OPTIMAL or was UNDEFINED).
bool attachmentOut(const VkImageMemoryBarrier2& in, VkPipelineStageFlags2 lastStage, VkAccessFlags2 lastAccess, VkImageMemoryBarrier2& back) {
  if (in.oldLayout == VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL || in.oldLayout == VK_IMAGE_LAYOUT_UNDEFINED) return false;
  back = in;
  back.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  back.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  back.dstStageMask = lastStage;
  back.dstAccessMask = lastAccess;
  back.oldLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  back.newLayout = in.oldLayout;
  return true;
}
}  // namespace

HostImages::HostImages(const FrameTarget& color, const DepthTarget* depth, VkFormat depthFormat, const OccluderDepth* occluders,
                       const IrradianceTarget* irradiance)
    : color_(color), depth_(depth), occluders_(occluders), irradiance_(irradiance) {
  checkColor(color);
  if (irradiance) {
    if (!irradiance->image || !irradiance->view)
      throw gpu::VulkanError("frame.irradiance has no image or view", VK_ERROR_INITIALIZATION_FAILED);
    if (!depth) throw gpu::VulkanError("frame.irradiance needs frame.depth (it is written where the rays end at the host's depth)",
                                       VK_ERROR_INITIALIZATION_FAILED);
    irradianceIn_ = attachmentIn(irradiance->image, irradiance->layout, irradiance->lastStage, irradiance->lastAccess);
  }
  if (occluders) {
    checkOccluders(*occluders);
    occludersReadLayout_ = sampledLayoutOf(occluders->layout, "frame.occluders");
    // read by the tiles pass (compute) and the shafts' fragments
    occludersIn_ = sampledIn(occluders->image, occluders->format, occluders->layout, occludersReadLayout_, occluders->lastStage,
                             occluders->lastAccess, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT);
  }
  colorIn_ = attachmentIn(color.image, color.layout, color.lastStage, color.lastAccess);
  if (!depth) return;
  depthReadLayout_ = readLayoutOf(*depth, depthFormat);
  depthIn_ = sampledIn(depth->image, depthFormat, depth->layout, depthReadLayout_, depth->lastStage, depth->lastAccess);
}

void HostImages::acquire(const gpu::DeviceRef& dev, VkCommandBuffer cmd) const {
  VkImageMemoryBarrier2 in[4] = {colorIn_};
  uint32_t count = 1;
  if (depth_) in[count++] = depthIn_;
  if (occluders_) in[count++] = occludersIn_;
  if (irradiance_) in[count++] = irradianceIn_;
  gpu::cmdBarriers(dev, cmd, nullptr, 0, in, count);
}

void HostImages::release(const gpu::DeviceRef& dev, VkCommandBuffer cmd) const {
  VkImageMemoryBarrier2 out[4];
  uint32_t count = 0;
  if (irradiance_ && attachmentOut(irradianceIn_, irradiance_->lastStage, irradiance_->lastAccess, out[count])) ++count;
  if (attachmentOut(colorIn_, color_.lastStage, color_.lastAccess, out[count])) ++count;
  if (depth_ && depthReadLayout_ != depth_->layout) out[count++] = sampledOut(depthIn_, depth_->lastStage, depth_->lastAccess);
  if (occluders_ && occludersReadLayout_ != occluders_->layout)
    out[count++] = sampledOut(occludersIn_, occluders_->lastStage, occluders_->lastAccess);
  if (count) gpu::cmdBarriers(dev, cmd, nullptr, 0, out, count);
}

}  // namespace lightshafts::frame
