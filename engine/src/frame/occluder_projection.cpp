#include "frame/occluder_projection.h"

#include <algorithm>
#include <cmath>

#include "lightshafts/surface.h"
#include "math/vec3.h"

namespace lightshafts::frame {

namespace {
using math::cross;
using math::dot;
using math::normalize;

// The lit prism's margin around the patch's projection: beams on waves tilt away from t0.
constexpr double kSideMargin = 0.1;
constexpr double kTexelMetres = 0.02;
constexpr uint32_t kMaxSuggested = 2048, kMinSuggested = 256;
// A point counts as occluded this many texels (or 1 mm) behind the stored depth: a surface tilted
// by up to atan(1.5) = 56 degrees to the light does not shadow itself within a texel (acne).
constexpr double kBiasTexels = 1.5;

// Depth range of the projection along t0 [m of path along t0].
struct Ranges {
  double lo[3], hi[3];
};
}  // namespace

OccluderProjection occluderProjection(const Scene& scene) {
  const SurfaceModel model(scene);
  const Refraction r = refractSunlight({0, 0, 1}, model.toSun(), scene.water.ior);
  const Vec3 w = normalize(r.direction);
  const Vec3 axis = std::abs(w[2]) > 0.999999 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  const Vec3 u = normalize(cross(axis, w)), v = cross(w, u);
  const Vec3 basis[3] = {u, v, w};
  const Surface& sf = scene.surface;
  const double half = 0.5 * sf.size, amp = model.maxHeight();
  // How deep a lit point that matters can be: the floor, or the farthest a view ray reaches.
  const double deepest = scene.floor ? scene.floor->depth : std::max(0.0, -scene.camera.position[2]) + scene.render.maxDistance;
  const double muMax = (deepest + amp) / std::max(-w[2], 0.05);
  Ranges g{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  for (int corner = 0; corner < 4; ++corner) {
    const Vec3 p{sf.center[0] + ((corner & 1) ? half : -half), sf.center[1] + ((corner & 2) ? half : -half), amp};
    for (int k = 0; k < 3; ++k) {
      g.lo[k] = std::min(g.lo[k], dot(basis[k], p));
      g.hi[k] = std::max(g.hi[k], dot(basis[k], p));
    }
  }
  g.hi[2] += muMax;
  for (int k = 0; k < 2; ++k) {
    const double m = kSideMargin * (g.hi[k] - g.lo[k]) + amp;
    g.lo[k] -= m;
    g.hi[k] += m;
  }
  // Nothing drawn lies farther than max_distance from the eye (view rays, the floor and objects
  // they end on): the map need not reach beyond.
  const double reach = 1.01 * scene.render.maxDistance;
  for (int k = 0; k < 3; ++k) {
    const double e = dot(basis[k], scene.camera.position);
    g.lo[k] = std::max(g.lo[k], e - reach);
    g.hi[k] = std::min(g.hi[k], e + reach);
    if (!(g.lo[k] < g.hi[k])) g.lo[k] = e - reach, g.hi[k] = e + reach;  // the eye far outside the lit prism: nothing is lit
  }
  const double dm = 0.01 * (g.hi[2] - g.lo[2]);
  g.lo[2] -= dm;
  g.hi[2] += dm;
  OccluderProjection out;
  // clip.x = 2 (u.p - u0) / (u1 - u0) - 1, clip.y likewise with v, clip.z = (w.p - w0) / (w1 - w0).
  for (int row = 0; row < 3; ++row) {
    const double span = g.hi[row] - g.lo[row];
    const double scale = row < 2 ? 2.0 / span : 1.0 / span;
    const double offset = row < 2 ? -2.0 * g.lo[row] / span - 1.0 : -g.lo[row] / span;
    for (int col = 0; col < 3; ++col) out.worldToClip[size_t(col * 4 + row)] = float(scale * basis[row][col]);
    out.worldToClip[size_t(12 + row)] = float(offset);
  }
  out.worldToClip[15] = 1.0f;
  for (int k = 0; k < 3; ++k) out.direction[size_t(k)] = float(w[k]);
  const double side = std::max(g.hi[0] - g.lo[0], g.hi[1] - g.lo[1]);
  out.suggestedSize = uint32_t(std::clamp(std::ceil(side / kTexelMetres), double(kMinSuggested), double(kMaxSuggested)));
  return out;
}

float occluderBias(const OccluderProjection& p, uint32_t width, uint32_t height) {
  auto rowNorm = [&](int r) {
    return std::sqrt(double(p.worldToClip[size_t(r)]) * p.worldToClip[size_t(r)] + double(p.worldToClip[size_t(4 + r)]) * p.worldToClip[size_t(4 + r)] +
                     double(p.worldToClip[size_t(8 + r)]) * p.worldToClip[size_t(8 + r)]);
  };
  // Clip x and y span 2 over the map's side; depth spans 1 over its range.
  const double texel = std::max(2.0 / (rowNorm(0) * std::max(width, 1u)), 2.0 / (rowNorm(1) * std::max(height, 1u)));
  const double metres = std::max(1e-3, kBiasTexels * texel);
  return float(metres * rowNorm(2));
}

}  // namespace lightshafts::frame
