#version 460
// Surface pass: heights, analytic normals, refraction vectors, Fresnel T and flux per grid vertex.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = LIGHTSHAFTS_SURFACE_GROUP_SIZE) in;
layout(std430, set = 0, binding = kBindingSurface) writeonly buffer SurfaceBuf { SurfaceVertexGpu vertices[]; };

void main() {
  uint n = frame.gridN;
  uint id = gl_GlobalInvocationID.x;
  if (id >= n * n) return;
  uint i = id % n, j = id / n;
  vec2 p = vec2(frame.surfaceCenterX - 0.5 * frame.surfaceSize + float(i) * frame.gridStep,
                frame.surfaceCenterY - 0.5 * frame.surfaceSize + float(j) * frame.gridStep);
  vec3 nrm = waveNormal(p);
  vec3 l = frame.toSun;
  float cosI = dot(nrm, l);
  bool lit = cosI > 0.0;
  if (!lit) {  // grazing limit, keeps the geometry continuous (docs/conventions.md)
    vec3 tl = l - cosI * nrm;
    float len = length(tl);
    if (len < 1e-6) {
      tl = abs(nrm.x) < 0.9 ? vec3(1, 0, 0) : vec3(0, 1, 0);
      tl -= dot(tl, nrm) * nrm;
      len = length(tl);
    }
    l = tl / len;
    cosI = 0.0;
  }
  float ior = frame.ior;
  float eta = 1.0 / ior;
  float cosT = sqrt(max(0.0, 1.0 - eta * eta * (1.0 - cosI * cosI)));
  vec3 t = normalize(-eta * l + (eta * cosI - cosT) * nrm);
  float T = lit ? fresnelTransmittance(cosI, cosT, 1.0, ior) : 0.0;
  SurfaceVertexGpu v;
  v.position = vec4(p, waveHeight(p), T * cosI);
  v.refracted = vec4(t, T);
  v.normal = vec4(nrm, cosI);
  vertices[id] = v;
}
