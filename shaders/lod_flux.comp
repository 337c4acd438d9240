#version 460
// Level of detail (engine/src/lod/surface_lod.h): the flux scale of every coarse block, so that the
// power entering the water through its coarse triangles equals the power through its cells at full
// detail. Power through a triangle = E_sun x its area x the mean of its corners' f (the light field
// of shared/volume.glsl: irradiance E f / D across the beam, D the cross-section ratio). One
// invocation per coarse block; runs after the surface pass.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = LIGHTSHAFTS_SURFACE_GROUP_SIZE) in;
layout(std430, set = 0, binding = kBindingSurface) readonly buffer SurfaceBuf { SurfaceVertexGpu sv[]; };
layout(std430, set = 0, binding = kBindingLodVolumes) readonly buffer LodVolumeBuf { LodVolumeGpu lodVolumes[]; };
layout(std430, set = 0, binding = kBindingLodBlocks) readonly buffer LodBlockBuf { LodBlockGpu lodBlocks[]; };
layout(std430, set = 0, binding = kBindingLodScale) writeonly buffer LodScaleBuf { float lodScale[]; };

float trianglePower(uint a, uint b, uint c) {
  vec4 p0 = sv[a].position, p1 = sv[b].position, p2 = sv[c].position;
  return 0.5 * length(cross(p1.xyz - p0.xyz, p2.xyz - p0.xyz)) * (p0.w + p1.w + p2.w) / 3.0;
}

void main() {
  uint b = gl_GlobalInvocationID.x;
  if (b >= frame.lodBlocks) return;
  LodBlockGpu block = lodBlocks[b];
  uint n = frame.gridN, i0 = block.origin & 0xffffu, j0 = block.origin >> 16;
  float fine = 0.0;
  for (uint j = j0; j < j0 + block.cells; ++j)
    for (uint i = i0; i < i0 + block.cells; ++i) {
      uint a = j * n + i;  // the grid's two triangles (volume_view.glsl: volumeVertices)
      fine += trianglePower(a, a + 1u, a + n + 1u) + trianglePower(a, a + n, a + n + 1u);
    }
  float coarse = 0.0;
  for (uint v = block.firstVolume; v < block.firstVolume + block.volumeCount; ++v)
    coarse += trianglePower(lodVolumes[v].v0, lodVolumes[v].v1, lodVolumes[v].v2);
  // A block lit only between its coarse corners keeps no light (the sun at grazing incidence).
  lodScale[b] = coarse > 0.0 ? fine / coarse : 0.0;
}
