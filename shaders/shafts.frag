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
layout(constant_id = kSpecTrivial) const uint kShading = kShadingFull;  // bench: shading-cost floor, counts

#include "volume.glsl"

layout(location = 0) noperspective in vec4 vEntry;
layout(location = 1) noperspective in vec4 vExit;
layout(location = 2) flat in uint vVolume;
layout(location = 3) flat in uint vFlags;
layout(location = 0) out vec4 outColor;

void main() {
  if (kShading == kShadingTrivial) {
    outColor = vec4(1e-6, 1e-6, 1e-6, 0.0);
    return;
  }
  if (kShading == kShadingCount) {  // fragments only: crossings are counted exactly by volumes.frag
    outColor = vec4(0.0, 1.0, 0.0, 0.0);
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
  float lend = min(frame.maxDistance / gRayScale, hostViewDepth(gl_FragCoord.xy));
  if (!(lout > lin) || !(lin < lend)) discard;
  if (lout > lend) {
    cout = mix(cin, cout, (lend - lin) / (lout - lin));
    lout = lend;
  }
  loadVolume(vVolume);
  loadMedium();
  float segment = (lout - lin) * gRayScale;
  vec3 radiance = vec3(0.0);
  if (kQuadrature == 0u) {
    float q0, L0, q1, L1;
    lightScalars(cin, lin, q0, L0);
    lightScalars(cout, lout, q1, L1);
    radiance = segment * linearExpIntegralScalar(q0, q1, L0, L1);
  } else {
    // Gauss-Legendre on [0, 1]
    float nodes[4], weights[4];
    int n = int(kQuadrature);
    if (n == 2) {
      nodes[0] = kGauss2Lo; nodes[1] = kGauss2Hi;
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
