// Occluder tiles pass (compute, only when the host hands over occluders): the least depth of each
// kOccluderTile^2 tile of the host's light-space depth map, for the shafts' walk along their
// segments (shaders/occluder_tiles.comp, shared/occluders.glsl).
// Reads: FrameUniforms, the host's occluder depth. Writes: the slot's tile buffer.
#pragma once

#include "passes/pass.h"

namespace lightshafts::passes {

class OccluderTilesPass {
 public:
  explicit OccluderTilesPass(const PassContext& ctx);
  void updateBindings(uint32_t slot, const FrameResources& res) { bindings_.update(slot, res); }
  // `tiles`: the map's tile count; `buffer`: the slot's tile buffer.
  void record(VkCommandBuffer cmd, uint32_t slot, VkBuffer buffer, uint32_t tiles) const;

 private:
  PassContext ctx_;
  PassBindings bindings_;
  gpu::OwnedPipeline pipeline_;
};

}  // namespace lightshafts::passes
