// lightshafts-view's Vulkan host (vk_host.h).
#include "vk_host.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace lightshafts::view {

const char* resultName(VkResult r) {
  switch (r) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_SURFACE_LOST_KHR: return "VK_ERROR_SURFACE_LOST_KHR";
    case VK_ERROR_NATIVE_WINDOW_IN_USE_KHR: return "VK_ERROR_NATIVE_WINDOW_IN_USE_KHR";
    case VK_ERROR_OUT_OF_DATE_KHR: return "VK_ERROR_OUT_OF_DATE_KHR";
    case VK_SUBOPTIMAL_KHR: return "VK_SUBOPTIMAL_KHR";
    default: return "VkResult";
  }
}

void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw std::runtime_error(std::string(what) + " failed: " + resultName(r) + " (" + std::to_string(int(r)) + ")");
}

namespace {

bool envFlag(const char* name, const char* value = nullptr) {
  const char* v = std::getenv(name);
  if (!v || !*v || std::strcmp(v, "0") == 0) return false;
  return value ? std::strcmp(v, value) == 0 : true;
}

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
    pickDevice(options);
    createDevice();
  } catch (...) {
    release();
    throw;
  }
}

WindowHost::~WindowHost() { release(); }

void WindowHost::release() {
  if (device_) {
    vk_.vkDeviceWaitIdle(device_);
    destroySwapchain();
    vk_.vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (surface_) vk_.vkDestroySurfaceKHR(instance_, surface_, nullptr);
  surface_ = VK_NULL_HANDLE;
  if (messenger_) vk_.vkDestroyDebugUtilsMessengerEXT(instance_, messenger_, nullptr);
  messenger_ = VK_NULL_HANDLE;
  if (instance_) vk_.vkDestroyInstance(instance_, nullptr);
  instance_ = VK_NULL_HANDLE;
  if (window_) glfwDestroyWindow(window_);
  window_ = nullptr;
  glfw_.reset();
}

VKAPI_ATTR VkBool32 VKAPI_CALL WindowHost::onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
                                                 const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* self = static_cast<WindowHost*>(user);
  const bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  const bool warning = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) && (type & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT);
  if (error || warning) {
    self->validationErrors_.fetch_add(1);
    std::lock_guard lock(self->messageMutex_);
    self->lastMessage_ = data->pMessage ? data->pMessage : "";
    std::fprintf(stderr, "[vulkan %s] %s\n", error ? "error" : "warning", self->lastMessage_.c_str());
  }
  return VK_FALSE;
}

void WindowHost::checkValidation() const {
  if (validationErrors_.load() == 0) return;
  std::lock_guard lock(messageMutex_);
  throw std::runtime_error(std::to_string(validationErrors_.load()) + " Vulkan validation messages; last: " + lastMessage_);
}

void WindowHost::createInstance(const HostOptions& opt) {
  glfw_.emplace();
  if (!glfwVulkanSupported()) throw NoDisplayError("GLFW finds no Vulkan loader with window-system support: " + glfwError());
  vk_.vkGetInstanceProcAddr = reinterpret_cast<PFN_vkGetInstanceProcAddr>(glfwGetInstanceProcAddress(nullptr, "vkGetInstanceProcAddr"));
  if (!vk_.vkGetInstanceProcAddr) throw std::runtime_error("the Vulkan loader has no vkGetInstanceProcAddr");
  vk_.vkCreateInstance = reinterpret_cast<PFN_vkCreateInstance>(vk_.vkGetInstanceProcAddr(nullptr, "vkCreateInstance"));
  vk_.vkEnumerateInstanceLayerProperties =
      reinterpret_cast<PFN_vkEnumerateInstanceLayerProperties>(vk_.vkGetInstanceProcAddr(nullptr, "vkEnumerateInstanceLayerProperties"));

  uint32_t glfwExtCount = 0;
  const char** glfwExts = glfwGetRequiredInstanceExtensions(&glfwExtCount);
  if (!glfwExts) throw NoDisplayError("no Vulkan surface extensions for this window system: " + glfwError());
  std::vector<const char*> extensions(glfwExts, glfwExts + glfwExtCount);

  validation_ = opt.validation || envFlag("LIGHTSHAFTS_VALIDATION");
  const bool sync = envFlag("LIGHTSHAFTS_VALIDATION", "sync");
  const char* layer = "VK_LAYER_KHRONOS_validation";
  if (validation_) {
    uint32_t n = 0;
    vk_.vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vk_.vkEnumerateInstanceLayerProperties(&n, layers.data());
    const bool found = std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, layer) == 0; });
    if (!found) throw std::runtime_error("validation requested but VK_LAYER_KHRONOS_validation is not installed (vulkan-validationlayers)");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "lightshafts-view";
  app.apiVersion = VK_API_VERSION_1_3;
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = &WindowHost::onMessage;
  mci.pUserData = this;
  VkValidationFeatureEnableEXT syncFeature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT vf{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  vf.enabledValidationFeatureCount = 1;
  vf.pEnabledValidationFeatures = &syncFeature;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  ici.enabledExtensionCount = uint32_t(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  if (validation_) {
    ici.enabledLayerCount = 1;
    ici.ppEnabledLayerNames = &layer;
    // The messenger info also covers instance creation; the validation features go in the
    // instance chain only (vkCreateDebugUtilsMessengerEXT takes no pNext).
    ici.pNext = &mci;
    if (sync) {
      vf.pNext = &mci;
      ici.pNext = &vf;
    }
  }
  check(vk_.vkCreateInstance(&ici, nullptr, &instance_), "vkCreateInstance");
#define VIEW_LOAD(name) vk_.name = reinterpret_cast<PFN_##name>(vk_.vkGetInstanceProcAddr(instance_, #name));
  VIEW_INSTANCE_FUNCTIONS(VIEW_LOAD)
#undef VIEW_LOAD
  if (validation_) check(vk_.vkCreateDebugUtilsMessengerEXT(instance_, &mci, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
}

void WindowHost::createWindow(const HostOptions& opt) {
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  window_ = glfwCreateWindow(int(opt.width), int(opt.height), "lightshafts-view", nullptr, nullptr);
  if (!window_) throw NoDisplayError("cannot create a window: " + glfwError());
  const VkResult r = glfwCreateWindowSurface(instance_, window_, nullptr, &surface_);
  if (r != VK_SUCCESS) throw NoDisplayError(std::string("glfwCreateWindowSurface failed: ") + resultName(r) + "; " + glfwError());
}

void WindowHost::pickDevice(const HostOptions& opt) {
  uint32_t n = 0;
  vk_.vkEnumeratePhysicalDevices(instance_, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vk_.vkEnumeratePhysicalDevices(instance_, &n, devices.data());
  if (n == 0) throw std::runtime_error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
  std::string want = opt.device;
  if (want.empty() && std::getenv("LIGHTSHAFTS_DEVICE")) want = std::getenv("LIGHTSHAFTS_DEVICE");
  int bestScore = -1;
  std::string names;
  for (uint32_t i = 0; i < n; ++i) {
    VkPhysicalDeviceProperties p;
    vk_.vkGetPhysicalDeviceProperties(devices[i], &p);
    names += (names.empty() ? "" : ", ") + std::string(p.deviceName);
    if (p.apiVersion < VK_API_VERSION_1_3) continue;
    if (!want.empty()) {
      const bool byIndex = want.find_first_not_of("0123456789") == std::string::npos;
      if (byIndex ? std::stoul(want) != i : std::string(p.deviceName).find(want) == std::string::npos) continue;
    }
    uint32_t qn = 0;
    vk_.vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, nullptr);
    std::vector<VkQueueFamilyProperties> q(qn);
    vk_.vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, q.data());
    uint32_t family = ~0u;
    for (uint32_t f = 0; f < qn && family == ~0u; ++f) {
      VkBool32 present = VK_FALSE;
      vk_.vkGetPhysicalDeviceSurfaceSupportKHR(devices[i], f, surface_, &present);
      const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      if ((q[f].queueFlags & need) == need && present) family = f;
    }
    if (family == ~0u) continue;
    int score = 1;
    switch (p.deviceType) {
      case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: score = 4; break;
      case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: score = 3; break;
      case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: score = 2; break;
      default: break;
    }
    if (score > bestScore) {
      bestScore = score;
      physical_ = devices[i];
      family_ = family;
      deviceName_ = p.deviceName;
    }
  }
  if (!physical_)
    throw std::runtime_error("no Vulkan 1.3 device with a graphics+compute queue that can present to the window" +
                             (want.empty() ? std::string() : " matching \"" + want + "\"") + " among: " + names);
  vk_.vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
}

void WindowHost::createDevice() {
  VkPhysicalDeviceVulkan13Features have13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceFeatures2 have{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &have13};
  vk_.vkGetPhysicalDeviceFeatures2(physical_, &have);
  if (!have13.dynamicRendering || !have13.synchronization2)
    throw std::runtime_error("device " + deviceName_ + " lacks the Vulkan 1.3 features dynamicRendering and synchronization2");
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.dynamicRendering = VK_TRUE;
  f13.synchronization2 = VK_TRUE;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f13};
  f2.features.pipelineStatisticsQuery = have.features.pipelineStatisticsQuery;
  const float prio = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &prio;
  const char* ext = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f2};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = 1;
  dci.ppEnabledExtensionNames = &ext;
  check(vk_.vkCreateDevice(physical_, &dci, nullptr, &device_), "vkCreateDevice");
#define VIEW_LOAD(name)                                                              \
  vk_.name = reinterpret_cast<PFN_##name>(vk_.vkGetDeviceProcAddr(device_, #name)); \
  if (!vk_.name) throw std::runtime_error("cannot load " #name);
  VIEW_DEVICE_FUNCTIONS(VIEW_LOAD)
#undef VIEW_LOAD
  vk_.vkGetDeviceQueue(device_, family_, 0, &queue_);
}

DeviceInfo WindowHost::deviceInfo(uint32_t framesInFlight, VkFormat colorFormat) const {
  DeviceInfo info;
  info.instance = instance_;
  info.physicalDevice = physical_;
  info.device = device_;
  info.queueFamilyIndex = family_;
  info.getInstanceProcAddr = vk_.vkGetInstanceProcAddr;
  info.framesInFlight = framesInFlight;
  info.colorFormat = colorFormat;
  return info;
}

uint32_t WindowHost::memoryType(uint32_t bits, VkMemoryPropertyFlags want, VkMemoryPropertyFlags fallback) const {
  for (VkMemoryPropertyFlags flags : {want, fallback})
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
      if ((bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & flags) == flags) return i;
  throw std::runtime_error("no suitable Vulkan memory type");
}

HostImage WindowHost::makeImage(uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage) const {
  HostImage img;
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = format;
  ci.extent = {w, h, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = usage;
  ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  check(vk_.vkCreateImage(device_, &ci, nullptr, &img.image), "vkCreateImage");
  VkMemoryRequirements req;
  vk_.vkGetImageMemoryRequirements(device_, img.image, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
  check(vk_.vkAllocateMemory(device_, &ai, nullptr, &img.memory), "vkAllocateMemory");
  check(vk_.vkBindImageMemory(device_, img.image, img.memory, 0), "vkBindImageMemory");
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = img.image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  check(vk_.vkCreateImageView(device_, &vi, nullptr, &img.view), "vkCreateImageView");
  return img;
}

void WindowHost::destroy(HostImage& i) const {
  if (i.view) vk_.vkDestroyImageView(device_, i.view, nullptr);
  if (i.image) vk_.vkDestroyImage(device_, i.image, nullptr);
  if (i.memory) vk_.vkFreeMemory(device_, i.memory, nullptr);
  i = {};
}

HostBuffer WindowHost::makeHostBuffer(VkDeviceSize size) const {
  HostBuffer b;
  b.size = size;
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = size;
  ci.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  check(vk_.vkCreateBuffer(device_, &ci, nullptr, &b.buffer), "vkCreateBuffer");
  VkMemoryRequirements req;
  vk_.vkGetBufferMemoryRequirements(device_, b.buffer, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  const VkMemoryPropertyFlags hv = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  ai.memoryTypeIndex = memoryType(req.memoryTypeBits, hv | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, hv);
  check(vk_.vkAllocateMemory(device_, &ai, nullptr, &b.memory), "vkAllocateMemory");
  check(vk_.vkBindBufferMemory(device_, b.buffer, b.memory, 0), "vkBindBufferMemory");
  check(vk_.vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped), "vkMapMemory");
  return b;
}

void WindowHost::destroy(HostBuffer& b) const {
  if (b.buffer) vk_.vkDestroyBuffer(device_, b.buffer, nullptr);
  if (b.memory) vk_.vkFreeMemory(device_, b.memory, nullptr);  // unmaps
  b = {};
}

void WindowHost::recreateSwapchain(uint32_t framesInFlight) {
  destroySwapchain();
  VkSurfaceCapabilitiesKHR caps;
  check(vk_.vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical_, surface_, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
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
  vk_.vkGetPhysicalDeviceSurfaceFormatsKHR(physical_, surface_, &n, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(n);
  vk_.vkGetPhysicalDeviceSurfaceFormatsKHR(physical_, surface_, &n, formats.data());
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
  check(vk_.vkCreateSwapchainKHR(device_, &ci, nullptr, &swap_.handle), "vkCreateSwapchainKHR");
  vk_.vkGetSwapchainImagesKHR(device_, swap_.handle, &n, nullptr);
  swap_.images.resize(n);
  vk_.vkGetSwapchainImagesKHR(device_, swap_.handle, &n, swap_.images.data());
  for (VkImage img : swap_.images) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = swap_.format;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView v;
    check(vk_.vkCreateImageView(device_, &vi, nullptr, &v), "vkCreateImageView");
    swap_.views.push_back(v);
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s;
    check(vk_.vkCreateSemaphore(device_, &sci, nullptr, &s), "vkCreateSemaphore");
    swap_.rendered.push_back(s);
  }
}

void WindowHost::destroySwapchain() {
  for (VkImageView v : swap_.views) vk_.vkDestroyImageView(device_, v, nullptr);
  for (VkSemaphore s : swap_.rendered) vk_.vkDestroySemaphore(device_, s, nullptr);
  swap_.views.clear();
  swap_.rendered.clear();
  swap_.images.clear();
  if (swap_.handle) vk_.vkDestroySwapchainKHR(device_, swap_.handle, nullptr);
  swap_.handle = VK_NULL_HANDLE;
}

}  // namespace lightshafts::view
