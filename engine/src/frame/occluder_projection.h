// The light-space projection for a host's occluders (renderer.h: OccluderProjection,
// docs/embedding.md "Host occluders"): orthographic along flat water's refracted sun direction t0,
// covering the lit prism {p + mu t0 : p in the surface patch, mu >= 0} down to the deepest point a
// view ray or the floor needs, within render.max_distance of the eye (nothing drawn is farther).
#pragma once

#include "lightshafts/renderer.h"
#include "lightshafts/scene.h"

namespace lightshafts::frame {

OccluderProjection occluderProjection(const Scene& scene);

// The depth bias in light-space depth units for a map of width x height texels: a point counts as
// occluded only 1.5 texels (at least 1 mm) behind the stored depth, so that the host's surfaces
// tilted to the light by up to 56 degrees do not shadow themselves between texel centres.
float occluderBias(const OccluderProjection& p, uint32_t width, uint32_t height);

}  // namespace lightshafts::frame
