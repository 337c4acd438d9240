// Ray against triangle (Moller-Trumbore) in double precision, for the CPU code that meets meshes:
// the reference's ray casts and shadow rays, and validateScene's "is the camera inside" test.
// The GPU's copy is shaders/shared/objects.glsl (hitTriangle).
#pragma once

#include <array>
#include <cmath>

#include "math/vec3.h"

namespace lightshafts::math {

// The parameter t > tMin where o + t d meets triangle (a, b, c), or false. Two-sided.
inline bool hitTriangle(const std::array<Vec3, 3>& tri, const Vec3& o, const Vec3& d, double tMin, double& t) {
  const Vec3 e1 = tri[1] - tri[0], e2 = tri[2] - tri[0];
  const Vec3 p = cross(d, e2);
  const double det = dot(e1, p);
  if (det == 0.0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const Vec3 s = o - tri[0];
  const double u = dot(s, p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 q = cross(s, e1);
  const double v = dot(d, q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  t = dot(e2, q) * inv;
  return t > tMin;
}

// The triangle's unit normal facing against d (the side a ray along d sees).
inline Vec3 facingNormal(const std::array<Vec3, 3>& tri, const Vec3& d) {
  Vec3 n = normalize(cross(tri[1] - tri[0], tri[2] - tri[0]));
  return dot(n, d) > 0.0 ? -1.0 * n : n;
}

}  // namespace lightshafts::math
