#version 460
// Composite pass: ambient in-scatter along the whole view ray and the surface term (sky through
// Snell's window, total internal reflection outside it), added to the shafts (docs/conventions.md).
// At render.shafts_row_step k > 1 the shafts were drawn at every k-th row only (their own target,
// kBindingShaftRows): this pass adds them too, linear between the two nearest drawn rows.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "depth.glsl"
#include "objects.glsl"

layout(constant_id = kSpecHasSky) const bool kHasSurfaceTerm = true;
layout(constant_id = kSpecHasAmbient) const bool kHasAmbient = true;
// The scene's waves, when at most kMaxHeldWaves (0: read from the frame block at every step).
layout(constant_id = kSpecWaveCount) const uint kWaveCount = 0u;
layout(constant_id = kSpecShaftRows) const bool kShaftRows = false;
layout(set = 0, binding = kBindingShaftRows) uniform sampler2D shaftRows;
// The row step's refinement: the pixels row_refine.comp marked were drawn at their own row already.
layout(constant_id = kSpecRowRefine) const bool kRowRefine = false;
layout(set = 0, binding = kBindingRowFlags) uniform sampler2D rowFlags;
const uint kWaveSlots = kWaveCount > 0u ? kWaveCount : 1u;
vec4 gWaves[kWaveSlots];  // (k cos direction, k sin direction, amplitude, phase), set once per pixel

void holdWaves() {
  for (uint i = 0u; i < kWaveCount; ++i) {
    Wave w = wave(i);
    gWaves[i] = vec4(w.k * cos(w.direction), w.k * sin(w.direction), w.amplitude, w.phase);
  }
}

float heightAt(vec2 p) {
  if (kWaveCount == 0u) return waveHeight(p);
  float h = 0.0;
  for (uint i = 0u; i < kWaveCount; ++i) h += gWaves[i].z * cos(dot(gWaves[i].xy, p) - gWaves[i].w);
  return h;
}

layout(location = 0) out vec4 outColor;

float surfaceGap(vec3 e, vec3 v, float l) {  // > 0 above the surface
  vec3 p = e + l * v;
  return p.z - heightAt(p.xy);
}

// Distance to the first crossing of the height field along the ray, or -1 within maxL.
float surfaceHit(vec3 e, vec3 v, float maxL) {
  float amp = frame.maxWaveHeight;
  float lo = 0.0, hi = maxL;
  if (v.z > 0.0) {
    lo = max(0.0, (-amp - e.z) / v.z);
    hi = min(maxL, (amp - e.z) / v.z + kSurfaceSearchSlack);
  } else {
    if (e.z < -amp || amp == 0.0) return -1.0;
    if (v.z < 0.0) hi = min(maxL, (-amp - e.z) / v.z);
  }
  if (lo > hi) return -1.0;
  // Steps of at most 1/16 of the shortest wavelength across the water (between 8 and 96): the
  // height field cannot rise and fall back between two samples; a steep ray crosses the band of
  // the crests in a few.
  float kMax = 0.0;
  for (uint i = 0u; i < frame.waveCount; ++i) kMax = max(kMax, wave(i).k);
  float across = (hi - lo) * length(v.xy) * kMax / (2.0 * kPi);
  int steps = int(clamp(ceil(16.0 * across), 8.0, 96.0));
  float prev = lo;
  if (surfaceGap(e, v, lo) >= 0.0) return lo;
  for (int i = 1; i <= steps; ++i) {
    float l = mix(lo, hi, float(i) / float(steps));
    if (surfaceGap(e, v, l) >= 0.0) {
      float a = prev, b = l;
      for (int k = 0; k < 24; ++k) {
        float m = 0.5 * (a + b);
        if (surfaceGap(e, v, m) >= 0.0) b = m; else a = m;
      }
      return 0.5 * (a + b);
    }
    prev = l;
  }
  return -1.0;
}

// The shafts at this pixel from the rows drawn: row i of shaftRows holds the pixel row whose centre
// is at y = (i + 1/2) k (volumes.vert maps the rows so; the renderer's drawnRows keeps those inside
// the frame). Linear between the two nearest; the rows above the first and below the last drawn
// (less than k / 2 and k frame rows away) extrapolate the first two or the last two linearly, not
// below 0 (the light darkens quickly toward the bottom: holding the last row's value put 6-8 % too
// much in the last frame row at k = 3 and 4). One row drawn: its value.
vec3 interpolatedShafts() {
  if (kRowRefine && texelFetch(rowFlags, ivec2(gl_FragCoord.xy), 0).r != 0.0) return vec3(0.0);
  float k = float(frame.shaftsRowStep);
  int rows = textureSize(shaftRows, 0).y;
  float fy = gl_FragCoord.y / k - 0.5;
  int i0 = clamp(int(floor(fy)), 0, max(rows - 2, 0)), x = int(gl_FragCoord.x);
  int i1 = min(i0 + 1, rows - 1);
  float w = rows > 1 ? fy - float(i0) : 0.0;
  return max(mix(texelFetch(shaftRows, ivec2(x, i0), 0).rgb, texelFetch(shaftRows, ivec2(x, i1), 0).rgb, w), vec3(0.0));
}

void main() {
  if (!kHasAmbient && !kHasSurfaceTerm) {  // only the shafts' rows to add
    outColor = vec4(interpolatedShafts(), 0.0);
    return;
  }
  holdWaves();
  vec3 d = pixelRay(gl_FragCoord.xy);
  vec3 v = normalize(d);
  vec3 e = frame.eye;
  // Host geometry, the floor and the objects end the ray.
  float floorL = floorViewDepth(d) * length(d);
  vec3 nObject;
  uint object;
  float objectL = frame.objectCount > 0u ? objectsAlong(e, v, nObject, object) : 3.0e38;
  float receiverL = min(floorL, objectL);
  float maxL = min(min(frame.maxDistance, hostViewDepth(gl_FragCoord.xy) * length(d)), receiverL);
  vec3 c = frame.extinction, b = frame.scattering;
  float hit = kHasSurfaceTerm ? surfaceHit(e, v, maxL) : -1.0;
  float L = hit >= 0.0 ? hit : maxL;
  vec3 radiance = vec3(0.0);
  if (kHasAmbient) {
    for (int k = 0; k < 3; ++k) radiance[k] = b[k] * frame.ambient[k] * L * phi0(c[k] * L);
    // A receiver (the floor, an object) under the deep water's ambient radiance b A / c from every
    // direction (Lambertian).
    if (hit < 0.0 && L == receiverL) {
      vec3 albedo = floorL <= objectL ? frame.floorAlbedo : frame.objectAlbedo[object].rgb;
      radiance += albedo * (b * frame.ambient / c) * exp(-c * L);
    }
  }
  if (kHasSurfaceTerm && hit >= 0.0) {
    vec3 q = e + hit * v;
    vec3 n = waveNormal(q.xy);
    float cosI = abs(dot(v, n));
    float ior = frame.ior;
    float sinT2 = ior * ior * (1.0 - cosI * cosI);
    float T = 0.0;
    if (sinT2 < 1.0) T = fresnelTransmittance(cosI, sqrt(1.0 - sinT2), ior, 1.0);
    vec3 deep = b * frame.ambient / c;
    vec3 iq = T * ior * ior * frame.sky + (1.0 - T) * deep;
    radiance += iq * exp(-c * L);
  }
  if (kShaftRows) radiance += interpolatedShafts();
  outColor = vec4(radiance, 0.0);
}
