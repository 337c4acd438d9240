// One illumination volume as the fragment stages see it: its corners read from the surface buffer
// by volume id, and the light field at volume coordinates C = (w1, w2, s) (docs/conventions.md).
// Include after common.glsl (and before it declares nothing else at binding kBindingSurface).
#ifndef LIGHTSHAFTS_VOLUME_GLSL
#define LIGHTSHAFTS_VOLUME_GLSL

#include "volume_view.glsl"
#include "objects.glsl"
#include "occluders.glsl"

layout(std430, set = 0, binding = kBindingSurface) readonly buffer SurfaceBuf { SurfaceVertexGpu sv[]; };
layout(std430, set = 0, binding = kBindingLodScale) readonly buffer LodScaleBuf { float lodScale[]; };

// Volume data
vec3 gS0, gE1, gE2, gT0, gT1, gT2, gF;
float gInvC0, gEpsScale;
vec3 gView;
float gRayScale;
// The medium as lightAt reads it: sun irradiance times scattering, extinction and HG g
// (loadMedium from the frame block; volumes.frag from its flat inputs instead).
vec3 gSunScatter, gExtinction;
float gHgG;

void loadMedium() {
  gSunScatter = frame.sunIrradiance * frame.scattering;
  gExtinction = frame.extinction;
  gHgG = frame.hgG;
}

void loadVolume(uint volume) {
  uvec3 idx = volumeVertices(volume);
  SurfaceVertexGpu v0 = sv[idx.x], v1 = sv[idx.y], v2 = sv[idx.z];
  gS0 = v0.position.xyz;
  gE1 = v1.position.xyz - gS0;
  gE2 = v2.position.xyz - gS0;
  gT0 = v0.refracted.xyz;
  gT1 = v1.refracted.xyz;
  gT2 = v2.refracted.xyz;
  gF = vec3(v0.position.w, v1.position.w, v2.position.w);
  if (frame.lodIndexed != 0u && lodVolumes[volume].block != kLodFineVolume) gF *= lodScale[lodVolumes[volume].block];
  float c0 = length(cross(gE1, gE2));
  gInvC0 = 1.0 / c0;
  float alpha = frame.sunRadiusInWater;
  gEpsScale = kPi * alpha * alpha / (0.5 * c0);  // eps = min(gEpsScale s^2, kFocusEpsMax)
}

// The beam at volume coordinates C = (w1, w2, s): its unit direction th, its irradiance across the
// beam per unit E_sun before attenuation (f / D, the flux ratio with the sun's-disc regulariser),
// and the path length s |t| it has run in the water.
void beamAt(vec3 C, out vec3 th, out float irradiance, out float path) {
  vec3 w = max(vec3(1.0 - C.x - C.y, C.x, C.y), vec3(0.0));
  w /= (w.x + w.y + w.z);
  float s = max(C.z, 0.0);
  vec3 tw = w.x * gT0 + w.y * gT1 + w.z * gT2;
  float tl = length(tw);
  th = tw / tl;
  vec3 cs = cross(gE1 + s * (gT1 - gT0), gE2 + s * (gT2 - gT0));
  float D = abs(dot(cs, th)) * gInvC0;
  float eps = max(min(gEpsScale * s * s, kFocusEpsMax), kFocusEpsMin);
  float D2 = D * D, e2 = eps * eps;
  float Deff = sqrt(sqrt(D2 * D2 + e2 * e2));
  irradiance = dot(w, gF) / Deff;
  path = s * tl;
}

// Non-attenuated in-scatter G (per channel) and optical depth a at volume coordinates C = (w1, w2, s)
// on the view ray at parameter lambda.
void lightAt(vec3 C, float lambda, out vec3 G, out vec3 a) {
  vec3 th;
  float irradiance, path;
  beamAt(C, th, irradiance, path);
  float p = phaseFunction(-dot(th, gView), kPhase, gHgG);
  G = gSunScatter * (p * irradiance);
  a = gExtinction * (path + lambda * gRayScale);
}

// lightAt's two scalars: G = gSunScatter q and a = gExtinction L (every channel shares the beam's
// irradiance, the phase and the optical path; only the medium's coefficients differ).
void lightScalars(vec3 C, float lambda, out float q, out float L) {
  vec3 th;
  float irradiance, path;
  beamAt(C, th, irradiance, path);
  q = phaseFunction(-dot(th, gView), kPhase, gHgG) * irradiance;
  L = path + lambda * gRayScale;
}

// integral_0^1 (G0 (1-u) + G1 u) e^{-(a0 + (a1-a0) u)} du, per channel, for G = gSunScatter q and
// a = gExtinction L: the light linear in q and in L between the ends (phi0, psi1: common.glsl). The sign of L1 - L0 is every channel's, so the segment is reversed
// once; the weight's scalar part, q, is folded into the exponent (exp(log(q S) - a), S the largest
// channel of gSunScatter) so that nothing underflows that the product does not.
vec3 linearExpIntegralScalar(float q0, float q1, float L0, float L1) {
  if (L1 < L0) {
    float t = q0; q0 = q1; q1 = t;
    t = L0; L0 = L1; L1 = t;
  }
  float qm = max(q0, q1), sMax = max(max(gSunScatter.r, gSunScatter.g), gSunScatter.b);
  if (!(qm > 0.0) || !(sMax > 0.0)) return vec3(0.0);
  vec3 x = gExtinction * (L1 - L0), phi, psi;
  for (int c = 0; c < 3; ++c) {
    phi[c] = phi0(x[c]);
    psi[c] = psi1(x[c]);
  }
  float iq = 1.0 / qm;
  vec3 w = (q0 * iq) * (phi - psi) + (q1 * iq) * psi;
  return (gSunScatter / sMax) * w * exp(log(qm * sMax) - gExtinction * L0);
}

// A receiver (the floor, or object `id`; kNoObject for the floor) where the view ray ends on it at
// parameter lambda, inside this volume at C, with outward normal n: its Lambertian radiance from
// this beam, (albedo / pi) E_perp max(0, -n.t) unless another object shadows the point along the
// beam, attenuated along the beam and back along the view ray (docs/conventions.md, "Receivers").
vec3 receiverRadianceAt(vec3 C, float lambda, vec3 n, vec3 albedo, uint id) {
  vec3 th;
  float irradiance, path;
  beamAt(C, th, irradiance, path);
  float facing = max(0.0, -dot(n, th));
  vec3 y = frame.eye + lambda * gRayScale * gView;
  if (!(facing > 0.0) || (frame.objectCount > 0u && shadowed(y, th, id)) || occluded(y)) return vec3(0.0);
  vec3 a = frame.extinction * (path + lambda * gRayScale);
  return albedo * (1.0 / kPi) * frame.sunIrradiance * (irradiance * facing) * exp(-a);
}

// The beams' irradiance E_perp V where the view ray ends at parameter lambda inside this volume at C
// (the host's irradiance output: renderer.h, FrameInputs::irradiance): perpendicular to the beam,
// attenuated along it, zero in the shadows of the scene's objects and the host's occluders; the
// host applies its own surface's cosine and the water between it and the eye.
vec3 beamIrradianceAt(vec3 C, float lambda) {
  vec3 th;
  float irradiance, path;
  beamAt(C, th, irradiance, path);
  vec3 y = frame.eye + lambda * gRayScale * gView;
  if ((frame.objectCount > 0u && shadowed(y, th, kNoObject)) || occluded(y)) return vec3(0.0);
  return frame.sunIrradiance * irradiance * exp(-frame.extinction * path);
}

#endif
