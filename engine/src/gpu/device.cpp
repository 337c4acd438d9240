#include "gpu/device.h"

namespace lightshafts::gpu {

const char* resultName(VkResult r) {
  switch (r) {
#define LIGHTSHAFTS_RESULT_CASE(x) \
  case x:          \
    return #x;
    LIGHTSHAFTS_RESULT_CASE(VK_SUCCESS)
    LIGHTSHAFTS_RESULT_CASE(VK_NOT_READY)
    LIGHTSHAFTS_RESULT_CASE(VK_TIMEOUT)
    LIGHTSHAFTS_RESULT_CASE(VK_INCOMPLETE)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_INITIALIZATION_FAILED)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_DEVICE_LOST)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_SURFACE_LOST_KHR)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    LIGHTSHAFTS_RESULT_CASE(VK_SUBOPTIMAL_KHR)
    LIGHTSHAFTS_RESULT_CASE(VK_ERROR_OUT_OF_DATE_KHR)
#undef LIGHTSHAFTS_RESULT_CASE
    default:
      return "VkResult error";
  }
}

uint32_t findMemoryType(const DeviceRef& dev, uint32_t typeBits, MemoryKind kind) {
  const VkMemoryPropertyFlags hostVisible = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  VkMemoryPropertyFlags preferred = hostVisible, required = hostVisible;
  if (kind == MemoryKind::DeviceLocal) preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, required = 0;
  if (kind == MemoryKind::HostReadback) preferred |= VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
  for (const VkMemoryPropertyFlags want : {preferred, required}) {
    for (uint32_t i = 0; i < dev.memory.memoryTypeCount; ++i) {
      if ((typeBits & (1u << i)) && (dev.memory.memoryTypes[i].propertyFlags & want) == want) return i;
    }
  }
  throw VulkanError("no suitable Vulkan memory type", VK_ERROR_OUT_OF_DEVICE_MEMORY);
}

namespace {
// "vkBindBufferMemory (surface, 12 MiB) failed: VK_ERROR_OUT_OF_DEVICE_MEMORY": the call first (the
// cause a host looks up), then what it was for.
std::string failed(const char* call, const char* name, VkDeviceSize bytes, VkResult r) {
  std::string s = std::string(call) + " (" + name;
  if (bytes) s += ", " + (bytes >= (1u << 20) ? std::to_string(bytes >> 20) + " MiB" : std::to_string(bytes) + " bytes");
  return s + ") failed: " + resultName(r);
}
}  // namespace

// Every step that can fail releases what the earlier steps made (a constructor that throws runs no
// destructor): reset() before each throw.
Buffer::Buffer(const DeviceRef& dev, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind, const char* name)
    : dev_(&dev), size_(size) {
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = size;
  ci.usage = usage;
  ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  const auto fail = [&](const char* call, VkDeviceSize bytes, VkResult r) {
    reset();
    throw VulkanError(failed(call, name, bytes, r), r);
  };
  VkResult r = dev.fn->vkCreateBuffer(dev.device, &ci, dev.allocator, &buffer_);
  if (r != VK_SUCCESS) buffer_ = VK_NULL_HANDLE, fail("vkCreateBuffer", size, r);
  VkMemoryRequirements req;
  dev.fn->vkGetBufferMemoryRequirements(dev.device, buffer_, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  try {
    ai.memoryTypeIndex = findMemoryType(dev, req.memoryTypeBits, kind);
  } catch (...) {
    reset();
    throw;
  }
  r = dev.fn->vkAllocateMemory(dev.device, &ai, dev.allocator, &memory_);
  if (r != VK_SUCCESS) memory_ = VK_NULL_HANDLE, fail("vkAllocateMemory", req.size, r);
  r = dev.fn->vkBindBufferMemory(dev.device, buffer_, memory_, 0);
  if (r != VK_SUCCESS) fail("vkBindBufferMemory", 0, r);
  if (kind != MemoryKind::DeviceLocal) {
    r = dev.fn->vkMapMemory(dev.device, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_);
    if (r != VK_SUCCESS) mapped_ = nullptr, fail("vkMapMemory", 0, r);
  }
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    reset();
    dev_ = o.dev_;
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
  }
  return *this;
}

void Buffer::reset() {
  if (!dev_) return;
  if (buffer_) dev_->fn->vkDestroyBuffer(dev_->device, buffer_, dev_->allocator);
  if (memory_) dev_->fn->vkFreeMemory(dev_->device, memory_, dev_->allocator);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
  size_ = 0;
}

Image::Image(const DeviceRef& dev, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
             VkImageAspectFlags aspect, const char* name)
    : dev_(&dev) {
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = format;
  ci.extent = {width, height, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = usage;
  ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  const auto fail = [&](const char* call, VkDeviceSize bytes, VkResult r) {
    reset();
    throw VulkanError(failed(call, name, bytes, r), r);
  };
  VkResult r = dev.fn->vkCreateImage(dev.device, &ci, dev.allocator, &image_);
  if (r != VK_SUCCESS) image_ = VK_NULL_HANDLE, fail("vkCreateImage", 0, r);
  VkMemoryRequirements req;
  dev.fn->vkGetImageMemoryRequirements(dev.device, image_, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  try {
    ai.memoryTypeIndex = findMemoryType(dev, req.memoryTypeBits, MemoryKind::DeviceLocal);
  } catch (...) {
    reset();
    throw;
  }
  r = dev.fn->vkAllocateMemory(dev.device, &ai, dev.allocator, &memory_);
  if (r != VK_SUCCESS) memory_ = VK_NULL_HANDLE, fail("vkAllocateMemory", req.size, r);
  r = dev.fn->vkBindImageMemory(dev.device, image_, memory_, 0);
  if (r != VK_SUCCESS) fail("vkBindImageMemory", 0, r);
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = image_;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {aspect, 0, 1, 0, 1};
  r = dev.fn->vkCreateImageView(dev.device, &vi, dev.allocator, &view_);
  if (r != VK_SUCCESS) view_ = VK_NULL_HANDLE, fail("vkCreateImageView", 0, r);
}

Image& Image::operator=(Image&& o) noexcept {
  if (this != &o) {
    reset();
    dev_ = o.dev_;
    image_ = std::exchange(o.image_, VK_NULL_HANDLE);
    view_ = std::exchange(o.view_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
  }
  return *this;
}

void Image::reset() {
  if (!dev_) return;
  if (view_) dev_->fn->vkDestroyImageView(dev_->device, view_, dev_->allocator);
  if (image_) dev_->fn->vkDestroyImage(dev_->device, image_, dev_->allocator);
  if (memory_) dev_->fn->vkFreeMemory(dev_->device, memory_, dev_->allocator);
  view_ = VK_NULL_HANDLE;
  image_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
}

VkBufferMemoryBarrier2 bufferBarrier(VkBuffer buffer, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                                     VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
  VkBufferMemoryBarrier2 b{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
  b.srcStageMask = srcStage;
  b.srcAccessMask = srcAccess;
  b.dstStageMask = dstStage;
  b.dstAccessMask = dstAccess;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.buffer = buffer;
  b.offset = 0;
  b.size = VK_WHOLE_SIZE;
  return b;
}

VkImageMemoryBarrier2 imageBarrier(VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                                   VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage,
                                   VkAccessFlags2 dstAccess) {
  VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  b.srcStageMask = srcStage;
  b.srcAccessMask = srcAccess;
  b.dstStageMask = dstStage;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  return b;
}

void cmdBarriers(const DeviceRef& dev, VkCommandBuffer cmd, const VkBufferMemoryBarrier2* buffers, uint32_t bufferCount,
                 const VkImageMemoryBarrier2* images, uint32_t imageCount) {
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.bufferMemoryBarrierCount = bufferCount;
  dep.pBufferMemoryBarriers = buffers;
  dep.imageMemoryBarrierCount = imageCount;
  dep.pImageMemoryBarriers = images;
  dev.fn->vkCmdPipelineBarrier2(cmd, &dep);
}

}  // namespace lightshafts::gpu
