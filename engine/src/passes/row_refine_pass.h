// Row refinement pass (compute, at a row step with render.shafts_row_tolerance > 0): marks the
// pixels between drawn rows where the drawn rows' second difference down the column says the
// composite's linear interpolation errs by more than the tolerance, and the kRowTile tiles that
// hold them, with the tiles' summed-area table (shaders/row_refine.comp). The shafts pass then
// draws those pixels again at their own rows (volumes.vert drops the triangles that meet no marked
// tile; an early stencil test, of the marks the caller copies in, the unmarked pixels), and the
// composite leaves them out of its interpolation.
// Reads: FrameUniforms, the drawn rows. Writes: the slot's mark image and tile buffer.
#pragma once

#include "passes/pass.h"

namespace lightshafts::passes {

class RowRefinePass {
 public:
  explicit RowRefinePass(const PassContext& ctx);
  void updateBindings(uint32_t slot, const FrameResources& res) { bindings_.update(slot, res); }
  // `marks`: the slot's mark image (in GENERAL), `tiles`: its tile buffer
  // (tilesX x tilesY marks, then the table); `width` x `height`: the frame.
  // `stencil`: the marks as bytes (for the refining draw's stencil; the caller copies them).
  void record(VkCommandBuffer cmd, uint32_t slot, VkImage marks, VkBuffer tiles, VkBuffer stencil, uint32_t width, uint32_t height,
              uint32_t tilesX, uint32_t tilesY) const;

 private:
  PassContext ctx_;
  PassBindings bindings_;
  gpu::OwnedPipeline markPipeline_;
  gpu::OwnedPipeline sumPipeline_;
};

}  // namespace lightshafts::passes
