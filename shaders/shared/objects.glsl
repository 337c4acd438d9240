// Submerged objects (scene.objects: boxes and spheres in FrameUniforms, meshes' triangles in their
// own buffer): where a view ray meets them, and which part of it lies in their shadow for light
// travelling along a direction th (docs/conventions.md, "Objects"). Include after common.glsl.
#ifndef LIGHTSHAFTS_OBJECTS_GLSL
#define LIGHTSHAFTS_OBJECTS_GLSL

layout(std430, set = 0, binding = kBindingObjectTriangles) readonly buffer ObjectTriangleBuf { vec4 objectTriangles[]; };

// Keeps [lo, hi] where c0 + c1 l >= 0.
void keepWhere(float c0, float c1, inout float lo, inout float hi) {
  if (c1 > 0.0) lo = max(lo, -c0 / c1);
  else if (c1 < 0.0) hi = min(hi, -c0 / c1);
  else if (c0 < 0.0) hi = lo - 1.0;
}

// The parameter range [lo, hi] (lo >= 0) of o + t d inside the box [a, b]; the axis and side of the
// entry face (axis -1: o is inside or the ray misses).
void boxRange(vec3 a, vec3 b, vec3 o, vec3 d, out float lo, out float hi, out int axis, out float sgn) {
  lo = 0.0;
  hi = 3.0e38;
  axis = -1;
  sgn = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < a[k] || o[k] > b[k]) hi = -1.0;
      continue;
    }
    float t0 = (a[k] - o[k]) / d[k], t1 = (b[k] - o[k]) / d[k];
    float near = min(t0, t1), far = max(t0, t1);
    if (near > lo) {
      lo = near;
      axis = k;
      sgn = d[k] > 0.0 ? -1.0 : 1.0;
    }
    hi = min(hi, far);
  }
}

vec3 meshVertex(uint tri, uint k) { return objectTriangles[3u * tri + k].xyz; }

// The nearest t > tMin where o + t d meets mesh i (two-sided: the normal faces the ray); within its
// bounding box only (math/triangle.h is the CPU's copy).
bool hitMesh(uint i, vec3 o, vec3 d, float tMin, out float t, out vec3 n) {
  t = 3.0e38;
  n = vec3(0.0, 0.0, 1.0);
  float lo, hi, sgn;
  int axis;
  boxRange(frame.objectShape[i].xyz, frame.objectSize[i].xyz, o, d, lo, hi, axis, sgn);
  if (!(lo <= hi) || !(hi > tMin)) return false;
  uint first = uint(frame.objectSize[i].w), count = uint(frame.objectAlbedo[i].w);
  bool hit = false;
  for (uint k = first; k < first + count; ++k) {
    vec3 p0 = meshVertex(k, 0u), e1 = meshVertex(k, 1u) - p0, e2 = meshVertex(k, 2u) - p0;
    vec3 p = cross(d, e2);
    float det = dot(e1, p);
    if (det == 0.0) continue;
    float inv = 1.0 / det;
    vec3 q = o - p0;
    float u = dot(q, p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    vec3 r = cross(q, e1);
    float v = dot(d, r) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    float tt = dot(e2, r) * inv;
    if (tt > tMin && tt < t) {
      t = tt;
      n = cross(e1, e2);
      hit = true;
    }
  }
  if (hit) n = normalize(dot(n, d) > 0.0 ? -n : n);
  return hit;
}

// The nearest parameter t > 0 where o + t d meets object i, and the outward normal there; false
// when it does not (or o is inside).
bool hitObject(uint i, vec3 o, vec3 d, out float t, out vec3 n) {
  vec4 a = frame.objectShape[i], b = frame.objectSize[i];
  t = 3.0e38;
  n = vec3(0.0, 0.0, 1.0);
  if (a.w == kObjectMesh) return hitMesh(i, o, d, 0.0, t, n);
  if (a.w == kObjectSphere) {
    vec3 p = o - a.xyz;
    float A = dot(d, d), B = dot(p, d), C = dot(p, p) - b.x * b.x;
    float disc = B * B - A * C;
    if (disc < 0.0 || C <= 0.0) return false;
    float q = -B - sqrt(disc);
    if (!(q > 0.0)) return false;
    t = q / A;
    n = normalize(p + t * d);
    return true;
  }
  float lo, hi, sgn;
  int axis;
  boxRange(a.xyz, b.xyz, o, d, lo, hi, axis, sgn);
  if (!(lo <= hi) || axis < 0 || !(lo > 0.0)) return false;
  t = lo;
  n = vec3(0.0);
  n[axis] = sgn;
  return true;
}

// The nearest object along e + t d (t in units of d): its parameter (3e38: none), normal and index.
float objectsAlong(vec3 e, vec3 d, out vec3 normal, out uint id) {
  float best = 3.0e38;
  normal = vec3(0.0, 0.0, 1.0);
  id = 0xffffffffu;
  for (uint i = 0u; i < frame.objectCount; ++i) {
    float t;
    vec3 n;
    if (hitObject(i, e, d, t, n) && t < best) {
      best = t;
      normal = n;
      id = i;
    }
  }
  return best;
}

// The interval of the ray e + l d whose points x lie in the shadow of the box [a, b] (or inside it)
// for light along th, intersected with [lo, hi]. For each axis the mu-range where x - mu th lies in
// its slab is affine in l: entry_k(l) and exit_k(l). Some mu >= 0 lies in all three iff every exit
// >= 0 and every entry <= every exit.
void boxShadowInterval(vec3 a, vec3 b, vec3 e, vec3 d, vec3 th, inout float lo, inout float hi) {
  float en0[3], en1[3], ex0[3], ex1[3];
  bool used[3];
  for (int k = 0; k < 3; ++k) {
    used[k] = abs(th[k]) > 1e-12;
    if (!used[k]) {  // the slab holds x itself: lo_k <= e_k + l d_k <= hi_k
      keepWhere(e[k] - a[k], d[k], lo, hi);
      keepWhere(b[k] - e[k], -d[k], lo, hi);
      en0[k] = en1[k] = ex0[k] = ex1[k] = 0.0;
      continue;
    }
    float u = (e[k] - b[k]) / th[k], v = (e[k] - a[k]) / th[k], s = d[k] / th[k];
    en0[k] = th[k] > 0.0 ? u : v;
    ex0[k] = th[k] > 0.0 ? v : u;
    en1[k] = ex1[k] = s;
  }
  for (int j = 0; j < 3; ++j) {
    if (!used[j]) continue;
    keepWhere(ex0[j], ex1[j], lo, hi);  // exit_j(l) >= 0
    for (int k = 0; k < 3; ++k)
      if (used[k] && k != j) keepWhere(ex0[j] - en0[k], ex1[j] - en1[k], lo, hi);  // entry_k(l) <= exit_j(l)
  }
}

// The interval of e + l d in the shadow of triangle (p0, p1, p2) for light along th, intersected
// with [lo, hi]: x - mu th meets the triangle for some mu >= 0. Each condition is affine in l: the
// line through x along th passes inside each edge (the triple product (p_b - p_a, x - p_a, th) has
// the sign of n.th, n = (p1 - p0) x (p2 - p0)), and x lies downstream of the triangle's plane.
void triangleShadowInterval(vec3 p0, vec3 p1, vec3 p2, vec3 e, vec3 d, vec3 th, inout float lo, inout float hi) {
  vec3 n = cross(p1 - p0, p2 - p0);
  float nt = dot(n, th);
  if (!(abs(nt) > 1e-7 * length(n))) {  // edge-on to the light: casts no shadow
    hi = lo - 1.0;
    return;
  }
  float sg = nt > 0.0 ? 1.0 : -1.0;
  vec3 m0 = sg * cross(th, p1 - p0), m1 = sg * cross(th, p2 - p1), m2 = sg * cross(th, p0 - p2);
  keepWhere(dot(e - p0, m0), dot(d, m0), lo, hi);
  keepWhere(dot(e - p1, m1), dot(d, m1), lo, hi);
  keepWhere(dot(e - p2, m2), dot(d, m2), lo, hi);
  keepWhere(sg * dot(e - p0, n), sg * dot(d, n), lo, hi);
}

// The shadow intervals of one segment: sorted, disjoint, at most kMaxShadowParts (shadowsAdd merges
// intervals that overlap or nearly touch, gShadowGap apart, so a mesh's adjacent triangles give one).
float gShadowLo[kMaxShadowParts], gShadowHi[kMaxShadowParts];
int gShadowCount;
float gShadowGap;

void shadowsClear(float segmentLength) {
  gShadowCount = 0;
  gShadowGap = 1e-4 * segmentLength;
}

void shadowsAdd(float lo, float hi) {
  int k = 0;
  while (k < gShadowCount && gShadowHi[k] + gShadowGap < lo) ++k;
  int m = k;
  while (m < gShadowCount && gShadowLo[m] <= hi + gShadowGap) {
    lo = min(lo, gShadowLo[m]);
    hi = max(hi, gShadowHi[m]);
    ++m;
  }
  if (m == k) {  // no overlap: insert at k, or merge with the nearer neighbour when full
    if (gShadowCount == kMaxShadowParts) {
      int j = k == gShadowCount ? k - 1 : (k == 0 ? 0 : (lo - gShadowHi[k - 1] < gShadowLo[k] - hi ? k - 1 : k));
      gShadowLo[j] = min(gShadowLo[j], lo);
      gShadowHi[j] = max(gShadowHi[j], hi);
      return;
    }
    for (int i = gShadowCount; i > k; --i) {
      gShadowLo[i] = gShadowLo[i - 1];
      gShadowHi[i] = gShadowHi[i - 1];
    }
    ++gShadowCount;
  } else {  // [k, m) merged into k: close the gap
    for (int i = k + 1; i + (m - k - 1) < gShadowCount; ++i) {
      gShadowLo[i] = gShadowLo[i + m - k - 1];
      gShadowHi[i] = gShadowHi[i + m - k - 1];
    }
    gShadowCount -= m - k - 1;
  }
  gShadowLo[k] = lo;
  gShadowHi[k] = hi;
}

// Adds the parts of the segment [la, lb] of e + l d in object i's shadow (or inside it) for light
// along th (unit): x - mu th meets the object for some mu >= 0.
void addObjectShadow(uint i, vec3 e, vec3 d, vec3 th, float la, float lb) {
  vec4 a = frame.objectShape[i], b = frame.objectSize[i];
  float lo = la, hi = lb;
  if (a.w == kObjectSphere) {
    // Inside the cylinder of radius r around the line through the centre along th, and downstream of
    // the centre's plane (upstream, a point of the cylinder outside the sphere is lit).
    vec3 p0 = e - a.xyz;
    float pt = dot(p0, th), dt = dot(d, th);
    float A = dot(d, d) - dt * dt, B = 2.0 * (dot(p0, d) - pt * dt), C = dot(p0, p0) - pt * pt - b.x * b.x;
    if (A > 1e-12 * dot(d, d)) {
      float disc = B * B - 4.0 * A * C;
      if (disc < 0.0) return;
      float q = sqrt(disc);
      lo = max(lo, (-B - q) / (2.0 * A));
      hi = min(hi, (-B + q) / (2.0 * A));
    } else if (C > 0.0) {
      return;
    }
    keepWhere(pt, dt, lo, hi);
    if (lo < hi) shadowsAdd(lo, hi);
    return;
  }
  boxShadowInterval(a.xyz, b.xyz, e, d, th, lo, hi);  // a mesh: its bounding box's shadow first
  if (!(lo < hi)) return;
  if (a.w != kObjectMesh) {
    shadowsAdd(lo, hi);
    return;
  }
  uint first = uint(b.w), count = uint(frame.objectAlbedo[i].w);
  for (uint k = first; k < first + count; ++k) {
    float tlo = lo, thi = hi;
    triangleShadowInterval(meshVertex(k, 0u), meshVertex(k, 1u), meshVertex(k, 2u), e, d, th, tlo, thi);
    if (tlo < thi) shadowsAdd(tlo, thi);
  }
}

// Whether x lies in the shadow of an object other than `skip` for light along th. A mesh receiver
// (`skip`) may shadow itself: its own triangles count beyond a small offset from x.
bool shadowed(vec3 x, vec3 th, uint skip) {
  for (uint i = 0u; i < frame.objectCount; ++i) {
    float t;
    vec3 n;
    if (frame.objectShape[i].w == kObjectMesh) {
      float tMin = i == skip ? 1e-4 * (1.0 + length(frame.objectSize[i].xyz - frame.objectShape[i].xyz)) : 0.0;
      if (hitMesh(i, x, -th, tMin, t, n)) return true;
      continue;
    }
    if (i == skip) continue;
    if (hitObject(i, x, -th, t, n)) return true;
  }
  return false;
}

#endif  // LIGHTSHAFTS_OBJECTS_GLSL
