// The frame parameters the shaders read (interface.h: FrameUniforms), from the scene, the target's
// extent and the host's depth projection.
#pragma once

#include "interface.h"
#include "lightshafts/renderer.h"
#include "lightshafts/scene.h"

namespace lightshafts::frame {

// `batchCapacity`: triangles per batch of the sub-volume vertex buffer.
gpu::FrameUniforms makeFrameUniforms(const Scene& scene, uint32_t width, uint32_t height, const DepthTarget* depth,
                                     uint32_t batchCapacity);

}  // namespace lightshafts::frame
