#version 460
// Decomposition pass (the proposed method): one invocation per illumination volume.
//
// A volume (the prism swept by a surface triangle's refraction vectors, truncated at s_max) is cut
// along the rays where its cross-section inverts (caustic foci) and into at least `segments` pieces
// (more where the rays spread or the cross-section changes beyond render.shape_tolerance /
// focus_tolerance), each piece into three tetrahedra (diagonals chosen by global vertex order, so neighbouring volumes
// share their side faces exactly). Each tetrahedron is clipped at the near plane and split on
// screen into the regions where its (entry face, exit face) pair is constant: the intersections of
// each front face's projection with each back face's projection. Every region is written as a fan
// of triangles whose vertices carry the entry and exit points of their view ray in homogeneous
// form (C mu, mu), C = volume coordinates (w1, w2, s), mu = 1/lambda; both are affine in screen
// space, so noperspective interpolation reproduces them exactly per fragment.
//
// Run twice: the count pass (kEmit = false) stores each volume's triangle count; scan.comp turns the
// counts into offsets; the emit pass writes the triangles at those offsets. The output order is
// therefore independent of scheduling and the additive image is bit-for-bit reproducible.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "volume_view.glsl"

layout(local_size_x = LIGHTSHAFTS_DECOMPOSE_GROUP_SIZE) in;
layout(constant_id = kSpecEmit) const bool kEmit = false;

layout(std430, set = 0, binding = kBindingSurface) readonly buffer SurfaceBuf { SurfaceVertexGpu sv[]; };
layout(std430, set = 0, binding = kBindingCounts) buffer CountsBuf { uint counts[]; };
layout(std430, set = 0, binding = kBindingVertices) writeonly buffer VertexBuf { ShaftVertexGpu outVerts[]; };
layout(push_constant) uniform BatchBlock { BatchPush batch; };

#include "volume_range.glsl"

// Automatic splitting along the rays (see main): the tolerance on the spread of the refraction
// vectors over one piece relative to the triangle's size, and a cap on pieces per interval.
// (render.shape_tolerance and render.focus_tolerance arrive in frame.shapeTolerance and frame.focusTolerance)
const uint kMaxAutoPieces = 48u;

uint gVolume;
uint gCursor;  // triangles counted (count pass) or next triangle slot (emit pass)
uint gLimit;   // emit pass: end of this volume's slots (the count pass's count may differ from the
              // emit pass's in borderline rounding, since the two are compiled separately)


// ---- per tetrahedron state ----------------------------------------------------------------------
const int kMaxFaces = 5;
const int kMaxFaceVerts = 9;
vec3 faceVerts[kMaxFaces][kMaxFaceVerts];
int faceCount[kMaxFaces];
vec3 faceNormal[kMaxFaces];
float facePlane[kMaxFaces];  // dot(n, x) = d on the face (view space)
bool faceIsCap[kMaxFaces];
int numFaces;
vec3 tetP0;   // affine map of volume coordinates: C(x) = tetC0 + tetG (x - tetP0)
vec3 tetC0;
mat3 tetG;

float faceScale[kMaxFaces];

// Regions smaller than kMinRegionPixels of a pixel are dropped: they are slivers of rounding (faces
// sharing an edge, faces seen edge-on) and would hold no pixel centre anyway in all but rare cases.
float pixelArea() { return 4.0 * frame.tanHalfFovX * frame.tanHalfFovY * frame.invViewport.x * frame.invViewport.y; }

vec3 coordAt(vec3 x) { return tetC0 + tetG * (x - tetP0); }

const int kMaxPoly = 18;

void emitVertex(uint slot, vec2 q, int front, int back, bool eyeEntry) {
  vec3 dir = vec3(q, 1.0);
  ShaftVertexGpu v;
  if (eyeEntry) {
    v.entry = vec4(coordAt(vec3(0.0)), 1.0);
  } else {
    float lin = facePlane[front] / dot(faceNormal[front], dir);
    v.entry = vec4(coordAt(lin * dir) / lin, 1.0 / lin);
  }
  float lout = facePlane[back] / dot(faceNormal[back], dir);
  v.exit = vec4(coordAt(lout * dir) / lout, 1.0 / lout);
  v.ndc = vec2(q.x / frame.tanHalfFovX, -q.y / frame.tanHalfFovY);
  v.volume = gVolume;
  v.flags = eyeEntry ? kFlagEyeEntry : 0u;
  outVerts[slot - 3u * batch.windowBegin] = v;
}

float signedArea(vec2 poly[kMaxPoly], int n) {
  float a = 0.0;
  for (int i = 0; i < n; ++i) {
    vec2 p = poly[i], q = poly[(i + 1) % n];
    a += p.x * q.y - p.y * q.x;
  }
  return 0.5 * a;
}

// Projects face f to the screen's tangent plane (q = xy / z), counter-clockwise.
int projectFace(int f, out vec2 poly[kMaxPoly]) {
  int n = faceCount[f];
  for (int i = 0; i < n; ++i) poly[i] = faceVerts[f][i].xy / faceVerts[f][i].z;
  if (signedArea(poly, n) < 0.0) {
    for (int i = 0; i < n / 2; ++i) {
      vec2 t = poly[i];
      poly[i] = poly[n - 1 - i];
      poly[n - 1 - i] = t;
    }
  }
  return n;
}

// Clips convex polygon `subject` by convex counter-clockwise polygon `clip` (Sutherland-Hodgman).
int clipConvex(vec2 subject[kMaxPoly], int ns, vec2 clip[kMaxPoly], int nc, out vec2 result[kMaxPoly]) {
  vec2 cur[kMaxPoly];
  int n = ns;
  for (int i = 0; i < ns; ++i) cur[i] = subject[i];
  for (int e = 0; e < nc && n > 0; ++e) {
    vec2 a = clip[e], b = clip[(e + 1) % nc];
    vec2 edge = b - a;
    vec2 next[kMaxPoly];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      vec2 p = cur[i], q = cur[(i + 1) % n];
      float dp = edge.x * (p.y - a.y) - edge.y * (p.x - a.x);
      float dq = edge.x * (q.y - a.y) - edge.y * (q.x - a.x);
      bool pin = dp >= 0.0, qin = dq >= 0.0;
      if (pin && m < kMaxPoly) next[m++] = p;
      if (pin != qin && m < kMaxPoly) next[m++] = p + (q - p) * (dp / (dp - dq));
    }
    n = m;
    for (int i = 0; i < n; ++i) cur[i] = next[i];
  }
  for (int i = 0; i < n; ++i) result[i] = cur[i];
  return n;
}

// Drops vertices that coincide with their predecessor (clipping along shared edges produces
// them), so regions fan into fewer triangles. Collinear vertices stay: removing them by a
// distance tolerance can cut real corners, and they only add empty triangles.
int simplifyPolygon(inout vec2 poly[kMaxPoly], int n, float scale) {
  float tol = kPolygonMergeTolerance * scale;
  vec2 outp[kMaxPoly];
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (m == 0 || distance(poly[i], outp[m - 1]) > tol) outp[m++] = poly[i];
  }
  if (m > 1 && distance(outp[m - 1], outp[0]) <= tol) --m;
  for (int i = 0; i < m; ++i) poly[i] = outp[i];
  return m;
}

// Half-spaces dot(p.xyz, x) + p.w >= 0 in view space: 0 near plane, 1-4 the frustum's sides
// widened by the guard band kTetClipGuard.
vec4 clipPlane(int i) {
  float gx = kTetClipGuard * frame.tanHalfFovX, gy = kTetClipGuard * frame.tanHalfFovY;
  if (i == 0) return vec4(0.0, 0.0, 1.0, -frame.nearPlane);
  if (i == 1) return vec4(-1.0, 0.0, gx, 0.0);
  if (i == 2) return vec4(1.0, 0.0, gx, 0.0);
  if (i == 3) return vec4(0.0, -1.0, gy, 0.0);
  return vec4(0.0, 1.0, gy, 0.0);
}

int clipPolyPlane(inout vec3 poly[kMaxFaceVerts], int n, vec4 plane) {
  vec3 outp[kMaxFaceVerts];
  int m = 0;
  for (int i = 0; i < n; ++i) {
    vec3 p = poly[i], q = poly[(i + 1) % n];
    float dp = dot(plane.xyz, p) + plane.w, dq = dot(plane.xyz, q) + plane.w;
    if (dp >= 0.0 && m < kMaxFaceVerts) outp[m++] = p;
    if ((dp >= 0.0) != (dq >= 0.0) && m < kMaxFaceVerts) outp[m++] = mix(p, q, dp / (dp - dq));
  }
  for (int i = 0; i < m; ++i) poly[i] = outp[i];
  return m;
}

float orient2(vec2 a, vec2 b, vec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

// Emits the screen triangle (apex, qu, qv) whose rays cross the two faces that contain the
// tetrahedron's edge (u, v): the faces opposite the other two vertices r and s.
void emitRegion(vec2 apex, vec2 qu, vec2 qv, int r, int s) {
  float dr = facePlane[r], ds = facePlane[s];
  int front, back;
  if (dr < 0.0 && ds > 0.0) {
    front = r;
    back = s;
  } else if (ds < 0.0 && dr > 0.0) {
    front = s;
    back = r;
  } else {
    return;  // both faces edge-on or on one side: the region has no thickness
  }
  if (!(0.5 * abs(orient2(apex, qu, qv)) > kMinRegionPixels * pixelArea())) return;
  if (kEmit && gCursor >= batch.windowBegin && gCursor < gLimit) {
    vec2 corner[3] = vec2[3](apex, qu, qv);
    for (uint i = 0u; i < 3u + frame.opaqueZero; ++i) emitVertex(gCursor * 3u + i, corner[i], front, back, false);
  }
  gCursor += 1u;
}

// The common case, a tetrahedron entirely beyond the near plane: its projection is split
// directly by the Shirley-Tuchman classification. Class 1, one vertex m projects inside the
// triangle of the others: three regions (m, a, b). Class 2, two opposite edges (a, b) and (c, d)
// cross at x: four regions (x, a, c), (x, c, b), (x, b, d), (x, d, a). Each region's rays enter
// and leave through the two faces that share its outer edge. This is the paper's split at the
// crossings of the projected refraction vectors, without any polygon clipping.
void processTetProjected(vec3 V[4]) {
  vec2 q[4];
  for (int i = 0; i < 4; ++i) q[i] = V[i].xy / V[i].z;
  const ivec3 kFace[4] = ivec3[4](ivec3(1, 2, 3), ivec3(0, 3, 2), ivec3(0, 1, 3), ivec3(0, 2, 1));
  for (int f = 0; f < 4; ++f) {
    vec3 a = V[kFace[f].x], b = V[kFace[f].y], c = V[kFace[f].z];
    vec3 n = normalize(cross(b - a, c - a));
    if (dot(n, V[f] - a) > 0.0) n = -n;
    faceNormal[f] = n;
    facePlane[f] = dot(n, a);
  }
  vec2 lo = min(min(q[0], q[1]), min(q[2], q[3])), hi = max(max(q[0], q[1]), max(q[2], q[3]));
  faceScale[0] = max(hi.x - lo.x, hi.y - lo.y);
  vec2 apex = vec2(0.0);
  int regions = 0;
  ivec4 reg[4];  // (u, v, r, s): outer edge (u, v), faces opposite r and s
  // Class 1?
  for (int m = 0; m < 4; ++m) {
    int a = (m + 1) & 3, b = (m + 2) & 3, c = (m + 3) & 3;
    float o = orient2(q[a], q[b], q[c]);
    float o1 = orient2(q[a], q[b], q[m]), o2 = orient2(q[b], q[c], q[m]), o3 = orient2(q[c], q[a], q[m]);
    if ((o > 0.0 && o1 >= 0.0 && o2 >= 0.0 && o3 >= 0.0) || (o < 0.0 && o1 <= 0.0 && o2 <= 0.0 && o3 <= 0.0)) {
      apex = q[m];
      regions = 3;
      reg[0] = ivec4(a, b, m, c);
      reg[1] = ivec4(b, c, m, a);
      reg[2] = ivec4(c, a, m, b);
      break;
    }
  }
  // Class 2: exactly one pair of opposite edges crosses.
  const ivec4 kPairs[3] = ivec4[3](ivec4(0, 1, 2, 3), ivec4(0, 2, 1, 3), ivec4(0, 3, 1, 2));
  for (int k = 0; k < 3 && regions == 0; ++k) {
    int a = kPairs[k].x, b = kPairs[k].y, c = kPairs[k].z, d = kPairs[k].w;
    float oc = orient2(q[a], q[b], q[c]), od = orient2(q[a], q[b], q[d]);
    float oa = orient2(q[c], q[d], q[a]), ob = orient2(q[c], q[d], q[b]);
    if (regions == 0 && oc * od < 0.0 && oa * ob < 0.0) {
      apex = q[a] + (q[b] - q[a]) * (oa / (oa - ob));
      regions = 4;
      reg[0] = ivec4(a, c, b, d);  // edge (a, c): faces opposite b and d
      reg[1] = ivec4(c, b, a, d);  // edge (c, b)
      reg[2] = ivec4(b, d, a, c);  // edge (b, d)
      reg[3] = ivec4(d, a, b, c);  // edge (d, a)
    }
  }
  // Degenerate projection (a sliver or a point) leaves regions = 0: no area on screen.
  // One call site keeps the shader small (see the tetrahedron loop in main).
  for (int i = 0; i < regions; ++i) emitRegion(apex, q[reg[i].x], q[reg[i].y], reg[i].z, reg[i].w);
}

// The tetrahedron's affine map to volume coordinates (tetP0, tetC0, tetG) and its view-space
// corners; false when it is degenerate (no volume, no light).
bool setUpTet(vec3 P[4], vec3 C[4], out vec3 V[4], out float scale) {
  for (int i = 0; i < 4; ++i) V[i] = toView(P[i]);
  mat3 pm = mat3(V[1] - V[0], V[2] - V[0], V[3] - V[0]);
  float det = determinant(pm);
  scale = max(max(length(pm[0]), length(pm[1])), length(pm[2]));
  if (!(abs(det) > kTetDegenerate * scale * scale * scale)) return false;
  tetP0 = V[0];
  tetC0 = C[0];
  tetG = mat3(C[1] - C[0], C[2] - C[0], C[3] - C[0]) * inverse(pm);
  return true;
}

// Fast path: every vertex in front of the near plane and inside the clipping guard band (kTetClipGuard x
// the frustum, clipPlane), so projected coordinates stay small and the classification is exact
// enough. A wider band (4x) added up to 2.4x too much light over large regions of flat water
// with 50 m cells (tests/gpu/extremes_test.cpp, HenyeyGreensteinGMinus05 and others): projected
// tetrahedra reaching far beyond the screen go through the clipping path instead.
bool compactTet(vec3 V[4]) {
  bool compact = true;
  for (int i = 0; i < 4; ++i) {
    compact = compact && V[i].z >= frame.nearPlane && abs(V[i].x) <= kTetClipGuard * frame.tanHalfFovX * V[i].z &&
              abs(V[i].y) <= kTetClipGuard * frame.tanHalfFovY * V[i].z;
  }
  return compact;
}

// The four faces (opposite each vertex, outward normals), clipped by the near plane and the
// guard-banded sides, into the face lists; false if a face is degenerate. eyeInside: the eye lies
// inside or on every face's plane.
bool addSideFaces(vec3 V[4], float scale, out bool eyeInside) {
  const ivec3 kFace[4] = ivec3[4](ivec3(1, 2, 3), ivec3(0, 3, 2), ivec3(0, 1, 3), ivec3(0, 2, 1));
  eyeInside = true;
  for (int f = 0; f < 4; ++f) {
    vec3 a = V[kFace[f].x], b = V[kFace[f].y], c = V[kFace[f].z];
    vec3 n = cross(b - a, c - a);
    if (dot(n, V[f] - a) > 0.0) n = -n;
    float nl = length(n);
    if (!(nl > 0.0)) return false;
    n /= nl;
    float d = dot(n, a);
    eyeInside = eyeInside && d >= -kTetFaceTolerance * scale;  // the eye on a face counts: its cap entry is the eye
    // Clip the face against the near plane and the (guard-banded) side planes of the frustum:
    // projected coordinates then stay bounded, which keeps the screen-space clipping precise.
    vec3 poly[kMaxFaceVerts];
    poly[0] = a;
    poly[1] = b;
    poly[2] = c;
    int m = 3;
    for (int pl = 0; pl < 5; ++pl) m = clipPolyPlane(poly, m, clipPlane(pl));
    for (int k = 0; k < m; ++k) faceVerts[numFaces][k] = poly[k];
    if (m >= 3) {
      faceCount[numFaces] = m;
      faceNormal[numFaces] = n;
      // A face whose plane passes (within rounding) through the eye is seen edge-on: it is
      // neither an entry nor an exit face (0 marks that for the pair loop below).
      facePlane[numFaces] = abs(d) <= kTetFaceTolerance * scale ? 0.0 : d;
      faceIsCap[numFaces] = false;
      ++numFaces;
    }
  }
  return true;
}

// The near cap: the polygon where the tetrahedron's edges cross z = zn (inside[i]: vertex i in front).
void addNearCap(vec3 V[4], bool inside[4], float zn) {
  const ivec2 kEdge[6] = ivec2[6](ivec2(0, 1), ivec2(0, 2), ivec2(0, 3), ivec2(1, 2), ivec2(1, 3), ivec2(2, 3));
  vec3 pts[4];
  int m = 0;
  for (int e = 0; e < 6; ++e) {
    vec3 p = V[kEdge[e].x], q = V[kEdge[e].y];
    if (inside[kEdge[e].x] != inside[kEdge[e].y] && m < 4) pts[m++] = mix(p, q, (zn - p.z) / (q.z - p.z));
  }
  if (m < 3) return;
  vec2 cc = vec2(0.0);
  for (int i = 0; i < m; ++i) cc += pts[i].xy;
  cc /= float(m);
  // order by angle around the centroid (insertion sort, m <= 4)
  float ang[4];
  for (int i = 0; i < m; ++i) ang[i] = atan(pts[i].y - cc.y, pts[i].x - cc.x);
  for (int i = 1; i < m; ++i) {
    for (int k = i; k > 0 && ang[k - 1] > ang[k]; --k) {
      float ta = ang[k]; ang[k] = ang[k - 1]; ang[k - 1] = ta;
      vec3 tp = pts[k]; pts[k] = pts[k - 1]; pts[k - 1] = tp;
    }
  }
  vec3 poly[kMaxFaceVerts];
  for (int i = 0; i < m; ++i) poly[i] = vec3(pts[i].xy, zn);
  for (int pl = 1; pl < 5; ++pl) m = clipPolyPlane(poly, m, clipPlane(pl));
  for (int i = 0; i < m; ++i) faceVerts[numFaces][i] = poly[i];
  faceCount[numFaces] = m;
  faceNormal[numFaces] = vec3(0.0, 0.0, -1.0);
  facePlane[numFaces] = -zn;
  faceIsCap[numFaces] = true;
  ++numFaces;
}

// Pairs (front face, back face): the screen regions of one entry/exit pair, counted (and emitted).
void emitFacePairs(bool eyeInside) {
  for (int fi = 0; fi < numFaces; ++fi) {
    if (!(facePlane[fi] < 0.0)) continue;  // front faces have the eye on their outer side
    vec2 pf[kMaxPoly];
    int nf = projectFace(fi, pf);
    faceScale[fi] = 0.0;
    for (int k = 0; k < nf; ++k) faceScale[fi] = max(faceScale[fi], max(abs(pf[k].x - pf[0].x), abs(pf[k].y - pf[0].y)));
    bool eyeEntry = faceIsCap[fi] && eyeInside;
    for (int bi = 0; bi < numFaces; ++bi) {
      if (!(facePlane[bi] > 0.0)) continue;
      vec2 pb[kMaxPoly];
      int nb = projectFace(bi, pb);
      vec2 region[kMaxPoly];
      int nr = clipConvex(pf, nf, pb, nb, region);
      nr = simplifyPolygon(region, nr, faceScale[fi]);
      // Faces sharing an edge clip to slivers of rounding size: not a region.
      if (nr < 3 || !(signedArea(region, nr) > kMinRegionPixels * pixelArea())) continue;
      uint tris = uint(nr - 2);
      if (kEmit) {
        for (int t = 0; t < nr - 2; ++t) {
          uint slot = gCursor + uint(t);
          if (slot >= gLimit) break;
          if (slot < batch.windowBegin) continue;
          for (uint i = 0u; i < 3u + frame.opaqueZero; ++i)
            emitVertex(slot * 3u + i, region[i == 0u ? 0 : t + int(i)], fi, bi, eyeEntry);
        }
      }
      gCursor += tris;
    }
  }
}

void processTet(vec3 P[4], vec3 C[4]) {
  vec3 V[4];
  float scale;
  if (!setUpTet(P, C, V, scale)) return;
  if (compactTet(V)) {
    processTetProjected(V);
    return;
  }
  float zn = frame.nearPlane;
  bool inside[4];
  bool anyOut = false;
  for (int i = 0; i < 4; ++i) {
    inside[i] = V[i].z >= zn;
    anyOut = anyOut || !inside[i];
  }
  if (!(inside[0] || inside[1] || inside[2] || inside[3])) return;
  numFaces = 0;
  bool eyeInside;
  if (!addSideFaces(V, scale, eyeInside)) return;
  if (anyOut) addNearCap(V, inside, zn);
  emitFacePairs(eyeInside);
}

// ---- per volume -----------------------------------------------------------------------------------
// The three tetrahedra of the piece [s0, s1], vertex order a < b < c (docs/architecture.md). A loop
// with a bound the compiler cannot see (opaqueZero is 0) keeps one copy of processTet: unrolled
// three times, llvmpipe spends minutes compiling the shader.
void processPiece(vec3 S[3], vec3 t[3], float s0, float s1) {
  vec3 T0 = S[0] + s0 * t[0], T1 = S[1] + s0 * t[1], T2 = S[2] + s0 * t[2];
  vec3 B0 = S[0] + s1 * t[0], B1 = S[1] + s1 * t[1], B2 = S[2] + s1 * t[2];
  // coordinates (w1, w2, s) of the six corners
  vec3 cT0 = vec3(0, 0, s0), cT1 = vec3(1, 0, s0), cT2 = vec3(0, 1, s0);
  vec3 cB0 = vec3(0, 0, s1), cB1 = vec3(1, 0, s1), cB2 = vec3(0, 1, s1);
  for (uint k = 0u; k < 3u + frame.opaqueZero; ++k) {
    vec3 P[4], C[4];
    if (k == 0u) {
      P = vec3[4](T0, T1, T2, B2); C = vec3[4](cT0, cT1, cT2, cB2);
    } else if (k == 1u) {
      P = vec3[4](T0, T1, B1, B2); C = vec3[4](cT0, cT1, cB1, cB2);
    } else {
      P = vec3[4](T0, B0, B1, B2); C = vec3[4](cT0, cB0, cB1, cB2);
    }
    processTet(P, C);
  }
}

// Pieces along the rays: at least render.segments per interval between split levels; a piece is
// cut short where the refraction vectors' spread over it exceeds shape_tolerance times the
// triangle's size, and where the cross-section D(s) ~ dpoly.x + dpoly.y s + dpoly.z s^2 changes by
// more than focus_tolerance of itself (near a focus the pieces shrink geometrically), so each
// tetrahedron's affine map follows the true volume.
void processPieces(vec3 S[3], vec3 t[3], float levels[8], int numLevels, vec3 dpoly) {
  float c0 = dpoly.x, c1 = dpoly.y, c2 = dpoly.z;
  float spread = max(max(distance(t[0], t[1]), distance(t[1], t[2])), distance(t[0], t[2]));
  float edge = (distance(S[0], S[1]) + distance(S[1], S[2]) + distance(S[0], S[2])) / 3.0;
  float shapeStep = spread > 0.0 ? frame.shapeTolerance * edge / spread : 1e30;
  for (int L = 0; L + 1 < numLevels; ++L) {
    float a = levels[L], b = levels[L + 1];
    uint piecesLeft = kMaxAutoPieces / uint(numLevels - 1);  // every interval gets its share
    float minStep = (b - a) / float(piecesLeft);
    float maxStep = (b - a) / float(max(frame.minPieces, 1u));
    float s0 = a;
    while (s0 < b) {
      float Dv = c0 + s0 * (c1 + c2 * s0), dD = c1 + 2.0 * c2 * s0;
      float focusStep = abs(dD) > 0.0 ? frame.focusTolerance * abs(Dv) / abs(dD) : 1e30;
      float step = clamp(min(shapeStep, focusStep), minStep, maxStep);
      float s1 = (piecesLeft == 1u || b - (s0 + step) < 0.25 * step) ? b : s0 + step;
      --piecesLeft;
      processPiece(S, t, s0, s1);
      s0 = s1;
    }
  }
}

void main() {
  gVolume = gl_GlobalInvocationID.x;
  if (gVolume >= frame.volumeCount) return;
  gCursor = kEmit ? counts[gVolume] : 0u;
  gLimit = kEmit ? min(counts[gVolume + 1u], batch.windowEnd) : 0u;
  if (kEmit && (gLimit <= gCursor || counts[gVolume + 1u] <= batch.windowBegin)) return;  // not in this batch

  vec3 S[3], t[3];
  float sLo, sHi;
  if (litRangeInView(gVolume, S, t, sLo, sHi)) {
    // Split points: where the cross-section seen along the mean beam direction inverts.
    float levels[8];
    vec3 dpoly;
    int numLevels = splitLevels(S, t, sLo, sHi, false, levels, dpoly);
    processPieces(S, t, levels, numLevels, dpoly);
  }
  if (!kEmit) {
    counts[gVolume] = gCursor;
  } else {
    // Slots the count pass reserved but this pass did not fill become empty triangles.
    for (uint slot = max(gCursor, batch.windowBegin); slot < gLimit; ++slot) {
      ShaftVertexGpu v;
      v.entry = vec4(0.0, 0.0, 0.0, 1.0);
      v.exit = vec4(0.0, 0.0, 0.0, 1.0);
      v.ndc = vec2(-2.0);
      v.volume = gVolume;
      v.flags = 0u;
      uint local = (slot - batch.windowBegin) * 3u;
      outVerts[local + 0u] = v;
      outVerts[local + 1u] = v;
      outVerts[local + 2u] = v;
    }
  }
}
