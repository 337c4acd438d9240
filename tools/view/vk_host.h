// lightshafts-view's Vulkan host: the GLFW window, an instance (with the validation messenger when
// asked), the window surface, a device that can present to it, one queue, the swapchain, and small
// image/buffer helpers. Everything a host engine owns; the renderer only gets deviceInfo().
#pragma once

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <atomic>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lightshafts/renderer.h"
#include "viewer.h"  // NoDisplayError

namespace lightshafts::view {

// The engine's build defines VK_NO_PROTOTYPES: every function is loaded, through the loader GLFW
// found (glfwGetInstanceProcAddress).
#define VIEW_INSTANCE_FUNCTIONS(X)             \
  X(vkDestroyInstance)                         \
  X(vkEnumeratePhysicalDevices)                \
  X(vkGetPhysicalDeviceProperties)             \
  X(vkGetPhysicalDeviceQueueFamilyProperties)  \
  X(vkGetPhysicalDeviceFeatures2)              \
  X(vkGetPhysicalDeviceMemoryProperties)       \
  X(vkGetPhysicalDeviceSurfaceSupportKHR)      \
  X(vkGetPhysicalDeviceSurfaceCapabilitiesKHR) \
  X(vkGetPhysicalDeviceSurfaceFormatsKHR)      \
  X(vkDestroySurfaceKHR)                       \
  X(vkCreateDevice)                            \
  X(vkGetDeviceProcAddr)                       \
  X(vkCreateDebugUtilsMessengerEXT)            \
  X(vkDestroyDebugUtilsMessengerEXT)

#define VIEW_DEVICE_FUNCTIONS(X)    \
  X(vkDestroyDevice)                \
  X(vkGetDeviceQueue)               \
  X(vkDeviceWaitIdle)               \
  X(vkCreateSwapchainKHR)           \
  X(vkDestroySwapchainKHR)          \
  X(vkGetSwapchainImagesKHR)        \
  X(vkAcquireNextImageKHR)          \
  X(vkQueuePresentKHR)              \
  X(vkQueueSubmit)                  \
  X(vkCreateImageView)              \
  X(vkDestroyImageView)             \
  X(vkCreateImage)                  \
  X(vkDestroyImage)                 \
  X(vkGetImageMemoryRequirements)   \
  X(vkBindImageMemory)              \
  X(vkCreateBuffer)                 \
  X(vkDestroyBuffer)                \
  X(vkGetBufferMemoryRequirements)  \
  X(vkBindBufferMemory)             \
  X(vkAllocateMemory)               \
  X(vkFreeMemory)                   \
  X(vkMapMemory)                    \
  X(vkCreateCommandPool)            \
  X(vkDestroyCommandPool)           \
  X(vkAllocateCommandBuffers)       \
  X(vkBeginCommandBuffer)           \
  X(vkEndCommandBuffer)             \
  X(vkResetCommandBuffer)           \
  X(vkCreateFence)                  \
  X(vkDestroyFence)                 \
  X(vkWaitForFences)                \
  X(vkResetFences)                  \
  X(vkCreateSemaphore)              \
  X(vkDestroySemaphore)             \
  X(vkCreateShaderModule)           \
  X(vkDestroyShaderModule)          \
  X(vkCreatePipelineLayout)         \
  X(vkDestroyPipelineLayout)        \
  X(vkCreateGraphicsPipelines)      \
  X(vkDestroyPipeline)              \
  X(vkCreateDescriptorSetLayout)    \
  X(vkDestroyDescriptorSetLayout)   \
  X(vkCreateDescriptorPool)         \
  X(vkDestroyDescriptorPool)        \
  X(vkAllocateDescriptorSets)       \
  X(vkUpdateDescriptorSets)         \
  X(vkCreateSampler)                \
  X(vkDestroySampler)               \
  X(vkCmdPipelineBarrier2)          \
  X(vkCmdClearColorImage)           \
  X(vkCmdCopyImageToBuffer)         \
  X(vkCmdBeginRendering)            \
  X(vkCmdEndRendering)              \
  X(vkCmdBindPipeline)              \
  X(vkCmdBindDescriptorSets)        \
  X(vkCmdPushConstants)             \
  X(vkCmdSetViewport)               \
  X(vkCmdSetScissor)                \
  X(vkCmdDraw)

struct Vk {
  PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
  PFN_vkCreateInstance vkCreateInstance = nullptr;
  PFN_vkEnumerateInstanceLayerProperties vkEnumerateInstanceLayerProperties = nullptr;
#define VIEW_DECL(name) PFN_##name name = nullptr;
  VIEW_INSTANCE_FUNCTIONS(VIEW_DECL)
  VIEW_DEVICE_FUNCTIONS(VIEW_DECL)
#undef VIEW_DECL
};

// Throws std::runtime_error "<what> failed: VK_ERROR_... (code)" unless r is VK_SUCCESS.
void check(VkResult r, const char* what);
const char* resultName(VkResult r);

struct HostImage {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
};
struct HostBuffer {  // host-visible, coherent, persistently mapped; TRANSFER_DST
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  VkDeviceSize size = 0;
};

struct Swapchain {
  VkSwapchainKHR handle = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;  // B8G8R8A8/R8G8B8A8, _SRGB preferred
  bool encodeSrgb = false;                // UNORM format: the shader applies the sRGB curve
  bool readable = false;                  // images have TRANSFER_SRC usage (screenshots)
  VkExtent2D extent{};
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkSemaphore> rendered;      // per image: the submit signals it, present waits on it
};

struct HostOptions {
  uint32_t width = 640, height = 480;  // initial window size
  std::string device;                  // name substring or index (also LIGHTSHAFTS_DEVICE)
  bool validation = false;             // also LIGHTSHAFTS_VALIDATION=1; =sync adds synchronization validation
};

class WindowHost {
 public:
  // Throws NoDisplayError when no window can be opened, std::runtime_error otherwise.
  explicit WindowHost(const HostOptions& options);
  ~WindowHost();
  WindowHost(const WindowHost&) = delete;
  WindowHost& operator=(const WindowHost&) = delete;

  const Vk& vk() const { return vk_; }
  GLFWwindow* window() const { return window_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return family_; }
  const std::string& deviceName() const { return deviceName_; }
  // The embedding path: this host's handles for Renderer::create.
  DeviceInfo deviceInfo(uint32_t framesInFlight, VkFormat colorFormat) const;

  // (Re)creates the swapchain at the window's framebuffer size, with at least framesInFlight + 1
  // images; the device must be idle. Leaves swapchain().handle null while the window has no area
  // (minimised).
  void recreateSwapchain(uint32_t framesInFlight);
  const Swapchain& swapchain() const { return swap_; }

  HostImage makeImage(uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage) const;
  void destroy(HostImage& i) const;
  HostBuffer makeHostBuffer(VkDeviceSize size) const;
  void destroy(HostBuffer& b) const;

  // Validation errors and validation warnings so far (with validation on); throws with the count
  // and the last message if there was any.
  void checkValidation() const;

 private:
  void createInstance(const HostOptions& options);
  void createWindow(const HostOptions& options);
  void pickDevice(const HostOptions& options);
  void createDevice();
  void destroySwapchain();
  void release();  // idempotent: the destructor, and a constructor that throws
  uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags want, VkMemoryPropertyFlags fallback) const;
  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

  struct GlfwSession {
    GlfwSession();
    ~GlfwSession();
  };
  std::optional<GlfwSession> glfw_;
  Vk vk_;
  GLFWwindow* window_ = nullptr;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  std::string deviceName_;
  VkDevice device_ = VK_NULL_HANDLE;
  uint32_t family_ = 0;
  VkQueue queue_ = VK_NULL_HANDLE;
  Swapchain swap_;
  bool validation_ = false;
  std::atomic<uint32_t> validationErrors_{0};
  mutable std::mutex messageMutex_;
  std::string lastMessage_;
};

}  // namespace lightshafts::view
