// lightshafts-view's Vulkan host: the GLFW window, an instance (with the validation messenger when
// asked), the window surface, a device that can present to it, one queue and the swapchain.
// Everything a host engine owns; the renderer only gets deviceInfo(). The set-up itself is the
// engine's internal module shared with the headless context (engine/src/gpu/vk_setup.h).
#pragma once

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <optional>
#include <string>
#include <vector>

#include "gpu/vk_setup.h"
#include "lightshafts/renderer.h"
#include "viewer.h"  // NoDisplayError

namespace lightshafts::view {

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

  // Every Vulkan function the viewer calls, loaded through the loader GLFW found.
  const gpu::HostFunctions& vk() const { return vk_; }
  const gpu::DeviceRef& dev() const { return device_.ref; }  // for gpu::Buffer and gpu::Image
  GLFWwindow* window() const { return window_; }
  VkDevice device() const { return device_.ref.device; }
  VkQueue queue() const { return device_.queue; }
  uint32_t queueFamily() const { return physical_.queueFamily; }
  const std::string& deviceName() const { return physical_.name; }
  // The embedding path: this host's handles for Renderer::create.
  DeviceInfo deviceInfo(uint32_t framesInFlight, VkFormat colorFormat) const;

  // (Re)creates the swapchain at the window's framebuffer size, with at least framesInFlight + 1
  // images; the device must be idle. Leaves swapchain().handle null while the window has no area
  // (minimised).
  void recreateSwapchain(uint32_t framesInFlight);
  const Swapchain& swapchain() const { return swap_; }

  // Validation errors and validation warnings so far (with validation on); throws with the count
  // and the last message if there was any.
  void checkValidation() const;

 private:
  void createInstance(const HostOptions& options);
  void createWindow(const HostOptions& options);
  void destroySwapchain();
  void release();  // idempotent: the destructor, and a constructor that throws

  struct GlfwSession {
    GlfwSession();
    ~GlfwSession();
  };
  std::optional<GlfwSession> glfw_;
  gpu::HostFunctions vk_;
  gpu::ValidationLog log_;
  gpu::Instance instance_;
  GLFWwindow* window_ = nullptr;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  gpu::PhysicalDeviceChoice physical_;
  gpu::Device device_;
  Swapchain swap_;
};

}  // namespace lightshafts::view
