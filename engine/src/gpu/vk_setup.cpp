#include "gpu/vk_setup.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "gpu/requirements.h"

namespace lightshafts::gpu {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool envFlag(const char* name, const char* value = nullptr) {
  const char* v = std::getenv(name);
  if (!v || !*v || std::strcmp(v, "0") == 0) return false;
  return value ? std::strcmp(v, value) == 0 : true;
}

bool contains(const std::vector<const char*>& names, const char* name) {
  return std::any_of(names.begin(), names.end(), [&](const char* n) { return std::strcmp(n, name) == 0; });
}

void checkLoaded(const char* missing) {
  if (missing) throw std::runtime_error(std::string("cannot load Vulkan function ") + missing);
}

VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
                                         const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  const bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  const bool warning = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) && (type & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT);
  if ((error || warning) && user) static_cast<ValidationLog*>(user)->report(error, data->pMessage ? data->pMessage : "");
  return VK_FALSE;
}

void requireValidationLayer(const HostFunctions& fn) {
  uint32_t n = 0;
  fn.vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  fn.vkEnumerateInstanceLayerProperties(&n, layers.data());
  const bool found = std::any_of(layers.begin(), layers.end(), [](const VkLayerProperties& l) { return std::strcmp(l.layerName, kValidationLayer) == 0; });
  if (!found) throw std::runtime_error("validation requested but VK_LAYER_KHRONOS_validation is not installed (vulkan-validationlayers)");
}

int deviceTypeRank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    default: return 1;
  }
}

bool matches(const std::string& want, uint32_t index, const char* name) {
  if (want.empty()) return true;
  const bool byIndex = want.find_first_not_of("0123456789") == std::string::npos;
  return byIndex ? std::stoul(want) == index : std::string(name).find(want) != std::string::npos;
}

// A graphics+compute queue family (that can present to surface, if given), or ~0u.
uint32_t queueFamilyOf(const HostFunctions& fn, VkPhysicalDevice device, VkSurfaceKHR surface) {
  uint32_t n = 0;
  fn.vkGetPhysicalDeviceQueueFamilyProperties(device, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  fn.vkGetPhysicalDeviceQueueFamilyProperties(device, &n, families.data());
  const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
  for (uint32_t f = 0; f < n; ++f) {
    VkBool32 present = VK_TRUE;
    if (surface) fn.vkGetPhysicalDeviceSurfaceSupportKHR(device, f, surface, &present);
    if ((families[f].queueFlags & need) == need && present) return f;
  }
  return ~0u;
}

}  // namespace

std::string ValidationLog::last() const {
  std::lock_guard lock(mutex_);
  return last_;
}

void ValidationLog::report(bool error, const char* message) {
  count_.fetch_add(1);
  std::lock_guard lock(mutex_);
  last_ = message;
  if (!quiet) std::fprintf(stderr, "[vulkan %s] %s\n", error ? "error" : "warning", last_.c_str());
  if (onMessage) onMessage(last_);
}

void createInstance(HostFunctions& fn, const InstanceOptions& options, Instance& out) {
  checkLoaded(fn.loadGlobal(options.getInstanceProcAddr));
  out.validation = options.validation || envFlag("LIGHTSHAFTS_VALIDATION");
  const bool sync = options.synchronizationValidation || envFlag("LIGHTSHAFTS_VALIDATION", "sync");
  std::vector<const char*> extensions = options.extensions;
  if (out.validation) {
    requireValidationLayer(fn);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = options.applicationName;
  app.apiVersion = VK_API_VERSION_1_3;
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = &onMessage;
  mci.pUserData = options.log;
  const VkValidationFeatureEnableEXT syncFeature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT, &mci};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &syncFeature;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  ici.enabledExtensionCount = uint32_t(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  if (out.validation) {
    ici.enabledLayerCount = 1;
    ici.ppEnabledLayerNames = &kValidationLayer;
    // The instance chain: the validation features (sync), then the messenger for instance creation.
    // The messenger's own create info keeps pNext null.
    ici.pNext = sync ? static_cast<const void*>(&features) : static_cast<const void*>(&mci);
  }
  check(fn.vkCreateInstance(&ici, nullptr, &out.handle), "vkCreateInstance");
  checkLoaded(fn.loadInstance(out.handle, out.validation, contains(extensions, VK_KHR_SURFACE_EXTENSION_NAME)));
  if (out.validation) check(fn.vkCreateDebugUtilsMessengerEXT(out.handle, &mci, nullptr, &out.messenger), "vkCreateDebugUtilsMessengerEXT");
}

void destroyInstance(const HostFunctions& fn, Instance& instance) {
  // Null checks: a load that failed part-way leaves later functions unloaded.
  if (instance.messenger && fn.vkDestroyDebugUtilsMessengerEXT)
    fn.vkDestroyDebugUtilsMessengerEXT(instance.handle, instance.messenger, nullptr);
  if (instance.handle && fn.vkDestroyInstance) fn.vkDestroyInstance(instance.handle, nullptr);
  instance.messenger = VK_NULL_HANDLE;
  instance.handle = VK_NULL_HANDLE;
}

PhysicalDeviceChoice pickPhysicalDevice(const HostFunctions& fn, VkInstance instance, const std::string& device, VkSurfaceKHR surface) {
  uint32_t n = 0;
  fn.vkEnumeratePhysicalDevices(instance, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  fn.vkEnumeratePhysicalDevices(instance, &n, devices.data());
  if (n == 0) throw std::runtime_error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
  std::string want = device;
  if (want.empty() && std::getenv("LIGHTSHAFTS_DEVICE")) want = std::getenv("LIGHTSHAFTS_DEVICE");
  PhysicalDeviceChoice best;
  int bestRank = 0;
  std::string names;
  for (uint32_t i = 0; i < n; ++i) {
    VkPhysicalDeviceProperties p;
    fn.vkGetPhysicalDeviceProperties(devices[i], &p);
    names += (names.empty() ? "" : ", ") + std::string(p.deviceName);
    if (p.apiVersion < VK_API_VERSION_1_3 || !matches(want, i, p.deviceName)) continue;
    const uint32_t family = queueFamilyOf(fn, devices[i], surface);
    if (family == ~0u || deviceTypeRank(p.deviceType) <= bestRank) continue;
    bestRank = deviceTypeRank(p.deviceType);
    best = {devices[i], family, p.deviceName};
  }
  if (!best.handle)
    throw std::runtime_error(std::string("no Vulkan 1.3 device with a graphics+compute queue") + (surface ? " that can present to the window" : "") +
                             (want.empty() ? std::string() : " matching \"" + want + "\"") + " among: " + names);
  return best;
}

void createDevice(HostFunctions& fn, const PhysicalDeviceChoice& choice, const std::vector<const char*>& extensions, Device& out) {
  VkPhysicalDeviceVulkan13Features have13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceFeatures2 have{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &have13};
  fn.vkGetPhysicalDeviceFeatures2(choice.handle, &have);
  if (const Missing m = missingDeviceFeature(VK_API_VERSION_1_3, have13)) throw std::runtime_error("device " + choice.name + " " + m.what);

  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.dynamicRendering = VK_TRUE;
  f13.synchronization2 = VK_TRUE;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f13};
  f2.features.pipelineStatisticsQuery = have.features.pipelineStatisticsQuery;
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = choice.queueFamily;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f2};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = uint32_t(extensions.size());
  dci.ppEnabledExtensionNames = extensions.data();
  VkDevice device = VK_NULL_HANDLE;
  const VkResult r = fn.vkCreateDevice(choice.handle, &dci, nullptr, &device);
  if (r != VK_SUCCESS) throw VulkanError("vkCreateDevice on " + choice.name + " failed: " + resultName(r), r);
  out.ref.device = device;
  out.ref.physicalDevice = choice.handle;
  out.ref.fn = &fn;
  out.pipelineStatistics = have.features.pipelineStatisticsQuery;
  checkLoaded(fn.loadDevice(device, contains(extensions, VK_KHR_SWAPCHAIN_EXTENSION_NAME)));
  fn.vkGetPhysicalDeviceMemoryProperties(choice.handle, &out.ref.memory);
  fn.vkGetDeviceQueue(device, choice.queueFamily, 0, &out.queue);
}

}  // namespace lightshafts::gpu
