// Submerged objects (scene.objects: boxes and spheres in FrameUniforms): where a view ray meets
// them, and which part of it lies in their shadow for light travelling along a direction th
// (docs/conventions.md, "Objects"). Include after common.glsl.
#ifndef LIGHTSHAFTS_OBJECTS_GLSL
#define LIGHTSHAFTS_OBJECTS_GLSL

// Keeps [lo, hi] where c0 + c1 l >= 0.
void keepWhere(float c0, float c1, inout float lo, inout float hi) {
  if (c1 > 0.0) lo = max(lo, -c0 / c1);
  else if (c1 < 0.0) hi = min(hi, -c0 / c1);
  else if (c0 < 0.0) hi = lo - 1.0;
}

// The nearest parameter t > 0 where o + t d meets object i, and the outward normal there; false
// when it does not (or o is inside).
bool hitObject(uint i, vec3 o, vec3 d, out float t, out vec3 n) {
  vec4 a = frame.objectShape[i], b = frame.objectSize[i];
  t = 3.0e38;
  n = vec3(0.0, 0.0, 1.0);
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
  float lo = 0.0, hi = 3.0e38;
  int axis = -1;
  float sgn = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < a[k] || o[k] > b[k]) return false;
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

// The interval [lo, hi] of the ray e + l d whose points x lie in object i's shadow (or inside it)
// for light travelling along th (unit): x - mu th meets the object for some mu >= 0. Empty: lo > hi.
void shadowInterval(uint i, vec3 e, vec3 d, vec3 th, out float lo, out float hi) {
  vec4 a = frame.objectShape[i], b = frame.objectSize[i];
  lo = 0.0;
  hi = 3.0e38;
  if (a.w == kObjectSphere) {
    // Inside the cylinder of radius r around the line through the centre along th, and downstream of
    // the centre's plane (upstream, a point of the cylinder outside the sphere is lit).
    vec3 p0 = e - a.xyz;
    float pt = dot(p0, th), dt = dot(d, th);
    float A = dot(d, d) - dt * dt, B = 2.0 * (dot(p0, d) - pt * dt), C = dot(p0, p0) - pt * pt - b.x * b.x;
    if (A > 1e-12 * dot(d, d)) {
      float disc = B * B - 4.0 * A * C;
      if (disc < 0.0) {
        hi = lo - 1.0;
        return;
      }
      float q = sqrt(disc);
      lo = max(lo, (-B - q) / (2.0 * A));
      hi = min(hi, (-B + q) / (2.0 * A));
    } else if (C > 0.0) {
      hi = lo - 1.0;
      return;
    }
    keepWhere(pt, dt, lo, hi);
    return;
  }
  // Box: for each axis the mu-range where x - mu th lies in its slab is affine in l: entry_k(l) and
  // exit_k(l). Some mu >= 0 lies in all three iff every exit >= 0 and every entry <= every exit.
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

// Whether x lies in the shadow of an object other than `skip` for light along th.
bool shadowed(vec3 x, vec3 th, uint skip) {
  for (uint i = 0u; i < frame.objectCount; ++i) {
    if (i == skip) continue;
    float t;
    vec3 n;
    if (hitObject(i, x, -th, t, n)) return true;
  }
  return false;
}

#endif  // LIGHTSHAFTS_OBJECTS_GLSL
