// The renderer: owns the passes and the frame's buffers, orchestrates one frame (architecture.md).
#include "lightshafts/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "gpu/device.h"
#include "gpu/requirements.h"
#include "gpu/timer.h"
#include "interface.h"
#include "lightshafts/surface.h"
#include "passes/composite_pass.h"
#include "passes/decompose_pass.h"
#include "passes/shafts_pass.h"
#include "passes/surface_pass.h"

namespace lightshafts {

namespace {

constexpr VkDeviceSize kMaxVertexBufferBytes = VkDeviceSize(1536) << 20;  // lavapipe has a 2 GiB heap
constexpr uint32_t kTrianglesPerVolumeGuess = 8;

glm::vec4 v4(const Vec3& v, double w) { return {float(v[0]), float(v[1]), float(v[2]), float(w)}; }

Vec3 normalized(Vec3 v) {
  const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / l, v[1] / l, v[2] / l};
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace

struct Renderer::Impl {
  DeviceInfo info;
  gpu::VkFunctions fn;
  gpu::DeviceRef dev;
  VkPhysicalDeviceProperties props{};
  std::string deviceName;
  bool timestamps = false;

  gpu::OwnedDescriptorSetLayout setLayout;
  gpu::OwnedPipelineLayout pipelineLayout;
  gpu::OwnedDescriptorPool pool;
  passes::PassContext passCtx;

  std::unique_ptr<passes::SurfacePass> surfacePass;
  std::unique_ptr<passes::DecomposePass> decomposePass;
  std::shared_ptr<passes::ShaftsPass> shaftsPass;
  std::shared_ptr<passes::CompositePass> compositePass;

  struct Slot {
    gpu::Buffer uniforms;
    gpu::Buffer counters;
    VkDescriptorSet set = VK_NULL_HANDLE;
    uint64_t boundVersion = ~0ull;
    bool recorded = false;
    uint32_t capacity = 0;
  };
  std::vector<Slot> slots;
  gpu::GpuTimer timer;

  // Shared across slots (a frame's compute waits on the previous frame's reads, see record()).
  std::shared_ptr<gpu::Buffer> surface, counts, vertices;
  uint64_t version = 0;
  uint32_t gridN = 0;
  uint32_t capacity = 0;
  uint32_t pendingCapacity = 0;

  std::vector<std::pair<uint64_t, std::shared_ptr<void>>> retired;  // (frame of retirement, object)
  uint64_t frameCounter = 0;

  Scene scene;
  bool hasScene = false;

  void retire(std::shared_ptr<void> obj) {
    if (obj) retired.emplace_back(frameCounter, std::move(obj));
  }
  void collectRetired() {
    std::erase_if(retired, [&](const auto& r) { return frameCounter - r.first > info.framesInFlight; });
  }

  void init();
  void applyScene(const Scene& s);
  void ensureVertexCapacity(uint32_t triangles);
  void writeUniforms(Slot& slot, uint32_t width, uint32_t height) const;
  void bindSlot(Slot& slot);
  void recordFrame(VkCommandBuffer cmd, const FrameInputs& frame);
};

void Renderer::Impl::init() {
  if (const char* missing = fn.load(info.getInstanceProcAddr, info.instance, info.device))
    throw gpu::VulkanError(std::string("cannot load Vulkan function ") + missing, VK_ERROR_INITIALIZATION_FAILED);
  dev.fn = &fn;
  dev.device = info.device;
  dev.physicalDevice = info.physicalDevice;
  dev.allocator = info.allocator;
  fn.vkGetPhysicalDeviceMemoryProperties(info.physicalDevice, &dev.memory);
  fn.vkGetPhysicalDeviceProperties(info.physicalDevice, &props);
  deviceName = props.deviceName;
  gpu::DeviceCapabilities caps;
  caps.apiVersion = props.apiVersion;
  caps.features13 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &caps.features13};
  if (props.apiVersion >= VK_API_VERSION_1_3) fn.vkGetPhysicalDeviceFeatures2(info.physicalDevice, &f2);
  VkFormatProperties fp{};
  fn.vkGetPhysicalDeviceFormatProperties(info.physicalDevice, info.colorFormat, &fp);
  caps.colorFormat = info.colorFormat;
  caps.colorFormatFeatures = fp.optimalTilingFeatures;
  uint32_t qfCount = 0;
  fn.vkGetPhysicalDeviceQueueFamilyProperties(info.physicalDevice, &qfCount, nullptr);
  std::vector<VkQueueFamilyProperties> qf(qfCount);
  fn.vkGetPhysicalDeviceQueueFamilyProperties(info.physicalDevice, &qfCount, qf.data());
  if (info.queueFamilyIndex >= qfCount)
    throw gpu::VulkanError("queueFamilyIndex " + std::to_string(info.queueFamilyIndex) + " does not exist", VK_ERROR_INITIALIZATION_FAILED);
  caps.queueFlags = qf[info.queueFamilyIndex].queueFlags;
  if (const gpu::Missing m = gpu::missingRequirement(caps)) throw gpu::VulkanError("device " + deviceName + " " + m.what, m.result);
  timestamps = qf[info.queueFamilyIndex].timestampValidBits > 0 && props.limits.timestampPeriod > 0;

  // One binding set shared by the passes (interface.h bindings).
  constexpr VkShaderStageFlags kAll = VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  VkDescriptorSetLayoutBinding b[5]{};
  b[0] = {gpu::kBindingFrame, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, kAll, nullptr};
  b[1] = {gpu::kBindingSurface, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, kAll, nullptr};
  b[2] = {gpu::kBindingCounts, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  b[3] = {gpu::kBindingVertices, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_VERTEX_BIT, nullptr};
  b[4] = {gpu::kBindingCounters, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  lci.bindingCount = 5;
  lci.pBindings = b;
  VkDescriptorSetLayout sl;
  gpu::check(fn.vkCreateDescriptorSetLayout(info.device, &lci, info.allocator, &sl), "vkCreateDescriptorSetLayout");
  setLayout = gpu::OwnedDescriptorSetLayout(dev, sl);
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &sl;
  VkPipelineLayout pl;
  gpu::check(fn.vkCreatePipelineLayout(info.device, &plci, info.allocator, &pl), "vkCreatePipelineLayout");
  pipelineLayout = gpu::OwnedPipelineLayout(dev, pl);

  const uint32_t n = info.framesInFlight;
  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, n}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4 * n}};
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.maxSets = n;
  pci.poolSizeCount = 2;
  pci.pPoolSizes = sizes;
  VkDescriptorPool p;
  gpu::check(fn.vkCreateDescriptorPool(info.device, &pci, info.allocator, &p), "vkCreateDescriptorPool");
  pool = gpu::OwnedDescriptorPool(dev, p);

  slots.resize(n);
  for (Slot& s : slots) {
    s.uniforms = gpu::Buffer(dev, sizeof(gpu::FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryKind::HostVisible,
                             "frame uniforms");
    s.counters = gpu::Buffer(dev, sizeof(gpu::CountersGpu),
                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT,
                             gpu::MemoryKind::HostVisible, "counters");
    std::memset(s.counters.mapped(), 0, sizeof(gpu::CountersGpu));
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = p;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &sl;
    gpu::check(fn.vkAllocateDescriptorSets(info.device, &ai, &s.set), "vkAllocateDescriptorSets");
  }
  if (timestamps) timer = gpu::GpuTimer(dev, n, props.limits.timestampPeriod, qf[info.queueFamilyIndex].timestampValidBits);

  passCtx = {&dev, info.pipelineCache, pl};
  surfacePass = std::make_unique<passes::SurfacePass>(passCtx);
  decomposePass = std::make_unique<passes::DecomposePass>(passCtx);
}

void Renderer::Impl::ensureVertexCapacity(uint32_t triangles) {
  const VkDeviceSize perTriangle = 3 * sizeof(gpu::ShaftVertexGpu);
  const uint32_t maxTriangles = uint32_t(kMaxVertexBufferBytes / perTriangle);
  triangles = std::clamp<uint32_t>(triangles, 1024, maxTriangles);
  if (vertices && triangles <= capacity) return;
  // The buffer is bound as one storage buffer, whose range the device limits (maxStorageBufferRange:
  // 128 MiB on lavapipe, 932k triangles; 4 GiB on desktop GPUs). Only a frame that needs more goes
  // beyond it (lavapipe copes; splitting the buffer over several bindings is the real fix).
  const VkDeviceSize bytes = VkDeviceSize(triangles) * perTriangle;
  if (bytes > props.limits.maxStorageBufferRange && info.diagnostics)
    info.diagnostics("lightshafts: the sub-volume buffer (" + std::to_string(bytes >> 20) + " MiB) exceeds this device's maxStorageBufferRange (" +
                     std::to_string(props.limits.maxStorageBufferRange >> 20) + " MiB)");
  retire(std::move(vertices));
  vertices = std::make_shared<gpu::Buffer>(dev, VkDeviceSize(triangles) * perTriangle, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                           gpu::MemoryKind::DeviceLocal, "sub-volume vertices");
  capacity = triangles;
  ++version;
}

void Renderer::Impl::applyScene(const Scene& s) {
  validateScene(s);
  const uint32_t n = s.surface.resolution;
  if (n != gridN) {
    retire(std::move(surface));
    retire(std::move(counts));
    const uint32_t volumes = 2 * (n - 1) * (n - 1);
    surface = std::make_shared<gpu::Buffer>(dev, VkDeviceSize(n) * n * sizeof(gpu::SurfaceVertexGpu),
                                            VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryKind::DeviceLocal, "surface");
    counts = std::make_shared<gpu::Buffer>(dev, VkDeviceSize(volumes + 1) * sizeof(uint32_t), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                           gpu::MemoryKind::DeviceLocal, "volume counts");
    gridN = n;
    ++version;
    // The first guess stays within maxStorageBufferRange; a frame that needs more grows it.
    const uint32_t limit = uint32_t(std::min<VkDeviceSize>(props.limits.maxStorageBufferRange / (3 * sizeof(gpu::ShaftVertexGpu)), ~0u));
    if (!vertices) ensureVertexCapacity(uint32_t(std::min<uint64_t>(uint64_t(volumes) * kTrianglesPerVolumeGuess, limit)));
  }
  passes::ShaftsVariant sv;
  sv.quadrature = s.render.quadrature == Quadrature::ClosedForm ? 0 : s.render.quadrature == Quadrature::Gauss2 ? 2 : 4;
  sv.phase = s.water.phase == PhaseModel::Isotropic ? 0 : 1;
  if (!shaftsPass || !(shaftsPass->variant() == sv)) {
    retire(std::move(shaftsPass));
    shaftsPass = std::make_shared<passes::ShaftsPass>(passCtx, info.colorFormat, sv);
  }
  auto positive = [](const Rgb& c) { return c[0] > 0 || c[1] > 0 || c[2] > 0; };
  passes::CompositeVariant cv;
  cv.ambient = positive(s.water.ambient);
  cv.surfaceTerm = positive(s.sky.radiance) || cv.ambient;
  if (!compositePass || !(compositePass->variant() == cv)) {
    retire(std::move(compositePass));
    compositePass = std::make_shared<passes::CompositePass>(passCtx, info.colorFormat, cv);
  }
  scene = s;
  hasScene = true;
}

void Renderer::Impl::writeUniforms(Slot& slot, uint32_t width, uint32_t height) const {
  gpu::FrameUniforms u{};
  const Camera& cam = scene.camera;
  const Vec3 f = normalized({cam.lookAt[0] - cam.position[0], cam.lookAt[1] - cam.position[1], cam.lookAt[2] - cam.position[2]});
  const Vec3 r = normalized(cross(f, cam.up));
  const Vec3 up = cross(r, f);
  const double tanY = std::tan(0.5 * cam.fovYDeg * kPi / 180.0);
  const double tanX = tanY * double(width) / double(height);
  u.eye = v4(cam.position, tanX);
  u.right = v4(r, tanY);
  u.up = v4(up, scene.render.maxDistance);
  u.forward = v4(f, gpu::kNearPlane);
  const SurfaceModel model(scene);
  u.toSun = v4(model.toSun(), model.sunRadiusInWater());
  u.sunIrradiance = v4(scene.sun.irradiance, scene.water.ior);
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = scene.water.absorption[k] + scene.water.scattering[k];
  u.extinction = v4(c, std::min({c[0], c[1], c[2]}));
  u.scattering = v4(scene.water.scattering, scene.water.phase == PhaseModel::Isotropic ? 0.0 : scene.water.g);
  u.ambient = v4(scene.water.ambient, 0.0);
  u.sky = v4(scene.sky.radiance, model.maxHeight());
  u.viewport = {float(width), float(height), 1.0f / float(width), 1.0f / float(height)};
  const Surface& sf = scene.surface;
  u.surface = {float(sf.size), float(sf.center[0]), float(sf.center[1]), float(sf.size / double(sf.resolution - 1))};
  u.counts = {sf.resolution, uint32_t(sf.waves.size()), 2 * (sf.resolution - 1) * (sf.resolution - 1), capacity};
  u.options = {std::max<uint32_t>(scene.render.segments, 1), scene.render.splitFoci ? 1u : 0u, 0u, 0u};
  u.tuning = {float(scene.render.shapeTolerance), float(scene.render.focusTolerance), 0.0f, 0.0f};
  for (size_t i = 0; i < sf.waves.size() && i < gpu::kMaxWaves; ++i) {
    const Wave& w = sf.waves[i];
    const double k = 2.0 * kPi / w.wavelength;
    const double phase = w.phaseDeg * kPi / 180.0 + std::sqrt(kGravity * k) * sf.time;
    // Reduce the phase so float keeps its precision for long animations.
    u.waves[i] = {float(w.amplitude), float(k), float(w.directionDeg * kPi / 180.0), float(std::remainder(phase, 2.0 * kPi))};
  }
  std::memcpy(slot.uniforms.mapped(), &u, sizeof(u));
}

void Renderer::Impl::bindSlot(Slot& slot) {
  if (slot.boundVersion == version) return;
  VkDescriptorBufferInfo bi[5] = {{slot.uniforms.handle(), 0, VK_WHOLE_SIZE},
                                  {surface->handle(), 0, VK_WHOLE_SIZE},
                                  {counts->handle(), 0, VK_WHOLE_SIZE},
                                  {vertices->handle(), 0, VK_WHOLE_SIZE},
                                  {slot.counters.handle(), 0, VK_WHOLE_SIZE}};
  VkWriteDescriptorSet w[5]{};
  for (uint32_t i = 0; i < 5; ++i) {
    w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w[i].dstSet = slot.set;
    w[i].dstBinding = i;
    w[i].descriptorCount = 1;
    w[i].descriptorType = i == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[i].pBufferInfo = &bi[i];
  }
  fn.vkUpdateDescriptorSets(info.device, 5, w, 0, nullptr);
  slot.boundVersion = version;
}

void Renderer::Impl::recordFrame(VkCommandBuffer cmd, const FrameInputs& frame) {
  if (!hasScene) throw gpu::VulkanError("record() called before setScene()", VK_ERROR_INITIALIZATION_FAILED);
  if (frame.slot >= slots.size())
    throw gpu::VulkanError("frame slot " + std::to_string(frame.slot) + " is not below framesInFlight " + std::to_string(slots.size()),
                           VK_ERROR_INITIALIZATION_FAILED);
  const FrameTarget& target = frame.color;
  if (!target.image || !target.view || target.width == 0 || target.height == 0)
    throw gpu::VulkanError("frame target has no image, view or extent", VK_ERROR_INITIALIZATION_FAILED);
  ++frameCounter;
  collectRetired();
  if (pendingCapacity > capacity) ensureVertexCapacity(pendingCapacity);
  Slot& slot = slots[frame.slot];
  writeUniforms(slot, target.width, target.height);
  bindSlot(slot);
  slot.recorded = true;
  slot.capacity = capacity;

  passes::FrameBuffers fb;
  fb.set = slot.set;
  fb.surface = surface->handle();
  fb.counts = counts->handle();
  fb.vertices = vertices->handle();
  fb.counters = slot.counters.handle();
  fb.gridVertices = gridN * gridN;
  fb.volumes = 2 * (gridN - 1) * (gridN - 1);

  if (timestamps) {
    timer.reset(cmd, frame.slot);
    timer.begin(cmd, frame.slot, gpu::GpuTimer::Frame);
  }
  // The previous frame's draws read the shared buffers this frame's compute passes overwrite.
  VkMemoryBarrier2 war{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  war.srcStageMask = VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT |
                     VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
  war.srcAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
  war.dstStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
  war.dstAccessMask = VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.memoryBarrierCount = 1;
  dep.pMemoryBarriers = &war;
  fn.vkCmdPipelineBarrier2(cmd, &dep);

  if (timestamps) timer.begin(cmd, frame.slot, gpu::GpuTimer::Surface);
  surfacePass->record(cmd, fb);
  if (timestamps) {
    timer.end(cmd, frame.slot, gpu::GpuTimer::Surface);
    timer.begin(cmd, frame.slot, gpu::GpuTimer::Decomposition);
  }
  decomposePass->record(cmd, fb);
  if (timestamps) timer.end(cmd, frame.slot, gpu::GpuTimer::Decomposition);

  // Host colour target: its layout -> COLOR_ATTACHMENT_OPTIMAL, and back afterwards.
  VkImageMemoryBarrier2 toAttachment{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  toAttachment.srcStageMask = target.lastStage;
  toAttachment.srcAccessMask = target.lastAccess;
  toAttachment.dstStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  toAttachment.dstAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  toAttachment.oldLayout = target.layout;
  toAttachment.newLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  toAttachment.srcQueueFamilyIndex = toAttachment.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  toAttachment.image = target.image;
  toAttachment.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  gpu::cmdBarriers(dev, cmd, nullptr, 0, &toAttachment, 1);

  VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color.imageView = target.view;
  color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {target.width, target.height}};
  ri.layerCount = 1;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &color;
  fn.vkCmdBeginRendering(cmd, &ri);
  const VkViewport vp{0, 0, float(target.width), float(target.height), 0, 1};
  const VkRect2D sc{{0, 0}, {target.width, target.height}};
  fn.vkCmdSetViewport(cmd, 0, 1, &vp);
  fn.vkCmdSetScissor(cmd, 0, 1, &sc);
  if (timestamps) timer.begin(cmd, frame.slot, gpu::GpuTimer::Raster);
  shaftsPass->record(cmd, fb);
  if (timestamps) {
    timer.end(cmd, frame.slot, gpu::GpuTimer::Raster);
    timer.begin(cmd, frame.slot, gpu::GpuTimer::Composite);
  }
  if (compositePass->variant().ambient || compositePass->variant().surfaceTerm) compositePass->record(cmd, fb);
  if (timestamps) timer.end(cmd, frame.slot, gpu::GpuTimer::Composite);
  fn.vkCmdEndRendering(cmd);

  if (target.layout != VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL && target.layout != VK_IMAGE_LAYOUT_UNDEFINED) {
    VkImageMemoryBarrier2 back = toAttachment;
    back.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    back.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    back.dstStageMask = target.lastStage;
    back.dstAccessMask = target.lastAccess;
    back.oldLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    back.newLayout = target.layout;
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &back, 1);
  }
  if (timestamps) timer.end(cmd, frame.slot, gpu::GpuTimer::Frame);
}

// ---- public API -------------------------------------------------------------------------------

namespace {
template <class F>
Status guarded(F&& f) {
  try {
    f();
    return Status::success();
  } catch (const gpu::VulkanError& e) {
    return Error{e.what(), e.result};
  } catch (const SceneError& e) {
    return Error{e.what(), VK_SUCCESS};
  } catch (const std::exception& e) {
    return Error{e.what(), VK_ERROR_UNKNOWN};
  }
}
}  // namespace

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create(const DeviceInfo& info) {
  if (!info.instance || !info.physicalDevice || !info.device || !info.getInstanceProcAddr)
    return Error{"DeviceInfo needs instance, physicalDevice, device and getInstanceProcAddr", VK_ERROR_INITIALIZATION_FAILED};
  if (info.framesInFlight < 1 || info.framesInFlight > 8)
    return Error{"DeviceInfo::framesInFlight must be in 1..8, got " + std::to_string(info.framesInFlight),
                 VK_ERROR_INITIALIZATION_FAILED};
  auto impl = std::make_unique<Impl>();
  impl->info = info;
  Status s = guarded([&] { impl->init(); });
  if (!s) return s.error();
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

Status Renderer::setScene(const Scene& scene) {
  return guarded([&] { impl_->applyScene(scene); });
}

Status Renderer::record(VkCommandBuffer cmd, const FrameInputs& frame) {
  return guarded([&] { impl_->recordFrame(cmd, frame); });
}

Result<FrameStats> Renderer::readStats(uint32_t slotIndex) {
  if (slotIndex >= impl_->slots.size()) return Error{"frame slot out of range", VK_ERROR_INITIALIZATION_FAILED};
  Impl::Slot& slot = impl_->slots[slotIndex];
  FrameStats st;
  if (!slot.recorded) return st;
  st.valid = true;
  gpu::CountersGpu c;
  std::memcpy(&c, slot.counters.mapped(), sizeof(c));
  st.volumes = 2 * (impl_->gridN - 1) * (impl_->gridN - 1);
  st.volumesKept = c.volumesKept;
  st.trianglesNeeded = c.trianglesNeeded;
  st.triangleCapacity = slot.capacity;
  st.overflow = c.trianglesNeeded > slot.capacity;
  if (st.overflow) {
    impl_->pendingCapacity = std::max(impl_->pendingCapacity, uint32_t(std::min<uint64_t>(uint64_t(c.trianglesNeeded) * 5 / 4, ~0u)));
    if (impl_->info.diagnostics)
      impl_->info.diagnostics("lightshafts: " + std::to_string(c.trianglesNeeded) + " sub-volume triangles exceed the capacity " +
                              std::to_string(slot.capacity) + "; growing for the next frame");
  }
  if (impl_->timestamps) {
    std::array<double, gpu::GpuTimer::kScopeCount> ms{};
    try {
      if (impl_->timer.read(slotIndex, ms)) {
        st.gpu.surface = ms[gpu::GpuTimer::Surface];
        st.gpu.decomposition = ms[gpu::GpuTimer::Decomposition];
        st.gpu.raster = ms[gpu::GpuTimer::Raster];
        st.gpu.composite = ms[gpu::GpuTimer::Composite];
        st.gpu.frame = ms[gpu::GpuTimer::Frame];
      }
    } catch (const gpu::VulkanError& e) {
      return Error{e.what(), e.result};
    }
  }
  return st;
}

const std::string& Renderer::deviceName() const { return impl_->deviceName; }

VkDeviceSize Renderer::surfaceBytes() const { return impl_->surface ? impl_->surface->size() : 0; }

Status Renderer::recordSurfaceCopy(VkCommandBuffer cmd, VkBuffer dst) const {
  if (!impl_->surface) return Error{"recordSurfaceCopy() before setScene()", VK_ERROR_INITIALIZATION_FAILED};
  const VkBufferMemoryBarrier2 b = gpu::bufferBarrier(impl_->surface->handle(), VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                                                      VK_ACCESS_2_TRANSFER_READ_BIT);
  gpu::cmdBarriers(impl_->dev, cmd, &b, 1);
  const VkBufferCopy region{0, 0, impl_->surface->size()};
  impl_->fn.vkCmdCopyBuffer(cmd, impl_->surface->handle(), dst, 1, &region);
  return Status::success();
}

}  // namespace lightshafts
