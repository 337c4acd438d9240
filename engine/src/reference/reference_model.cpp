#include "reference_model.h"

#include <limits>

namespace lightshafts::reference {

Optics makeOptics(const Scene& scene) {
  Optics o;
  const Rgb c = scene.water.extinction();
  for (int k = 0; k < 3; ++k) {
    o.b[k] = scene.water.scattering[k];
    o.c[k] = c[k];
    o.eSun[k] = scene.sun.irradiance[k];
  }
  o.cMin = std::min({o.c[0], o.c[1], o.c[2]});
  o.isotropic = scene.water.phase == PhaseModel::Isotropic;
  o.g = scene.water.g;
  return o;
}

bool setVolumeGeometry(const SurfaceVertex& a, const SurfaceVertex& b, const SurfaceVertex& c, double alpha, Volume& v) {
  v.s0 = a.position;
  v.e1 = b.position - a.position;
  v.e2 = c.position - a.position;
  v.t0 = a.refracted;
  v.d1 = b.refracted - a.refracted;
  v.d2 = c.refracted - a.refracted;
  v.c0 = cross(v.e1, v.e2);
  v.c1 = cross(v.e1, v.d2) + cross(v.d1, v.e2);
  v.c2 = cross(v.d1, v.d2);
  const double c0Len = length(v.c0);
  if (!(c0Len > 0.0)) return false;
  v.invC0 = 1.0 / c0Len;
  v.epsScale = kPi * alpha * alpha / (0.5 * c0Len);
  v.f0 = a.flux;
  v.f1 = b.flux;
  v.f2 = c.flux;
  return true;
}

int quadraticRoots(double a0, double a1, double a2, double roots[2]) {
  if (a2 == 0.0) {
    if (a1 == 0.0) return 0;
    roots[0] = -a0 / a1;
    return 1;
  }
  const double disc = a1 * a1 - 4.0 * a2 * a0;
  if (disc < 0.0) return 0;
  const double q = -0.5 * (a1 + std::copysign(std::sqrt(disc), a1));
  if (q == 0.0) {  // a1 = 0 and a0 = 0: double root at 0
    roots[0] = 0.0;
    return 1;
  }
  roots[0] = q / a2;
  roots[1] = a0 / q;
  return 2;
}

namespace {

inline double cubicValue(double a0, double a1, double a2, double a3, double s) {
  return a0 + s * (a1 + s * (a2 + s * a3));
}

// The root of a monotone cubic in [lo, hi], given the value at lo (signs at the ends differ).
double solveMonotone(double a0, double a1, double a2, double a3, double lo, double hi, double gLo, double gHi) {
  double a = lo, b = hi;
  const bool rising = gLo < 0.0;
  // Secant start, then Newton kept inside the bracket (bisection when it leaves it).
  double x = a - gLo * (b - a) / (gHi - gLo);
  if (!(x > a && x < b)) x = 0.5 * (a + b);
  for (int it = 0; it < 100; ++it) {
    const double g = cubicValue(a0, a1, a2, a3, x);
    if (g == 0.0) return x;
    if ((g < 0.0) == rising) a = x; else b = x;
    const double dg = a1 + x * (2.0 * a2 + x * 3.0 * a3);
    double xn = dg != 0.0 ? x - g / dg : 0.5 * (a + b);
    if (!(xn > a && xn < b)) xn = 0.5 * (a + b);
    // 1e-12 of the scale: g is formed with cancellation (its terms are ~ s / (cross-section width)
    // larger than its value near a root), so rounding noise in the root is far above epsilon;
    // asking for more would only make Newton wander inside the noise.
    const double tol = 1e-12 * std::max(std::abs(xn), std::abs(hi - lo));
    if (std::abs(xn - x) <= tol || b - a <= tol) return xn;
    x = xn;
  }
  return x;
}

// Where D can vanish: h_k(s) = C(s) . t_k (quadratic) for the three vertex directions; D(w, s)
// is a convex combination of them, so D > 0 wherever the three share a strict sign. Sets the chunks
// that contain any s in [0, s_max] where they do not.
void setFocalChunks(const SurfaceVertex& a, const SurfaceVertex& b, const SurfaceVertex& c, Volume& v) {
  const Vec3 ts[3] = {a.refracted, b.refracted, c.refracted};
  double focalLo = std::numeric_limits<double>::infinity(), focalHi = -focalLo;
  auto mixed = [&](double s) {
    const Vec3 cs = v.crossSection(s);
    int pos = 0, neg = 0;
    for (const Vec3& t : ts) {
      const double h = dot(cs, t);
      pos += h > 0.0;
      neg += h < 0.0;
    }
    return pos != 3 && neg != 3;
  };
  if (mixed(0.0)) focalLo = focalHi = 0.0;
  if (mixed(v.sMax)) {
    focalLo = std::min(focalLo, v.sMax);
    focalHi = v.sMax;
  }
  for (const Vec3& t : ts) {
    double r[2];
    const int nr = quadraticRoots(dot(v.c0, t), dot(v.c1, t), dot(v.c2, t), r);
    for (int k = 0; k < nr; ++k) {
      if (r[k] >= 0.0 && r[k] <= v.sMax) {
        focalLo = std::min(focalLo, r[k]);
        focalHi = std::max(focalHi, r[k]);
      }
    }
  }
  if (focalLo <= focalHi) {
    v.firstFocalChunk = std::min(v.chunks - 1, uint32_t(std::floor(focalLo / v.sMax * v.chunks)));
    v.lastFocalChunk = std::min(v.chunks - 1, uint32_t(std::floor(focalHi / v.sMax * v.chunks)));
  } else {
    v.firstFocalChunk = 1;
    v.lastFocalChunk = 0;
  }
}

}  // namespace

int cubicRootsIn(double a0, double a1, double a2, double a3, double lo, double hi, double roots[3]) {
  if (a0 == 0.0 && a1 == 0.0 && a2 == 0.0 && a3 == 0.0) return 0;  // identically zero: no isolated roots
  double xs[4];
  int n = 0;
  xs[n++] = lo;
  double crit[2];
  const int nc = quadraticRoots(a1, 2.0 * a2, 3.0 * a3, crit);
  if (nc == 2 && crit[0] > crit[1]) std::swap(crit[0], crit[1]);
  for (int k = 0; k < nc; ++k)
    if (crit[k] > lo && crit[k] < hi) xs[n++] = crit[k];
  xs[n++] = hi;
  double gs[4];
  for (int k = 0; k < n; ++k) gs[k] = cubicValue(a0, a1, a2, a3, xs[k]);
  int count = 0;
  if (gs[0] == 0.0) roots[count++] = xs[0];
  for (int k = 0; k + 1 < n && count < 3; ++k) {
    if ((gs[k] < 0.0 && gs[k + 1] > 0.0) || (gs[k] > 0.0 && gs[k + 1] < 0.0)) {
      roots[count++] = solveMonotone(a0, a1, a2, a3, xs[k], xs[k + 1], gs[k], gs[k + 1]);
    }
    if (gs[k + 1] == 0.0 && count < 3) roots[count++] = xs[k + 1];
  }
  return count;
}

int polynomialRootsIn(const double* coeffs, int degree, double lo, double hi, double* roots) {
  while (degree > 0 && coeffs[degree] == 0.0) --degree;
  if (degree <= 0) return 0;
  if (degree == 1) {
    const double r = -coeffs[0] / coeffs[1];
    if (r >= lo && r <= hi) {
      roots[0] = r;
      return 1;
    }
    return 0;
  }
  // Monotone pieces between the roots of the derivative.
  double deriv[8], crit[8];
  for (int k = 1; k <= degree; ++k) deriv[k - 1] = k * coeffs[k];
  const int nc = polynomialRootsIn(deriv, degree - 1, lo, hi, crit);
  std::sort(crit, crit + nc);
  auto value = [&](double x) {
    double v = coeffs[degree];
    for (int k = degree - 1; k >= 0; --k) v = v * x + coeffs[k];
    return v;
  };
  double xs[10];
  int n = 0;
  xs[n++] = lo;
  for (int k = 0; k < nc; ++k)
    if (crit[k] > xs[n - 1] && crit[k] < hi) xs[n++] = crit[k];
  xs[n++] = hi;
  int count = 0;
  double gPrev = value(xs[0]);
  if (gPrev == 0.0) roots[count++] = xs[0];
  for (int k = 0; k + 1 < n && count < degree; ++k) {
    const double gNext = value(xs[k + 1]);
    if ((gPrev < 0.0 && gNext > 0.0) || (gPrev > 0.0 && gNext < 0.0)) {
      double a = xs[k], b = xs[k + 1];
      const bool rising = gPrev < 0.0;
      for (int it = 0; it < 200 && b - a > 1e-13 * std::max({std::abs(a), std::abs(b), hi - lo}); ++it) {
        const double m = 0.5 * (a + b);
        const double g = value(m);
        if (g == 0.0) {
          a = b = m;
          break;
        }
        ((g < 0.0) == rising ? a : b) = m;
      }
      roots[count++] = 0.5 * (a + b);
    }
    if (gNext == 0.0 && count < degree) roots[count++] = xs[k + 1];
    gPrev = gNext;
  }
  return count;
}

std::vector<Volume> buildVolumes(const Scene& scene, const SurfaceModel& surface, const Optics& optics,
                                 const Vec3& eye, const Vec2& shear, uint32_t maxChunks) {
  const uint32_t n = surface.resolution();
  std::vector<SurfaceVertex> vertices(size_t(n) * n);
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) vertices[size_t(j) * n + i] = surface.vertex(i, j);

  const double alpha = surface.sunRadiusInWater();
  const double budget = optics.cMin > 0.0 ? std::log(1.0 / scene.render.tolerance) / optics.cMin : std::numeric_limits<double>::infinity();
  std::vector<Volume> volumes;
  const uint32_t count = surface.volumeCount();
  for (uint32_t id = 0; id < count; ++id) {
    const auto idx = surface.volumeVertices(id);
    const SurfaceVertex& a = vertices[idx[0]];
    const SurfaceVertex& b = vertices[idx[1]];
    const SurfaceVertex& c = vertices[idx[2]];
    if (!(std::max({a.flux, b.flux, c.flux}) > 0.0)) continue;  // unlit: contributes nothing
    Volume v;
    if (!setVolumeGeometry(a, b, c, alpha, v)) continue;
    const double reach = std::max({length(a.position - eye), length(b.position - eye), length(c.position - eye)}) +
                         scene.render.maxDistance;
    const double sEye = std::max({beamToEyeDepth(a, eye), beamToEyeDepth(b, eye), beamToEyeDepth(c, eye)});
    v.sMax = std::min(sEye + budget, reach);

    // Chunks: in the sheared frame a chunk of length ds is boxed by its cross-section widened by
    // ds times the volume's largest sheared horizontal slope; cut so that the widening is at most
    // the surface triangle's size.
    double slope = 0.0;
    for (const SurfaceVertex* sv : {&a, &b, &c}) {
      const Vec3& t = sv->refracted;
      slope = std::max(slope, std::hypot(t[0] - shear[0] * t[2], t[1] - shear[1] * t[2]));
    }
    const double width = std::max({length(v.e1), length(v.e2), length(v.e2 - v.e1)});
    const double want = std::ceil(v.sMax * slope / width);
    v.chunks = uint32_t(std::clamp(want, 1.0, double(std::max(1u, maxChunks))));

    setFocalChunks(a, b, c, v);
    volumes.push_back(v);
  }
  return volumes;
}

}  // namespace lightshafts::reference
