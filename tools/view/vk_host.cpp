// lightshafts-view's Vulkan host (vk_host.h).
#include "vk_host.h"

#include <algorithm>
#include <stdexcept>

namespace lightshafts::view {

namespace {

std::string glfwError() {
  const char* d = nullptr;
  const int code = glfwGetError(&d);
  return code == GLFW_NO_ERROR ? std::string("no GLFW error reported") : std::string(d ? d : "unknown") + " (GLFW error " + std::to_string(code) + ")";
}

}  // namespace

WindowHost::GlfwSession::GlfwSession() {
  if (!glfwInit()) throw NoDisplayError("cannot open a window: " + glfwError() + "; is DISPLAY set? (xvfb-run -a runs it without a screen)");
}
WindowHost::GlfwSession::~GlfwSession() { glfwTerminate(); }

WindowHost::WindowHost(const HostOptions& options) {
  // On failure the destructor does not run: release what was created so far.
  try {
    createInstance(options);
    createWindow(options);
    physical_ = gpu::pickPhysicalDevice(vk_, instance_.handle, options.device, surface_);
    gpu::createDevice(vk_, physical_, {VK_KHR_SWAPCHAIN_EXTENSION_NAME}, device_);
  } catch (...) {
    release();
    throw;
  }
}

WindowHost::~WindowHost() { release(); }

void WindowHost::release() {
  if (VkDevice d = device_.ref.device; d && vk_.vkDestroyDevice && vk_.vkDeviceWaitIdle) {  // loaded first
    vk_.vkDeviceWaitIdle(d);
    destroySwapchain();
    vk_.vkDestroyDevice(d, nullptr);
    device_ = {};
  }
  if (surface_) vk_.vkDestroySurfaceKHR(instance_.handle, surface_, nullptr);
  surface_ = VK_NULL_HANDLE;
  gpu::destroyInstance(vk_, instance_);
  if (window_) glfwDestroyWindow(window_);
  window_ = nullptr;
  glfw_.reset();
}

void WindowHost::checkValidation() const {
  if (log_.count() == 0) return;
  throw std::runtime_error(std::to_string(log_.count()) + " Vulkan validation messages; last: " + log_.last());
}

void WindowHost::createInstance(const HostOptions& opt) {
  glfw_.emplace();
  if (!glfwVulkanSupported()) throw NoDisplayError("GLFW finds no Vulkan loader with window-system support: " + glfwError());
  gpu::InstanceOptions io;
  io.getInstanceProcAddr = reinterpret_cast<PFN_vkGetInstanceProcAddr>(glfwGetInstanceProcAddress(nullptr, "vkGetInstanceProcAddr"));
  if (!io.getInstanceProcAddr) throw std::runtime_error("the Vulkan loader has no vkGetInstanceProcAddr");
  uint32_t glfwExtCount = 0;
  const char** glfwExts = glfwGetRequiredInstanceExtensions(&glfwExtCount);
  if (!glfwExts) throw NoDisplayError("no Vulkan surface extensions for this window system: " + glfwError());
  io.applicationName = "lightshafts-view";
  io.validation = opt.validation;
  io.extensions.assign(glfwExts, glfwExts + glfwExtCount);
  io.log = &log_;
  gpu::createInstance(vk_, io, instance_);
}

void WindowHost::createWindow(const HostOptions& opt) {
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  window_ = glfwCreateWindow(int(opt.width), int(opt.height), "lightshafts-view", nullptr, nullptr);
  if (!window_) throw NoDisplayError("cannot create a window: " + glfwError());
  const VkResult r = glfwCreateWindowSurface(instance_.handle, window_, nullptr, &surface_);
  if (r != VK_SUCCESS) throw NoDisplayError(std::string("glfwCreateWindowSurface failed: ") + gpu::resultName(r) + "; " + glfwError());
}

DeviceInfo WindowHost::deviceInfo(uint32_t framesInFlight, VkFormat colorFormat) const {
  DeviceInfo info;
  info.instance = instance_.handle;
  info.physicalDevice = physical_.handle;
  info.device = device_.ref.device;
  info.queueFamilyIndex = physical_.queueFamily;
  info.getInstanceProcAddr = vk_.vkGetInstanceProcAddr;
  info.framesInFlight = framesInFlight;
  info.colorFormat = colorFormat;
  return info;
}

void WindowHost::recreateSwapchain(uint32_t framesInFlight) {
  destroySwapchain();
  VkSurfaceCapabilitiesKHR caps;
  gpu::check(vk_.vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical_.handle, surface_, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
  if (caps.currentExtent.width != 0xFFFFFFFFu) {
    swap_.extent = caps.currentExtent;
  } else {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    swap_.extent = {std::clamp(uint32_t(w), caps.minImageExtent.width, caps.maxImageExtent.width),
               std::clamp(uint32_t(h), caps.minImageExtent.height, caps.maxImageExtent.height)};
  }
  if (swap_.extent.width == 0 || swap_.extent.height == 0) return;  // minimised: no swapchain until it has a size

  uint32_t n = 0;
  vk_.vkGetPhysicalDeviceSurfaceFormatsKHR(physical_.handle, surface_, &n, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(n);
  vk_.vkGetPhysicalDeviceSurfaceFormatsKHR(physical_.handle, surface_, &n, formats.data());
  if (n == 0) throw std::runtime_error("the window surface offers no formats");
  // An _SRGB format applies the sRGB curve in hardware; a UNORM one gets it in the shader.
  const VkFormat preferred[] = {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM};
  VkSurfaceFormatKHR chosen = formats[0];
  bool found = false;
  for (VkFormat f : preferred) {
    for (const auto& sf : formats)
      if (sf.format == f && sf.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
        chosen = sf;
        found = true;
        break;
      }
    if (found) break;
  }
  if (!found) throw std::runtime_error("the window surface offers no 8-bit RGBA/BGRA format in the sRGB colour space");
  swap_.format = chosen.format;
  swap_.encodeSrgb = swap_.format == VK_FORMAT_B8G8R8A8_UNORM || swap_.format == VK_FORMAT_R8G8B8A8_UNORM;
  swap_.readable = caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT;

  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = std::max(caps.minImageCount, framesInFlight + 1);
  if (caps.maxImageCount > 0) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = chosen.format;
  ci.imageColorSpace = chosen.colorSpace;
  ci.imageExtent = swap_.extent;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (swap_.readable ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  if (!(caps.supportedCompositeAlpha & ci.compositeAlpha)) {
    for (uint32_t bit = 1; bit <= VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR; bit <<= 1)
      if (caps.supportedCompositeAlpha & bit) {
        ci.compositeAlpha = VkCompositeAlphaFlagBitsKHR(bit);
        break;
      }
  }
  ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always supported
  ci.clipped = VK_TRUE;
  gpu::check(vk_.vkCreateSwapchainKHR(device(), &ci, nullptr, &swap_.handle), "vkCreateSwapchainKHR");
  vk_.vkGetSwapchainImagesKHR(device(), swap_.handle, &n, nullptr);
  swap_.images.resize(n);
  vk_.vkGetSwapchainImagesKHR(device(), swap_.handle, &n, swap_.images.data());
  for (VkImage img : swap_.images) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = swap_.format;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView v;
    gpu::check(vk_.vkCreateImageView(device(), &vi, nullptr, &v), "vkCreateImageView");
    swap_.views.push_back(v);
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s;
    gpu::check(vk_.vkCreateSemaphore(device(), &sci, nullptr, &s), "vkCreateSemaphore");
    swap_.rendered.push_back(s);
  }
}

void WindowHost::destroySwapchain() {
  for (VkImageView v : swap_.views) vk_.vkDestroyImageView(device(), v, nullptr);
  for (VkSemaphore s : swap_.rendered) vk_.vkDestroySemaphore(device(), s, nullptr);
  swap_.views.clear();
  swap_.rendered.clear();
  swap_.images.clear();
  if (swap_.handle) vk_.vkDestroySwapchainKHR(device(), swap_.handle, nullptr);
  swap_.handle = VK_NULL_HANDLE;
}

}  // namespace lightshafts::view
