// Shared by the decomposition passes (hulls.comp, decompose.comp): which part of a volume's rays is
// lit and in view. Include after the surface buffer (sv) and volume_view.glsl.
#ifndef LIGHTSHAFTS_VOLUME_RANGE_GLSL
#define LIGHTSHAFTS_VOLUME_RANGE_GLSL

// The volume's corners S and refraction vectors t, and the part [sLo, sHi] of its rays that is lit,
// within the truncation budget and in view (trimToView); false when nothing is.
bool litRangeInView(uint volume, out vec3 S[3], out vec3 t[3], out float sLo, out float sHi) {
  uvec3 idx = volumeVertices(volume);
  float flux = 0.0, reach = 0.0, sEye = 0.0;
  for (int k = 0; k < 3; ++k) {
    SurfaceVertexGpu v = sv[idx[k]];
    S[k] = v.position.xyz;
    t[k] = v.refracted.xyz;
    flux += v.position.w;
    reach = max(reach, distance(S[k], frame.eye));
    sEye = max(sEye, max(0.0, (S[k].z - frame.eye.z) / max(-t[k].z, kMinBeamDescent)));
  }
  bool keep = flux > 0.0;
  // Truncation (interface.h, docs/conventions.md): the budget counted from the eye's depth.
  float sMax = min(sEye + frame.truncationBudget / frame.minExtinction, reach + frame.maxDistance);
  // The floor stops the light: past the s where every corner is below it, so is the cross-section.
  // The cut lies kFloorTrimGuard beyond, so that the floor, not the piece's end cap, ends the rays
  // that reach it (on flat water the cap would lie in the floor's plane).
  if (frame.floorDepth > 0.0) {
    float sFloor = 0.0;
    for (int k = 0; k < 3; ++k)
      sFloor = max(sFloor, t[k].z < 0.0 ? (S[k].z + frame.floorDepth) / -t[k].z : 3.0e38);
    sMax = min(sMax, sFloor * (1.0 + kFloorTrimGuard) + kFloorTrimGuard);
  }
  if (keep) {
    vec3 pts[6] = vec3[6](S[0], S[1], S[2], S[0] + sMax * t[0], S[1] + sMax * t[1], S[2] + sMax * t[2]);
    keep = !outsideFrustum(pts);
  }
  sLo = 0.0;
  sHi = sMax;
  if (keep) {
    trimToView(S, t, sLo, sHi);
    keep = sLo < sHi;
  }
  return keep;
}

#endif  // LIGHTSHAFTS_VOLUME_RANGE_GLSL
