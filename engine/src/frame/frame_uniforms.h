// The frame parameters the shaders read (interface.h: FrameUniforms), from the scene, the target's
// extent and the host's depth projection.
#pragma once

#include <vector>

#include "interface.h"
#include "lightshafts/renderer.h"
#include "lightshafts/scene.h"

namespace lightshafts::frame {

// `batchCapacity`: triangles per batch of the sub-volume vertex buffer.
gpu::FrameUniforms makeFrameUniforms(const Scene& scene, uint32_t width, uint32_t height, const DepthTarget* depth,
                                     const OccluderDepth* occluders, uint32_t batchCapacity);

// The meshes' triangles for binding kBindingObjectTriangles: three vec4 (xyz) per triangle, the
// objects in scene order (makeFrameUniforms numbers them the same way); one zero triangle when the
// scene has no mesh (a binding needs a buffer).
std::vector<glm::vec4> meshTriangleData(const Scene& scene);

}  // namespace lightshafts::frame
