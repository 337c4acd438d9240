// The conventional method (Iwasaki, Dobashi, Nishita 2002) as the seed paper compares against it:
// per frame on the CPU, every illumination volume is cut into K slabs along its refraction vectors,
// each slab into 3 tetrahedra, each tetrahedron projected and split by the Shirley-Tuchman
// classification into 3 or 4 screen triangles whose radiance (thickness at the thick vertex times
// the scattered intensity there, 0 on the silhouette) is interpolated over the triangle; the GPU only
// rasterises and blends additively (shaders/conventional.vert, .frag). docs/architecture.md.
#pragma once

#include <cstdint>
#include <vector>

#include "interface.h"
#include "lightshafts/scene.h"
#include "passes/pass.h"

namespace lightshafts::passes {

struct ConventionalStats {
  double cpuPrepareMs = 0;   // CPU time of prepare(): surface, tetrahedra, intensities, upload
  uint32_t volumesKept = 0;  // volumes that drew at least one tetrahedron
  uint32_t tetrahedra = 0;   // tetrahedra drawn (after culling and near-plane clipping)
  uint32_t triangles = 0;    // screen triangles drawn
};

// Draws of one frame: index values stay below 2^24 (the limit without fullDrawIndexUint32), each
// batch's indices are relative to its first vertex.
struct ConventionalBatch {
  uint32_t firstIndex = 0, indexCount = 0;
  int32_t vertexOffset = 0;
};

class ConventionalPass {
 public:
  ConventionalPass(const PassContext& ctx, VkFormat colorFormat, uint32_t slots);
  // Throws SceneError when the scene's grid x slabs would need more CPU memory than this method
  // allows itself (kMaxRayPoints ray points, about 36 bytes each).
  static void checkScene(const Scene& scene);
  static constexpr uint64_t kMaxRayPoints = uint64_t(64) << 20;
  // CPU: builds the frame's geometry for `scene` into the slot's host-visible buffers (grown as
  // needed; the slot must not be in flight). Throws gpu::VulkanError on allocation failure.
  void prepare(const Scene& scene, uint32_t slot, uint32_t width, uint32_t height);
  // Inside the renderer's dynamic-rendering scope: one indexed draw of what prepare() built.
  void record(VkCommandBuffer cmd, uint32_t slot) const;
  const ConventionalStats& stats(uint32_t slot) const { return slots_[slot].stats; }

 private:
  struct Slot {
    gpu::Buffer vertices, indices;
    std::vector<ConventionalBatch> batches;
    ConventionalStats stats;
  };
  PassContext ctx_;
  PassBindings bindings_;  // none: vertex input only (an empty pipeline layout)
  gpu::OwnedPipeline pipeline_;
  std::vector<Slot> slots_;
  std::vector<gpu::ConventionalVertexGpu> vertexScratch_;  // reused across frames
  std::vector<uint32_t> indexScratch_;
  std::vector<ConventionalBatch> batchScratch_;
};

}  // namespace lightshafts::passes
