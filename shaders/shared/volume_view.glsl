// Shared by the decomposition passes (decompose.comp: tetrahedra, hulls.comp: whole volumes): view
// space, culling against the frustum, the visible s-range of a volume and its split points at
// caustic foci. Include after common.glsl.
#ifndef LIGHTSHAFTS_VOLUME_VIEW_GLSL
#define LIGHTSHAFTS_VOLUME_VIEW_GLSL

vec3 toView(vec3 x) {
  vec3 d = x - frame.eye;
  return vec3(dot(frame.right, d), dot(frame.up, d), dot(frame.forward, d));
}

bool outsideFrustum(vec3 pts[6]) {
  float tx = frame.tanHalfFovX * kCullGuard, ty = frame.tanHalfFovY * kCullGuard;
  bool r = true, l = true, u = true, d = true, n = true;
  for (int i = 0; i < 6; ++i) {
    vec3 p = toView(pts[i]);
    r = r && p.x > tx * p.z;
    l = l && -p.x > tx * p.z;
    u = u && p.y > ty * p.z;
    d = d && -p.y > ty * p.z;
    n = n && p.z < frame.nearPlane;
  }
  return r || l || u || d || n;
}

// Narrows [sLo, sHi] to the part of the volume that can be seen: for each half-space of the view
// frustum (near plane and sides) the cross-section Delta(s) meets it iff one of its vertices does,
// and each vertex's signed distance is affine in s, so every plane allows a half-line of s (or
// all, or nothing); their intersection bounds the visible piece. Conservative: a cross-section
// meeting every half-space need not meet the frustum, but nothing visible is cut.
void trimToView(vec3 S[3], vec3 t[3], inout float sLo, inout float sHi) {
  float tx = kTrimGuard * frame.tanHalfFovX, ty = kTrimGuard * frame.tanHalfFovY;
  for (int pl = 0; pl < 5; ++pl) {
    // inward plane in view space: dot(n, x) + w >= 0
    vec4 P = pl == 0 ? vec4(0.0, 0.0, 1.0, -frame.nearPlane)
           : pl == 1 ? vec4(-1.0, 0.0, tx, 0.0)
           : pl == 2 ? vec4(1.0, 0.0, tx, 0.0)
           : pl == 3 ? vec4(0.0, -1.0, ty, 0.0)
                     : vec4(0.0, 1.0, ty, 0.0);
    float lower = 1e30, upper = -1e30;
    bool all = false;
    for (int k = 0; k < 3; ++k) {
      float a = dot(P.xyz, toView(S[k])) + P.w;
      vec3 dv = vec3(dot(frame.right, t[k]), dot(frame.up, t[k]), dot(frame.forward, t[k]));
      float b = dot(P.xyz, dv);
      if (b > 0.0) lower = min(lower, -a / b);
      else if (b < 0.0) upper = max(upper, -a / b);
      else if (a >= 0.0) all = true;
    }
    if (all || (upper >= lower)) continue;  // the union of the half-lines is everything
    if (lower < 1e30 && upper > -1e30) continue;  // two disjoint pieces: keep the hull (all)
    if (lower < 1e30) sLo = max(sLo, lower);
    else if (upper > -1e30) sHi = min(sHi, upper);
    else { sHi = sLo; return; }  // no vertex ever inside this half-space
  }
}

// Split points of [sLo, sHi] (levels[0] = sLo, ..., levels[n-1] = sHi): where the cross-section
// seen along the mean beam direction inverts (render.split_foci), i.e. the roots of
// D(s) = dpoly.x + dpoly.y s + dpoly.z s^2 inside the range, and with `cornerRoots` (the volume
// hulls; the tetrahedra keep the 2002 split) where it inverts along each corner's ray too.
// Returns the number of levels.
int splitLevels(vec3 S[3], vec3 t[3], float sLo, float sHi, bool cornerRoots, out float levels[8], out vec3 dpoly) {
  int numLevels = 0;
  levels[numLevels++] = sLo;
  vec3 tb = normalize(t[0] + t[1] + t[2]);
  vec3 e1 = S[1] - S[0], e2 = S[2] - S[0], d1 = t[1] - t[0], d2 = t[2] - t[0];
  float c0 = dot(cross(e1, e2), tb);
  float c1 = dot(cross(e1, d2) + cross(d1, e2), tb);
  float c2 = dot(cross(d1, d2), tb);
  dpoly = vec3(c0, c1, c2);
  if (frame.splitFoci != 0u) {
    // Where the cross-section seen along the mean beam inverts, and where it does along each
    // corner's own ray: det dx/dC = N(s) . t(w) is linear in the barycentric weights w, so between
    // consecutive roots of N(s) . t_k (k = 0, 1, 2) it keeps one sign over the whole cross-section
    // and the piece is one-to-one; only the thin slabs between one corner's root and another's
    // are folded.
    vec3 n0 = cross(e1, e2), n1 = cross(e1, d2) + cross(d1, e2), n2 = cross(d1, d2);
    float margin = kFocusMargin * (sHi - sLo);
    for (int dir = 0; dir < (cornerRoots ? 4 : 1) + int(frame.opaqueZero); ++dir) {  // a bound the compiler cannot see: one copy
      vec3 tt = dir == 0 ? tb : dir == 1 ? t[0] : dir == 2 ? t[1] : t[2];
      float a0 = dot(n0, tt), a1 = dot(n1, tt), a2 = dot(n2, tt);
      float r0 = 3.0e38, r1 = 3.0e38;
      if (abs(a2) > kLinearTolerance * max(abs(a1), abs(a0))) {
        float disc = a1 * a1 - 4.0 * a2 * a0;
        if (disc > 0.0) {
          float qq = -0.5 * (a1 + (a1 >= 0.0 ? 1.0 : -1.0) * sqrt(disc));
          r0 = qq / a2;
          r1 = qq != 0.0 ? a0 / qq : 3.0e38;
        }
      } else if (a1 != 0.0) {
        r0 = -a0 / a1;
      }
      if (r0 > sLo + margin && r0 < sHi - margin && numLevels < 7) levels[numLevels++] = r0;
      if (r1 > sLo + margin && r1 < sHi - margin && numLevels < 7) levels[numLevels++] = r1;
    }
    for (int i = 2; i < numLevels; ++i) {  // insertion sort of the split points
      float x = levels[i];
      int k = i - 1;
      while (k >= 1 && levels[k] > x) {
        levels[k + 1] = levels[k];
        --k;
      }
      levels[k + 1] = x;
    }
  }
  levels[numLevels++] = sHi;
  return numLevels;
}

// Newton's method on x(C) = x for the volume coordinates C = (w1, w2, s) of a point, where corner
// k of the cross-section at s is A[k] + s T[k]. Returns the length of the last residual.
float invertVolumePoint(vec3 A[3], vec3 T[3], vec3 x, inout vec3 C, int iterations) {
  float residual = 1e30;
  for (int it = 0; it < iterations; ++it) {
    vec3 p0 = A[0] + C.z * T[0], p1 = A[1] + C.z * T[1], p2 = A[2] + C.z * T[2];
    vec3 r = p0 + C.x * (p1 - p0) + C.y * (p2 - p0) - x;
    residual = length(r);
    vec3 tw = (1.0 - C.x - C.y) * T[0] + C.x * T[1] + C.y * T[2];
    mat3 J = mat3(p1 - p0, p2 - p0, tw);
    if (!(abs(determinant(J)) > 0.0)) break;
    C -= inverse(J) * r;
  }
  return residual;
}

// Whether point x lies inside the piece [s0, s1] of the volume with corners A[k] + s T[k] (the
// piece holds no focus, so the map C -> x is one-to-one there and a converged Newton solution in
// range is the only one), by more than `margin` of its coordinates (a negative margin: within
// -margin outside). Also returns the point's coordinates.
bool pieceContains(vec3 A[3], vec3 T[3], float s0, float s1, vec3 x, float margin, out vec3 C) {
  vec3 lo = min(min(A[0], A[1]), A[2]) + min(min(min(s0 * T[0], s1 * T[0]), min(s0 * T[1], s1 * T[1])), min(s0 * T[2], s1 * T[2]));
  vec3 hi = max(max(A[0], A[1]), A[2]) + max(max(max(s0 * T[0], s1 * T[0]), max(s0 * T[1], s1 * T[1])), max(s0 * T[2], s1 * T[2]));
  C = vec3(0.0);
  float size = max(max(distance(A[0], A[1]), distance(A[1], A[2])), distance(A[0], A[2])) + (s1 - s0);
  float pad = max(-margin, 0.0) * size;
  if (any(lessThan(x, lo - pad)) || any(greaterThan(x, hi + pad))) return false;
  // Guess: the point of the mean ray nearest to x, then x's barycentric coordinates in the
  // cross-section there.
  vec3 tm = (T[0] + T[1] + T[2]) / 3.0, am = (A[0] + A[1] + A[2]) / 3.0;
  float s = clamp(dot(x - am, tm) / dot(tm, tm), s0, s1);
  vec3 p0 = A[0] + s * T[0], e1 = A[1] + s * T[1] - p0, e2 = A[2] + s * T[2] - p0, q = x - p0;
  float d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2), det = d11 * d22 - d12 * d12;
  C = det > 0.0 ? vec3((d22 * dot(q, e1) - d12 * dot(q, e2)) / det, (d11 * dot(q, e2) - d12 * dot(q, e1)) / det, s)
                : vec3(1.0 / 3.0, 1.0 / 3.0, s);
  float residual = invertVolumePoint(A, T, x, C, 12);
  float m = margin, ms = margin * (s1 - s0);
  return residual <= 1e-4 * size && C.x > m && C.y > m && C.x + C.y < 1.0 - m && C.z > s0 + ms && C.z < s1 - ms;
}

layout(std430, set = 0, binding = kBindingLodVolumes) readonly buffer LodVolumeBuf { LodVolumeGpu lodVolumes[]; };

// The three surface vertices of volume v: the level of detail's triangle, or two triangles per
// grid cell.
uvec3 volumeVertices(uint v) {
  if (frame.lodIndexed != 0u) return uvec3(lodVolumes[v].v0, lodVolumes[v].v1, lodVolumes[v].v2);
  uint n = frame.gridN;
  uint cell = v / 2u, i = cell % (n - 1u), j = cell / (n - 1u);
  uint a = j * n + i;
  return (v % 2u) == 0u ? uvec3(a, a + 1u, a + n + 1u) : uvec3(a, a + n, a + n + 1u);
}

#endif
