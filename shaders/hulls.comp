#version 460
// Decomposition pass for render.decomposition = "volumes" (the default; the paper's form): one
// invocation per illumination volume.
//
// The visible part of a volume (its s-range trimmed to the view frustum, as for the tetrahedra) is
// cut along the rays only where its cross-section inverts (caustic foci): each piece between foci
// is one sub-volume, bounded by two caps (the cross-sections at s0 and s1) and three ruled side
// faces (bilinear patches between neighbouring refraction vectors). Every point of the piece is a
// convex combination of its six corners, so the convex hull of the corners' projections covers the
// piece's projection; where corners lie behind the near plane, the points where the corners'
// connecting segments cross it take their place (the hull of the clipped corner set still contains
// the piece's part in front of the plane). The hull, clipped to the screen, is written as one
// triangle fan: each pixel the piece covers shades exactly one fragment for it, and the fragment
// (shaders/volumes.frag) finds its ray's exact entry and exit against the piece's true faces.
//
// Run twice like decompose.comp: the count pass stores each volume's triangle count, scan.comp turns
// counts into offsets, the emit pass writes the triangles at those offsets (bit-for-bit
// reproducible images).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "volume_view.glsl"

layout(local_size_x = LIGHTSHAFTS_DECOMPOSE_GROUP_SIZE) in;
layout(constant_id = kSpecEmit) const bool kEmit = false;

layout(std430, set = 0, binding = kBindingSurface) readonly buffer SurfaceBuf { SurfaceVertexGpu sv[]; };
layout(std430, set = 0, binding = kBindingCounts) buffer CountsBuf { uint counts[]; };
layout(std430, set = 0, binding = kBindingVertices) writeonly buffer VertexBuf { HullVertexGpu outVerts[]; };
layout(push_constant) uniform BatchBlock { BatchPush batch; };

#include "volume_range.glsl"

const int kMaxPoints = 15;  // 6 corners + at most 9 corner pairs straddling the near plane
const int kMaxHull = kMaxPoints + 4;  // after clipping to the screen rectangle

float cross2(vec2 o, vec2 a, vec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

// Convex hull (Andrew's monotone chain), counter-clockwise, of pts[0..n). Returns its size.
int convexHull(inout vec2 pts[kMaxPoints], int n, out vec2 hull[kMaxHull]) {
  for (int i = 1; i < n; ++i) {  // insertion sort by (x, y)
    vec2 p = pts[i];
    int k = i - 1;
    while (k >= 0 && (pts[k].x > p.x || (pts[k].x == p.x && pts[k].y > p.y))) {
      pts[k + 1] = pts[k];
      --k;
    }
    pts[k + 1] = p;
  }
  vec2 chain[2 * kMaxPoints];
  int m = 0;
  for (int i = 0; i < n; ++i) {  // lower hull
    while (m >= 2 && cross2(chain[m - 2], chain[m - 1], pts[i]) <= 0.0) --m;
    chain[m++] = pts[i];
  }
  int lower = m + 1;
  for (int i = n - 2; i >= 0; --i) {  // upper hull
    while (m >= lower && cross2(chain[m - 2], chain[m - 1], pts[i]) <= 0.0) --m;
    chain[m++] = pts[i];
  }
  m = max(m - 1, 0);  // the last point repeats the first
  for (int i = 0; i < m && i < kMaxHull; ++i) hull[i] = chain[i];
  return min(m, kMaxHull);
}

// Clips a counter-clockwise convex polygon to the half-plane dot(e.xy, q) <= e.z.
int clipHalfPlane(inout vec2 poly[kMaxHull], int n, vec3 e) {
  vec2 outp[kMaxHull];
  int m = 0;
  for (int i = 0; i < n; ++i) {
    vec2 p = poly[i], q = poly[(i + 1) % n];
    float dp = e.z - dot(e.xy, p), dq = e.z - dot(e.xy, q);
    if (dp >= 0.0 && m < kMaxHull) outp[m++] = p;
    if ((dp >= 0.0) != (dq >= 0.0) && m < kMaxHull) outp[m++] = p + (q - p) * (dp / (dp - dq));
  }
  for (int i = 0; i < m; ++i) poly[i] = outp[i];
  return m;
}

// The screen polygon (tangent-plane coordinates q = xy / z) covering the piece [s0, s1].
int pieceHull(vec3 S[3], vec3 t[3], float s0, float s1, out vec2 hull[kMaxHull]) {
  vec3 V[6];
  for (int k = 0; k < 3; ++k) {
    V[k] = toView(S[k] + s0 * t[k]);
    V[k + 3] = toView(S[k] + s1 * t[k]);
  }
  float zn = frame.nearPlane;
  vec2 pts[kMaxPoints];
  int n = 0;
  for (int i = 0; i < 6; ++i)
    if (V[i].z >= zn) pts[n++] = V[i].xy / V[i].z;
  if (n < 6) {
    for (int i = 0; i < 6; ++i) {
      for (int j = i + 1; j < 6; ++j) {
        if ((V[i].z >= zn) == (V[j].z >= zn) || n >= kMaxPoints) continue;
        vec3 p = mix(V[i], V[j], (zn - V[i].z) / (V[j].z - V[i].z));
        pts[n++] = p.xy / zn;
      }
    }
  }
  if (n < 3) return 0;
  int m = convexHull(pts, n, hull);
  float gx = kHullGuard * frame.tanHalfFovX, gy = kHullGuard * frame.tanHalfFovY;
  for (int e = 0; e < 4 + int(frame.opaqueZero); ++e)  // one copy of the clip (compile time)
    m = clipHalfPlane(hull, m, e == 0 ? vec3(1.0, 0.0, gx) : e == 1 ? vec3(-1.0, 0.0, gx) : e == 2 ? vec3(0.0, 1.0, gy) : vec3(0.0, -1.0, gy));
  if (m < 3) return 0;
  float area = 0.0;
  for (int i = 1; i + 1 < m; ++i) area += cross2(hull[0], hull[i], hull[i + 1]);
  float pixel = 4.0 * frame.tanHalfFovX * frame.tanHalfFovY * frame.invViewport.x * frame.invViewport.y;
  return 0.5 * area > kMinHullPixels * pixel ? m : 0;
}

// Narrows [sLo, sHi] to the part of the volume within `reach` of the eye (view rays end at the
// max render distance): each cross-section lies within its largest edge of each of its vertices,
// so it meets the ball only where some vertex ray is within reach + that edge.
void trimToDistance(vec3 S[3], vec3 t[3], float reach, inout float sLo, inout float sHi) {
  float diameter = 0.0;
  for (int k = 0; k < 3; ++k) {
    int j = (k + 1) % 3;
    diameter = max(diameter, max(distance(S[k] + sLo * t[k], S[j] + sLo * t[j]), distance(S[k] + sHi * t[k], S[j] + sHi * t[j])));
  }
  float r = reach + diameter;
  float lo = 3.0e38, hi = -3.0e38;
  for (int k = 0; k < 3; ++k) {
    vec3 a = S[k] - frame.eye;
    float b = dot(a, t[k]) / dot(t[k], t[k]);
    float disc = b * b - (dot(a, a) - r * r) / dot(t[k], t[k]);
    if (disc < 0.0) continue;
    float q = sqrt(disc);
    lo = min(lo, -b - q);
    hi = max(hi, -b + q);
  }
  sLo = max(sLo, lo);
  sHi = min(sHi, hi);
}

// kFlagEyeEntry / kFlagEyeNear: the eye inside the piece [s0, s1], or on its boundary.
uint eyeFlags(vec3 S[3], vec3 t[3], float s0, float s1) {
  vec3 A[3] = vec3[3](S[0] - frame.eye, S[1] - frame.eye, S[2] - frame.eye);
  vec3 eyeC;
  for (int k = 0; k < 2 + int(frame.opaqueZero); ++k)  // one copy of pieceContains (compile time)
    if (pieceContains(A, t, s0, s1, vec3(0.0), k == 0 ? kEyeInsideMargin : -kEyeNearMargin, eyeC))
      return k == 0 ? kFlagEyeEntry : kFlagEyeNear;
  return 0u;
}

// kFlagFolded (render.fold_preimages): the piece [s0, s1] folds. det dx/dC = N(s) . t(w) is
// linear in the barycentric weights w; splitLevels cut at every corner's root, so within the
// piece each corner's sign is constant, and the piece folds where the corners' signs differ (at
// its middle).
uint foldFlag(vec3 S[3], vec3 t[3], float s0, float s1) {
  if (frame.foldPreimages == 0u) return 0u;
  float s = 0.5 * (s0 + s1);
  vec3 N = cross(S[1] - S[0] + s * (t[1] - t[0]), S[2] - S[0] + s * (t[2] - t[0]));
  float d0 = dot(N, t[0]), d1 = dot(N, t[1]), d2 = dot(N, t[2]);
  bool positive = d0 > 0.0 || d1 > 0.0 || d2 > 0.0, negative = d0 < 0.0 || d1 < 0.0 || d2 < 0.0;
  return positive && negative ? kFlagFolded : 0u;
}

void writeHullVertex(uint index, vec2 ndc, vec2 sRange, uint volume, uint flags) {
  HullVertexGpu hv;
  hv.ndc = ndc;
  hv.sRange = sRange;
  hv.volume = volume;
  hv.flags = flags;
  hv.pad0 = 0u;
  hv.pad1 = 0u;
  outVerts[index] = hv;
}

void main() {
  uint volume = gl_GlobalInvocationID.x;
  if (volume >= frame.volumeCount) return;
  uint cursor = kEmit ? counts[volume] : 0u;
  uint limit = kEmit ? min(counts[volume + 1u], batch.windowEnd) : 0u;
  if (kEmit && (limit <= cursor || counts[volume + 1u] <= batch.windowBegin)) return;  // not in this batch

  vec3 S[3], t[3];
  float sLo, sHi;
  bool keep = litRangeInView(volume, S, t, sLo, sHi);
  if (keep) {
    trimToDistance(S, t, frame.maxDistance, sLo, sHi);
    keep = sLo < sHi;
  }
  if (keep) {
    float levels[8];
    vec3 dpoly;
    int numLevels = splitLevels(S, t, sLo, sHi, true, levels, dpoly);
    // One hull per piece; a loop bound the compiler cannot see keeps one copy of pieceHull.
    for (int L = 0; L + 1 < numLevels + int(frame.opaqueZero); ++L) {
      float s0 = levels[L], s1 = levels[L + 1];
      vec2 hull[kMaxHull];
      int m = pieceHull(S, t, s0, s1, hull);
      uint flags = kEmit && m >= 3 ? eyeFlags(S, t, s0, s1) | foldFlag(S, t, s0, s1) : 0u;
      for (int k = 0; k + 2 < m; ++k) {  // the hull as a fan of triangles
        uint slot = cursor + uint(k);
        if (!kEmit || slot >= limit || slot < batch.windowBegin) continue;
        vec2 corner[3] = vec2[3](hull[0], hull[k + 1], hull[k + 2]);
        for (uint i = 0u; i < 3u; ++i)
          writeHullVertex((slot - batch.windowBegin) * 3u + i,
                          vec2(corner[i].x / frame.tanHalfFovX, -corner[i].y / frame.tanHalfFovY), vec2(s0, s1), volume, flags);
      }
      cursor += uint(max(m - 2, 0));
    }
  }
  if (!kEmit) {
    counts[volume] = cursor;
  } else {
    // Slots the count pass reserved but this pass did not fill become empty triangles.
    for (uint slot = max(cursor, batch.windowBegin); slot < limit; ++slot)
      for (uint i = 0u; i < 3u; ++i) writeHullVertex((slot - batch.windowBegin) * 3u + i, vec2(-2.0), vec2(0.0), volume, 0u);
  }
}
