#version 460
// Shafts pass, fragment stage: the in-scattered sunlight of one sub-volume along this pixel's ray.
// Entry/exit points arrive as interpolated homogeneous volume coordinates; the light field
// (flux ratio D, Fresnel flux f, phase angle, both attenuations) is evaluated from them exactly,
// and the segment integral is taken in closed form (linear x exponential) or by Gauss-Legendre.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "depth.glsl"

layout(constant_id = kSpecQuadrature) const uint kQuadrature = 0u;
layout(constant_id = kSpecPhase) const uint kPhase = 1u;
layout(constant_id = kSpecTrivial) const bool kTrivial = false;  // bench: shading-cost floor

layout(std430, set = 0, binding = kBindingSurface) readonly buffer SurfaceBuf { SurfaceVertexGpu sv[]; };

layout(location = 0) noperspective in vec4 vEntry;
layout(location = 1) noperspective in vec4 vExit;
layout(location = 2) flat in uint vVolume;
layout(location = 3) flat in uint vFlags;
layout(location = 0) out vec4 outColor;

// Volume data
vec3 gS0, gE1, gE2, gT0, gT1, gT2, gF;
float gInvC0, gEpsScale;
vec3 gView;
float gRayScale;

void loadVolume(uint volume) {
  uint n = frame.counts.x;
  uint cell = volume / 2u, i = cell % (n - 1u), j = cell / (n - 1u);
  uint a = j * n + i;
  uvec3 idx = (volume % 2u) == 0u ? uvec3(a, a + 1u, a + n + 1u) : uvec3(a, a + n, a + n + 1u);
  SurfaceVertexGpu v0 = sv[idx.x], v1 = sv[idx.y], v2 = sv[idx.z];
  gS0 = v0.position.xyz;
  gE1 = v1.position.xyz - gS0;
  gE2 = v2.position.xyz - gS0;
  gT0 = v0.refracted.xyz;
  gT1 = v1.refracted.xyz;
  gT2 = v2.refracted.xyz;
  gF = vec3(v0.position.w, v1.position.w, v2.position.w);
  float c0 = length(cross(gE1, gE2));
  gInvC0 = 1.0 / c0;
  float alpha = frame.toSun.w;
  gEpsScale = kPi * alpha * alpha / (0.5 * c0);  // eps = min(gEpsScale s^2, kFocusEpsMax)
}

// Non-attenuated in-scatter G (per channel) and optical depth a at volume coordinates C = (w1, w2, s)
// on the view ray at parameter lambda.
void lightAt(vec3 C, float lambda, out vec3 G, out vec3 a) {
  vec3 w = max(vec3(1.0 - C.x - C.y, C.x, C.y), vec3(0.0));
  w /= (w.x + w.y + w.z);
  float s = max(C.z, 0.0);
  vec3 tw = w.x * gT0 + w.y * gT1 + w.z * gT2;
  float tl = length(tw);
  vec3 th = tw / tl;
  vec3 cs = cross(gE1 + s * (gT1 - gT0), gE2 + s * (gT2 - gT0));
  float D = abs(dot(cs, th)) * gInvC0;
  float eps = max(min(gEpsScale * s * s, kFocusEpsMax), 1e-8);
  float D2 = D * D, e2 = eps * eps;
  float Deff = sqrt(sqrt(D2 * D2 + e2 * e2));
  float f = dot(w, gF);
  float p = phaseFunction(-dot(th, gView), kPhase, frame.scattering.w);
  G = frame.sunIrradiance.rgb * frame.scattering.rgb * (p * f / Deff);
  a = frame.extinction.rgb * (s * tl + lambda * gRayScale);
}

void main() {
  if (kTrivial) {
    outColor = vec4(1e-6, 1e-6, 1e-6, 0.0);
    return;
  }
  vec3 d = pixelRay(gl_FragCoord.xy);
  gRayScale = length(d);
  gView = d / gRayScale;
  float lin = 0.0;
  vec3 cin = vEntry.xyz;
  if ((vFlags & kFlagEyeEntry) == 0u) {
    lin = 1.0 / vEntry.w;
    cin = vEntry.xyz * lin;
  }
  float lout = 1.0 / vExit.w;
  vec3 cout = vExit.xyz * lout;
  // The ray ends at the max render distance or at the host's geometry (lambda is the view depth,
  // since d . forward = 1), whichever is nearer.
  float lend = min(frame.up.w / gRayScale, hostViewDepth(gl_FragCoord.xy));
  if (!(lout > lin) || !(lin < lend)) discard;
  if (lout > lend) {
    cout = mix(cin, cout, (lend - lin) / (lout - lin));
    lout = lend;
  }
  loadVolume(vVolume);
  float segment = (lout - lin) * gRayScale;
  vec3 radiance = vec3(0.0);
  if (kQuadrature == 0u) {
    vec3 g0, a0, g1, a1;
    lightAt(cin, lin, g0, a0);
    lightAt(cout, lout, g1, a1);
    radiance = segment * linearExpIntegral(g0, g1, a0, a1);
  } else {
    // Gauss-Legendre on [0, 1]
    float nodes[4], weights[4];
    int n = int(kQuadrature);
    if (n == 2) {
      nodes[0] = 0.21132486540518713; nodes[1] = 0.7886751345948129;
      weights[0] = 0.5; weights[1] = 0.5;
    } else {
      nodes[0] = 0.06943184420297371; nodes[1] = 0.33000947820757187;
      nodes[2] = 0.6699905217924281; nodes[3] = 0.9305681557970262;
      weights[0] = 0.17392742256872692; weights[1] = 0.3260725774312731;
      weights[2] = 0.3260725774312731; weights[3] = 0.17392742256872692;
    }
    for (int k = 0; k < n; ++k) {
      vec3 g, a;
      lightAt(mix(cin, cout, nodes[k]), mix(lin, lout, nodes[k]), g, a);
      for (int c = 0; c < 3; ++c) radiance[c] += g[c] > 0.0 ? weights[k] * exp(log(g[c]) - a[c]) : 0.0;
    }
    radiance *= segment;
  }
  outColor = vec4(radiance, 0.0);
}
