// The level of detail of a frame (lod/surface_lod.h) on the device: the leaves' volumes and blocks
// in per-slot host-visible buffers (written at record; a slot is idle then), the blocks' flux
// scales in one device-local buffer that the surface pass writes each frame. The quadtree is built
// on the CPU when the view changes (eye, field of view, image height, scene), not every frame: it
// does not depend on time, so an animation reuses it.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "gpu/device.h"
#include "lightshafts/scene.h"
#include "lod/surface_lod.h"

namespace lightshafts::frame {

struct FrameLod {
  bool indexed = false;   // volumes come from the slot's LodVolumeGpu buffer
  uint32_t volumes = 0;   // volumes drawn (the grid's 2 (N-1)^2 when not indexed)
  uint32_t blocks = 0;    // coarse blocks (flux scales)
  bool replaced = false;  // a buffer was replaced: descriptors must be rewritten
};

class SurfaceLodBuffers {
 public:
  using Retire = std::function<void(std::shared_ptr<void>)>;
  SurfaceLodBuffers(const gpu::DeviceRef& dev, uint32_t slots);

  // This frame's level of detail of `scene` (the drawn grid) seen `height` pixels high; `enabled`:
  // waves under render.level_of_detail = auto with the volumes decomposition; `hostReceives`: the
  // host takes the beams' irradiance on its own surfaces (FrameInputs::irradiance), a receiver.
  FrameLod prepare(const Scene& scene, bool enabled, bool hostReceives, uint32_t slot, uint32_t height, uint64_t sceneVersion,
                   const Retire& retire);

  VkBuffer volumes(uint32_t slot) const { return slots_[slot].volumes.handle(); }
  VkBuffer blocks(uint32_t slot) const { return slots_[slot].blocks.handle(); }
  VkBuffer scale() const { return scale_->handle(); }

 private:
  struct Slot {
    gpu::Buffer volumes, blocks;
    uint64_t stamp = 0;  // which build the buffers hold
  };
  const gpu::DeviceRef& dev_;
  std::vector<Slot> slots_;
  std::shared_ptr<gpu::Buffer> scale_;
  // The last build and what it was built for.
  lod::GridLod lod_;
  lod::GridLodInput input_;
  uint64_t sceneVersion_ = ~0ull;
  uint64_t stamp_ = 0;
};

}  // namespace lightshafts::frame
