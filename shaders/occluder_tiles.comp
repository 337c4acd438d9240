#version 460
// Host occluders: the least depth of each kOccluderTile x kOccluderTile tile of the host's
// light-space depth map (renderer.h: OccluderDepth), so that occluders.glsl's walk along a segment
// skips every tile the segment passes wholly in front of. One invocation per tile.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = LIGHTSHAFTS_OCCLUDER_TILES_GROUP_SIZE) in;
layout(set = 0, binding = kBindingOccluders) uniform sampler2D uOccluders;
layout(std430, set = 0, binding = kBindingOccluderTiles) writeonly buffer OccluderTiles { float tileMin[]; };

void main() {
  ivec2 size = ivec2(frame.occluderTexels);
  uint tilesX = frame.occluderTilesX, tilesY = (uint(size.y) + kOccluderTile - 1u) / kOccluderTile;
  uint id = gl_GlobalInvocationID.x;
  if (id >= tilesX * tilesY) return;
  ivec2 origin = ivec2(id % tilesX, id / tilesX) * int(kOccluderTile);
  ivec2 end = min(origin + int(kOccluderTile), size);
  float least = 3.0e38;
  for (int y = origin.y; y < end.y; ++y)
    for (int x = origin.x; x < end.x; ++x) least = min(least, texelFetch(uOccluders, ivec2(x, y), 0).r);
  tileMin[id] = least;
}
