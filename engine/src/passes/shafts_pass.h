// Shafts pass (graphics): rasterises the sub-volume triangles with additive blending and integrates
// the in-scattered sunlight per fragment (shaders/volumes.vert + volumes.frag for the volume hulls,
// shafts.vert + shafts.frag for the tetrahedra regions). Draws indirectly
// from the counters buffer. Recorded inside the renderer's dynamic-rendering scope.
//
// The volume hulls are drawn twice from the same triangles, each draw keeping one class of pieces
// (volumes.vert moves the other's triangles off screen): the rare pieces (the eye in or on them,
// kFlagEyeEntry / kFlagEyeNear, a handful per frame; folded ones, kFlagFolded, a fraction of a
// percent of the fragments) with all of volumes.frag, every other piece with a fragment stage
// specialised without their code (kSpecRarePieces). On lavapipe code that no lane runs still
// costs: the eye's and the folds' made every fragment about 25 % slower (docs/benchmarks.md).

#pragma once

#include "passes/pass.h"

namespace lightshafts::passes {

struct ShaftsVariant {
  uint32_t quadrature = 0;  // 0 closed form, 2 or 4 Gauss points
  uint32_t phase = 1;       // 0 isotropic, 1 Henyey-Greenstein
  uint32_t shading = 0;     // gpu::kShading*: full, trivial (bench: constant colour), count
  uint32_t decomposition = 0;  // 0 volumes (hull fans), 1 tetrahedra (regions)
  bool depth = false;       // host depth bound: segments are cut at the scene depth
  bool objects = false;     // scene.objects present (volumes.frag: shadows and ray ends)
  bool receivers = false;   // a floor or objects present (volumes.frag: view rays may end on them)
  bool occluders = false;   // a host occluder depth bound (volumes.frag: the host's shadows)
  bool irradiance = false;  // the host's irradiance output (a second colour attachment; volumes only)
  bool rowRefine = false;   // volumes at a row step with refinement: also the refining draw's pipelines
  VkFormat stencilFormat = VK_FORMAT_UNDEFINED;  // ... whose stencil attachment holds the marks
  bool operator==(const ShaftsVariant&) const = default;
};

class ShaftsPass {
 public:
  ShaftsPass(const PassContext& ctx, VkFormat colorFormat, const ShaftsVariant& variant);
  // Draws batch `batch` (its indirect arguments in the counters buffer); `refine`: the row step's
  // refining draw (the marked pixels only; variant().rowRefine).
  void record(VkCommandBuffer cmd, const FrameBuffers& fb, uint32_t batch, bool refine = false) const;
  const ShaftsVariant& variant() const { return variant_; }
  void updateBindings(uint32_t slot, const FrameResources& res) { bindings_.update(slot, res); }

 private:
  PassContext ctx_;
  ShaftsVariant variant_;
  PassBindings bindings_;
  gpu::OwnedPipeline pipeline_;      // tetrahedra; volumes: the common pieces
  gpu::OwnedPipeline rarePipeline_;  // volumes: the rare pieces (none for tetrahedra)
  gpu::OwnedPipeline refinePipeline_, refineRarePipeline_;  // the same for the row step's refining draw
};

}  // namespace lightshafts::passes
