// lightshafts: the renderer, embeddable in a host Vulkan engine.
//
// Lifecycle contract
//   create(DeviceInfo)  the host's handles must outlive the renderer. No GPU work is recorded.
//   setScene(scene)     any time between frames; cheap unless the grid resolution or the shading
//                       variant changes (then buffers/pipelines are rebuilt; old ones are retired
//                       only after framesInFlight further record() calls).
//   record(cmd, frame)  records compute passes, barriers on the renderer's own resources and one
//                       additive dynamic-rendering scope on the host's colour target into `cmd`.
//                       Never submits, never waits. frame.slot in [0, framesInFlight) must not be
//                       in flight on the GPU (the host's usual frame-slot fence wait).
//   readStats(slot)     after the GPU finished the command buffer recorded for `slot`: per-pass
//                       GPU times and counters of that frame.
//   destroy (dtor)      the device must be idle with respect to everything recorded.
// No global state: any number of renderers may share one device. A renderer is not thread-safe;
// use it from one thread at a time.
#pragma once

#include <vulkan/vulkan.h>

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
  VkFormat colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;     // host colour target; must support blending
  std::function<void(const std::string&)> diagnostics;      // optional: warnings (e.g. buffer growth)
};

struct FrameTarget {
  VkImage image = VK_NULL_HANDLE;          // the host's colour target (format DeviceInfo::colorFormat)
  VkImageView view = VK_NULL_HANDLE;
  VkImageLayout layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;  // current layout; restored after
  VkPipelineStageFlags2 lastStage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;  // last writer/reader
  VkAccessFlags2 lastAccess = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
  uint32_t width = 0, height = 0;          // must equal the scene camera's width/height
};

struct FrameInputs {
  FrameTarget color;
  uint32_t slot = 0;  // frame slot in [0, framesInFlight)
};

struct PassTimes {  // GPU time [ms] from timestamp queries
  double surface = 0, decomposition = 0, raster = 0, composite = 0, frame = 0;
};

struct FrameStats {
  bool valid = false;           // false if the slot never recorded a frame
  PassTimes gpu;
  uint32_t volumes = 0;         // illumination volumes (2 (N-1)^2)
  uint32_t volumesKept = 0;     // volumes that emitted geometry (after culling)
  uint32_t trianglesNeeded = 0; // sub-volume screen triangles the decomposition produced
  uint32_t triangleCapacity = 0;
  bool overflow = false;        // trianglesNeeded > capacity: the frame dropped geometry; the
                                // capacity grows for the next record(), render the frame again
  // Conventional method (render.method = conventional): trianglesNeeded counts its screen
  // triangles; it prepares the frame on the CPU inside record(), which takes cpuPrepareMs.
  uint32_t tetrahedra = 0;      // conventional method: projected tetrahedra drawn
  double cpuPrepareMs = 0;      // conventional method: CPU time of the frame's preparation [ms]
};

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const DeviceInfo& info);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Status setScene(const Scene& scene);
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
