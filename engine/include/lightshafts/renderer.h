// lightshafts: the renderer, embeddable in a host Vulkan engine.
//
// Lifecycle contract
//   create(DeviceInfo)  the host's handles must outlive the renderer. Cheap: no GPU work, no pipelines.
//   setScene(scene)     the first call builds the pipelines (shader compilation: can take seconds).
//   setScene(scene)     any time between frames; cheap unless the grid resolution or the shading
//                       variant changes (then buffers/pipelines are rebuilt; old ones are retired
//                       only after framesInFlight further record() calls).
//   record(cmd, frame)  records compute passes, barriers on the renderer's own resources and one
//                       additive dynamic-rendering scope on the host's colour target into `cmd`.
//                       Never submits, never waits. frame.slot in [0, framesInFlight) must not be
//                       in flight on the GPU (the host's usual frame-slot fence wait). With
//                       frame.depth the host's depth image is sampled (not attached): every view
//                       segment is cut at the scene depth. Host images are left in the layouts given.
//                       A record() whose depth target appears or disappears against the previous
//                       frame rebuilds the shafts and composite pipelines inside record() (shader
//                       compilation, like setScene's; only one variant is kept, so every such
//                       switch pays it): keep the depth choice stable. A lost device is reported
//                       here (VK_ERROR_DEVICE_LOST) and by readStats, for every later call.
//   resize              nothing to call: each record() takes the extent (and so the aspect ratio)
//                       from its target; the scene camera's width/height matter to the tools only.
//                       Target images and views may change from one frame to the next.
//   readStats(slot)     after the GPU finished the command buffer recorded for `slot`: per-pass
//                       GPU times and counters of that frame.
//   destroy (dtor)      the device must be idle with respect to everything recorded.
// No global state: any number of renderers may share one device. A renderer is not thread-safe;
// use it from one thread at a time.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <functional>
#include <memory>
#include <string>

#include "lightshafts/result.h"
#include "lightshafts/scene.h"

namespace lightshafts {

struct DeviceInfo {
  VkInstance instance = VK_NULL_HANDLE;            // lifetime: >= the renderer's
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;                // created with Vulkan 1.3 dynamicRendering + synchronization2
  uint32_t queueFamilyIndex = 0;                   // graphics+compute family of the command buffers given to record()
  PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;  // the host's loader entry point
  const VkAllocationCallbacks* allocator = nullptr;         // optional, used for every object the renderer creates
  VkPipelineCache pipelineCache = VK_NULL_HANDLE;           // optional
  uint32_t framesInFlight = 2;                     // 1..8: frame slots whose resources may be in flight at once
  VkFormat colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;     // host colour target; must support blending (and sampling for render.shafts_row_step > 1, else every row is drawn)
  VkFormat depthFormat = VK_FORMAT_UNDEFINED;               // host depth target (sampled), if any frame passes one
  bool pipelineStatistics = false;  // the device was created with pipelineStatisticsQuery: count fragments
  // Memory budget of the sub-volume vertex buffer in bytes (0: 256 MiB); also capped by the device's
  // maxStorageBufferRange. A frame needing more triangles emits and draws them in batches.
  VkDeviceSize vertexBufferBytes = 0;
  std::function<void(const std::string&)> diagnostics;      // optional: warnings (e.g. buffer growth)
};

struct FrameTarget {
  VkImage image = VK_NULL_HANDLE;          // the host's colour target (format DeviceInfo::colorFormat)
  VkImageView view = VK_NULL_HANDLE;
  VkImageLayout layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;  // current layout; restored after
  VkPipelineStageFlags2 lastStage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;  // last writer/reader
  VkAccessFlags2 lastAccess = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  uint32_t width = 0, height = 0;          // any extent; the aspect ratio is width / height
};

// The host's depth buffer, produced with the scene camera (same eye, view direction, field of view)
// and a standard Vulkan perspective projection with depth in [0, 1]:
//   d = f/(f-n) - f n / ((f-n) z)   (reversed: 1 - that; zFar = 0: infinite far plane)
// where z is the view depth along the camera's forward axis. The renderer cuts each view segment at
// that depth (not a depth test: the light in front of the object is kept). Pixels at the clear value
// (d = 1, reversed 0) do not cut. Its layout must allow sampling: DEPTH_READ_ONLY_OPTIMAL,
// DEPTH_STENCIL_READ_ONLY_OPTIMAL, SHADER_READ_ONLY_OPTIMAL or DEPTH_ATTACHMENT_OPTIMAL /
// DEPTH_STENCIL_ATTACHMENT_OPTIMAL (transitioned to read-only and back); usage must include SAMPLED.
struct DepthTarget {
  VkImage image = VK_NULL_HANDLE;  // format DeviceInfo::depthFormat, same extent as the colour target
  VkImageView view = VK_NULL_HANDLE;  // depth aspect only
  VkImageLayout layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  VkPipelineStageFlags2 lastStage = VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
  VkAccessFlags2 lastAccess = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  float zNear = 0.1f;  // [m] of the host's projection
  float zFar = 0.0f;   // [m]; 0 = infinite
  bool reversed = false;
};

// Host occluders (docs/embedding.md, "Host occluders"): the host's own geometry casting shadows into
// the shafts and onto the scene's floor and objects without handing it over. The renderer publishes
// an orthographic projection along the refracted sun (Renderer::occluderProjection); the host renders
// its occluders' depth with it (depth test LESS, cleared to 1, only geometry under water matters)
// into a depth image it owns and passes it here. A point x is in shadow where its light-space depth
// exceeds the stored one: exact on flat water (every beam is parallel to the projection), on waves
// the beams' own directions deviate from it (docs/accuracy.md, "Host occluders").
struct OccluderProjection {
  std::array<float, 16> worldToClip{};  // column-major: scene coordinates [m] -> Vulkan clip space (x, y in [-1, 1], depth in [0, 1], w = 1)
  std::array<float, 3> direction{};     // the direction it projects along: the refracted sun of flat water (unit, downward)
  uint32_t suggestedSize = 0;           // texels per side for about 2 cm per texel over the lit patch (256 to 2048)
};

struct OccluderDepth {
  VkImage image = VK_NULL_HANDLE;  // a depth format with SAMPLED usage (`format`)
  VkImageView view = VK_NULL_HANDLE;  // depth aspect only
  VkFormat format = VK_FORMAT_D32_SFLOAT;
  VkImageLayout layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;  // as DepthTarget::layout
  VkPipelineStageFlags2 lastStage = VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
  VkAccessFlags2 lastAccess = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  uint32_t width = 0, height = 0;
  std::array<float, 16> worldToClip{};  // the projection it was rendered with (occluderProjection() of this scene)
};

// The refracted sunlight at the host's geometry, for the host's own lighting (docs/embedding.md,
// "Irradiance output"): where a view ray ends at the host's depth, the renderer adds there the beams'
// irradiance E_perp V [W m^-2 per channel] (rgb; a = 0): perpendicular to the beam, attenuated along
// it from the surface, zero in the shadows of the scene's objects and of the host's occluders, summed
// over every beam that reaches the point (the caustics). The host multiplies by its surface's
// max(0, -n.t) (t: OccluderProjection::direction, flat water's beam; the beams on waves deviate by a
// few degrees), its albedo / pi and the water's e^{-c L} toward the eye. Format DeviceInfo::colorFormat,
// the colour target's extent; the renderer adds to it (the host clears it). Needs FrameInputs::depth
// and render.decomposition "volumes".
struct IrradianceTarget {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkImageLayout layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;  // as FrameTarget::layout
  VkPipelineStageFlags2 lastStage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkAccessFlags2 lastAccess = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
};

struct FrameInputs {
  FrameTarget color;
  const DepthTarget* depth = nullptr;  // optional: shafts stop at the host's opaque geometry
  const OccluderDepth* occluders = nullptr;  // optional: the host's geometry stops the sunlight
  const IrradianceTarget* irradiance = nullptr;  // optional: the sunlight at the host's depth, for its lighting
  uint32_t slot = 0;  // frame slot in [0, framesInFlight)
};

struct PassTimes {  // GPU time [ms] from timestamp queries
  double surface = 0, decomposition = 0, raster = 0, composite = 0, frame = 0;
};

struct FrameStats {
  bool valid = false;           // false if the slot never recorded a frame
  PassTimes gpu;
  double cpuRecordMs = 0;       // CPU time spent in record() for this frame (wall clock)
  bool pipelineStatisticsValid = false;  // DeviceInfo::pipelineStatistics and results available
  uint64_t fragmentsShaded = 0;     // shafts pass: fragment shader invocations
  uint64_t primitivesRasterised = 0;// shafts pass: primitives output by clipping
  uint64_t verticesShaded = 0;      // shafts pass: vertex shader invocations
  uint32_t volumes = 0;         // illumination volumes drawn: 2 (N-1)^2 of the grid drawn (the level of detail
                                // draws flat water on a coarser grid: render.level_of_detail)
  uint32_t volumesKept = 0;     // volumes that emitted geometry (after culling)
  uint32_t trianglesNeeded = 0; // sub-volume screen triangles the decomposition produced
  uint32_t triangleCapacity = 0;  // batches x triangles per batch (the vertex buffer holds one batch)
  uint32_t batches = 1;           // emit+draw batches recorded (> 1 when a frame needs more triangles
                                  // than the vertex buffer's budget / maxStorageBufferRange allow)
  bool overflow = false;        // trianglesNeeded > capacity: the frame dropped geometry; the
                                // next record() into this slot makes room, render the frame again
  // Conventional method (render.method = conventional): trianglesNeeded counts its screen
  // triangles; it prepares the frame on the CPU inside record(), which takes cpuPrepareMs.
  uint32_t tetrahedra = 0;      // conventional method: projected tetrahedra drawn
  double cpuPrepareMs = 0;      // conventional method: CPU time of the frame's preparation [ms]
  // The row step the shafts were drawn at (render.shafts_row_step; 1 where the frame had a host
  // depth, occluders or irradiance output, counted crossings, or did not draw volumes).
  uint32_t shaftsRowStep = 1;
};

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const DeviceInfo& info);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Status setScene(const Scene& scene);
  // The light-space projection for the current scene's host occluders (FrameInputs::occluders); an
  // error before the first setScene. It depends on the sun, the water's ior, the surface patch, the
  // floor, the camera's depth and render.max_distance only.
  Result<OccluderProjection> occluderProjection() const;
  // Benchmark mode: shade the shafts with a constant-colour fragment shader (same geometry, same
  // rasterisation), the lower bound on the shafts pass's cost on a given rasteriser. Off by default.
  Status setTrivialShading(bool trivial);
  // Diagnostic mode (bench): the shafts pass writes counts instead of light, R = the sub-volumes
  // (volumes, or pieces of a volume between caustic foci) this pixel's ray crosses, counted exactly
  // by the "volumes" decomposition's ray/piece intersection (0 with "tetrahedra"), G = fragments
  // shaded; the composite pass is skipped. Off by default; setTrivialShading(false) ends it too.
  Status setCrossingCount(bool count);
  Status record(VkCommandBuffer cmd, const FrameInputs& frame);
  Result<FrameStats> readStats(uint32_t slot);
  const std::string& deviceName() const;

  // Diagnostics: records a copy of the GPU surface buffer (SurfaceVertexGpu[N*N] of
  // shaders/shared/interface.h, 12 floats per vertex) into `dst` after the last recorded frame's
  // surface pass. `dst` needs surfaceBytes() bytes and TRANSFER_DST usage.
  Status recordSurfaceCopy(VkCommandBuffer cmd, VkBuffer dst) const;
  VkDeviceSize surfaceBytes() const;

  struct Impl;

 private:
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lightshafts
