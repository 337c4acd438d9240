// The standalone headless context: instance, device, queue, validation messenger, offscreen target.
#include "lightshafts/context.h"

#include <dlfcn.h>

#include <chrono>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "gpu/vk_setup.h"

namespace lightshafts {

struct HeadlessContext::Impl {
  void* library = nullptr;
  gpu::HostFunctions fn;
  gpu::ValidationLog log;
  gpu::Instance instance;
  gpu::PhysicalDeviceChoice physical;
  gpu::Device device;
  const gpu::DeviceRef& dev = device.ref;  // for Buffer and Image
  VkCommandPool commandPool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  std::string driver;
  VkFormat colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

  ~Impl() {
    if (VkDevice d = device.ref.device; d && fn.vkDestroyDevice && fn.vkDeviceWaitIdle) {  // loaded first
      fn.vkDeviceWaitIdle(d);
      if (fence) fn.vkDestroyFence(d, fence, nullptr);
      if (commandPool) fn.vkDestroyCommandPool(d, commandPool, nullptr);
      fn.vkDestroyDevice(d, nullptr);
    }
    gpu::destroyInstance(fn, instance);
    if (library) dlclose(library);
  }

  void create(const ContextOptions& opt) {
    colorFormat = opt.colorFormat;
    if (colorFormat != VK_FORMAT_R32G32B32A32_SFLOAT && colorFormat != VK_FORMAT_R16G16B16A16_SFLOAT)
      throw std::runtime_error("ContextOptions::colorFormat must be R32G32B32A32_SFLOAT or R16G16B16A16_SFLOAT");
    library = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!library) throw std::runtime_error("cannot load the Vulkan loader libvulkan.so.1 (install libvulkan1 and mesa-vulkan-drivers)");
    auto gipa = reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(library, "vkGetInstanceProcAddr"));
    if (!gipa) throw std::runtime_error("libvulkan.so.1 has no vkGetInstanceProcAddr");
    if (opt.interposeProcAddr) gipa = opt.interposeProcAddr(gipa);
    log.quiet = opt.quiet;
    log.onMessage = opt.onValidationMessage;
    gpu::InstanceOptions io;
    io.getInstanceProcAddr = gipa;
    io.validation = opt.validation;
    io.synchronizationValidation = opt.synchronizationValidation;
    io.log = &log;
    gpu::createInstance(fn, io, instance);
    physical = gpu::pickPhysicalDevice(fn, instance.handle, opt.device);
    readDriverInfo();
    gpu::createDevice(fn, physical, {}, device);
    createCommands();
  }

  void readDriverInfo() {
    VkPhysicalDeviceDriverProperties dp{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &dp};
    fn.vkGetPhysicalDeviceProperties2(physical.handle, &p2);
    driver = std::string(dp.driverName) + " " + dp.driverInfo;
  }

  void createCommands() {
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = physical.queueFamily;
    gpu::check(fn.vkCreateCommandPool(dev.device, &pci, nullptr, &commandPool), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = commandPool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    gpu::check(fn.vkAllocateCommandBuffers(dev.device, &ai, &cmd), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    gpu::check(fn.vkCreateFence(dev.device, &fci, nullptr, &fence), "vkCreateFence");
  }

  void beginCommands() {
    gpu::check(fn.vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    gpu::check(fn.vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
  }

  // Submits the command buffer and waits for it; returns the CPU wall time [ms].
  double submitAndWait() {
    const auto t0 = std::chrono::steady_clock::now();
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    gpu::check(fn.vkResetFences(dev.device, 1, &fence), "vkResetFences");
    gpu::check(fn.vkQueueSubmit(device.queue, 1, &si, fence), "vkQueueSubmit");
    gpu::check(fn.vkWaitForFences(dev.device, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }

  // A host depth image (the depth, or the occluder depth): uploaded, then handed over in
  // DEPTH_ATTACHMENT_OPTIMAL as after a host's depth pass.
  struct DepthUpload {
    gpu::Image image;
    gpu::Buffer staging;
    DepthTarget target;
    OccluderDepth occluders;
  };

  void recordDepthImageUpload(const std::vector<float>& values, uint32_t width, uint32_t height, DepthUpload& up, const char* name) {
    up.image = gpu::Image(dev, width, height, VK_FORMAT_D32_SFLOAT,
                          VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                          VK_IMAGE_ASPECT_DEPTH_BIT, name);
    up.staging = gpu::Buffer(dev, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryKind::HostVisible, name);
    std::memcpy(up.staging.mapped(), values.data(), size_t(width) * height * 4);
    const VkImage image = up.image.handle();
    VkImageMemoryBarrier2 b = gpu::imageBarrier(image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                                VK_PIPELINE_STAGE_2_NONE, 0, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &b, 1);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    fn.vkCmdCopyBufferToImage(cmd, up.staging.handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    b = gpu::imageBarrier(image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                          VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                          VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &b, 1);
    // layout, stage, access: the targets' defaults (DEPTH_ATTACHMENT_OPTIMAL after depth tests)
    up.target.image = up.occluders.image = image;
    up.target.view = up.occluders.view = up.image.view();
  }

  void recordDepthUpload(const HostDepth& hostDepth, uint32_t width, uint32_t height, DepthUpload& up) {
    recordDepthImageUpload(hostDepth.values, width, height, up, "host depth");
    up.target.zNear = hostDepth.zNear;
    up.target.zFar = hostDepth.zFar;
    up.target.reversed = hostDepth.reversed;
  }

  void recordOccluderUpload(const HostOccluders& o, DepthUpload& up) {
    if (o.values.size() != size_t(o.width) * o.height)
      throw std::runtime_error("HostOccluders::values has " + std::to_string(o.values.size()) + " values for a " + std::to_string(o.width) +
                               "x" + std::to_string(o.height) + " map");
    recordDepthImageUpload(o.values, o.width, o.height, up, "host occluder depth");
    up.occluders.width = o.width;
    up.occluders.height = o.height;
    up.occluders.worldToClip = o.worldToClip;
  }

  // The target in TRANSFER_SRC, copied into readback, made visible to the host.
  void recordReadback(const gpu::Image& target, const gpu::Buffer& readback, uint32_t width, uint32_t height) {
    const VkImageMemoryBarrier2 b =
        gpu::imageBarrier(target.handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                          VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &b, 1);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    fn.vkCmdCopyImageToBuffer(cmd, target.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &region);
    const VkBufferMemoryBarrier2 hb = gpu::bufferBarrier(readback.handle(), VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                         VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    gpu::cmdBarriers(dev, cmd, &hb, 1);
  }

  ImageRgb readImage(const gpu::Buffer& readback, uint32_t width, uint32_t height) const {
    ImageRgb image(width, height);
    const size_t pixels = size_t(width) * height;
    if (colorFormat == VK_FORMAT_R16G16B16A16_SFLOAT) {
      const uint16_t* src = static_cast<const uint16_t*>(readback.mapped());
      for (size_t i = 0; i < pixels; ++i)
        for (int c = 0; c < 3; ++c) image.rgb[i * 3 + c] = glm::unpackHalf1x16(src[i * 4 + c]);
    } else {
      const float* src = static_cast<const float*>(readback.mapped());
      for (size_t i = 0; i < pixels; ++i)
        for (int c = 0; c < 3; ++c) image.rgb[i * 3 + c] = src[i * 4 + c];
    }
    return image;
  }

  HeadlessContext::Frame renderOnce(Renderer& renderer, uint32_t width, uint32_t height, const HostDepth* hostDepth,
                                    const HostOccluders* hostOccluders, ImageRgb* irradianceOut) {
    if (hostDepth && hostDepth->values.size() != size_t(width) * height)
      throw std::runtime_error("HostDepth::values has " + std::to_string(hostDepth->values.size()) + " values for a " +
                               std::to_string(width) + "x" + std::to_string(height) + " frame");
    gpu::Image target(dev, width, height, colorFormat,
                      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                      VK_IMAGE_ASPECT_COLOR_BIT, "offscreen target");
    const VkDeviceSize texel = colorFormat == VK_FORMAT_R16G16B16A16_SFLOAT ? 8 : 16;
    gpu::Buffer readback(dev, VkDeviceSize(width) * height * texel, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryKind::HostVisible,
                         "readback");
    beginCommands();
    const VkImageMemoryBarrier2 b =
        gpu::imageBarrier(target.handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                          VK_PIPELINE_STAGE_2_NONE, 0, VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &b, 1);
    const VkClearColorValue zero{};
    fn.vkCmdClearColorImage(cmd, target.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &b.subresourceRange);
    DepthUpload depth;
    if (hostDepth) recordDepthUpload(*hostDepth, width, height, depth);
    DepthUpload occluders;
    if (hostOccluders) recordOccluderUpload(*hostOccluders, occluders);
    // The irradiance output: like the target, cleared, handed over in TRANSFER_DST, read back.
    std::optional<gpu::Image> irradiance;
    std::optional<gpu::Buffer> irradianceReadback;
    IrradianceTarget irradianceTarget;
    if (irradianceOut) {
      irradiance.emplace(dev, width, height, colorFormat,
                         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                         VK_IMAGE_ASPECT_COLOR_BIT, "irradiance target");
      irradianceReadback.emplace(dev, VkDeviceSize(width) * height * texel, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryKind::HostVisible,
                                 "irradiance readback");
      VkImageMemoryBarrier2 ib = b;
      ib.image = irradiance->handle();
      gpu::cmdBarriers(dev, cmd, nullptr, 0, &ib, 1);
      fn.vkCmdClearColorImage(cmd, irradiance->handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &b.subresourceRange);
      irradianceTarget.image = irradiance->handle();
      irradianceTarget.view = irradiance->view();
      irradianceTarget.layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
      irradianceTarget.lastStage = VK_PIPELINE_STAGE_2_CLEAR_BIT;
      irradianceTarget.lastAccess = VK_ACCESS_2_TRANSFER_WRITE_BIT;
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
    if (hostDepth) in.depth = &depth.target;
    if (hostOccluders) in.occluders = &occluders.occluders;
    if (irradianceOut) in.irradiance = &irradianceTarget;
    if (Status s = renderer.record(cmd, in); !s) {
      fn.vkEndCommandBuffer(cmd);
      throw std::runtime_error(s.error().message);
    }
    recordReadback(target, readback, width, height);
    if (irradianceOut) recordReadback(*irradiance, *irradianceReadback, width, height);
    gpu::check(fn.vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

    HeadlessContext::Frame frame;
    frame.wallMs = submitAndWait();
    auto st = renderer.readStats(0);
    if (!st) throw std::runtime_error(st.error().message);
    frame.stats = st.value();
    frame.image = readImage(readback, width, height);
    if (irradianceOut) *irradianceOut = readImage(*irradianceReadback, width, height);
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
  d.instance = impl_->instance.handle;
  d.physicalDevice = impl_->physical.handle;
  d.device = impl_->dev.device;
  d.queueFamilyIndex = impl_->physical.queueFamily;
  d.getInstanceProcAddr = impl_->fn.vkGetInstanceProcAddr;
  d.framesInFlight = framesInFlight;
  d.colorFormat = impl_->colorFormat;
  d.depthFormat = VK_FORMAT_D32_SFLOAT;
  d.pipelineStatistics = impl_->device.pipelineStatistics;
  return d;
}

const std::string& HeadlessContext::deviceName() const { return impl_->physical.name; }
std::string HeadlessContext::driverInfo() const { return impl_->driver; }
bool HeadlessContext::validationEnabled() const { return impl_->instance.validation; }
uint32_t HeadlessContext::validationErrors() const { return impl_->log.count(); }
std::string HeadlessContext::lastValidationMessage() const { return impl_->log.last(); }

std::vector<float> HeadlessContext::readSurface(const Renderer& renderer) {
  Impl& m = *impl_;
  const VkDeviceSize bytes = renderer.surfaceBytes();
  if (bytes == 0) throw std::runtime_error("the renderer has no surface yet");
  gpu::Buffer dst(m.dev, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryKind::HostVisible, "surface readback");
  m.beginCommands();
  Status s = renderer.recordSurfaceCopy(m.cmd, dst.handle());
  VkBufferMemoryBarrier2 hb = gpu::bufferBarrier(dst.handle(), VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                 VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
  gpu::cmdBarriers(m.dev, m.cmd, &hb, 1);
  gpu::check(m.fn.vkEndCommandBuffer(m.cmd), "vkEndCommandBuffer");
  if (!s) throw std::runtime_error(s.error().message);
  m.submitAndWait();
  const float* p = static_cast<const float*>(dst.mapped());
  return std::vector<float>(p, p + bytes / sizeof(float));
}

HeadlessContext::Frame HeadlessContext::render(Renderer& renderer, uint32_t width, uint32_t height, const HostDepth* depth,
                                               const HostOccluders* occluders, ImageRgb* irradiance) {
  Frame f = impl_->renderOnce(renderer, width, height, depth, occluders, irradiance);
  for (int attempt = 2; f.stats.overflow && attempt <= 4; ++attempt) {
    f = impl_->renderOnce(renderer, width, height, depth, occluders, irradiance);
    f.attempts = attempt;
  }
  if (f.stats.overflow)
    throw std::runtime_error("the sub-volume buffer still overflows after growing (" + std::to_string(f.stats.trianglesNeeded) +
                             " triangles needed)");
  return f;
}

}  // namespace lightshafts
