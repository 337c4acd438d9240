#version 460
// Shafts pass, vertex stage: pulls the sub-volume triangles written by decompose.comp.
#extension GL_GOOGLE_include_directive : require
#include "interface.h"

layout(std430, set = 0, binding = kBindingVertices) readonly buffer VertexBuf { ShaftVertexGpu verts[]; };

layout(location = 0) noperspective out vec4 vEntry;
layout(location = 1) noperspective out vec4 vExit;
layout(location = 2) flat out uint vVolume;
layout(location = 3) flat out uint vFlags;

void main() {
  ShaftVertexGpu v = verts[gl_VertexIndex];
  gl_Position = vec4(v.ndc, 0.5, 1.0);
  vEntry = v.entry;
  vExit = v.exit;
  vVolume = v.volume;
  vFlags = v.flags;
}
