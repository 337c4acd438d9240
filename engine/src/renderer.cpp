// The renderer: owns the passes and the frame's buffers, orchestrates one frame (architecture.md).
#include "lightshafts/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "frame/frame_uniforms.h"
#include "frame/host_images.h"
#include "frame/occluder_projection.h"
#include "frame/surface_lod_buffers.h"
#include "gpu/device.h"
#include "gpu/requirements.h"
#include "gpu/timer.h"
#include "interface.h"
#include "lightshafts/surface.h"
#include "passes/composite_pass.h"
#include "passes/conventional_pass.h"
#include "passes/decompose_pass.h"
#include "passes/occluder_tiles_pass.h"
#include "passes/row_refine_pass.h"
#include "passes/shafts_pass.h"
#include "passes/surface_pass.h"

namespace lightshafts {

namespace {

// Memory budget of the sub-volume vertex buffer (one batch of triangles); frames that need more
// emit and draw several batches in turn. Also capped by the device's maxStorageBufferRange.
constexpr VkDeviceSize kVertexBudgetBytes = VkDeviceSize(256) << 20;
// The first frame's plan, in triangles per volume of the grid (later frames plan from the
// triangles the slot's previous frame needed): a volume's hull fans into about 3 triangles (the
// default view: 3.3 per kept volume, half the volumes kept); the tetrahedra regions of the default
// view need about 45 per volume of the grid.
constexpr uint32_t kHullTrianglesPerVolumeGuess = 6;
constexpr uint32_t kTetTrianglesPerVolumeGuess = 48;

}  // namespace

struct Renderer::Impl {
  DeviceInfo info;
  gpu::VkFunctions fn;
  gpu::DeviceRef dev;
  VkPhysicalDeviceProperties props{};
  VkQueueFamilyProperties queueFamily{};
  std::string deviceName;
  bool timestamps = false;
  passes::PassContext passCtx;

  std::unique_ptr<passes::SurfacePass> surfacePass;
  std::shared_ptr<passes::DecomposePass> decomposePass;
  std::shared_ptr<passes::ShaftsPass> shaftsPass;
  std::shared_ptr<passes::CompositePass> compositePass;
  std::unique_ptr<passes::OccluderTilesPass> occluderTilesPass;  // made by the first frame with host occluders
  std::unique_ptr<passes::RowRefinePass> rowRefinePass;          // made by the first frame the row step refines
  std::unique_ptr<passes::ConventionalPass> conventionalPass;  // created when a scene asks for it
  uint32_t shading = gpu::kShadingFull;  // setTrivialShading / setCrossingCount
  bool colorSampled = true;  // DeviceInfo::colorFormat can be sampled (the row step's own image is of it)
  // The row step's refinement: a stencil format the device can render with and copy into
  // (VK_FORMAT_UNDEFINED: none, and a frame that would refine draws every row instead).
  VkFormat stencilFormat = VK_FORMAT_UNDEFINED;
  VkImageAspectFlags stencilAspects = 0;

  // Bound at binding kBindingDepth when the host gives no depth (the binding is always valid).
  gpu::Image dummyDepth;
  bool dummyDepthReady = false;
  gpu::OwnedSampler depthSampler;

  struct Slot {
    gpu::Buffer uniforms;
    gpu::Buffer counters;
    bool recorded = false;
    uint32_t capacity = 0;  // batches x triangles per batch, as recorded
    uint32_t batches = 1;
    gpu::OwnedQueryPool statistics;  // shafts pass: vertex, clipping, fragment invocations
    bool statisticsRecorded = false;
    double cpuRecordMs = 0;
    bool conventional = false;  // the slot's last frame used the conventional method
    uint64_t sceneVersion = 0;  // Impl::sceneVersion when the slot's last frame was recorded
    uint32_t volumes = 0;       // volumes drawn by the slot's last frame (level of detail)
    std::shared_ptr<gpu::Buffer> occluderTiles;  // kBindingOccluderTiles: the host occluders' tile minima
    // render.shafts_row_step > 1: the shafts of every rowStep-th row (width x drawnRows(height,
    // rowStep), the colour format), which the composite interpolates onto the host's target.
    std::shared_ptr<gpu::Image> shaftRows;
    uint32_t shaftRowsWidth = 0, shaftRowsHeight = 0;
    uint32_t rowStep = 1;  // as recorded
    // The row step's refinement (render.shafts_row_tolerance > 0): the pixels drawn again at their
    // own row (an r32f storage image of the frame's size) and the marked tiles with their
    // summed-area table (kBindingRowTiles; a small placeholder without refinement).
    bool rowRefine = false;  // as recorded
    std::shared_ptr<gpu::Image> rowFlags;
    uint32_t rowFlagsWidth = 0, rowFlagsHeight = 0;
    std::shared_ptr<gpu::Buffer> rowTiles;
    uint32_t rowTilesX = 0, rowTilesY = 0;
    std::shared_ptr<gpu::Buffer> rowStencilBytes;  // kBindingRowStencil
    std::shared_ptr<gpu::Image> rowStencil;        // the refining draw's stencil attachment (the marks' size)
  };
  std::vector<Slot> slots;
  gpu::GpuTimer timer;
  std::unique_ptr<frame::SurfaceLodBuffers> lodBuffers;  // the level of detail of waves

  // Shared across slots (each pass waits for the previous frame's uses of what it overwrites).
  std::shared_ptr<gpu::Buffer> surface, counts, vertices;
  // The meshes' triangles (kBindingObjectTriangles; frame::meshTriangleData), written once per
  // scene that changes them: a new buffer each time, the old one retired (frames in flight read it).
  std::shared_ptr<gpu::Buffer> objectTriangles;
  std::vector<glm::vec4> objectTriangleData;
  uint64_t version = 0;  // changes whenever one of them is replaced (passes rewrite their descriptors)
  uint32_t gridN = 0;
  uint32_t capacity = 0;         // triangles per batch (the vertex buffer's size)
  uint32_t batches = 1;          // batches recorded per frame
  VkDeviceSize maxBatchBytes = 0;  // the vertex buffer's limit (budget, maxStorageBufferRange)
  VkDeviceSize maxStorageRange = 0;  // maxStorageBufferRange: the largest buffer one binding sees
  VkDeviceSize deviceLocalHeap = 0;  // the largest device-local memory heap
  void checkSceneFits(uint32_t n) const;
  Decomposition decomposition = Decomposition::Volumes;  // of the current decomposePass and capacity
  uint32_t plannedTriangles = 0;  // the first frame's guess after setScene (planBatches)
  uint64_t sceneVersion = 0;      // setScene count: a slot's counters are of this scene or not
  // Set once a call reported VK_ERROR_DEVICE_LOST (a query read, or record()'s liveness probe):
  // every later record() and readStats() report it; only destruction is left to do.
  std::string deviceLost;
  void noteDeviceLost(const std::string& where) {
    if (deviceLost.empty()) deviceLost = "the device was lost (" + where + " returned VK_ERROR_DEVICE_LOST); destroy the renderer and the device";
  }
  void probeDevice(const Slot& slot);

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
  void loadDevice();
  void createSlots();
  void createDepthPlaceholder();
  void applyScene(const Scene& s);
  void ensureVertexCapacity(uint32_t triangles);
  VkDeviceSize triangleBytes() const {  // one triangle of the current decomposition's vertices
    return 3 * (decomposition == Decomposition::Volumes ? sizeof(gpu::HullVertexGpu) : sizeof(gpu::ShaftVertexGpu));
  }
  void planBatches(const Slot& slot);
  void ensureVariants(bool depth, bool occluders, bool irradiance, uint32_t rowStep);
  uint32_t rowStepFor(bool depth, bool occluders, bool irradiance, uint32_t height) const;
  // Whether a frame drawn at row step k refines it (render.shafts_row_tolerance > 0).
  bool refinesAt(uint32_t k) const { return k > 1 && scene.render.shaftsRowTolerance > 0.0; }
  void recordFrame(VkCommandBuffer cmd, const FrameInputs& frame);
  passes::FrameBuffers prepareSlot(const FrameInputs& frame, const frame::HostImages& host);
  void recordPlaceholderLayout(VkCommandBuffer cmd);
  void recordCompute(VkCommandBuffer cmd, const passes::FrameBuffers& fb, bool conventional);
  void recordBatches(VkCommandBuffer cmd, const passes::FrameBuffers& fb, const FrameTarget& target, const IrradianceTarget* irradiance,
                     bool conventional);
  void recordShaftRowsLayout(VkCommandBuffer cmd, const Slot& slot, bool forDrawing) const;
  void recordRowStencil(VkCommandBuffer cmd, const Slot& slot, uint32_t width, uint32_t height) const;
  void recordComposite(VkCommandBuffer cmd, const passes::FrameBuffers& fb, const FrameTarget& target);
  void beginScope(VkCommandBuffer cmd, const FrameTarget& target, const IrradianceTarget* irradiance = nullptr,
                  VkAttachmentLoadOp load = VK_ATTACHMENT_LOAD_OP_LOAD, float viewportHeight = 0.0f,
                  VkImageView stencil = VK_NULL_HANDLE) const;
  void orderScopes(VkCommandBuffer cmd) const;
};

// The host's device: functions, properties, and what the renderer requires of it.
void Renderer::Impl::loadDevice() {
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
  colorSampled = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT) != 0;
  for (const VkFormat f : {VK_FORMAT_S8_UINT, VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D32_SFLOAT_S8_UINT, VK_FORMAT_D16_UNORM_S8_UINT}) {
    VkFormatProperties sp{};
    fn.vkGetPhysicalDeviceFormatProperties(info.physicalDevice, f, &sp);
    const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
    if ((sp.optimalTilingFeatures & need) == need) {
      stencilFormat = f;
      stencilAspects = f == VK_FORMAT_S8_UINT ? VK_IMAGE_ASPECT_STENCIL_BIT : VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT;
      break;
    }
  }
  uint32_t qfCount = 0;
  fn.vkGetPhysicalDeviceQueueFamilyProperties(info.physicalDevice, &qfCount, nullptr);
  std::vector<VkQueueFamilyProperties> qf(qfCount);
  fn.vkGetPhysicalDeviceQueueFamilyProperties(info.physicalDevice, &qfCount, qf.data());
  if (info.queueFamilyIndex >= qfCount)
    throw gpu::VulkanError("queueFamilyIndex " + std::to_string(info.queueFamilyIndex) + " does not exist", VK_ERROR_INITIALIZATION_FAILED);
  queueFamily = qf[info.queueFamilyIndex];
  caps.queueFlags = queueFamily.queueFlags;
  caps.maxPerStageStorageBuffers = props.limits.maxPerStageDescriptorStorageBuffers;
  if (const gpu::Missing m = gpu::missingRequirement(caps)) throw gpu::VulkanError("device " + deviceName + " " + m.what, m.result);
  if (info.depthFormat != VK_FORMAT_UNDEFINED) {
    VkFormatProperties dfp;
    fn.vkGetPhysicalDeviceFormatProperties(info.physicalDevice, info.depthFormat, &dfp);
    if (!(dfp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT))
      throw gpu::VulkanError("depth format " + std::to_string(int(info.depthFormat)) + " cannot be sampled on " + deviceName +
                                 " (VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT)",
                             VK_ERROR_FORMAT_NOT_SUPPORTED);
  }
  timestamps = queueFamily.timestampValidBits > 0 && props.limits.timestampPeriod > 0;
  const VkDeviceSize budget = info.vertexBufferBytes ? info.vertexBufferBytes : kVertexBudgetBytes;
  maxBatchBytes = std::min<VkDeviceSize>(budget, props.limits.maxStorageBufferRange);
  maxStorageRange = props.limits.maxStorageBufferRange;
  for (uint32_t h = 0; h < dev.memory.memoryHeapCount; ++h)
    if (dev.memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      deviceLocalHeap = std::max(deviceLocalHeap, dev.memory.memoryHeaps[h].size);
}

// Per frame slot: the frame parameters, the counters (indirect draws, totals) and the statistics query.
void Renderer::Impl::createSlots() {
  slots.resize(info.framesInFlight);
  for (Slot& s : slots) {
    s.uniforms = gpu::Buffer(dev, sizeof(gpu::FrameUniforms), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, gpu::MemoryKind::HostVisible,
                             "frame uniforms");
    s.counters = gpu::Buffer(dev, sizeof(gpu::CountersGpu),
                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT,
                             gpu::MemoryKind::HostVisible, "counters");
    std::memset(s.counters.mapped(), 0, sizeof(gpu::CountersGpu));
    if (!info.pipelineStatistics) continue;
    VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qci.queryType = VK_QUERY_TYPE_PIPELINE_STATISTICS;
    qci.queryCount = 1;
    qci.pipelineStatistics = VK_QUERY_PIPELINE_STATISTIC_VERTEX_SHADER_INVOCATIONS_BIT |
                             VK_QUERY_PIPELINE_STATISTIC_CLIPPING_PRIMITIVES_BIT |
                             VK_QUERY_PIPELINE_STATISTIC_FRAGMENT_SHADER_INVOCATIONS_BIT;
    VkQueryPool qp;
    gpu::check(fn.vkCreateQueryPool(info.device, &qci, info.allocator, &qp), "vkCreateQueryPool (pipeline statistics)");
    s.statistics = gpu::OwnedQueryPool(dev, qp);
  }
}

// The depth binding is always valid: without a host depth it samples a 1x1 placeholder (never read).
void Renderer::Impl::createDepthPlaceholder() {
  dummyDepth = gpu::Image(dev, 1, 1, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, VK_IMAGE_ASPECT_COLOR_BIT,
                          "placeholder depth");
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
  sci.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  VkSampler smp;
  gpu::check(fn.vkCreateSampler(info.device, &sci, info.allocator, &smp), "vkCreateSampler");
  depthSampler = gpu::OwnedSampler(dev, smp);
}

void Renderer::Impl::init() {
  loadDevice();
  createSlots();
  lodBuffers = std::make_unique<frame::SurfaceLodBuffers>(dev, info.framesInFlight);
  createDepthPlaceholder();
  if (timestamps) timer = gpu::GpuTimer(dev, info.framesInFlight, props.limits.timestampPeriod, queueFamily.timestampValidBits);
  // Each pass makes its own descriptor sets (one per slot) and pipeline layout (passes/bindings.h).
  passCtx = {&dev, info.pipelineCache, info.framesInFlight};
  // Pipelines are built by the first setScene(): create() stays cheap for hosts that build
  // renderers up front.
}

// The vertex buffer holds at least `triangles` triangles of the current decomposition (within the
// budget and maxStorageBufferRange); it only grows. `capacity` is what it holds, in triangles.
void Renderer::Impl::ensureVertexCapacity(uint32_t triangles) {
  const VkDeviceSize perTriangle = triangleBytes();
  const VkDeviceSize most = std::max<VkDeviceSize>(maxBatchBytes / perTriangle, 1024);
  const VkDeviceSize want = std::clamp<VkDeviceSize>(triangles, 1024, most);
  if (vertices && vertices->size() / perTriangle >= want) {
    capacity = uint32_t(std::min(vertices->size() / perTriangle, most));
    return;
  }
  retire(std::move(vertices));
  vertices = std::make_shared<gpu::Buffer>(dev, want * perTriangle, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                           gpu::MemoryKind::DeviceLocal, "sub-volume vertices");
  capacity = uint32_t(want);
  ++version;
}

// How many triangles this frame's emit may write, decided here at record time (never in
// readStats): 25% more than the slot's previous frame of this scene needed (its counters are
// readable, since the slot is not in flight), or, for the first frames after setScene, the
// scene's guess (applyScene: plannedTriangles). The buffer only grows (up to its limit); the number
// of batches follows the plan both ways.
void Renderer::Impl::planBatches(const Slot& slot) {
  uint32_t plan = plannedTriangles;
  if (slot.recorded && !slot.conventional && slot.sceneVersion == sceneVersion) {
    gpu::CountersGpu c;
    std::memcpy(&c, slot.counters.mapped(), sizeof(c));
    plan = uint32_t(std::min<uint64_t>(uint64_t(c.trianglesNeeded) * 5 / 4 + 1, ~0u));
    if (c.trianglesNeeded > slot.capacity && info.diagnostics)
      info.diagnostics("lightshafts: the last frame needed " + std::to_string(c.trianglesNeeded) +
                       " sub-volume triangles, more than its capacity " + std::to_string(slot.capacity) +
                       "; this frame has room for them");
  }
  if (plan > capacity) ensureVertexCapacity(plan);
  batches = std::clamp<uint32_t>((plan + capacity - 1) / capacity, 1, gpu::kMaxBatches);
}

// The grid's buffers are bound whole (one storage binding each), so a grid whose surface buffer
// exceeds maxStorageBufferRange cannot be drawn on this device; refused before anything changes,
// with what it would need and the largest grid that fits (docs/reliability.md). Frames that need
// more triangles than the vertex buffer holds are drawn in batches instead.
// The scene's wave limit is the uniform array's size: raising one without the other fails here.
static_assert(limits().maxWaves == gpu::kMaxWaves, "Limits::maxWaves must equal kMaxWaves (interface.h)");

void Renderer::Impl::checkSceneFits(uint32_t n) const {
  const VkDeviceSize surfaceBytes = VkDeviceSize(n) * n * sizeof(gpu::SurfaceVertexGpu);
  const VkDeviceSize countBytes = (2 * VkDeviceSize(n - 1) * (n - 1) + 1) * sizeof(uint32_t);
  const auto mib = [](VkDeviceSize b) { return std::to_string((b + (1u << 20) - 1) >> 20) + " MiB"; };
  const uint32_t largest = uint32_t(std::sqrt(double(maxStorageRange / sizeof(gpu::SurfaceVertexGpu))));
  if (surfaceBytes > maxStorageRange || countBytes > maxStorageRange)
    throw gpu::VulkanError("surface.resolution " + std::to_string(n) + ": the surface buffer would need " + mib(surfaceBytes) +
                               ", more than this device's maxStorageBufferRange of " + mib(maxStorageRange) +
                               "; the largest grid " + deviceName + " can draw is " + std::to_string(largest) + " vertices per side",
                           VK_ERROR_OUT_OF_DEVICE_MEMORY);
  const VkDeviceSize need = surfaceBytes + countBytes + std::min<VkDeviceSize>(maxBatchBytes, 64ull << 20);
  if (deviceLocalHeap && need > deviceLocalHeap)
    throw gpu::VulkanError("surface.resolution " + std::to_string(n) + ": the frame would need " + mib(need) +
                               " of device memory, more than the " + mib(deviceLocalHeap) + " heap of " + deviceName,
                           VK_ERROR_OUT_OF_DEVICE_MEMORY);
}

// Level of detail (scene.h: LevelOfDetail, docs/architecture.md): the grid the decomposition
// draws. On flat water every vertex has the same refraction vector, Fresnel transmittance and flux,
// so coarser cells give the same light field: the grid becomes the coarsest whose cells are at most
// kLodMaxCellExtinctionLengths extinction lengths (1 / c of the most attenuated channel) wide, two
// volumes for the whole patch in clear water. The bound is the fragment's: it integrates a volume's
// segment in at most kMaxSubSegments pieces, too few where the in-scatter falls by e^-25 and more
// along one segment (the eye 10 km down, cells of 25 / 50 / 100 extinction lengths: image means
// 1.000 / 0.992 / 0.824 of the 9^2 grid's). Only the proposed method's volume hulls use it (the
// tetrahedra clip rays at the near plane and need small cells; the reference and the conventional
// method draw the grid as given).
constexpr double kLodMaxCellExtinctionLengths = 10.0;

// Tiles of kOccluderTile^2 texels of a host occluder map (occluder_tiles.comp).
static uint32_t occluderTileCount(const OccluderDepth& o) {
  return ((o.width + gpu::kOccluderTile - 1) / gpu::kOccluderTile) * ((o.height + gpu::kOccluderTile - 1) / gpu::kOccluderTile);
}

static Scene drawnScene(const Scene& s) {
  Scene drawn = s;
  const bool flat = std::all_of(s.surface.waves.begin(), s.surface.waves.end(), [](const Wave& w) { return w.amplitude == 0.0; });
  if (!flat || s.render.levelOfDetail != LevelOfDetail::Auto || s.render.method != Method::Proposed ||
      s.render.decomposition != Decomposition::Volumes)
    return drawn;
  const Rgb c = s.water.extinction();
  const double cMax = std::max({c[0], c[1], c[2]});
  const double cells = cMax > 0.0 ? std::ceil(s.surface.size * cMax / kLodMaxCellExtinctionLengths) : 1.0;
  drawn.surface.resolution = uint32_t(std::min<double>(s.surface.resolution, std::max(2.0, cells + 1.0)));
  return drawn;
}

void Renderer::Impl::applyScene(const Scene& given) {
  validateScene(given);
  const Scene s = drawnScene(given);
  checkSceneFits(s.surface.resolution);
  if (s.render.method == Method::Conventional) passes::ConventionalPass::checkScene(s);  // before any change
  // The tetrahedra are clipped at the near plane (kNearPlane): a ray loses up to that much of its
  // length, so they draw right only where rays are much longer (docs/accuracy.md, "Tessellation").
  constexpr double kTetMinDistance = 1000.0 * gpu::kNearPlane;
  if (s.render.method == Method::Proposed && s.render.decomposition == Decomposition::Tetrahedra &&
      s.render.maxDistance < kTetMinDistance)
    throw gpu::VulkanError("render.max_distance " + std::to_string(s.render.maxDistance) +
                               " m: render.decomposition \"tetrahedra\" clips rays at " + std::to_string(gpu::kNearPlane) +
                               " m and needs max_distance >= " + std::to_string(kTetMinDistance) + " m; use \"volumes\"",
                           VK_ERROR_FEATURE_NOT_PRESENT);
  // From here on a failure (an allocation, a pipeline) leaves no scene: record() refuses until a
  // setScene succeeds, rather than drawing buffers and passes of two different scenes. New objects
  // are made before the old ones are retired, so each member stays whole.
  hasScene = false;
  const uint32_t n = s.surface.resolution;
  if (n != gridN) {
    const uint32_t volumes = 2 * (n - 1) * (n - 1);
    auto newSurface = std::make_shared<gpu::Buffer>(dev, VkDeviceSize(n) * n * sizeof(gpu::SurfaceVertexGpu),
                                                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                                    gpu::MemoryKind::DeviceLocal, "surface");
    auto newCounts = std::make_shared<gpu::Buffer>(dev, VkDeviceSize(volumes + 1) * sizeof(uint32_t), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                                   gpu::MemoryKind::DeviceLocal, "volume counts");
    retire(std::exchange(surface, std::move(newSurface)));
    retire(std::exchange(counts, std::move(newCounts)));
    gridN = n;
    ++version;
  }
  if (!decomposePass || s.render.decomposition != decomposition) {
    auto pass = std::make_shared<passes::DecomposePass>(passCtx, s.render.decomposition);
    retire(std::exchange(decomposePass, std::move(pass)));
    decomposition = s.render.decomposition;
    batches = 1;
    capacity = 0;
  }
  // The first frame's guess (the conventional method does not use the buffer: the minimum; the
  // buffer grows at record time if the method changes and a frame needs more).
  const uint32_t volumes = 2 * (n - 1) * (n - 1);
  const uint32_t perVolume = decomposition == Decomposition::Volumes ? kHullTrianglesPerVolumeGuess : kTetTrianglesPerVolumeGuess;
  plannedTriangles = s.render.method == Method::Conventional ? 0 : uint32_t(std::min<uint64_t>(uint64_t(volumes) * perVolume, ~0u));
  ensureVertexCapacity(plannedTriangles);
  std::vector<glm::vec4> triangles = frame::meshTriangleData(s);
  if (!objectTriangles || triangles != objectTriangleData) {
    auto buffer = std::make_shared<gpu::Buffer>(dev, VkDeviceSize(triangles.size() * sizeof(glm::vec4)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                                gpu::MemoryKind::HostVisible, "mesh triangles");
    std::memcpy(buffer->mapped(), triangles.data(), triangles.size() * sizeof(glm::vec4));
    retire(std::exchange(objectTriangles, std::move(buffer)));
    objectTriangleData = std::move(triangles);
    ++version;
  }
  ++sceneVersion;
  if (!surfacePass) surfacePass = std::make_unique<passes::SurfacePass>(passCtx);
  if (s.render.method == Method::Conventional && !conventionalPass)
    conventionalPass = std::make_unique<passes::ConventionalPass>(passCtx, info.colorFormat, info.framesInFlight);
  scene = s;
  const bool depth = compositePass && compositePass->variant().depth, occluders = shaftsPass && shaftsPass->variant().occluders,
             irradiance = shaftsPass && shaftsPass->variant().irradiance;
  // The frame's height is not known here: the scene's row step until prepareSlot decides the frame's.
  ensureVariants(depth, occluders, irradiance, rowStepFor(depth, occluders, irradiance, 0));
  hasScene = true;
}

// Pipelines are specialised on the scene's shading needs and on whether a host depth is bound
// (model only what the frame requires), and the composite on the row step (rowStepFor); a change
// rebuilds them, the old ones are retired.
void Renderer::Impl::ensureVariants(bool depth, bool occluders, bool irradiance, uint32_t rowStep) {
  const Scene& s = scene;
  passes::ShaftsVariant sv;
  sv.quadrature = s.render.quadrature == Quadrature::ClosedForm ? 0 : s.render.quadrature == Quadrature::Gauss2 ? 2 : 4;
  sv.phase = s.water.phase == PhaseModel::Isotropic ? 0 : 1;
  sv.shading = shading;
  sv.decomposition = s.render.decomposition == Decomposition::Volumes ? 0u : 1u;
  sv.depth = depth;
  sv.objects = !s.objects.empty();
  sv.receivers = sv.objects || s.floor.has_value();
  sv.occluders = occluders;
  sv.irradiance = irradiance && sv.decomposition == 0;
  sv.rowRefine = refinesAt(rowStep) && sv.decomposition == 0;
  sv.stencilFormat = sv.rowRefine ? stencilFormat : VK_FORMAT_UNDEFINED;
  if (!shaftsPass || !(shaftsPass->variant() == sv)) {
    retire(std::move(shaftsPass));
    shaftsPass = std::make_shared<passes::ShaftsPass>(passCtx, info.colorFormat, sv);
  }
  auto positive = [](const Rgb& c) { return c[0] > 0 || c[1] > 0 || c[2] > 0; };
  passes::CompositeVariant cv;
  cv.ambient = positive(s.water.ambient);
  cv.surfaceTerm = positive(s.sky.radiance) || cv.ambient;
  cv.depth = depth;
  cv.waves = s.surface.waves.size() <= gpu::kMaxHeldWaves ? uint32_t(s.surface.waves.size()) : 0u;
  cv.shaftRows = rowStep > 1;
  cv.rowRefine = sv.rowRefine;
  if (!compositePass || !(compositePass->variant() == cv)) {
    retire(std::move(compositePass));
    compositePass = std::make_shared<passes::CompositePass>(passCtx, info.colorFormat, cv);
  }
}

// Waves with height (flat water has none, or all of amplitude 0): the level of detail's quadtree and
// the automatic row step are for them.
static bool hasWaves(const Scene& s) {
  return std::any_of(s.surface.waves.begin(), s.surface.waves.end(), [](const Wave& w) { return w.amplitude != 0.0; });
}

// The rows drawn at row step k of a frame `height` rows tall: those whose centre, (i + 1/2) k, lies
// inside the frame (a row below the viewport's edge would hold nothing), at least one for k <= height.
static uint32_t drawnRows(uint32_t height, uint32_t k) { return (2 * height + k - 1) / (2 * k); }

// render.shafts_row_step where the frame allows it: the volumes' fragments, no host depth, occluders
// or irradiance output (their edges and the host's surfaces are not smooth between rows; the scene's
// validation refuses a floor and objects), not while counting crossings (a geometric diagnostic of
// every pixel), a colour format that can be sampled, and at most the frame's height (one drawn row
// at least; 0: not known yet).
uint32_t Renderer::Impl::rowStepFor(bool depth, bool occluders, bool irradiance, uint32_t height) const {
  const bool volumes = scene.render.method == Method::Proposed && scene.render.decomposition == Decomposition::Volumes;
  if (!volumes || depth || occluders || irradiance || shading == gpu::kShadingCount || !colorSampled) return 1;
  uint32_t k = scene.render.shaftsRowStep;
  if (k == Render::kAutoRowStep) {  // waves without floor and objects, refined; else every row
    const bool waves = hasWaves(scene);
    k = waves && !scene.floor && scene.objects.empty() && scene.render.shaftsRowTolerance > 0.0 ? Render::kAutoRowStepWaves : 1;
  }
  const bool refine = refinesAt(k);
  if (refine && stencilFormat == VK_FORMAT_UNDEFINED) return 1;  // no refinement: every row
  // The refinement reads the light's second difference off the drawn rows: at least three of them
  // (a shorter frame is drawn at every row).
  if (refine && height > 0 && drawnRows(height, k) < 3) return 1;
  return height > 0 ? std::min(k, height) : k;
}


// A lost device shows in the slot's last queries (the slot is idle by contract, so the read does not
// wait): record() says so instead of recording into a device that will never run it.
void Renderer::Impl::probeDevice(const Slot& slot) {
  if (!deviceLost.empty()) throw gpu::VulkanError(deviceLost, VK_ERROR_DEVICE_LOST);
  if (!slot.recorded) return;
  VkResult r = VK_SUCCESS;
  if (slot.statisticsRecorded) {
    uint64_t q[4] = {};
    r = fn.vkGetQueryPoolResults(info.device, slot.statistics.get(), 0, 1, sizeof(q), q, sizeof(q),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
  } else if (timestamps) {
    std::array<double, gpu::GpuTimer::kScopeCount> ms{};
    try {
      timer.read(uint32_t(&slot - slots.data()), ms);
    } catch (const gpu::VulkanError& e) {
      r = e.result;
    }
  }
  if (r == VK_ERROR_DEVICE_LOST) {
    noteDeviceLost("vkGetQueryPoolResults");
    throw gpu::VulkanError(deviceLost, VK_ERROR_DEVICE_LOST);
  }
}

void Renderer::Impl::recordFrame(VkCommandBuffer cmd, const FrameInputs& frame) {
  if (!hasScene)
    throw gpu::VulkanError("record() called before a setScene() that succeeded", VK_ERROR_INITIALIZATION_FAILED);
  if (frame.slot >= slots.size())
    throw gpu::VulkanError("frame slot " + std::to_string(frame.slot) + " is not below framesInFlight " + std::to_string(slots.size()),
                           VK_ERROR_INITIALIZATION_FAILED);
  probeDevice(slots[frame.slot]);
  const frame::HostImages host(frame.color, frame.depth, info.depthFormat, frame.occluders, frame.irradiance);  // checks the targets
  if (frame.irradiance && (scene.render.method != Method::Proposed || scene.render.decomposition != Decomposition::Volumes))
    throw gpu::VulkanError("frame.irradiance needs render.method \"proposed\" with render.decomposition \"volumes\"",
                           VK_ERROR_FEATURE_NOT_PRESENT);
  const auto cpuStart = std::chrono::steady_clock::now();
  ++frameCounter;
  collectRetired();
  Slot& slot = slots[frame.slot];
  const passes::FrameBuffers fb = prepareSlot(frame, host);
  // Conventional method (passes/conventional_pass.h): the CPU builds the projected tetrahedra here,
  // at record time; only its draw replaces the surface, decomposition and shafts passes below.
  const bool conventional = scene.render.method == Method::Conventional;
  slot.conventional = conventional;
  if (conventional) conventionalPass->prepare(scene, frame.slot, frame.color.width, frame.color.height);

  if (timestamps) {
    timer.reset(cmd, frame.slot);
    timer.begin(cmd, frame.slot, gpu::GpuTimer::Frame);
  }
  recordPlaceholderLayout(cmd);
  recordCompute(cmd, fb, conventional);
  host.acquire(dev, cmd);
  if (frame.occluders && !conventional)
    occluderTilesPass->record(cmd, frame.slot, slot.occluderTiles->handle(), occluderTileCount(*frame.occluders));
  if (slot.statistics) fn.vkCmdResetQueryPool(cmd, slot.statistics.get(), 0, 1);
  recordBatches(cmd, fb, frame.color, frame.irradiance, conventional);
  recordComposite(cmd, fb, frame.color);
  // Give the host its images back in the layouts it gave them, ordered before its next use.
  host.release(dev, cmd);
  if (timestamps) timer.end(cmd, frame.slot, gpu::GpuTimer::Frame);
  slot.cpuRecordMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpuStart).count();
}

// The slot's plan (capacity, batches), pipelines for this frame's inputs, frame parameters, and every
// pass's descriptors pointed at this frame's buffers and depth.
passes::FrameBuffers Renderer::Impl::prepareSlot(const FrameInputs& frame, const frame::HostImages& host) {
  Slot& slot = slots[frame.slot];
  planBatches(slot);
  slot.sceneVersion = sceneVersion;
  slot.rowStep = rowStepFor(frame.depth != nullptr, frame.occluders != nullptr, frame.irradiance != nullptr, frame.color.height);
  ensureVariants(frame.depth != nullptr, frame.occluders != nullptr, frame.irradiance != nullptr, slot.rowStep);
  // Waves under level_of_detail auto: the view's restricted quadtree (flat water has drawnScene's grid).
  const bool waves = hasWaves(scene);
  const bool lodEnabled = waves && scene.render.levelOfDetail == LevelOfDetail::Auto && scene.render.method == Method::Proposed &&
                          scene.render.decomposition == Decomposition::Volumes;
  const frame::FrameLod lod = lodBuffers->prepare(scene, lodEnabled, frame.irradiance != nullptr, frame.slot, frame.color.height, sceneVersion,
                                                  [this](std::shared_ptr<void> p) { retire(std::move(p)); });
  if (lod.replaced) ++version;
  gpu::FrameUniforms u = frame::makeFrameUniforms(scene, frame.color.width, frame.color.height, frame.depth, frame.occluders, capacity);
  u.lodIndexed = lod.indexed ? 1u : 0u;
  u.lodBlocks = lod.indexed ? lod.blocks : 0u;
  u.volumeCount = lod.volumes;
  u.shaftsRowStep = slot.rowStep;
  if (slot.rowStep == 1 && slot.shaftRows) {  // drawn at every row now: the image goes (after the frames that use it)
    retire(std::move(slot.shaftRows));
    slot.shaftRowsWidth = slot.shaftRowsHeight = 0;
  }
  if (slot.rowStep > 1) {
    const uint32_t w = frame.color.width, h = drawnRows(frame.color.height, slot.rowStep);
    if (!slot.shaftRows || slot.shaftRowsWidth != w || slot.shaftRowsHeight != h) {
      retire(std::exchange(slot.shaftRows, std::make_shared<gpu::Image>(dev, w, h, info.colorFormat,
                                                                          VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                                                          VK_IMAGE_ASPECT_COLOR_BIT, "shaft rows")));
      slot.shaftRowsWidth = w;
      slot.shaftRowsHeight = h;
    }
  }
  // The refinement: marks of the frame's size and its tiles (the tile buffer stays, a placeholder
  // of one table entry, when the frame is not refined; the marks go).
  slot.rowRefine = refinesAt(slot.rowStep);
  const uint32_t tilesX = slot.rowRefine ? (frame.color.width + gpu::kRowTile - 1) / gpu::kRowTile : 0,
                 tilesY = slot.rowRefine ? (frame.color.height + gpu::kRowTile - 1) / gpu::kRowTile : 0;
  u.rowTolerance = slot.rowRefine ? float(scene.render.shaftsRowTolerance) : 0.0f;
  u.rowTilesX = tilesX;
  u.rowTilesY = tilesY;
  const VkDeviceSize tileBytes = (VkDeviceSize(tilesX) * tilesY + VkDeviceSize(tilesX + 1) * (tilesY + 1)) * sizeof(uint32_t);
  if (!slot.rowTiles || slot.rowTiles->size() < tileBytes) {
    retire(std::exchange(slot.rowTiles, std::make_shared<gpu::Buffer>(dev, tileBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                                       gpu::MemoryKind::DeviceLocal, "row tiles")));
    ++version;
  }
  slot.rowTilesX = tilesX;
  slot.rowTilesY = tilesY;
  const VkDeviceSize stencilBytes = slot.rowRefine ? VkDeviceSize((frame.color.width + 3) / 4) * 4 * frame.color.height : 16;
  if (!slot.rowStencilBytes || slot.rowStencilBytes->size() < stencilBytes) {
    retire(std::exchange(slot.rowStencilBytes, std::make_shared<gpu::Buffer>(dev, stencilBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                                                              gpu::MemoryKind::DeviceLocal, "row stencil bytes")));
    ++version;
  }
  if (!slot.rowRefine && slot.rowFlags) {
    retire(std::move(slot.rowFlags));
    retire(std::move(slot.rowStencil));
    slot.rowFlagsWidth = slot.rowFlagsHeight = 0;
  }
  if (slot.rowRefine && (!slot.rowFlags || slot.rowFlagsWidth != frame.color.width || slot.rowFlagsHeight != frame.color.height)) {
    retire(std::exchange(slot.rowFlags, std::make_shared<gpu::Image>(dev, frame.color.width, frame.color.height, VK_FORMAT_R32_SFLOAT,
                                                                       VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, VK_IMAGE_ASPECT_COLOR_BIT,
                                                                       "row marks")));
    retire(std::exchange(slot.rowStencil, std::make_shared<gpu::Image>(dev, frame.color.width, frame.color.height, stencilFormat,
                                                                         VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                                                         stencilAspects, "row stencil")));
    slot.rowFlagsWidth = frame.color.width;
    slot.rowFlagsHeight = frame.color.height;
  }
  std::memcpy(slot.uniforms.mapped(), &u, sizeof(u));
  slot.volumes = lod.volumes;
  passes::FrameResources res;
  res.frame = slot.uniforms.handle();
  res.surface = surface->handle();
  res.counts = counts->handle();
  res.vertices = vertices->handle();
  res.counters = slot.counters.handle();
  res.lodVolumes = lodBuffers->volumes(frame.slot);
  res.lodBlocks = lodBuffers->blocks(frame.slot);
  res.lodScale = lodBuffers->scale();
  res.objectTriangles = objectTriangles->handle();
  const uint32_t tiles = frame.occluders ? occluderTileCount(*frame.occluders) : 1;
  if (!slot.occluderTiles || slot.occluderTiles->size() < VkDeviceSize(tiles) * sizeof(float)) {
    retire(std::exchange(slot.occluderTiles, std::make_shared<gpu::Buffer>(dev, VkDeviceSize(tiles) * sizeof(float), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                                                           gpu::MemoryKind::DeviceLocal, "occluder tiles")));
    ++version;
  }
  res.occluderTiles = slot.occluderTiles->handle();
  res.rowTiles = slot.rowTiles->handle();
  res.rowStencil = slot.rowStencilBytes->handle();
  res.version = version;
  res.depth = frame.depth ? VkDescriptorImageInfo{depthSampler.get(), frame.depth->view, host.depthReadLayout()}
                          : VkDescriptorImageInfo{depthSampler.get(), dummyDepth.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  res.occluders = frame.occluders ? VkDescriptorImageInfo{depthSampler.get(), frame.occluders->view, host.occludersReadLayout()}
                                  : VkDescriptorImageInfo{depthSampler.get(), dummyDepth.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  res.shaftRows = VkDescriptorImageInfo{depthSampler.get(), slot.rowStep > 1 ? slot.shaftRows->view() : dummyDepth.view(),
                                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  res.rowFlags = slot.rowRefine ? VkDescriptorImageInfo{depthSampler.get(), slot.rowFlags->view(), VK_IMAGE_LAYOUT_GENERAL}
                                : VkDescriptorImageInfo{depthSampler.get(), dummyDepth.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  surfacePass->updateBindings(frame.slot, res);
  decomposePass->updateBindings(frame.slot, res);
  shaftsPass->updateBindings(frame.slot, res);
  compositePass->updateBindings(frame.slot, res);
  if (slot.rowRefine) {
    if (!rowRefinePass) rowRefinePass = std::make_unique<passes::RowRefinePass>(passCtx);
    rowRefinePass->updateBindings(frame.slot, res);
  }
  if (frame.occluders) {
    if (!occluderTilesPass) occluderTilesPass = std::make_unique<passes::OccluderTilesPass>(passCtx);
    occluderTilesPass->updateBindings(frame.slot, res);
  }
  slot.recorded = true;
  slot.capacity = capacity * batches;
  slot.batches = batches;

  passes::FrameBuffers fb;
  fb.slot = frame.slot;
  fb.surface = surface->handle();
  fb.counts = counts->handle();
  fb.vertices = vertices->handle();
  fb.counters = slot.counters.handle();
  fb.lodScale = lodBuffers->scale();
  fb.gridVertices = gridN * gridN;
  fb.volumes = lod.volumes;
  fb.lodBlocks = u.lodBlocks;
  return fb;
}

void Renderer::Impl::recordPlaceholderLayout(VkCommandBuffer cmd) {
  if (dummyDepthReady) return;  // once: the placeholder's layout for sampling (never read)
  VkImageMemoryBarrier2 ib{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  ib.dstStageMask = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
  ib.dstAccessMask = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
  ib.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  ib.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  ib.srcQueueFamilyIndex = ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  ib.image = dummyDepth.handle();
  ib.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  gpu::cmdBarriers(dev, cmd, nullptr, 0, &ib, 1);
  dummyDepthReady = true;
}

// Surface, count, scan and the first batch's emit (each pass orders its own writes).
void Renderer::Impl::recordCompute(VkCommandBuffer cmd, const passes::FrameBuffers& fb, bool conventional) {
  if (timestamps) timer.begin(cmd, fb.slot, gpu::GpuTimer::Surface);
  if (!conventional) surfacePass->record(cmd, fb);
  if (timestamps) {
    timer.end(cmd, fb.slot, gpu::GpuTimer::Surface);
    timer.begin(cmd, fb.slot, gpu::GpuTimer::Decomposition);
  }
  if (!conventional) {
    decomposePass->recordCountAndScan(cmd, fb);
    decomposePass->recordEmit(cmd, fb, 0, capacity);
  }
  if (timestamps) timer.end(cmd, fb.slot, gpu::GpuTimer::Decomposition);
}

// A rendering scope on the host's colour target (and, for the shafts, its irradiance output).
// `load` CLEAR clears it to 0 first; `viewportHeight` (0: the target's) maps the frame's rows onto
// fewer (the row step's target).
void Renderer::Impl::beginScope(VkCommandBuffer cmd, const FrameTarget& target, const IrradianceTarget* irradiance,
                                VkAttachmentLoadOp load, float viewportHeight, VkImageView stencil) const {
  VkRenderingAttachmentInfo color[2] = {{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO}, {VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO}};
  color[0].imageView = target.view;
  color[0].imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color[0].loadOp = load;
  color[0].clearValue.color = {{0.0f, 0.0f, 0.0f, 0.0f}};
  color[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color[1] = color[0];
  if (irradiance) color[1].imageView = irradiance->view;
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {target.width, target.height}};
  ri.layerCount = 1;
  ri.colorAttachmentCount = irradiance ? 2 : 1;
  ri.pColorAttachments = color;
  VkRenderingAttachmentInfo st{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  if (stencil) {  // the row step's refining draw: its marks, tested and kept
    st.imageView = stencil;
    st.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    st.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    st.storeOp = VK_ATTACHMENT_STORE_OP_NONE;  // no write: the next batch's scope loads the same marks
    ri.pStencilAttachment = &st;
  }
  const VkViewport vp{0, 0, float(target.width), viewportHeight > 0.0f ? viewportHeight : float(target.height), 0, 1};
  const VkRect2D sc{{0, 0}, {target.width, target.height}};
  fn.vkCmdBeginRendering(cmd, &ri);
  fn.vkCmdSetViewport(cmd, 0, 1, &vp);
  fn.vkCmdSetScissor(cmd, 0, 1, &sc);
}

// Additive blends of one rendering scope before the next scope's (a new render pass instance).
void Renderer::Impl::orderScopes(VkCommandBuffer cmd) const {
  VkMemoryBarrier2 b{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  b.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  b.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  b.dstStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  b.dstAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  VkDependencyInfo d{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  d.memoryBarrierCount = 1;
  d.pMemoryBarriers = &b;
  fn.vkCmdPipelineBarrier2(cmd, &d);
}

// Batches: batch 0 was emitted by recordCompute; each further batch is emitted (the decomposition
// pass waits for the previous draw's reads of the vertex buffer) and drawn in a rendering scope of
// its own (additive, so the order of the scopes is the order of the slots: the image stays
// reproducible). With more than one batch the raster scope includes the later batches' emits.
void Renderer::Impl::recordBatches(VkCommandBuffer cmd, const passes::FrameBuffers& fb, const FrameTarget& target,
                                   const IrradianceTarget* irradiance, bool conventional) {
  Slot& slot = slots[fb.slot];
  // At a row step the shafts go to the slot's own target of every rowStep-th row (cleared by the
  // first batch; its viewport is the frame's, rowStep times shorter), for the composite to sample.
  const bool rows = slot.rowStep > 1 && !conventional;
  FrameTarget rowTarget;
  if (rows) {
    rowTarget.image = slot.shaftRows->handle();
    rowTarget.view = slot.shaftRows->view();
    rowTarget.width = slot.shaftRowsWidth;
    rowTarget.height = slot.shaftRowsHeight;
    recordShaftRowsLayout(cmd, slot, true);
  }
  if (rows && slot.rowRefine) {  // the marks' layout for every draw of the frame (its contents are rewritten)
    const VkImageMemoryBarrier2 ib =
        gpu::imageBarrier(slot.rowFlags->handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                          VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    gpu::cmdBarriers(dev, cmd, nullptr, 0, &ib, 1);
  }
  if (timestamps) timer.begin(cmd, fb.slot, gpu::GpuTimer::Raster);
  if (slot.statistics) fn.vkCmdBeginQuery(cmd, slot.statistics.get(), 0, 0);
  for (uint32_t b = 0; b < (conventional ? 1 : batches); ++b) {
    if (b > 0) {
      orderScopes(cmd);
      decomposePass->recordEmit(cmd, fb, b, capacity);
    }
    if (rows) beginScope(cmd, rowTarget, nullptr, b == 0 ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD,
                         float(target.height) / float(slot.rowStep));
    else beginScope(cmd, target, conventional ? nullptr : irradiance);
    if (conventional) conventionalPass->record(cmd, fb.slot);
    else shaftsPass->record(cmd, fb, b);
    fn.vkCmdEndRendering(cmd);
  }
  if (rows) recordShaftRowsLayout(cmd, slot, false);
  // The refinement: the marks from the drawn rows, then the marked pixels drawn at their own rows
  // onto the host's target (where every row would have drawn them). A frame of several batches
  // emits each again (the vertex buffer holds the last one).
  if (rows && slot.rowRefine) {
    rowRefinePass->record(cmd, fb.slot, slot.rowFlags->handle(), slot.rowTiles->handle(), slot.rowStencilBytes->handle(), target.width,
                          target.height, slot.rowTilesX, slot.rowTilesY);
    recordRowStencil(cmd, slot, target.width, target.height);
    for (uint32_t b = 0; b < batches; ++b) {
      if (batches > 1) {
        orderScopes(cmd);
        decomposePass->recordEmit(cmd, fb, b, capacity);
      }
      beginScope(cmd, target, nullptr, VK_ATTACHMENT_LOAD_OP_LOAD, 0.0f, slot.rowStencil->view());
      shaftsPass->record(cmd, fb, b, true);
      fn.vkCmdEndRendering(cmd);
    }
  }
  if (slot.statistics) fn.vkCmdEndQuery(cmd, slot.statistics.get(), 0);
  slot.statisticsRecorded = bool(slot.statistics);
  if (timestamps) timer.end(cmd, fb.slot, gpu::GpuTimer::Raster);
}

// The refining draw's stencil: the marks' bytes copied in (every texel; the aspects of a combined
// format move together), then read by the early stencil test.
void Renderer::Impl::recordRowStencil(VkCommandBuffer cmd, const Slot& slot, uint32_t width, uint32_t height) const {
  const VkBufferMemoryBarrier2 bytes = gpu::bufferBarrier(slot.rowStencilBytes->handle(), VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                                                          VK_ACCESS_2_TRANSFER_READ_BIT);
  const VkImageMemoryBarrier2 toCopy = gpu::imageBarrier(slot.rowStencil->handle(), stencilAspects, VK_IMAGE_LAYOUT_UNDEFINED,
                                                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                                         VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                                                         VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
  gpu::cmdBarriers(dev, cmd, &bytes, 1, &toCopy, 1);
  VkBufferImageCopy region{};
  region.bufferRowLength = (width + 3) / 4 * 4;
  region.bufferImageHeight = height;
  region.imageSubresource = {VK_IMAGE_ASPECT_STENCIL_BIT, 0, 0, 1};
  region.imageExtent = {width, height, 1};
  fn.vkCmdCopyBufferToImage(cmd, slot.rowStencilBytes->handle(), slot.rowStencil->handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  const VkImageMemoryBarrier2 toTest = gpu::imageBarrier(slot.rowStencil->handle(), stencilAspects, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                                         VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                                                         VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT,
                                                         VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT);
  gpu::cmdBarriers(dev, cmd, nullptr, 0, &toTest, 1);
}

// The row step's target: to a colour attachment before the shafts (its last use, the previous
// frame's composite in this slot, done: the slot is idle), to sampled after them.
void Renderer::Impl::recordShaftRowsLayout(VkCommandBuffer cmd, const Slot& slot, bool forDrawing) const {
  const VkImageMemoryBarrier2 ib =
      forDrawing ? gpu::imageBarrier(slot.shaftRows->handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                                     VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                     VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, 0,
                                     VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                     VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT)
                 : gpu::imageBarrier(slot.shaftRows->handle(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                     VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                                     VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,  // the composite; the refinement
                                     VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  gpu::cmdBarriers(dev, cmd, nullptr, 0, &ib, 1);
}

// Ambient in-scatter and the surface term, in a scope after the shafts' (specialised away when the
// scene has neither, and in the crossing-count mode); at a row step it also adds the shafts.
void Renderer::Impl::recordComposite(VkCommandBuffer cmd, const passes::FrameBuffers& fb, const FrameTarget& target) {
  if (timestamps) timer.begin(cmd, fb.slot, gpu::GpuTimer::Composite);
  const passes::CompositeVariant& cv = compositePass->variant();
  if (cv.shaftRows || (shading != gpu::kShadingCount && (cv.ambient || cv.surfaceTerm))) {
    orderScopes(cmd);
    beginScope(cmd, target);
    compositePass->record(cmd, fb);
    fn.vkCmdEndRendering(cmd);
  }
  if (timestamps) timer.end(cmd, fb.slot, gpu::GpuTimer::Composite);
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

Result<OccluderProjection> Renderer::occluderProjection() const {
  if (!impl_->hasScene) return Error{"occluderProjection: no scene (call setScene first)", VK_ERROR_INITIALIZATION_FAILED};
  return frame::occluderProjection(impl_->scene);
}

Status Renderer::setTrivialShading(bool trivial) {
  impl_->shading = trivial ? gpu::kShadingTrivial : gpu::kShadingFull;
  return Status::success();
}

Status Renderer::setCrossingCount(bool count) {
  impl_->shading = count ? gpu::kShadingCount : gpu::kShadingFull;
  return Status::success();
}

Status Renderer::record(VkCommandBuffer cmd, const FrameInputs& frame) {
  return guarded([&] { impl_->recordFrame(cmd, frame); });
}

Result<FrameStats> Renderer::readStats(uint32_t slotIndex) {
  if (slotIndex >= impl_->slots.size()) return Error{"frame slot out of range", VK_ERROR_INITIALIZATION_FAILED};
  Impl::Slot& slot = impl_->slots[slotIndex];
  FrameStats st;
  if (!impl_->deviceLost.empty()) return Error{impl_->deviceLost, VK_ERROR_DEVICE_LOST};
  if (!slot.recorded) return st;
  st.valid = true;
  gpu::CountersGpu c;
  std::memcpy(&c, slot.counters.mapped(), sizeof(c));
  st.volumes = slot.volumes;
  st.volumesKept = c.volumesKept;
  st.trianglesNeeded = c.trianglesNeeded;
  st.triangleCapacity = slot.capacity;
  st.batches = slot.batches;  // as recorded (the renderer's count may have grown since)
  st.shaftsRowStep = slot.conventional ? 1 : slot.rowStep;
  st.overflow = c.trianglesNeeded > slot.capacity;
  if (slot.conventional) {  // its counters come from the CPU, not from the counters buffer
    const passes::ConventionalStats& cs = impl_->conventionalPass->stats(slotIndex);
    st.volumesKept = cs.volumesKept;
    st.trianglesNeeded = cs.triangles;
    st.triangleCapacity = cs.triangles;
    st.tetrahedra = cs.tetrahedra;
    st.cpuPrepareMs = cs.cpuPrepareMs;
    st.overflow = false;  // the CPU's buffers grow to fit (the GPU counters are a proposed frame's)
    st.batches = 1;
  }
  st.cpuRecordMs = slot.cpuRecordMs;
  if (slot.statisticsRecorded) {
    uint64_t q[4] = {};  // vertex, clipping primitives, fragment (bit order), availability
    const VkResult r = impl_->fn.vkGetQueryPoolResults(impl_->info.device, slot.statistics.get(), 0, 1, sizeof(q), q, sizeof(q),
                                                       VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
    if (r == VK_ERROR_DEVICE_LOST) {
      impl_->noteDeviceLost("vkGetQueryPoolResults");
      return Error{impl_->deviceLost, VK_ERROR_DEVICE_LOST};
    }
    if (r == VK_SUCCESS && q[3]) {
      st.pipelineStatisticsValid = true;
      st.verticesShaded = q[0];
      st.primitivesRasterised = q[1];
      st.fragmentsShaded = q[2];
    }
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
      if (e.result == VK_ERROR_DEVICE_LOST) {
        impl_->noteDeviceLost("vkGetQueryPoolResults");
        return Error{impl_->deviceLost, VK_ERROR_DEVICE_LOST};
      }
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
