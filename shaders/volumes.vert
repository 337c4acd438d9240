#version 460
// Shafts pass for render.decomposition = "volumes", vertex stage: pulls the hull triangles written
// by hulls.comp; the piece (volume id, s-range) is constant over each triangle.
#extension GL_GOOGLE_include_directive : require
#include "interface.h"

layout(std430, set = 0, binding = kBindingVertices) readonly buffer VertexBuf { HullVertexGpu verts[]; };

layout(location = 0) flat out uint vVolume;
layout(location = 1) flat out vec2 vSRange;
layout(location = 2) flat out uint vFlags;

void main() {
  HullVertexGpu v = verts[gl_VertexIndex];
  gl_Position = vec4(v.ndc, 0.5, 1.0);
  vVolume = v.volume;
  vSRange = v.sRange;
  vFlags = v.flags;
}
