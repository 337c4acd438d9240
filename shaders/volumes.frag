#version 460
// Shafts pass for render.decomposition = "volumes", fragment stage: the in-scattered sunlight of
// one volume piece (hulls.comp) along this pixel's ray.
//
// The piece [s0, s1] of illumination volume v arrives as flat inputs (volumes.vert read it from the
// surface buffer by volume id, with the frame's constants: shared/piece_inputs.glsl). The ray is
// intersected with the piece's exact boundary: the two caps (triangles, Moller-Trumbore)
// and the three ruled side faces (bilinear patches between neighbouring refraction vectors, the
// ray/patch test of Reshetov, "Cool Patches", Ray Tracing Gems 2019). Each hit carries its volume
// coordinates C = (w1, w2, s) and whether the ray leaves there (outward normal); walking the hits
// in order gives the inside segments (an eye inside the piece has a first hit that leaves; a hit
// on an edge that two faces both report is seen once). Along each segment the light field is
// integrated in sub-segments (render.shape_tolerance / focus_tolerance decide how many), with the
// exact volume coordinates at every node (Newton on x(C) = point), in closed form (linear x
// exponential) or by Gauss-Legendre. Flat water is exact: the map x(C) is affine there.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "depth.glsl"

layout(constant_id = kSpecQuadrature) const uint kQuadrature = 0u;
layout(constant_id = kSpecPhase) const uint kPhase = 1u;
layout(constant_id = kSpecTrivial) const uint kShading = kShadingFull;
// Without objects the segment is one lit part: no per-fragment arrays (lavapipe keeps them in
// per-lane memory, and they made the raster 1.5x slower even where they went unused).
layout(constant_id = kSpecHasObjects) const bool kHasObjects = false;
// Code no lane runs still costs on lavapipe: the receivers' (a floor or objects) is specialised away,
// and so is the code of the rare pieces (the eye in or on them, folded: a fraction of a percent of
// the fragments) in the draw of the others (kSpecRarePieces: passes/shafts_pass.h).
layout(constant_id = kSpecHasReceivers) const bool kHasReceivers = false;
layout(constant_id = kSpecRarePieces) const bool kRarePieces = true;
#ifdef LIGHTSHAFTS_VARIANT_REFINE
// The row step's refining draw (the SPIR-V variant volumes_frag_refine): only the pixels that
// row_refine.comp marked, by a stencil test before the shader (the shader's discard would make the
// test late); lavapipe skips a block of pixels that the early test rejects, but never code in the
// shader that no lane runs.
layout(early_fragment_tests) in;
#endif
#include "volume.glsl"

#include "piece_inputs.glsl"
layout(location = 0) out vec4 outColor;
#ifdef LIGHTSHAFTS_VARIANT_IRRADIANCE
// The host's irradiance output (renderer.h: FrameInputs::irradiance; the SPIR-V variant
// volumes_frag_irradiance): the beams' irradiance where the ray ends at the host's depth.
layout(location = 1) out vec4 outIrradiance;
#endif

vec3 gA[3];  // surface vertices relative to the eye: corner k at s is gA[k] + s gT[k]
vec3 gT[3];
float gSLo, gSHi;
vec3 gDir;        // the pixel's ray direction (forward . d = 1); points are lambda * gDir
bool gAffine;     // all refraction vectors equal (flat water): x(C) is affine
float gShapeStep; // s-length over which the piece's shape stays affine within shape_tolerance
vec3 gDpoly;      // cross-section D(s) along the mean beam: gDpoly.x + gDpoly.y s + gDpoly.z s^2
float gDD;        // dot(gDir, gDir)

vec3 cornerAt(int k, float s) { return gA[k] + s * gT[k]; }


bool plausible(vec3 C, float tol) {  // C lies in the piece (within tol of its size)
  return C.x >= -tol && C.y >= -tol && C.x + C.y <= 1.0 + tol && C.z >= gSLo - tol * (gSHi - gSLo) &&
         C.z <= gSHi + tol * (gSHi - gSLo);
}

// Volume coordinates at ray parameter lambda from a nearby guess (exact where x(C) is affine). Near
// a caustic focus the map is nearly singular: a Newton step that leaves the piece is not taken.
vec3 coordsOnRay(float lambda, vec3 guess) {
  if (gAffine) return guess;
  vec3 C = guess;
  invertVolumePoint(gA, gT, lambda * gDir, C, 2);
  return plausible(C, kCoordsTolerance) ? C : guess;
}

// ---- hits ----------------------------------------------------------------------------------------
// Kept as they stream in (no arrays: llvmpipe turns dynamically indexed arrays into per-lane memory
// traffic): the nearest hit where the ray enters, and the two nearest where it leaves.
float gInL = 3.0e38, gOutL = 3.0e38, gOut2L = 3.0e38;
vec3 gInC, gOutC, gOut2C;
float gHitSLo = 3.0e38, gHitSHi = -3.0e38;  // the s-range of all hits (folded pieces)

void addHit(float l, vec3 C, bool leaves) {
  gHitSLo = min(gHitSLo, C.z);
  gHitSHi = max(gHitSHi, C.z);
  if (!leaves) {
    if (l < gInL) {
      gInL = l;
      gInC = C;
    }
  } else if (l < gOutL) {
    gOut2L = gOutL;
    gOut2C = gOutC;
    gOutL = l;
    gOutC = C;
  } else if (l < gOut2L) {
    gOut2L = l;
    gOut2C = C;
  }
}

// The cap through p0, p1, p2 at s (`inner` is a point inside the piece).
void capHit(vec3 p0, vec3 p1, vec3 p2, float s, vec3 inner) {
  vec3 e1 = p1 - p0, e2 = p2 - p0;
  vec3 pv = cross(gDir, e2);
  float det = dot(e1, pv);
  if (det == 0.0) return;
  float inv = 1.0 / det;
  vec3 tv = -p0;
  float u = dot(tv, pv) * inv;
  vec3 qv = cross(tv, e1);
  float v = dot(gDir, qv) * inv;
  if (u < -kEdgeTolerance || v < -kEdgeTolerance || u + v > 1.0 + kEdgeTolerance) return;
  float l = dot(e2, qv) * inv;
  if (!(l > -kEyeFaceTolerance)) return;
  l = max(l, 0.0);
  vec3 n = cross(e1, e2);
  if (dot(n, inner - p0) > 0.0) n = -n;
  addHit(l, vec3(u, v, s), dot(n, gDir) > 0.0);
}

// The side face through corners i and j (the third corner k): the bilinear patch P(u, v) whose
// rulings (straight lines along the interpolated refraction vector) lie at fixed u; u = 0 at corner
// i, v = 0 at s0. `ai`, `ti` etc. are the corners' surface points (eye-relative) and directions;
// `face` 0, 1, 2 for the edges (0,1), (1,2), (2,0).
void sideHits(vec3 ai, vec3 ti, vec3 aj, vec3 tj, vec3 ak, vec3 tk, uint face) {
  vec3 p00 = ai + gSLo * ti, p10 = aj + gSLo * tj, p01 = ai + gSHi * ti, p11 = aj + gSHi * tj;
  // u such that the ray and the ruling at u are coplanar: a u^2 + b u + c = 0 (ray origin 0)
  float a = dot(cross(p10 - p00, p01 - p11), gDir);
  float c = dot(cross(p00, gDir), p01 - p00);
  float b = dot(cross(p10, gDir), p11 - p10) - (a + c);
  float disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return;
  float q = -0.5 * (b + (b >= 0.0 ? 1.0 : -1.0) * sqrt(disc));
  if (q == 0.0) return;  // the ray lies in a planar face: it grazes the piece
  // The rulings the ray meets: u = q / a (+-inf or NaN for a planar face) and c / q. Most rays meet
  // a face at most once within it; the hit's code runs a second time only where a lane needs both
  // (a loop's body runs as long as any lane does; both in one loop of two cost 1.04-1.06x).
  float uA = q / a, uB = c / q;
  bool inA = uA >= -kEdgeTolerance && uA <= 1.0 + kEdgeTolerance, inB = uB >= -kEdgeTolerance && uB <= 1.0 + kEdgeTolerance;
  for (int r = 0; r < (inA && inB ? 2 : 1); ++r) {
    float u = r == 0 && inA ? uA : uB;
    if (!(u >= -kEdgeTolerance && u <= 1.0 + kEdgeTolerance)) continue;
    vec3 uo = mix(p00, p10, u), ud = mix(p01, p11, u) - uo;
    vec3 perp = cross(gDir, ud);
    float p2 = dot(perp, perp);
    if (!(p2 > 0.0)) continue;  // the ray runs along the ruling
    // v = uo . (d x perp) / p2 and lambda = uo . (ud x perp) / p2, with the triple products
    // expanded (d x (d x ud) = d (d.ud) - ud (d.d), ud x (d x ud) = d (ud.ud) - ud (ud.d)).
    float od = dot(uo, gDir), du = dot(gDir, ud), ou = dot(uo, ud), ip = 1.0 / p2;
    float v = (od * du - ou * gDD) * ip;
    float l = (od * dot(ud, ud) - ou * du) * ip;
    if (!(v >= -kEdgeTolerance && v <= 1.0 + kEdgeTolerance) || !(l > -kEyeFaceTolerance)) continue;
    l = max(l, 0.0);
    float s = mix(gSLo, gSHi, clamp(v, 0.0, 1.0));
    vec3 n = cross(mix(p10 - p00, p11 - p01, v), ud);
    if (dot(n, ak + s * tk - (uo + v * ud)) > 0.0) n = -n;
    float uc = clamp(u, 0.0, 1.0);
    vec3 C = face == 0u ? vec3(uc, 0.0, s) : face == 1u ? vec3(1.0 - uc, uc, s) : vec3(0.0, 1.0 - uc, s);
    addHit(l, C, dot(n, gDir) > 0.0);
  }
}

// ---- the light along a segment -----------------------------------------------------------------
float crossSectionAt(float s) { return max(abs(gDpoly.x + s * (gDpoly.y + s * gDpoly.z)), 1e-30); }

// Gauss-Legendre (render.quadrature gauss2 / gauss4) over one sub-segment, the volume
// coordinates at each node found on the ray.
vec3 gaussSubSegment(float l0, vec3 C0, float l1, vec3 C1) {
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
  vec3 radiance = vec3(0.0);
  for (int k = 0; k < n; ++k) {
    float l = mix(l0, l1, nodes[k]);
    vec3 g, a;
    lightAt(coordsOnRay(l, mix(C0, C1, nodes[k])), l, g, a);
    for (int c = 0; c < 3; ++c) radiance[c] += g[c] > 0.0 ? weights[k] * exp(log(g[c]) - a[c]) : 0.0;
  }
  return (l1 - l0) * gRayScale * radiance;
}

// How many sub-segments the segment needs: the piece's shape (render.shape_tolerance: the rays'
// spread) and the in-scatter's change (render.focus_tolerance: toward a caustic focus it grows like
// 1 / D, and the cross-section D along the mean beam tells how far), from the in-scatter G and the
// cross-section D at both ends and the s-length ds between them. `graded`: space the nodes so that
// G changes by the same factor over each sub-segment (1 / G taken as linear along the ray), where
// uniform nodes would overshoot near the focus.
uint subSegments(float Ga, float Gb, float Da, float Db, float ds, out bool graded) {
  float rG = Gb / Ga, rD = Db / Da;
  float logChange = log(max(max(rG, 1.0 / rG), max(rD, 1.0 / rD)));  // max(|log rG|, |log rD|)
  float focusPieces = logChange / log(1.0 + pT2.w);
  float pieces = max(ds / gShapeStep, focusPieces);
  graded = focusPieces > 1.0 && abs(Gb - Ga) > 1e-6 * max(Ga, Gb);
  return uint(clamp(ceil(pieces), 1.0, float(kMaxSubSegments)));
}

// The node f in [0, 1] of sub-segment boundary k of m (Gk: the in-scatter there if graded).
float subSegmentNode(uint k, uint m, bool graded, float Ga, float Gb, float Gk) {
  return graded ? clamp((1.0 / Gk - 1.0 / Ga) / (1.0 / Gb - 1.0 / Ga), 0.0, 1.0) : float(k) / float(m);
}

// render.quadrature gauss2 / gauss4: the same sub-segments, each by Gauss-Legendre.
vec3 integrateSegmentGauss(float la, vec3 Ca, float lb, vec3 Cb) {
  vec3 ga, aa, gb, ab;
  lightAt(Ca, la, ga, aa);
  lightAt(Cb, lb, gb, ab);
  float Ga = max(ga.g, 1e-30), Gb = max(gb.g, 1e-30);
  float Da = min(crossSectionAt(Ca.z), 1e30), Db = min(crossSectionAt(Cb.z), 1e30);
  bool graded;
  uint m = subSegments(Ga, Gb, Da, Db, abs(Cb.z - Ca.z), graded);
  vec3 radiance = vec3(0.0);
  float l0 = la;
  vec3 C0 = Ca;
  float Gk = Ga, ratio = 1.0;
  for (uint k = 1u; k < m; ++k) {
    if (k == 1u) ratio = pow(Gb / Ga, 1.0 / float(m));
    Gk *= ratio;
    float f = subSegmentNode(k, m, graded, Ga, Gb, Gk);
    float l1 = mix(la, lb, f);
    vec3 C1 = coordsOnRay(l1, mix(Ca, Cb, f));
    radiance += gaussSubSegment(l0, C0, l1, C1);
    l0 = l1;
    C0 = C1;
  }
  return radiance + gaussSubSegment(l0, C0, lb, Cb);
}

// The segment [la, lb] (exact coordinates at both ends), in as many sub-segments as its light's
// change needs (subSegments). In closed form each sub-segment takes the light as linear times
// exponential between its exact end values; every channel's in-scatter is gSunScatter times one
// scalar and its optical depth gExtinction times one path length, so the nodes carry two scalars
// (lightScalars, linearExpIntegralScalar).
// Most segments need one sub-segment: the interior nodes are a loop that lanes needing none do not
// enter (LIGHTSHAFTS_RARELY's reason), the last sub-segment is taken by every lane after it.
vec3 integrateSegment(float la, vec3 Ca, float lb, vec3 Cb) {
  if (kQuadrature != 0u) return integrateSegmentGauss(la, Ca, lb, Cb);
  float qa, La, qb, Lb;
  lightScalars(Ca, la, qa, La);
  lightScalars(Cb, lb, qb, Lb);
  float Ga = max(qa * gSunScatter.g, 1e-30), Gb = max(qb * gSunScatter.g, 1e-30);
  float Da = min(crossSectionAt(Ca.z), 1e30), Db = min(crossSectionAt(Cb.z), 1e30);
  bool graded;
  uint m = subSegments(Ga, Gb, Da, Db, abs(Cb.z - Ca.z), graded);
  vec3 radiance = vec3(0.0);
  float l0 = la, q0 = qa, L0 = La;
  float Gk = Ga, ratio = 1.0;
  for (uint k = 1u; k < m; ++k) {
    if (k == 1u) ratio = pow(Gb / Ga, 1.0 / float(m));
    Gk *= ratio;
    float f = subSegmentNode(k, m, graded, Ga, Gb, Gk);
    float l1 = mix(la, lb, f), q1, L1;
    lightScalars(coordsOnRay(l1, mix(Ca, Cb, f)), l1, q1, L1);
    radiance += (l1 - l0) * gRayScale * linearExpIntegralScalar(q0, q1, L0, L1);
    l0 = l1;
    q0 = q1;
    L0 = L1;
  }
  return radiance + (lb - l0) * gRayScale * linearExpIntegralScalar(q0, qb, L0, Lb);
}

// The light of the segment [la, lb] outside the objects' shadows (each object's shadow along the
// piece's mean beam direction: exact on flat water, where every ray of a volume is parallel), in
// its lit parts; one call site of integrateSegment (compile time).
vec3 litIntegral(float la, vec3 Ca, float lb, vec3 Cb) {
  if (!kHasObjects && !kHasOccluders) return integrateSegment(la, Ca, lb, Cb);  // the specialisation keeps one call
  if (!kHasObjects) {  // the host's occluders alone: their intervals come in order, no list needed
    OccluderWalk w = startOccluderWalk(frame.eye, gDir, la, lb);
    vec3 radiance = vec3(0.0);
    float cursor = la;
    vec3 C = Ca;
    for (;;) {
      float lo, hi;
      bool more = nextOccluderShadow(w, lo, hi);
      float end = more ? lo : lb;
      if (end > cursor) {
        vec3 Cend = end == lb ? Cb : coordsOnRay(end, mix(Ca, Cb, (end - la) / (lb - la)));
        radiance += integrateSegment(cursor, C, end, Cend);
      }
      if (!more) break;
      if (hi > cursor) {
        cursor = hi;
        C = coordsOnRay(cursor, mix(Ca, Cb, (cursor - la) / (lb - la)));
      }
    }
    return radiance;
  }
  float partA[kMaxShadowParts + 1], partB[kMaxShadowParts + 1];
  int parts = 0;
  {
    vec3 th = normalize(gT0 + gT1 + gT2);
    shadowsClear(lb - la);
    for (uint i = 0u; i < frame.objectCount; ++i) addObjectShadow(i, frame.eye, gDir, th, la, lb);
    if (kHasOccluders) addOccluderShadows(frame.eye, gDir, la, lb);
    float cursor = la;
    for (int k = 0; k < gShadowCount; ++k) {
      if (gShadowLo[k] > cursor) {
        partA[parts] = cursor;
        partB[parts] = gShadowLo[k];
        ++parts;
      }
      cursor = max(cursor, gShadowHi[k]);
    }
    if (cursor < lb) {
      partA[parts] = cursor;
      partB[parts] = lb;
      ++parts;
    }
  }
  vec3 radiance = vec3(0.0);
  for (int k = 0; k < parts; ++k) {
    float l0 = partA[k], l1 = partB[k];
    vec3 C0 = l0 == la ? Ca : coordsOnRay(l0, mix(Ca, Cb, (l0 - la) / (lb - la)));
    vec3 C1 = l1 == lb ? Cb : coordsOnRay(l1, mix(Ca, Cb, (l1 - la) / (lb - la)));
    radiance += integrateSegment(l0, C0, l1, C1);
  }
  return radiance;
}

// ---- folded pieces -------------------------------------------------------------------------------
// Between one corner ray's focus and another's a piece folds (kFlagFolded): det dx/dC changes sign
// across its cross-section, points near the fold have two or three preimages, each with its own
// beam, and the light field sums over them (as the reference does); an entry-to-exit segment
// followed by one coordinate path counts one. And the region such a piece covers is bounded by
// its caustic too, which no face hit marks. So a folded piece is integrated over s instead of
// along the ray: the cross-section at s meets the ray in one point lambda(s) d, and as s runs over
// [s0, s1] these points pass every preimage once. With x(w, s) = c0(s) + w1 E1(s) + w2 E2(s),
// J = [E1 E2 t(w)], det J = N(s) . t(w), N(s) = E1 x E2: lambda'(s) = det J / (N . d), so
//   int G e^{-a} dlambda = int_{inside} G(C(s)) e^{-a} |N . t(w) / N . d| ds,
// and since G ~ 1 / |det J| the integrand stays bounded at the fold, where lambda'(s) = 0. "Inside"
// (w in the triangle, lambda in [0, the ray's end]) is found by kFoldedSubSegments samples of s and
// bisection where it changes; each inside part is integrated by two Gauss-Legendre nodes. In s the
// inside set is bounded only by the faces the ray crosses (the fold is no boundary there), the eye
// and the ray's end, so the samples span [sa, sb], the s-range of the hits and of the eye.
vec3 gN0, gN1, gN2;  // N(s) = gN0 + s gN1 + s^2 gN2 (set by setUpFold)

void setUpFold() {
  vec3 d1 = gT1 - gT0, d2 = gT2 - gT0;
  gN0 = cross(gE1, gE2);
  gN1 = cross(gE1, d2) + cross(d1, gE2);
  gN2 = cross(d1, d2);
}

// The ray's point in the cross-section at s: its ray parameter lambda, volume coordinates C and
// |lambda'(s)|. Returns by how much it lies inside the piece and within [0, lend] of the ray (the
// smallest of w0, w1, w2, lambda, lend - lambda; <= 0 outside).
float foldedPoint(float s, float lend, out vec3 C, out float lambda, out float dlds) {
  vec3 N = gN0 + s * (gN1 + s * gN2);
  vec3 c0 = gA[0] + s * gT0, E1 = gE1 + s * (gT1 - gT0), E2 = gE2 + s * (gT2 - gT0);
  float nd = dot(N, gDir), nn = dot(N, N);
  lambda = dot(N, c0) / nd;
  vec3 r = lambda * gDir - c0;
  C = vec3(dot(cross(r, E2), N) / nn, dot(cross(E1, r), N) / nn, s);  // r = w1 E1 + w2 E2
  dlds = abs(dot(N, (1.0 - C.x - C.y) * gT0 + C.x * gT1 + C.y * gT2) / nd);
  float m = min(min(min(C.x, C.y), 1.0 - C.x - C.y), min(lambda, lend - lambda));
  return m > 0.0 ? m : -1.0;  // NaN (the ray in the cross-section's plane, a point focus): outside
}

// The in-scattered light of a folded piece up to the ray's end lend, over all preimages.
vec3 foldedLight(float sa, float sb, float lend, out bool inside) {
  float h = (sb - sa) / float(kFoldedSubSegments);
  vec3 C;
  float lambda, dlds;
  bool in0 = foldedPoint(sa, lend, C, lambda, dlds) > 0.0;
  vec3 radiance = vec3(0.0);
  inside = false;
  for (uint i = 0u; i < kFoldedSubSegments; ++i) {
    float u = sa + h * float(i), v = i + 1u == kFoldedSubSegments ? sb : u + h;
    bool in1 = foldedPoint(v, lend, C, lambda, dlds) > 0.0;
    float a = u, b = v;
    if (in0 != in1) {  // a boundary: a side face, the eye or the ray's end
      float lo = u, hi = v;
      for (int it = 0; it < 12; ++it) {
        float mid = 0.5 * (lo + hi);
        if ((foldedPoint(mid, lend, C, lambda, dlds) > 0.0) == in0) lo = mid;
        else hi = mid;
      }
      float edge = in0 ? lo : hi;
      if (in0) b = edge;
      else a = edge;
    }
    for (int k = 0; k < 2 && (in0 || in1); ++k) {
      float s = mix(a, b, k == 0 ? kGauss2Lo : kGauss2Hi);
      if (!(foldedPoint(s, lend, C, lambda, dlds) > 0.0)) continue;
      inside = true;
      vec3 g, at;
      lightAt(C, lambda, g, at);
      if (kHasObjects) {
        vec3 th = normalize((1.0 - C.x - C.y) * gT0 + C.x * gT1 + C.y * gT2);
        if (shadowed(frame.eye + lambda * gRayScale * gView, th, kNoObject)) continue;
      }
      if (occluded(frame.eye + lambda * gRayScale * gView)) continue;
      float weight = 0.5 * (b - a) * dlds * gRayScale;
      for (int c = 0; c < 3; ++c) radiance[c] += g[c] > 0.0 ? weight * exp(log(g[c]) - at[c]) : 0.0;
    }
    in0 = in1;
  }
  return radiance;
}

// The fragment's ray and its piece (globals g*), from the flat inputs volumes.vert prepared: the
// corners relative to the eye, refraction vectors, the step sizes and the cross-section polynomial.
void setUpPiece() {
  float qx = (2.0 * gl_FragCoord.x * pDpoly.w - 1.0) * pForward.w;  // pixelRay's terms
  float qy = (1.0 - 2.0 * gl_FragCoord.y * pF.w) * pRight.w;
  gDir = pForward.xyz + qx * pRight.xyz + qy * pUp.xyz;
  gRayScale = length(gDir);
  gView = gDir / gRayScale;
  gA[0] = pA0.xyz;
  gA[1] = pA1.xyz;
  gA[2] = pA2.xyz;
  gSLo = pA0.w;
  gSHi = pA1.w;
  gInvC0 = pA2.w;
  gT0 = pT0.xyz;
  gT1 = pT1.xyz;
  gT2 = pT2.xyz;
  gT[0] = gT0;
  gT[1] = gT1;
  gT[2] = gT2;
  gEpsScale = pT0.w;
  gShapeStep = pT1.w;
  gE1 = pE1.xyz;
  gE2 = pE2.xyz;
  gF = pF.xyz;
  gDpoly = pDpoly.xyz;
  gSunScatter = pSunScatter.xyz;
  gExtinction = pExtinction;
  gHgG = pE1.w;
  gAffine = gT0 == gT1 && gT1 == gT2;
  gDD = dot(gDir, gDir);
}

// The ray against the piece's exact faces: its two caps and three bilinear side patches.
void intersectPiece() {
  vec3 lo0 = cornerAt(0, gSLo), lo1 = cornerAt(1, gSLo), lo2 = cornerAt(2, gSLo);
  vec3 hi0 = cornerAt(0, gSHi), hi1 = cornerAt(1, gSHi), hi2 = cornerAt(2, gSHi);
  capHit(lo0, lo1, lo2, gSLo, (hi0 + hi1 + hi2) / 3.0);
  capHit(hi0, hi1, hi2, gSHi, (lo0 + lo1 + lo2) / 3.0);
  // One call site for the patch test (a loop bound the compiler cannot see: compile time).
  for (uint f = 0u; f < 3u + pFlags.y; ++f) {
    bool f0 = f == 0u, f1 = f == 1u;
    sideHits(f0 ? gA[0] : f1 ? gA[1] : gA[2], f0 ? gT0 : f1 ? gT1 : gT2,
             f0 ? gA[1] : f1 ? gA[2] : gA[0], f0 ? gT1 : f1 ? gT2 : gT0,
             f0 ? gA[2] : f1 ? gA[0] : gA[1], f0 ? gT2 : f1 ? gT0 : gT1, f);
  }
}

// The segment: from the eye when it is inside the piece (decided once per piece in hulls.comp:
// hits alone cannot tell a ray leaving from one grazing an edge from outside, whose two face hits
// come in either order), else from the nearest entry, to the nearest exit beyond it. Two faces
// reporting one hit on their shared edge give the same point twice; a ray grazing an edge from
// outside gets an exit before its entry and no segment. (Where a twisted piece lets a ray leave
// and re-enter, the second part is not counted.)
void segmentStart(out float lIn, out vec3 cIn) {
  lIn = 0.0;
  cIn = vec3(0.0);
  bool eyeInside = kRarePieces && (pFlags.x & kFlagEyeEntry) != 0u;
  LIGHTSHAFTS_RARELY(kRarePieces && (pFlags.x & kFlagEyeNear) != 0u) {  // the eye on the boundary: does this ray go in?
    float size = max(max(length(gE1), length(gE2)), distance(gE1, gE2)) + (gSHi - gSLo);
    eyeInside = pieceContains(gA, gT, gSLo, gSHi, (kEyeProbe * size / gRayScale) * gDir, 0.0, cIn);
  }
  LIGHTSHAFTS_RARELY(kRarePieces && eyeInside) {
    pieceContains(gA, gT, gSLo, gSHi, vec3(0.0), -kEyeNearMargin, cIn);
    cIn = clamp(cIn, vec3(0.0, 0.0, gSLo), vec3(1.0, 1.0, gSHi));
  }
  if (!eyeInside) {
    lIn = gInL;
    cIn = gInC;
  }
}

// ---- receivers in folded pieces -----------------------------------------------------------------
// In a folded piece (kFlagFolded) a receiver's point y can have two or three preimages, each on its
// own beam, and the caustic at y is their sum. The cross-section at s contains y where
// f(s) = det[P0(s) - y, P1(s) - y, P2(s) - y] = 0, P_k(s) = A_k + s T_k: a cubic in s. Its roots in
// the piece's s-range are found exactly (the stationary points split the range into monotonic
// parts, each bisected where f changes sign); those whose barycentrics lie in the triangle are the
// preimages.
float preimageCubic(vec3 a[3], float s) {
  vec3 p0 = a[0] + s * gT[0], p1 = a[1] + s * gT[1], p2 = a[2] + s * gT[2];
  return dot(p0, cross(p1, p2));
}

// The receiver's light from every preimage of y (relative to the eye, at ray parameter lambda);
// `hostSurface`: instead the beams' irradiance there (the host's irradiance output).
vec3 foldedEndLight(float lambda, bool hostSurface, vec3 n, vec3 albedo, uint id) {
  vec3 y = lambda * gDir;
  vec3 a[3] = vec3[3](gA[0] - y, gA[1] - y, gA[2] - y);
  // f(s) = c0 + c1 s + c2 s^2 + c3 s^3; its derivative's roots bound the monotonic parts.
  float c1 = dot(gT[0], cross(a[1], a[2])) + dot(a[0], cross(gT[1], a[2])) + dot(a[0], cross(a[1], gT[2]));
  float c2 = dot(a[0], cross(gT[1], gT[2])) + dot(gT[0], cross(a[1], gT[2])) + dot(gT[0], cross(gT[1], a[2]));
  float c3 = dot(gT[0], cross(gT[1], gT[2]));
  float cuts[4] = float[4](gSLo, gSHi, gSHi, gSHi);
  int ncut = 1;
  float qa = 3.0 * c3, qb = 2.0 * c2, qc = c1;
  if (abs(qa) > 1e-30) {
    float disc = qb * qb - 4.0 * qa * qc;
    if (disc > 0.0) {
      float r = sqrt(disc), q = -0.5 * (qb + (qb >= 0.0 ? r : -r));
      float s1 = q / qa, s2 = q != 0.0 ? qc / q : s1;
      float lo = min(s1, s2), hi = max(s1, s2);
      if (lo > gSLo && lo < gSHi) cuts[ncut++] = lo;
      if (hi > gSLo && hi < gSHi && hi > lo) cuts[ncut++] = hi;
    }
  } else if (abs(qb) > 1e-30) {
    float s1 = -qc / qb;
    if (s1 > gSLo && s1 < gSHi) cuts[ncut++] = s1;
  }
  cuts[ncut] = gSHi;
  vec3 light = vec3(0.0);
  for (int k = 0; k < ncut; ++k) {
    float lo = cuts[k], hi = cuts[k + 1];
    float flo = preimageCubic(a, lo), fhi = preimageCubic(a, hi);
    // (lo, hi]: a root on a cut belongs to the part before it (counted once).
    if (!(flo * fhi < 0.0 || fhi == 0.0) || !(hi > lo)) continue;
    for (int it = 0; it < 40; ++it) {
      float mid = 0.5 * (lo + hi), fm = preimageCubic(a, mid);
      if ((fm <= 0.0) == (flo <= 0.0)) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
      }
    }
    float s = 0.5 * (lo + hi);
    vec3 p0 = gA[0] + s * gT[0], e1 = gA[1] + s * gT[1] - p0, e2 = gA[2] + s * gT[2] - p0, d = y - p0;
    vec3 nn = cross(e1, e2);
    float nn2 = dot(nn, nn);
    if (!(nn2 > 0.0)) continue;
    float w1 = dot(cross(d, e2), nn) / nn2, w2 = dot(cross(e1, d), nn) / nn2;
    const float tol = 1e-4;
    if (w1 < -tol || w2 < -tol || w1 + w2 > 1.0 + tol) continue;
    light += hostSurface ? beamIrradianceAt(vec3(w1, w2, s), lambda) : receiverRadianceAt(vec3(w1, w2, s), lambda, n, albedo, id);
  }
  return light;
}

void main() {
#ifdef LIGHTSHAFTS_VARIANT_IRRADIANCE
  outIrradiance = vec4(0.0);
#endif
  if (kShading == kShadingTrivial) {
    outColor = vec4(1e-6, 1e-6, 1e-6, 0.0);
    return;
  }
  setUpPiece();
  intersectPiece();
  float lIn;
  vec3 cIn;
  segmentStart(lIn, cIn);
  float lOut = gOutL;
  vec3 cOut = gOutC;
  if (!(lOut > lIn)) {
    lOut = gOut2L;
    cOut = gOut2C;
  }
  // The ray ends at the max render distance, at the host's geometry, on the floor or on an object
  // (lambda is the view depth). Where a receiver (the floor, an object) ends it inside this piece,
  // the piece's beam lights the receiver there.
  float lfloor = kHasReceivers ? floorViewDepthAt(gDir, pUp.w, pSunScatter.w) : 3.0e38;
  vec3 nObject;
  uint object;
  float lobject = kHasObjects ? objectsAlong(vec3(frame.eye), gDir, nObject, object) : 3.0e38;
  float lreceiver = min(lfloor, lobject);
  float lhost = hostViewDepth(gl_FragCoord.xy);
  float lend = min(min(pE2.w / gRayScale, lhost), lreceiver);
  bool crossed = lIn < lend && lOut > lIn && lOut < 1.0e38;
  vec3 radiance = vec3(0.0), receiverLight = vec3(0.0), hostLight = vec3(0.0);
  if (crossed && kShading == kShadingFull) {
    bool onReceiver = false, onHost = false;
    LIGHTSHAFTS_RARELY(lOut > lend) {  // the ray ends in this piece
      cOut = coordsOnRay(lend, mix(cIn, cOut, (lend - lIn) / (lOut - lIn)));
      lOut = lend;
      onReceiver = kHasReceivers && lend == lreceiver;
      onHost = lend == lhost && lhost < lreceiver;
    }
    radiance = litIntegral(lIn, cIn, lOut, cOut);
    LIGHTSHAFTS_RARELY(kHasReceivers && onReceiver) {  // a receiver shows the beam's irradiance directly: converge its coordinates there
      vec3 C = cOut;
      if (!gAffine) {
        invertVolumePoint(gA, gT, lOut * gDir, C, kFloorNewtonSteps);
        if (!plausible(C, kCoordsTolerance)) C = cOut;
      }
      bool floorEnd = lfloor <= lobject;
      receiverLight = receiverRadianceAt(C, lOut, floorEnd ? vec3(0.0, 0.0, 1.0) : nObject,
                                         floorEnd ? frame.floorAlbedo : frame.objectAlbedo[object].rgb, floorEnd ? kNoObject : object);
    }
#ifdef LIGHTSHAFTS_VARIANT_IRRADIANCE
    LIGHTSHAFTS_RARELY(onHost) {  // the host's surface: the beam's irradiance there, for its own lighting
      vec3 C = cOut;
      if (!gAffine) {
        invertVolumePoint(gA, gT, lOut * gDir, C, kFloorNewtonSteps);
        if (!plausible(C, kCoordsTolerance)) C = cOut;
      }
      hostLight = beamIrradianceAt(C, lOut);
    }
#endif
  }
  radiance += receiverLight;
  // A folded piece: the in-scattered light of every preimage, integrated over s (foldedLight),
  // instead of the one segment's, and its receiver's light from every preimage of the ray's end.
  LIGHTSHAFTS_RARELY(kRarePieces && (pFlags.x & kFlagFolded) != 0u) {
    setUpFold();
    // The eye bounds the range where the segment starts at it (lIn = 0; else cIn is a hit's).
    float sa = max(lIn == 0.0 ? min(gHitSLo, cIn.z) : gHitSLo, gSLo), sb = min(lIn == 0.0 ? max(gHitSHi, cIn.z) : gHitSHi, gSHi);
    float inset = 1e-5 * (sb - sa);  // the ends are boundaries: sample just inside them
    sa += inset;
    sb -= inset;
    bool anyInside;
    // Its receiver: every preimage of the ray's end, wherever the hits put the segment (they do not
    // bound a folded piece).
    if (kHasReceivers) {
      bool floorEnd = lfloor <= lobject;
      receiverLight = lend == lreceiver && lreceiver < 1.0e38
                          ? foldedEndLight(lreceiver, false, floorEnd ? vec3(0.0, 0.0, 1.0) : nObject,
                                           floorEnd ? frame.floorAlbedo : frame.objectAlbedo[object].rgb, floorEnd ? kNoObject : object)
                          : vec3(0.0);
    }
#ifdef LIGHTSHAFTS_VARIANT_IRRADIANCE
    hostLight = lend == lhost && lhost < lreceiver ? foldedEndLight(lhost, true, vec3(0.0), vec3(0.0), kNoObject) : vec3(0.0);
#endif
    radiance = foldedLight(sa, sb, lend, anyInside) + receiverLight;
    crossed = anyInside || any(greaterThan(receiverLight, vec3(0.0))) || any(greaterThan(hostLight, vec3(0.0)));
  }
#ifdef LIGHTSHAFTS_VARIANT_IRRADIANCE
  outIrradiance = vec4(kShading == kShadingFull ? hostLight : vec3(0.0), 0.0);
#endif
  if (kShading == kShadingCount) {
    outColor = vec4(crossed ? 1.0 : 0.0, 1.0, 0.0, 0.0);
    return;
  }
  if (!crossed) discard;
  outColor = vec4(radiance, 0.0);
}
