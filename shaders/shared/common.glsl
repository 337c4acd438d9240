// Shared GLSL: the frame block, the surface model and the optics (docs/conventions.md).
#ifndef LIGHTSHAFTS_COMMON_GLSL
#define LIGHTSHAFTS_COMMON_GLSL

#include "interface.h"

// A read-only storage buffer, not a uniform block: lavapipe compiles a new variant of a big shader
// for every new value of a uniform that reaches a branch (10-30 s of LLVM per new camera); it never
// does so for storage buffers (std430: FrameUniforms' offsets are asserted in interface.h).
layout(std430, set = 0, binding = kBindingFrame) readonly buffer FrameBlock { FrameUniforms frame; };

const float kPi = 3.14159265358979;
// The two-point Gauss-Legendre nodes on [0, 1] (weights 1/2 each).
const float kGauss2Lo = 0.21132486540518713, kGauss2Hi = 0.7886751345948129;

// lavapipe (llvmpipe) runs both sides of every `if` under a lane mask, whatever its lanes decided,
// but leaves a loop that no lane enters: costly work that few fragments need sits in a loop of at
// most one pass (measured: eight light evaluations in a never-taken `if` cost 12 % of the shafts
// raster, in such a loop nothing). On a GPU both are one branch. No break or continue inside.
#define LIGHTSHAFTS_RARELY(cond) for (bool rarely_ = (cond); rarely_; rarely_ = false)

// The view depth at which the ray lambda d (d: a pixel ray, forward . d = 1, from the eye) meets
// the floor z = -frame.floorDepth, or a huge value where there is no floor or the ray rises.
float floorViewDepthAt(vec3 d, float floorDepth, float eyeZ) {
  if (!(floorDepth > 0.0) || !(d.z < 0.0)) return 3.0e38;
  return max(-(floorDepth + eyeZ) / d.z, 0.0);
}
float floorViewDepth(vec3 d) { return floorViewDepthAt(d, frame.floorDepth, frame.eye.z); }

// ---- surface ----------------------------------------------------------------------------------
struct Wave {
  float amplitude;  // A [m]
  float k;          // wave number [rad/m]
  float direction;  // [rad]
  float phase;      // incl. omega t [rad]
};
Wave wave(uint i) {  // FrameUniforms::waves[i], its lanes named (one vec4 load)
  vec4 w = frame.waves[i];
  return Wave(w.x, w.y, w.z, w.w);
}

float waveHeight(vec2 p) {
  float h = 0.0;
  for (uint i = 0u; i < frame.waveCount; ++i) {
    Wave w = wave(i);
    h += w.amplitude * cos(w.k * (p.x * cos(w.direction) + p.y * sin(w.direction)) - w.phase);
  }
  return h;
}

vec2 waveGradient(vec2 p) {
  vec2 g = vec2(0.0);
  for (uint i = 0u; i < frame.waveCount; ++i) {
    Wave w = wave(i);
    vec2 d = vec2(cos(w.direction), sin(w.direction));
    g += (-w.amplitude * w.k * sin(w.k * dot(p, d) - w.phase)) * d;
  }
  return g;
}

vec3 waveNormal(vec2 p) {
  vec2 g = waveGradient(p);
  return normalize(vec3(-g, 1.0));
}

// ---- optics -------------------------------------------------------------------------------------
float fresnelTransmittance(float cosI, float cosT, float n1, float n2) {
  float rsD = n1 * cosI + n2 * cosT, rpD = n1 * cosT + n2 * cosI;
  if (rsD <= 0.0 || rpD <= 0.0) return 0.0;
  float rs = (n1 * cosI - n2 * cosT) / rsD, rp = (n1 * cosT - n2 * cosI) / rpD;
  return max(0.0, 1.0 - 0.5 * (rs * rs + rp * rp));
}

// Phase function p(cos theta), normalised over the sphere.
float phaseFunction(float cosTheta, uint model, float g) {
  if (model == 0u) return 1.0 / (4.0 * kPi);
  float d = 1.0 + g * g - 2.0 * g * cosTheta;
  return (1.0 - g * g) / (4.0 * kPi * d * sqrt(d));
}

// phi(x) = (1 - e^-x)/x for x >= 0, with its series near 0.
float phi0(float x) {
  if (x < 1e-3) return 1.0 - x * (0.5 - x * (1.0 / 6.0 - x / 24.0));
  return (1.0 - exp(-x)) / x;
}
// psi(x) = integral_0^1 u e^{-x u} du = (1 - (1 + x) e^-x) / x^2 for x >= 0.
float psi1(float x) {
  if (x < 1e-2) return 0.5 - x * (1.0 / 3.0 - x * (1.0 / 8.0 - x / 30.0));
  return (1.0 - (1.0 + x) * exp(-x)) / (x * x);
}

// View ray direction through a pixel position (gl_FragCoord.xy), with f.d = 1 (unnormalised).
vec3 pixelRay(vec2 fragCoord) {
  float qx = (2.0 * fragCoord.x * frame.invViewport.x - 1.0) * frame.tanHalfFovX;
  float qy = (1.0 - 2.0 * fragCoord.y * frame.invViewport.y) * frame.tanHalfFovY;
  return frame.forward + qx * frame.right + qy * frame.up;
}

#endif
