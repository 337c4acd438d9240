// Composite pass (graphics, full-screen triangle): ambient in-scatter along each view ray and the
// surface term (Snell's window, total internal reflection), added onto the shafts. Specialised
// away when the scene has neither ambient light nor sky (model only what the scene requires), unless
// the shafts were drawn at a row step: then it also adds them, interpolated between the rows.
#pragma once

#include "passes/pass.h"

namespace lightshafts::passes {

struct CompositeVariant {
  bool surfaceTerm = true;
  bool ambient = true;
  bool depth = false;  // host depth bound: the ray ends at the scene depth
  uint32_t waves = 0;  // the scene's wave count where at most gpu::kMaxHeldWaves (held in registers), else 0
  bool shaftRows = false;  // the shafts were drawn at a row step (kBindingShaftRows): add them, interpolated
  bool rowRefine = false;  // ... and refined (kBindingRowFlags): the marked pixels are not interpolated
  bool operator==(const CompositeVariant&) const = default;
};

class CompositePass {
 public:
  CompositePass(const PassContext& ctx, VkFormat colorFormat, const CompositeVariant& variant);
  void record(VkCommandBuffer cmd, const FrameBuffers& fb) const;
  const CompositeVariant& variant() const { return variant_; }
  void updateBindings(uint32_t slot, const FrameResources& res) { bindings_.update(slot, res); }

 private:
  PassContext ctx_;
  CompositeVariant variant_;
  PassBindings bindings_;
  gpu::OwnedPipeline pipeline_;
};

}  // namespace lightshafts::passes
