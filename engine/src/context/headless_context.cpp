// The standalone headless context: instance, device, queue, validation messenger, offscreen target.
#include "lightshafts/context.h"

#include <dlfcn.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "gpu/device.h"
#include "gpu/requirements.h"

namespace lightshafts {

namespace {

#define LS_CONTEXT_FUNCTIONS(X)           \
  X(vkDestroyInstance)                    \
  X(vkEnumeratePhysicalDevices)           \
  X(vkGetPhysicalDeviceProperties)        \
  X(vkGetPhysicalDeviceProperties2)       \
  X(vkGetPhysicalDeviceQueueFamilyProperties) \
  X(vkGetPhysicalDeviceFeatures2)         \
  X(vkCreateDevice)                       \
  X(vkGetDeviceProcAddr)                  \
  X(vkCreateDebugUtilsMessengerEXT)       \
  X(vkDestroyDebugUtilsMessengerEXT)

#define LS_CONTEXT_DEVICE_FUNCTIONS(X) \
  X(vkDestroyDevice)                   \
  X(vkGetDeviceQueue)                  \
  X(vkCreateCommandPool)               \
  X(vkDestroyCommandPool)              \
  X(vkAllocateCommandBuffers)          \
  X(vkResetCommandBuffer)              \
  X(vkBeginCommandBuffer)              \
  X(vkEndCommandBuffer)                \
  X(vkQueueSubmit)                     \
  X(vkCreateFence)                     \
  X(vkDestroyFence)                    \
  X(vkWaitForFences)                   \
  X(vkResetFences)                     \
  X(vkDeviceWaitIdle)                  \
  X(vkCmdClearColorImage)              \
  X(vkCmdCopyImageToBuffer)            \
  X(vkCmdCopyBufferToImage)            \
  X(vkCmdPipelineBarrier2)

bool envFlag(const char* name, const char* value = nullptr) {
  const char* v = std::getenv(name);
  if (!v || !*v || std::strcmp(v, "0") == 0) return false;
  return value ? std::strcmp(v, value) == 0 : true;
}

}  // namespace

struct HeadlessContext::Impl {
  void* library = nullptr;
  PFN_vkGetInstanceProcAddr gipa = nullptr;
#define LS_DECL(name) PFN_##name name = nullptr;
  LS_CONTEXT_FUNCTIONS(LS_DECL)
  LS_CONTEXT_DEVICE_FUNCTIONS(LS_DECL)
#undef LS_DECL
  gpu::VkFunctions fn;  // for the resource helpers
  gpu::DeviceRef dev;

  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkCommandPool commandPool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  std::string name;
  std::string driver;
  bool validation = false;
  bool quiet = false;
  bool pipelineStatistics = false;
  std::function<void(const std::string&)> onValidationMessage;
  VkFormat colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  std::atomic<uint32_t> errors{0};
  mutable std::mutex messageMutex;
  std::string lastMessage;

  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                  VkDebugUtilsMessageTypeFlagsEXT type,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<Impl*>(user);
    const bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    const bool warning = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) &&
                         (type & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT);
    if (error || warning) {
      self->errors.fetch_add(1);
      std::lock_guard lock(self->messageMutex);
      self->lastMessage = data->pMessage ? data->pMessage : "";
      if (!self->quiet) std::fprintf(stderr, "[vulkan %s] %s\n", error ? "error" : "warning", self->lastMessage.c_str());
      if (self->onValidationMessage) self->onValidationMessage(self->lastMessage);
    }
    return VK_FALSE;
  }

  ~Impl() {
    if (device) {
      vkDeviceWaitIdle(device);
      if (fence) vkDestroyFence(device, fence, nullptr);
      if (commandPool) vkDestroyCommandPool(device, commandPool, nullptr);
      vkDestroyDevice(device, nullptr);
    }
    if (messenger) vkDestroyDebugUtilsMessengerEXT(instance, messenger, nullptr);
    if (instance) vkDestroyInstance(instance, nullptr);
    if (library) dlclose(library);
  }

  void create(const ContextOptions& opt) {
    quiet = opt.quiet;
    colorFormat = opt.colorFormat;
    onValidationMessage = opt.onValidationMessage;
    if (colorFormat != VK_FORMAT_R32G32B32A32_SFLOAT && colorFormat != VK_FORMAT_R16G16B16A16_SFLOAT)
      throw std::runtime_error("ContextOptions::colorFormat must be R32G32B32A32_SFLOAT or R16G16B16A16_SFLOAT");
    library = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!library) throw std::runtime_error("cannot load the Vulkan loader libvulkan.so.1 (install libvulkan1 and mesa-vulkan-drivers)");
    gipa = reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(library, "vkGetInstanceProcAddr"));
    if (!gipa) throw std::runtime_error("libvulkan.so.1 has no vkGetInstanceProcAddr");
    if (opt.interposeProcAddr) gipa = opt.interposeProcAddr(gipa);
    auto createInstance = reinterpret_cast<PFN_vkCreateInstance>(gipa(nullptr, "vkCreateInstance"));
    auto enumerateLayers = reinterpret_cast<PFN_vkEnumerateInstanceLayerProperties>(gipa(nullptr, "vkEnumerateInstanceLayerProperties"));

    validation = opt.validation || envFlag("LIGHTSHAFTS_VALIDATION");
    const bool syncValidation = opt.synchronizationValidation || envFlag("LIGHTSHAFTS_VALIDATION", "sync");
    const char* layer = "VK_LAYER_KHRONOS_validation";
    if (validation) {
      uint32_t n = 0;
      enumerateLayers(&n, nullptr);
      std::vector<VkLayerProperties> layers(n);
      enumerateLayers(&n, layers.data());
      bool found = false;
      for (auto& l : layers) found = found || std::strcmp(l.layerName, layer) == 0;
      if (!found) throw std::runtime_error("validation requested but VK_LAYER_KHRONOS_validation is not installed (vulkan-validationlayers)");
    }
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "lightshafts";
    app.apiVersion = VK_API_VERSION_1_3;
    const char* ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mci.pfnUserCallback = &Impl::onMessage;
    mci.pUserData = this;
    VkValidationFeatureEnableEXT syncFeature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT vf{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    vf.enabledValidationFeatureCount = 1;
    vf.pEnabledValidationFeatures = &syncFeature;
    // The instance chain: validation features (sync), then the messenger for instance creation. The
    // messenger's own create info must keep pNext null.
    vf.pNext = &mci;
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    if (validation) {
      ici.enabledLayerCount = 1;
      ici.ppEnabledLayerNames = &layer;
      ici.enabledExtensionCount = 1;
      ici.ppEnabledExtensionNames = &ext;
      ici.pNext = syncValidation ? static_cast<const void*>(&vf) : static_cast<const void*>(&mci);
    }
    VkResult r = createInstance(&ici, nullptr, &instance);
    if (r != VK_SUCCESS) throw std::runtime_error(std::string("vkCreateInstance failed: ") + gpu::resultName(r));
#define LS_LOAD(name) name = reinterpret_cast<PFN_##name>(gipa(instance, #name));
    LS_CONTEXT_FUNCTIONS(LS_LOAD)
#undef LS_LOAD
    if (validation) {
      mci.pNext = nullptr;  // the validation features belong to the instance chain only
      r = vkCreateDebugUtilsMessengerEXT(instance, &mci, nullptr, &messenger);
      if (r != VK_SUCCESS) throw std::runtime_error(std::string("vkCreateDebugUtilsMessengerEXT failed: ") + gpu::resultName(r));
    }
    pickDevice(opt);
    createDevice();
  }

  void pickDevice(const ContextOptions& opt) {
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance, &n, devices.data());
    if (n == 0) throw std::runtime_error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
    std::string want = opt.device;
    if (want.empty() && std::getenv("LIGHTSHAFTS_DEVICE")) want = std::getenv("LIGHTSHAFTS_DEVICE");
    int best = -1, bestScore = -1;
    std::string names;
    for (uint32_t i = 0; i < n; ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      names += (names.empty() ? "" : ", ") + std::string(p.deviceName);
      if (p.apiVersion < VK_API_VERSION_1_3) continue;
      int score = 0;
      if (!want.empty()) {
        const bool byIndex = want.find_first_not_of("0123456789") == std::string::npos;
        if (byIndex ? std::stoul(want) != i : std::string(p.deviceName).find(want) == std::string::npos) continue;
      }
      switch (p.deviceType) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: score = 4; break;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: score = 3; break;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: score = 2; break;
        default: score = 1;
      }
      if (score > bestScore) {
        bestScore = score;
        best = int(i);
      }
    }
    if (best < 0)
      throw std::runtime_error("no Vulkan 1.3 device" + (want.empty() ? std::string() : " matching \"" + want + "\"") +
                               " among: " + names);
    physical = devices[best];
    VkPhysicalDeviceDriverProperties dp{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &dp};
    vkGetPhysicalDeviceProperties2(physical, &p2);
    name = p2.properties.deviceName;
    driver = std::string(dp.driverName) + " " + dp.driverInfo;
  }

  void createDevice() {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, nullptr);
    std::vector<VkQueueFamilyProperties> q(n);
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, q.data());
    family = ~0u;
    for (uint32_t i = 0; i < n && family == ~0u; ++i)
      if ((q[i].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) == (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) family = i;
    if (family == ~0u) throw std::runtime_error("device " + name + " has no graphics+compute queue");

    VkPhysicalDeviceVulkan13Features have13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 have{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &have13};
    vkGetPhysicalDeviceFeatures2(physical, &have);
    if (const gpu::Missing m = gpu::missingDeviceFeature(VK_API_VERSION_1_3, have13)) throw std::runtime_error("device " + name + " " + m.what);

    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    f13.dynamicRendering = VK_TRUE;
    f13.synchronization2 = VK_TRUE;
    VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f13};
    f2.features.pipelineStatisticsQuery = have.features.pipelineStatisticsQuery;
    pipelineStatistics = have.features.pipelineStatisticsQuery;
    const float prio = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &prio;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f2};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    VkResult r = vkCreateDevice(physical, &dci, nullptr, &device);
    if (r != VK_SUCCESS) throw std::runtime_error("vkCreateDevice on " + name + " failed: " + gpu::resultName(r));
#define LS_LOAD(name) name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name));
    LS_CONTEXT_DEVICE_FUNCTIONS(LS_LOAD)
#undef LS_LOAD
    if (const char* missing = fn.load(gipa, instance, device)) throw std::runtime_error(std::string("cannot load ") + missing);
    dev.fn = &fn;
    dev.device = device;
    dev.physicalDevice = physical;
    fn.vkGetPhysicalDeviceMemoryProperties(physical, &dev.memory);
    vkGetDeviceQueue(device, family, 0, &queue);
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = family;
    gpu::check(vkCreateCommandPool(device, &pci, nullptr, &commandPool), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = commandPool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    gpu::check(vkAllocateCommandBuffers(device, &ai, &cmd), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    gpu::check(vkCreateFence(device, &fci, nullptr, &fence), "vkCreateFence");
  }

  HeadlessContext::Frame renderOnce(Renderer& renderer, uint32_t width, uint32_t height, const HostDepth* hostDepth) {
    if (hostDepth && hostDepth->values.size() != size_t(width) * height)
      throw std::runtime_error("HostDepth::values has " + std::to_string(hostDepth->values.size()) + " values for a " +
                               std::to_string(width) + "x" + std::to_string(height) + " frame");
    const bool half = colorFormat == VK_FORMAT_R16G16B16A16_SFLOAT;
    gpu::Image target(dev, width, height, colorFormat,
                      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                      VK_IMAGE_ASPECT_COLOR_BIT, "offscreen target");
    const VkDeviceSize bytes = VkDeviceSize(width) * height * (half ? 8 : 16);
    gpu::Buffer readback(dev, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryKind::HostVisible, "readback");

    gpu::check(vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    gpu::check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
    const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = VK_PIPELINE_STAGE_2_NONE;
    b.dstStageMask = VK_PIPELINE_STAGE_2_CLEAR_BIT;
    b.dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = target.handle();
    b.subresourceRange = range;
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &b, 1);
    const VkClearColorValue zero{};
    vkCmdClearColorImage(cmd, target.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &range);
    // Host depth: uploaded, then handed over in DEPTH_ATTACHMENT_OPTIMAL as after a host's depth pass.
    gpu::Image depthImage;
    gpu::Buffer depthStaging;
    DepthTarget depthTarget;
    if (hostDepth) {
      depthImage = gpu::Image(dev, width, height, VK_FORMAT_D32_SFLOAT,
                              VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                              VK_IMAGE_ASPECT_DEPTH_BIT, "host depth");
      depthStaging = gpu::Buffer(dev, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryKind::HostVisible,
                                 "host depth upload");
      std::memcpy(depthStaging.mapped(), hostDepth->values.data(), size_t(width) * height * 4);
      VkImageMemoryBarrier2 db = b;
      db.image = depthImage.handle();
      db.subresourceRange = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
      db.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
      gpu::cmdBarriers(dev, cmd, nullptr, 0, &db, 1);
      VkBufferImageCopy up{};
      up.imageSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
      up.imageExtent = {width, height, 1};
      vkCmdCopyBufferToImage(cmd, depthStaging.handle(), depthImage.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &up);
      db.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
      db.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
      db.dstStageMask = VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
      db.dstAccessMask = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
      db.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
      db.newLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
      gpu::cmdBarriers(dev, cmd, nullptr, 0, &db, 1);
      depthTarget.image = depthImage.handle();
      depthTarget.view = depthImage.view();
      depthTarget.layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
      depthTarget.lastStage = VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
      depthTarget.lastAccess = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
      depthTarget.zNear = hostDepth->zNear;
      depthTarget.zFar = hostDepth->zFar;
      depthTarget.reversed = hostDepth->reversed;
    }

    // Hand the target to the renderer as a host would: in TRANSFER_DST after a clear; the renderer
    // leaves it in that layout again.
    FrameInputs in;
    in.color.image = target.handle();
    in.color.view = target.view();
    in.color.layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    in.color.lastStage = VK_PIPELINE_STAGE_2_CLEAR_BIT;
    in.color.lastAccess = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    in.color.width = width;
    in.color.height = height;
    in.slot = 0;
    if (hostDepth) in.depth = &depthTarget;
    Status s = renderer.record(cmd, in);
    if (!s) {
      vkEndCommandBuffer(cmd);
      throw std::runtime_error(s.error().message);
    }
    b.srcStageMask = VK_PIPELINE_STAGE_2_CLEAR_BIT;
    b.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    b.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    b.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &b, 1);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    vkCmdCopyImageToBuffer(cmd, target.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &region);
    VkBufferMemoryBarrier2 hb = gpu::bufferBarrier(readback.handle(), VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                   VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    gpu::cmdBarriers(dev, cmd, &hb, 1);
    gpu::check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

    const auto t0 = std::chrono::steady_clock::now();
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    gpu::check(vkResetFences(device, 1, &fence), "vkResetFences");
    gpu::check(vkQueueSubmit(queue, 1, &si, fence), "vkQueueSubmit");
    gpu::check(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    const auto t1 = std::chrono::steady_clock::now();

    HeadlessContext::Frame frame;
    frame.wallMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
    auto st = renderer.readStats(0);
    if (!st) throw std::runtime_error(st.error().message);
    frame.stats = st.value();
    frame.image = ImageRgb(width, height);
    if (half) {
      const uint16_t* src = static_cast<const uint16_t*>(readback.mapped());
      for (size_t i = 0; i < size_t(width) * height; ++i)
        for (int c = 0; c < 3; ++c) frame.image.rgb[i * 3 + c] = glm::unpackHalf1x16(src[i * 4 + c]);
    } else {
      const float* src = static_cast<const float*>(readback.mapped());
      for (size_t i = 0; i < size_t(width) * height; ++i)
        for (int c = 0; c < 3; ++c) frame.image.rgb[i * 3 + c] = src[i * 4 + c];
    }
    return frame;
  }
};

HeadlessContext::HeadlessContext(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HeadlessContext::~HeadlessContext() = default;

std::unique_ptr<HeadlessContext> HeadlessContext::create(const ContextOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->create(options);
  return std::unique_ptr<HeadlessContext>(new HeadlessContext(std::move(impl)));
}

DeviceInfo HeadlessContext::deviceInfo(uint32_t framesInFlight) const {
  DeviceInfo d;
  d.instance = impl_->instance;
  d.physicalDevice = impl_->physical;
  d.device = impl_->device;
  d.queueFamilyIndex = impl_->family;
  d.getInstanceProcAddr = impl_->gipa;
  d.framesInFlight = framesInFlight;
  d.colorFormat = impl_->colorFormat;
  d.depthFormat = VK_FORMAT_D32_SFLOAT;
  d.pipelineStatistics = impl_->pipelineStatistics;
  return d;
}

const std::string& HeadlessContext::deviceName() const { return impl_->name; }
std::string HeadlessContext::driverInfo() const { return impl_->driver; }
bool HeadlessContext::validationEnabled() const { return impl_->validation; }
uint32_t HeadlessContext::validationErrors() const { return impl_->errors.load(); }
std::string HeadlessContext::lastValidationMessage() const {
  std::lock_guard lock(impl_->messageMutex);
  return impl_->lastMessage;
}

std::vector<float> HeadlessContext::readSurface(const Renderer& renderer) {
  Impl& m = *impl_;
  const VkDeviceSize bytes = renderer.surfaceBytes();
  if (bytes == 0) throw std::runtime_error("the renderer has no surface yet");
  gpu::Buffer dst(m.dev, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryKind::HostVisible, "surface readback");
  gpu::check(m.vkResetCommandBuffer(m.cmd, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  gpu::check(m.vkBeginCommandBuffer(m.cmd, &bi), "vkBeginCommandBuffer");
  Status s = renderer.recordSurfaceCopy(m.cmd, dst.handle());
  VkBufferMemoryBarrier2 hb = gpu::bufferBarrier(dst.handle(), VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                 VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
  gpu::cmdBarriers(m.dev, m.cmd, &hb, 1);
  gpu::check(m.vkEndCommandBuffer(m.cmd), "vkEndCommandBuffer");
  if (!s) throw std::runtime_error(s.error().message);
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &m.cmd;
  gpu::check(m.vkResetFences(m.device, 1, &m.fence), "vkResetFences");
  gpu::check(m.vkQueueSubmit(m.queue, 1, &si, m.fence), "vkQueueSubmit");
  gpu::check(m.vkWaitForFences(m.device, 1, &m.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  const float* p = static_cast<const float*>(dst.mapped());
  return std::vector<float>(p, p + bytes / sizeof(float));
}

HeadlessContext::Frame HeadlessContext::render(Renderer& renderer, uint32_t width, uint32_t height, const HostDepth* depth) {
  Frame f = impl_->renderOnce(renderer, width, height, depth);
  for (int attempt = 2; f.stats.overflow && attempt <= 4; ++attempt) {
    f = impl_->renderOnce(renderer, width, height, depth);
    f.attempts = attempt;
  }
  if (f.stats.overflow)
    throw std::runtime_error("the sub-volume buffer still overflows after growing (" + std::to_string(f.stats.trianglesNeeded) +
                             " triangles needed)");
  return f;
}

}  // namespace lightshafts
