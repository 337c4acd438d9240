// lightshafts-view: a GLFW window with its own Vulkan instance, device and swapchain. It is a host
// of the Renderer like any embedding engine: the shafts are recorded through the public API
// (DeviceInfo + record()) into an RGBA32F offscreen target per frame slot, then the viewer's own
// tonemap pass (tonemap.frag: the tools' PNG curve) writes the swapchain image.
#include "viewer.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "camera.h"
#include "common/image_io.h"
#include "lightshafts/renderer.h"
#include "lightshafts/surface.h"
#include "view_spv/tonemap_frag.h"
#include "view_spv/tonemap_vert.h"

namespace lightshafts::view {

namespace {

constexpr uint32_t kFramesInFlight = 2;
constexpr VkFormat kRadianceFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

// ---- Vulkan functions (the engine's build defines VK_NO_PROTOTYPES: everything is loaded) ------

#define VIEW_INSTANCE_FUNCTIONS(X)             \
  X(vkDestroyInstance)                         \
  X(vkEnumeratePhysicalDevices)                \
  X(vkGetPhysicalDeviceProperties)             \
  X(vkGetPhysicalDeviceQueueFamilyProperties)  \
  X(vkGetPhysicalDeviceFeatures2)              \
  X(vkGetPhysicalDeviceMemoryProperties)       \
  X(vkGetPhysicalDeviceFormatProperties)       \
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

// ---- input state (GLFW callbacks) ---------------------------------------------------------------

struct Input {
  bool dragging = false;
  double lastX = 0, lastY = 0, dragX = 0, dragY = 0;
  bool resized = false;
  std::vector<int> keys;  // presses and repeats since the last frame
  double scroll = 0;
};

void onKey(GLFWwindow* w, int key, int, int action, int) {
  if (action == GLFW_PRESS || action == GLFW_REPEAT) static_cast<Input*>(glfwGetWindowUserPointer(w))->keys.push_back(key);
}
void onMouseButton(GLFWwindow* w, int button, int action, int) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  in->dragging = action == GLFW_PRESS;
  glfwGetCursorPos(w, &in->lastX, &in->lastY);
}
void onCursor(GLFWwindow* w, double x, double y) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (in->dragging) {
    in->dragX += x - in->lastX;
    in->dragY += y - in->lastY;
  }
  in->lastX = x;
  in->lastY = y;
}
void onScroll(GLFWwindow* w, double, double dy) { static_cast<Input*>(glfwGetWindowUserPointer(w))->scroll += dy; }
void onResize(GLFWwindow* w, int, int) { static_cast<Input*>(glfwGetWindowUserPointer(w))->resized = true; }

// ---- the host ------------------------------------------------------------------------------------

struct GlfwSession {
  GlfwSession() {
    if (!glfwInit()) throw NoDisplayError("cannot open a window: " + glfwError() + "; is DISPLAY set? (xvfb-run -a runs it without a screen)");
  }
  ~GlfwSession() { glfwTerminate(); }
};

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
};
struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  VkDeviceSize size = 0;
};

struct FrameSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkSemaphore acquired = VK_NULL_HANDLE;
  Image radiance;          // the renderer's colour target for this slot
  Buffer readback;         // RGBA32F copy of `radiance` when metering exposure
  VkDescriptorSet set = VK_NULL_HANDLE;
  bool submitted = false;
  bool readbackPending = false;
  bool screenshotPending = false;
  double frameTime = 0;    // wave time of the frame recorded in this slot
  bool exposureKnown = false;  // the frame was tone-mapped with a metered or manual exposure
  uint64_t frameNumber = 0;    // frameIndex_ when recorded
};

class Viewer {
 public:
  explicit Viewer(const ViewerOptions& opt) : opt_(opt), scene_(opt.scene), camera_(opt.scene.camera) {
    baseAbsorption_ = scene_.water.absorption;
    baseScattering_ = scene_.water.scattering;
    time_ = scene_.surface.time;
    paused_ = opt.paused;
    manualExposure_ = opt.exposure;
  }
  ~Viewer() { destroy(); }

  void run();

 private:
  void createInstance();
  void createWindow();
  void pickDevice();
  void createDevice();
  void createSwapchain();
  void destroySwapchain();
  void createTargets();
  void destroyTargets();
  void createTonemap();
  void destroy();

  Image makeImage(uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage);
  void destroyImage(Image& i);
  Buffer makeHostBuffer(VkDeviceSize size);
  void destroyBuffer(Buffer& b);
  uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags want, VkMemoryPropertyFlags fallback) const;

  bool frame(bool screenshotFrame);  // false: the swapchain was out of date, nothing was drawn
  void recordFrame(FrameSlot& s, uint32_t imageIndex, bool screenshotFrame);
  void finishSlot(FrameSlot& s);     // after its fence: stats, metering, screenshot
  void handleInput(double dt);
  void updateScene();
  void updateTitle();
  void checkValidation() const;
  void writeScreenshot();

  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

  ViewerOptions opt_;
  Scene scene_;
  ViewCamera camera_;
  Rgb baseAbsorption_{}, baseScattering_{};
  double turbidity_ = 1.0;
  double time_ = 0;
  bool paused_ = false;
  double manualExposure_ = 0;   // > 0: fixed
  double meteredExposure_ = 0;  // automatic, 0 until the first metering
  uint64_t frameIndex_ = 0;
  FrameStats lastStats_{};      // of the latest finished frame
  uint64_t lastStatsFrame_ = 0;
  double lastStatsTime_ = 0;
  bool quit_ = false;

  Vk vk_;
  std::optional<GlfwSession> glfw_;
  GLFWwindow* window_ = nullptr;
  Input input_;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  std::string deviceName_;
  VkDevice device_ = VK_NULL_HANDLE;
  uint32_t family_ = 0;
  VkQueue queue_ = VK_NULL_HANDLE;
  bool validation_ = false;
  std::atomic<uint32_t> validationErrors_{0};
  mutable std::mutex messageMutex_;
  std::string lastMessage_;

  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat swapFormat_ = VK_FORMAT_UNDEFINED;
  bool encodeSrgb_ = false;
  bool canReadSwapchain_ = false;
  VkExtent2D extent_{};
  VkExtent2D renderExtent_{};
  std::vector<VkImage> swapImages_;
  std::vector<VkImageView> swapViews_;
  std::vector<VkSemaphore> rendered_;  // per swapchain image (present waits on it)
  Buffer screenshotBuffer_;
  VkExtent2D screenshotExtent_{};
  bool screenshotReady_ = false;
  bool lastExposureKnown_ = false;

  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::array<FrameSlot, kFramesInFlight> slots_{};
  uint32_t slot_ = 0;
  VkSampler sampler_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool_ = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkFormat pipelineFormat_ = VK_FORMAT_UNDEFINED;

  std::unique_ptr<Renderer> renderer_;
};

VKAPI_ATTR VkBool32 VKAPI_CALL Viewer::onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
                                                 const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* self = static_cast<Viewer*>(user);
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

void Viewer::checkValidation() const {
  if (validationErrors_.load() == 0) return;
  std::lock_guard lock(messageMutex_);
  throw std::runtime_error(std::to_string(validationErrors_.load()) + " Vulkan validation messages; last: " + lastMessage_);
}

void Viewer::createInstance() {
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

  validation_ = opt_.validation || envFlag("LIGHTSHAFTS_VALIDATION");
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
  mci.pfnUserCallback = &Viewer::onMessage;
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

void Viewer::createWindow() {
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  window_ = glfwCreateWindow(int(scene_.camera.width), int(scene_.camera.height), "lightshafts-view", nullptr, nullptr);
  if (!window_) throw NoDisplayError("cannot create a window: " + glfwError());
  glfwSetWindowUserPointer(window_, &input_);
  glfwSetKeyCallback(window_, onKey);
  glfwSetMouseButtonCallback(window_, onMouseButton);
  glfwSetCursorPosCallback(window_, onCursor);
  glfwSetScrollCallback(window_, onScroll);
  glfwSetFramebufferSizeCallback(window_, onResize);
  const VkResult r = glfwCreateWindowSurface(instance_, window_, nullptr, &surface_);
  if (r != VK_SUCCESS) throw NoDisplayError(std::string("glfwCreateWindowSurface failed: ") + resultName(r) + "; " + glfwError());
}

void Viewer::pickDevice() {
  uint32_t n = 0;
  vk_.vkEnumeratePhysicalDevices(instance_, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vk_.vkEnumeratePhysicalDevices(instance_, &n, devices.data());
  if (n == 0) throw std::runtime_error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
  std::string want = opt_.device;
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

void Viewer::createDevice() {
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

  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = family_;
  check(vk_.vkCreateCommandPool(device_, &pci, nullptr, &pool_), "vkCreateCommandPool");
  for (FrameSlot& s : slots_) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    check(vk_.vkAllocateCommandBuffers(device_, &ai, &s.cmd), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    check(vk_.vkCreateFence(device_, &fci, nullptr, &s.fence), "vkCreateFence");
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    check(vk_.vkCreateSemaphore(device_, &sci, nullptr, &s.acquired), "vkCreateSemaphore");
  }

  // The embedding path: the renderer gets this device through DeviceInfo, like any host's.
  DeviceInfo info;
  info.instance = instance_;
  info.physicalDevice = physical_;
  info.device = device_;
  info.queueFamilyIndex = family_;
  info.getInstanceProcAddr = vk_.vkGetInstanceProcAddr;
  info.framesInFlight = kFramesInFlight;
  info.colorFormat = kRadianceFormat;
  if (!opt_.quiet) info.diagnostics = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
  auto r = Renderer::create(info);
  if (!r) throw std::runtime_error("Renderer::create: " + r.error().message);
  renderer_ = std::move(r.value());
}

uint32_t Viewer::memoryType(uint32_t bits, VkMemoryPropertyFlags want, VkMemoryPropertyFlags fallback) const {
  for (VkMemoryPropertyFlags flags : {want, fallback})
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
      if ((bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & flags) == flags) return i;
  throw std::runtime_error("no suitable Vulkan memory type");
}

Image Viewer::makeImage(uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage) {
  Image img;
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

void Viewer::destroyImage(Image& i) {
  if (i.view) vk_.vkDestroyImageView(device_, i.view, nullptr);
  if (i.image) vk_.vkDestroyImage(device_, i.image, nullptr);
  if (i.memory) vk_.vkFreeMemory(device_, i.memory, nullptr);
  i = {};
}

Buffer Viewer::makeHostBuffer(VkDeviceSize size) {
  Buffer b;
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

void Viewer::destroyBuffer(Buffer& b) {
  if (b.buffer) vk_.vkDestroyBuffer(device_, b.buffer, nullptr);
  if (b.memory) vk_.vkFreeMemory(device_, b.memory, nullptr);  // unmaps
  b = {};
}

void Viewer::createSwapchain() {
  VkSurfaceCapabilitiesKHR caps;
  check(vk_.vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical_, surface_, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
  if (caps.currentExtent.width != 0xFFFFFFFFu) {
    extent_ = caps.currentExtent;
  } else {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    extent_ = {std::clamp(uint32_t(w), caps.minImageExtent.width, caps.maxImageExtent.width),
               std::clamp(uint32_t(h), caps.minImageExtent.height, caps.maxImageExtent.height)};
  }
  if (extent_.width == 0 || extent_.height == 0) return;  // minimised: no swapchain until it has a size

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
  swapFormat_ = chosen.format;
  encodeSrgb_ = swapFormat_ == VK_FORMAT_B8G8R8A8_UNORM || swapFormat_ == VK_FORMAT_R8G8B8A8_UNORM;
  canReadSwapchain_ = caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT;

  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = std::max(caps.minImageCount, kFramesInFlight + 1);
  if (caps.maxImageCount > 0) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = chosen.format;
  ci.imageColorSpace = chosen.colorSpace;
  ci.imageExtent = extent_;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (canReadSwapchain_ ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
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
  check(vk_.vkCreateSwapchainKHR(device_, &ci, nullptr, &swapchain_), "vkCreateSwapchainKHR");
  vk_.vkGetSwapchainImagesKHR(device_, swapchain_, &n, nullptr);
  swapImages_.resize(n);
  vk_.vkGetSwapchainImagesKHR(device_, swapchain_, &n, swapImages_.data());
  for (VkImage img : swapImages_) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = swapFormat_;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView v;
    check(vk_.vkCreateImageView(device_, &vi, nullptr, &v), "vkCreateImageView");
    swapViews_.push_back(v);
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s;
    check(vk_.vkCreateSemaphore(device_, &sci, nullptr, &s), "vkCreateSemaphore");
    rendered_.push_back(s);
  }
  renderExtent_ = {std::max(1u, uint32_t(std::lround(extent_.width * opt_.scale))),
                   std::max(1u, uint32_t(std::lround(extent_.height * opt_.scale)))};
  if (pipelineFormat_ != swapFormat_) createTonemap();
  createTargets();
}

void Viewer::destroySwapchain() {
  destroyTargets();
  for (VkImageView v : swapViews_) vk_.vkDestroyImageView(device_, v, nullptr);
  for (VkSemaphore s : rendered_) vk_.vkDestroySemaphore(device_, s, nullptr);
  swapViews_.clear();
  rendered_.clear();
  swapImages_.clear();
  if (swapchain_) vk_.vkDestroySwapchainKHR(device_, swapchain_, nullptr);
  swapchain_ = VK_NULL_HANDLE;
}

void Viewer::createTargets() {
  const VkDeviceSize bytes = VkDeviceSize(renderExtent_.width) * renderExtent_.height * 16;
  for (FrameSlot& s : slots_) {
    s.radiance = makeImage(renderExtent_.width, renderExtent_.height, kRadianceFormat,
                           VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                               VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    s.readback = makeHostBuffer(bytes);
    s.readbackPending = s.screenshotPending = false;
    VkDescriptorImageInfo ii{sampler_, s.radiance.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = s.set;
    w.dstBinding = 0;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &ii;
    vk_.vkUpdateDescriptorSets(device_, 1, &w, 0, nullptr);
  }
  if (canReadSwapchain_) screenshotBuffer_ = makeHostBuffer(VkDeviceSize(extent_.width) * extent_.height * 4);
}

void Viewer::destroyTargets() {
  for (FrameSlot& s : slots_) {
    destroyImage(s.radiance);
    destroyBuffer(s.readback);
  }
  destroyBuffer(screenshotBuffer_);
}

void Viewer::createTonemap() {
  if (!setLayout_) {
    VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
    sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    check(vk_.vkCreateSampler(device_, &sci, nullptr, &sampler_), "vkCreateSampler");
    VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, &sampler_};
    VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    lci.bindingCount = 1;
    lci.pBindings = &b;
    check(vk_.vkCreateDescriptorSetLayout(device_, &lci, nullptr, &setLayout_), "vkCreateDescriptorSetLayout");
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kFramesInFlight};
    VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pci.maxSets = kFramesInFlight;
    pci.poolSizeCount = 1;
    pci.pPoolSizes = &size;
    check(vk_.vkCreateDescriptorPool(device_, &pci, nullptr, &descriptorPool_), "vkCreateDescriptorPool");
    for (FrameSlot& s : slots_) {
      VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
      ai.descriptorPool = descriptorPool_;
      ai.descriptorSetCount = 1;
      ai.pSetLayouts = &setLayout_;
      check(vk_.vkAllocateDescriptorSets(device_, &ai, &s.set), "vkAllocateDescriptorSets");
    }
    VkPushConstantRange pc{VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16};
    VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &setLayout_;
    plci.pushConstantRangeCount = 1;
    plci.pPushConstantRanges = &pc;
    check(vk_.vkCreatePipelineLayout(device_, &plci, nullptr, &pipelineLayout_), "vkCreatePipelineLayout");
  }
  if (pipeline_) vk_.vkDestroyPipeline(device_, pipeline_, nullptr);
  pipeline_ = VK_NULL_HANDLE;

  VkShaderModule modules[2]{};
  const std::pair<const uint32_t*, size_t> code[2] = {{kTonemapVertSpv, sizeof kTonemapVertSpv}, {kTonemapFragSpv, sizeof kTonemapFragSpv}};
  for (int i = 0; i < 2; ++i) {
    VkShaderModuleCreateInfo mci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    mci.codeSize = code[i].second;
    mci.pCode = code[i].first;
    check(vk_.vkCreateShaderModule(device_, &mci, nullptr, &modules[i]), "vkCreateShaderModule");
  }
  VkPipelineShaderStageCreateInfo stages[2]{};
  for (int i = 0; i < 2; ++i) {
    stages[i] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[i].stage = i == 0 ? VK_SHADER_STAGE_VERTEX_BIT : VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[i].module = modules[i];
    stages[i].pName = "main";
  }
  VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vps{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vps.viewportCount = 1;
  vps.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineColorBlendAttachmentState att{};
  att.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 1;
  cb.pAttachments = &att;
  const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  ds.dynamicStateCount = 2;
  ds.pDynamicStates = dyn;
  VkPipelineRenderingCreateInfo rci{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  rci.colorAttachmentCount = 1;
  rci.pColorAttachmentFormats = &swapFormat_;
  VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rci};
  gci.stageCount = 2;
  gci.pStages = stages;
  gci.pVertexInputState = &vin;
  gci.pInputAssemblyState = &ia;
  gci.pViewportState = &vps;
  gci.pRasterizationState = &rs;
  gci.pMultisampleState = &ms;
  gci.pColorBlendState = &cb;
  gci.pDynamicState = &ds;
  gci.layout = pipelineLayout_;
  const VkResult r = vk_.vkCreateGraphicsPipelines(device_, VK_NULL_HANDLE, 1, &gci, nullptr, &pipeline_);
  for (VkShaderModule m : modules) vk_.vkDestroyShaderModule(device_, m, nullptr);
  check(r, "vkCreateGraphicsPipelines (tonemap)");
  pipelineFormat_ = swapFormat_;
}

void Viewer::destroy() {
  if (device_) {
    vk_.vkDeviceWaitIdle(device_);
    renderer_.reset();
    destroySwapchain();
    if (pipeline_) vk_.vkDestroyPipeline(device_, pipeline_, nullptr);
    if (pipelineLayout_) vk_.vkDestroyPipelineLayout(device_, pipelineLayout_, nullptr);
    if (descriptorPool_) vk_.vkDestroyDescriptorPool(device_, descriptorPool_, nullptr);
    if (setLayout_) vk_.vkDestroyDescriptorSetLayout(device_, setLayout_, nullptr);
    if (sampler_) vk_.vkDestroySampler(device_, sampler_, nullptr);
    for (FrameSlot& s : slots_) {
      if (s.fence) vk_.vkDestroyFence(device_, s.fence, nullptr);
      if (s.acquired) vk_.vkDestroySemaphore(device_, s.acquired, nullptr);
    }
    if (pool_) vk_.vkDestroyCommandPool(device_, pool_, nullptr);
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

// ---- one frame -----------------------------------------------------------------------------------

void imageBarrier(const Vk& vk, VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 srcStage,
                  VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
  VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  b.srcStageMask = srcStage;
  b.srcAccessMask = srcAccess;
  b.dstStageMask = dstStage;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.imageMemoryBarrierCount = 1;
  dep.pImageMemoryBarriers = &b;
  vk.vkCmdPipelineBarrier2(cmd, &dep);
}

void hostReadBarrier(const Vk& vk, VkCommandBuffer cmd) {
  VkMemoryBarrier2 m{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  m.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
  m.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
  m.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
  m.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.memoryBarrierCount = 1;
  dep.pMemoryBarriers = &m;
  vk.vkCmdPipelineBarrier2(cmd, &dep);
}

void Viewer::recordFrame(FrameSlot& s, uint32_t imageIndex, bool screenshotFrame) {
  const VkCommandBuffer cmd = s.cmd;
  check(vk_.vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vk_.vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");

  // The radiance target: cleared to 0, then the renderer adds the shafts (and leaves it in the
  // layout it got, TRANSFER_DST, with its writes visible to the clear stage).
  const VkImage rad = s.radiance.image;
  imageBarrier(vk_, cmd, rad, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COPY_BIT, 0,
               VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
  const VkClearColorValue zero{};
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vk_.vkCmdClearColorImage(cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &range);
  FrameInputs in;
  in.color.image = rad;
  in.color.view = s.radiance.view;
  in.color.layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  in.color.lastStage = VK_PIPELINE_STAGE_2_CLEAR_BIT;
  in.color.lastAccess = VK_ACCESS_2_TRANSFER_WRITE_BIT;
  in.color.width = renderExtent_.width;
  in.color.height = renderExtent_.height;
  in.slot = slot_;
  const Status st = renderer_->record(cmd, in);
  if (!st) {
    vk_.vkEndCommandBuffer(cmd);
    throw std::runtime_error("Renderer::record: " + st.error().message);
  }

  // Meter the exposure from a copy of the radiance (the first frame, then every 8th; every frame
  // in scripted runs so that the last frame's exposure does not depend on timing).
  const bool meter = manualExposure_ <= 0 && (opt_.frames > 0 || meteredExposure_ <= 0 || frameIndex_ % 8 == 0);
  if (meter) {
    imageBarrier(vk_, cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_CLEAR_BIT,
                 VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {renderExtent_.width, renderExtent_.height, 1};
    vk_.vkCmdCopyImageToBuffer(cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, s.readback.buffer, 1, &region);
    imageBarrier(vk_, cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                 VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  } else {
    imageBarrier(vk_, cmd, rad, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_CLEAR_BIT,
                 VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  }
  s.readbackPending = meter;
  s.exposureKnown = manualExposure_ > 0 || meteredExposure_ > 0;
  lastExposureKnown_ = s.exposureKnown;

  // Tonemap into the swapchain image.
  const VkImage swap = swapImages_[imageIndex];
  imageBarrier(vk_, cmd, swap, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, 0,
               VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color.imageView = swapViews_[imageIndex];
  color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, extent_};
  ri.layerCount = 1;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &color;
  vk_.vkCmdBeginRendering(cmd, &ri);
  const VkViewport vp{0, 0, float(extent_.width), float(extent_.height), 0, 1};
  const VkRect2D sc{{0, 0}, extent_};
  vk_.vkCmdSetViewport(cmd, 0, 1, &vp);
  vk_.vkCmdSetScissor(cmd, 0, 1, &sc);
  vk_.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  vk_.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_, 0, 1, &s.set, 0, nullptr);
  struct {
    float scale[2];
    float exposure;
    uint32_t encodeSrgb;
  } push{{float(renderExtent_.width) / float(extent_.width), float(renderExtent_.height) / float(extent_.height)},
         float(manualExposure_ > 0 ? manualExposure_ : meteredExposure_ > 0 ? meteredExposure_ : 1.0), encodeSrgb_ ? 1u : 0u};
  static_assert(sizeof(push) == 16);
  vk_.vkCmdPushConstants(cmd, pipelineLayout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
  vk_.vkCmdDraw(cmd, 3, 1, 0, 0);
  vk_.vkCmdEndRendering(cmd);

  if (screenshotFrame) {
    imageBarrier(vk_, cmd, swap, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                 VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                 VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    vk_.vkCmdCopyImageToBuffer(cmd, swap, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, screenshotBuffer_.buffer, 1, &region);
    imageBarrier(vk_, cmd, swap, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                 VK_PIPELINE_STAGE_2_NONE, 0);
    screenshotExtent_ = extent_;
  } else {
    imageBarrier(vk_, cmd, swap, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                 VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, 0);
  }
  if (meter || screenshotFrame) hostReadBarrier(vk_, cmd);
  s.screenshotPending = screenshotFrame;
  check(vk_.vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
}

void Viewer::finishSlot(FrameSlot& s) {
  if (!s.submitted) return;
  s.submitted = false;
  auto st = renderer_->readStats(uint32_t(&s - slots_.data()));
  if (!st) throw std::runtime_error("Renderer::readStats: " + st.error().message);
  if (st.value().valid && (s.frameNumber >= lastStatsFrame_ || !lastStats_.valid)) {
    lastStatsFrame_ = s.frameNumber;
    lastStats_ = st.value();
    lastStatsTime_ = s.frameTime;
  }
  // A frame that overflowed the sub-volume buffer dropped geometry: it is not metered.
  if (s.readbackPending && st.value().valid && !st.value().overflow) {
    const size_t n = size_t(renderExtent_.width) * renderExtent_.height;
    ImageRgb img(renderExtent_.width, renderExtent_.height);
    const float* src = static_cast<const float*>(s.readback.mapped);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) img.rgb[i * 3 + c] = src[i * 4 + c];
    const double target = tools::autoExposure(img);
    // Scripted runs take the metered value as is; interactively the exposure adapts smoothly.
    meteredExposure_ = meteredExposure_ <= 0 || opt_.frames > 0 ? target : std::exp(0.5 * (std::log(meteredExposure_) + std::log(target)));
  }
  s.readbackPending = false;
  if (s.screenshotPending) {
    s.screenshotPending = false;
    screenshotReady_ = true;
  }
}

bool Viewer::frame(bool screenshotFrame) {
  FrameSlot& s = slots_[slot_];
  check(vk_.vkWaitForFences(device_, 1, &s.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  finishSlot(s);
  checkValidation();

  uint32_t imageIndex = 0;
  VkResult r = vk_.vkAcquireNextImageKHR(device_, swapchain_, UINT64_MAX, s.acquired, VK_NULL_HANDLE, &imageIndex);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) return false;
  if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) check(r, "vkAcquireNextImageKHR");

  updateScene();
  const Status ss = renderer_->setScene(scene_);
  if (!ss) throw std::runtime_error("Renderer::setScene: " + ss.error().message);
  s.frameTime = scene_.surface.time;
  s.frameNumber = frameIndex_;
  recordFrame(s, imageIndex, screenshotFrame);

  check(vk_.vkResetFences(device_, 1, &s.fence), "vkResetFences");
  const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &s.acquired;
  si.pWaitDstStageMask = &waitStage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &s.cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &rendered_[imageIndex];
  check(vk_.vkQueueSubmit(queue_, 1, &si, s.fence), "vkQueueSubmit");
  s.submitted = true;

  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &rendered_[imageIndex];
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain_;
  pi.pImageIndices = &imageIndex;
  r = vk_.vkQueuePresentKHR(queue_, &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) input_.resized = true;
  else check(r, "vkQueuePresentKHR");
  // Until the exposure is metered, wait for the metering frame so that the next one has it.
  if (s.readbackPending && meteredExposure_ <= 0) {
    check(vk_.vkWaitForFences(device_, 1, &s.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    finishSlot(s);
  }
  slot_ = (slot_ + 1) % kFramesInFlight;
  ++frameIndex_;
  return true;
}

// ---- interaction ---------------------------------------------------------------------------------

void Viewer::updateScene() {
  double crest = 0;
  for (const Wave& w : scene_.surface.waves) crest += w.amplitude;
  camera_.clampBelow(-crest - 0.05);  // the eye stays under water
  scene_.camera = camera_.camera(scene_.camera);
  scene_.camera.width = renderExtent_.width;
  scene_.camera.height = renderExtent_.height;
  scene_.surface.time = time_;
  for (int k = 0; k < 3; ++k) {
    scene_.water.absorption[k] = baseAbsorption_[k] * turbidity_;
    scene_.water.scattering[k] = baseScattering_[k] * turbidity_;
  }
}

void Viewer::handleInput(double dt) {
  const std::vector<int> keys = std::move(input_.keys);
  input_.keys.clear();
  for (int key : keys) {
    switch (key) {
      case GLFW_KEY_ESCAPE: quit_ = true; break;
      case GLFW_KEY_H:
        std::fprintf(stdout, "%s", keyHelp());
        std::fflush(stdout);
        break;
      case GLFW_KEY_SPACE: paused_ = !paused_; break;
      case GLFW_KEY_C: camera_.toggleMode(); break;
      case GLFW_KEY_R: camera_.reset(); break;
      case GLFW_KEY_LEFT: scene_.sun.azimuthDeg = std::remainder(scene_.sun.azimuthDeg - 5.0, 360.0); break;
      case GLFW_KEY_RIGHT: scene_.sun.azimuthDeg = std::remainder(scene_.sun.azimuthDeg + 5.0, 360.0); break;
      case GLFW_KEY_UP: scene_.sun.zenithDeg = std::max(0.0, scene_.sun.zenithDeg - 2.0); break;
      case GLFW_KEY_DOWN: scene_.sun.zenithDeg = std::min(85.0, scene_.sun.zenithDeg + 2.0); break;
      case GLFW_KEY_LEFT_BRACKET: turbidity_ = std::max(0.05, turbidity_ / 1.25); break;
      case GLFW_KEY_RIGHT_BRACKET: turbidity_ = std::min(50.0, turbidity_ * 1.25); break;
      case GLFW_KEY_COMMA: scene_.water.g = std::max(-0.95, scene_.water.g - 0.05); break;
      case GLFW_KEY_PERIOD: scene_.water.g = std::min(0.95, scene_.water.g + 0.05); break;
      case GLFW_KEY_N: scene_.surface.resolution = std::max(8u, scene_.surface.resolution / 2); break;
      case GLFW_KEY_M: scene_.surface.resolution = std::min(1024u, scene_.surface.resolution * 2); break;
      case GLFW_KEY_MINUS:
        manualExposure_ = (manualExposure_ > 0 ? manualExposure_ : std::max(meteredExposure_, 1e-9)) / 1.25;
        break;
      case GLFW_KEY_EQUAL:
        manualExposure_ = (manualExposure_ > 0 ? manualExposure_ : std::max(meteredExposure_, 1e-9)) * 1.25;
        break;
      case GLFW_KEY_X:
        manualExposure_ = 0;
        meteredExposure_ = 0;
        break;
      default: break;
    }
  }
  // Movement: held keys, metres per second of wall time (Shift: 4x), capped per frame so one slow
  // frame (software rendering) does not jump far.
  const double step = std::min(dt, 0.25) * 2.0 * (glfwGetKey(window_, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ? 4.0 : 1.0);
  auto held = [&](int k) { return glfwGetKey(window_, k) == GLFW_PRESS ? 1.0 : 0.0; };
  const double fwd = held(GLFW_KEY_W) - held(GLFW_KEY_S) + 0.5 * input_.scroll;
  const double right = held(GLFW_KEY_D) - held(GLFW_KEY_A);
  const double up = held(GLFW_KEY_E) - held(GLFW_KEY_Q);
  input_.scroll = 0;
  if (fwd != 0 || right != 0 || up != 0) camera_.move(fwd * step, right * step, up * step);
  if (input_.dragX != 0 || input_.dragY != 0) camera_.drag(input_.dragX, input_.dragY);
  input_.dragX = input_.dragY = 0;
}

void Viewer::updateTitle() {
  char buf[512];
  const PassTimes& g = lastStats_.gpu;
  const double exposure = manualExposure_ > 0 ? manualExposure_ : meteredExposure_;
  std::snprintf(buf, sizeof buf,
                "lightshafts-view | %ux%u grid %u | GPU %.1f ms: surface %.1f, decomposition %.1f, raster %.1f, composite %.1f%s | "
                "t %.2f s%s | sun %.0f/%.0f | turbidity %.2f | g %.2f | exposure %s%.3g | %s",
                renderExtent_.width, renderExtent_.height, scene_.surface.resolution, g.frame, g.surface, g.decomposition, g.raster,
                g.composite, lastStats_.overflow ? " (overflow)" : "", lastStatsTime_, paused_ ? " (paused)" : "", scene_.sun.zenithDeg,
                scene_.sun.azimuthDeg, turbidity_, scene_.water.g, manualExposure_ > 0 ? "" : "auto ", exposure,
                camera_.mode() == ViewCamera::Mode::Fly ? "fly" : "orbit");
  glfwSetWindowTitle(window_, buf);
}

void Viewer::writeScreenshot() {
  if (!screenshotReady_) throw std::runtime_error("no frame was rendered for the screenshot");
  const uint32_t w = screenshotExtent_.width, h = screenshotExtent_.height;
  std::vector<uint8_t> rgb(size_t(w) * h * 3);
  const uint8_t* src = static_cast<const uint8_t*>(screenshotBuffer_.mapped);
  const bool bgra = swapFormat_ == VK_FORMAT_B8G8R8A8_SRGB || swapFormat_ == VK_FORMAT_B8G8R8A8_UNORM;
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    rgb[i * 3 + 0] = src[i * 4 + (bgra ? 2 : 0)];
    rgb[i * 3 + 1] = src[i * 4 + 1];
    rgb[i * 3 + 2] = src[i * 4 + (bgra ? 0 : 2)];
  }
  tools::writePngRgb8(opt_.screenshot, w, h, rgb);
}

void Viewer::run() {
  createInstance();
  createWindow();
  pickDevice();
  createDevice();
  createSwapchain();
  if (!opt_.screenshot.empty() && !canReadSwapchain_)
    throw std::runtime_error("--screenshot: the window surface does not allow reading its images (no TRANSFER_SRC usage)");
  if (!opt_.quiet && opt_.frames == 0) std::fprintf(stderr, "lightshafts-view on %s; press H for the keys\n", deviceName_.c_str());

  auto last = std::chrono::steady_clock::now();
  uint64_t drawn = 0;
  // Scripted runs draw `frames` frames; if the last one overflowed the sub-volume buffer (the
  // renderer grows it for the next frame) a few more are drawn so the screenshot is complete.
  uint32_t extra = 0;
  while (!quit_ && !glfwWindowShouldClose(window_)) {
    glfwPollEvents();
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    handleInput(dt);
    if (input_.resized || !swapchain_) {
      input_.resized = false;
      check(vk_.vkDeviceWaitIdle(device_), "vkDeviceWaitIdle");
      for (FrameSlot& s : slots_) finishSlot(s);
      destroySwapchain();
      createSwapchain();
      if (!swapchain_) {
        glfwWaitEvents();  // minimised
        continue;
      }
    }
    const bool lastFrame = opt_.frames > 0 && drawn + 1 >= uint64_t(opt_.frames) + extra;
    if (!frame(lastFrame && !opt_.screenshot.empty())) {
      input_.resized = true;
      continue;
    }
    ++drawn;
    if (!paused_) time_ += opt_.frames > 0 ? opt_.timeStep : std::min(dt, 0.25);
    updateTitle();
    if (lastFrame) {
      check(vk_.vkDeviceWaitIdle(device_), "vkDeviceWaitIdle");
      for (FrameSlot& s : slots_) finishSlot(s);
      checkValidation();
      // One more frame when this one overflowed the sub-volume buffer (the renderer grows it) or
      // had no metered exposure yet (the very first frame with automatic exposure).
      if ((lastStats_.overflow || !lastExposureKnown_) && extra < 4) {
        ++extra;
        screenshotReady_ = false;
        continue;
      }
      if (lastStats_.overflow) throw std::runtime_error("the sub-volume buffer still overflows after growing");
      break;
    }
  }
  check(vk_.vkDeviceWaitIdle(device_), "vkDeviceWaitIdle");
  for (FrameSlot& s : slots_) finishSlot(s);
  checkValidation();
  if (!opt_.screenshot.empty()) {
    writeScreenshot();
    if (!opt_.quiet) {
      const PassTimes& g = lastStats_.gpu;
      std::fprintf(stderr,
                   "lightshafts-view on %s: %llu frames, last at t = %.3f s: GPU %.2f ms (surface %.2f, decomposition %.2f, raster %.2f, "
                   "composite %.2f); wrote %s (%ux%u)\n",
                   deviceName_.c_str(), static_cast<unsigned long long>(drawn), lastStatsTime_, g.frame, g.surface, g.decomposition,
                   g.raster, g.composite, opt_.screenshot.c_str(), screenshotExtent_.width, screenshotExtent_.height);
    }
  }
}

}  // namespace

const char* keyHelp() {
  return "Keys:\n"
         "  mouse drag (left)   look around (fly) / swing around the target (orbit)\n"
         "  W S / mouse wheel   forward, back (orbit: toward, away from the target)\n"
         "  A D                 left, right\n"
         "  Q E                 down, up (the eye stays under water)\n"
         "  Shift               move 4x faster\n"
         "  C                   toggle fly / orbit camera\n"
         "  R                   reset the camera to the scene's\n"
         "  Space               pause / run the waves\n"
         "  Left Right          sun azimuth -/+ 5 deg\n"
         "  Up Down             sun zenith -/+ 2 deg (0..85)\n"
         "  [ ]                 turbidity (scales absorption and scattering) / and x 1.25\n"
         "  , .                 Henyey-Greenstein g -/+ 0.05\n"
         "  N M                 surface grid resolution / and x 2\n"
         "  - =                 exposure / and x 1.25 (manual)\n"
         "  X                   automatic exposure again\n"
         "  H                   print these keys\n"
         "  Esc                 quit\n";
}

void runViewer(const ViewerOptions& options) {
  Viewer v(options);
  v.run();
}

}  // namespace lightshafts::view
