// Internal GPU layer: a device reference, error checking, RAII buffers and images, barriers. Shared
// by the renderer, the headless context and lightshafts-view (the lightshafts_vk_setup target).
// Exceptions are used inside the module and turned into lightshafts::Error at the API boundary.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

#include "gpu/vk_functions.h"

namespace lightshafts::gpu {

struct VulkanError : std::runtime_error {
  VulkanError(const std::string& what, VkResult r) : std::runtime_error(what), result(r) {}
  VkResult result;
};

const char* resultName(VkResult r);

// Throws VulkanError "<what> failed: VK_ERROR_..." unless r is VK_SUCCESS.
inline void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw VulkanError(std::string(what) + " failed: " + resultName(r), r);
}

struct DeviceRef {
  const VkFunctions* fn = nullptr;
  VkDevice device = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory{};
  const VkAllocationCallbacks* allocator = nullptr;
};

// HostVisible and HostReadback buffers are persistently mapped.
enum class MemoryKind { DeviceLocal, HostVisible, HostReadback };

// Picks a memory type: DeviceLocal prefers DEVICE_LOCAL; HostVisible needs HOST_VISIBLE|COHERENT;
// HostReadback (the host reads what the device wrote) needs the same and prefers HOST_CACHED too.
uint32_t findMemoryType(const DeviceRef& dev, uint32_t typeBits, MemoryKind kind);

class Buffer {
 public:
  Buffer() = default;
  Buffer(const DeviceRef& dev, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind, const char* name);
  ~Buffer() { reset(); }
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  void reset();

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  void* mapped() const { return mapped_; }  // non-null for host-visible kinds
  explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

 private:
  const DeviceRef* dev_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

class Image {
 public:
  Image() = default;
  Image(const DeviceRef& dev, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
        VkImageAspectFlags aspect, const char* name);
  ~Image() { reset(); }
  Image(Image&& o) noexcept { *this = std::move(o); }
  Image& operator=(Image&& o) noexcept;
  void reset();

  VkImage handle() const { return image_; }
  VkImageView view() const { return view_; }

 private:
  const DeviceRef* dev_ = nullptr;
  VkImage image_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
};

// A move-only owner of one Vulkan handle with its destroy call.
template <class Handle, auto DestroyMember>
class Owned {
 public:
  Owned() = default;
  Owned(const DeviceRef& dev, Handle h) : dev_(&dev), h_(h) {}
  ~Owned() { reset(); }
  Owned(Owned&& o) noexcept : dev_(o.dev_), h_(std::exchange(o.h_, Handle(VK_NULL_HANDLE))) {}
  Owned& operator=(Owned&& o) noexcept {
    if (this != &o) {
      reset();
      dev_ = o.dev_;
      h_ = std::exchange(o.h_, Handle(VK_NULL_HANDLE));
    }
    return *this;
  }
  void reset() {
    if (h_ != VK_NULL_HANDLE) (dev_->fn->*DestroyMember)(dev_->device, h_, dev_->allocator);
    h_ = VK_NULL_HANDLE;
  }
  Handle get() const { return h_; }
  explicit operator bool() const { return h_ != VK_NULL_HANDLE; }

 private:
  const DeviceRef* dev_ = nullptr;
  Handle h_ = VK_NULL_HANDLE;
};

using OwnedPipeline = Owned<VkPipeline, &VkFunctions::vkDestroyPipeline>;
using OwnedPipelineLayout = Owned<VkPipelineLayout, &VkFunctions::vkDestroyPipelineLayout>;
using OwnedDescriptorSetLayout = Owned<VkDescriptorSetLayout, &VkFunctions::vkDestroyDescriptorSetLayout>;
using OwnedDescriptorPool = Owned<VkDescriptorPool, &VkFunctions::vkDestroyDescriptorPool>;
using OwnedShaderModule = Owned<VkShaderModule, &VkFunctions::vkDestroyShaderModule>;
using OwnedQueryPool = Owned<VkQueryPool, &VkFunctions::vkDestroyQueryPool>;
using OwnedSampler = Owned<VkSampler, &VkFunctions::vkDestroySampler>;

// A buffer barrier, synchronization2 style.
VkBufferMemoryBarrier2 bufferBarrier(VkBuffer buffer, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                                     VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess);
// A layout transition of a whole single-mip, single-layer image.
VkImageMemoryBarrier2 imageBarrier(VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                                   VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage,
                                   VkAccessFlags2 dstAccess);
void cmdBarriers(const DeviceRef& dev, VkCommandBuffer cmd, const VkBufferMemoryBarrier2* buffers, uint32_t bufferCount,
                 const VkImageMemoryBarrier2* images = nullptr, uint32_t imageCount = 0);

}  // namespace lightshafts::gpu
