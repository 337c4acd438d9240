// Independent flat-water closed form (see closed_form.h). Nothing here calls the engine's maths.
#include "closed_form.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace lightshafts::testing {
namespace {

// Truncation (conventions.md): the sun path is kept to s_eye + ln(1/render.tolerance) / c_min, s_eye
// = the path down to the eye's depth (flat water: d_e / cos_t).
// Below this |x|, phi uses its Taylor series; the next omitted term is x^4/120 < 1e-22.
constexpr double kPhiSeriesLimit = 1e-5;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Vec3 normalized(const Vec3& a, const char* what) {
  const double len = std::sqrt(dot(a, a));
  if (!(len > 0.0) || !std::isfinite(len)) {
    throw std::invalid_argument(std::string("flatWaterPixel: degenerate camera (") + what + ")");
  }
  return {a[0] / len, a[1] / len, a[2] / len};
}

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

// Unpolarised Fresnel transmittance from medium n1 into n2, given both cosines (>= 0).
double fresnelT(double n1, double n2, double cosI, double cosT) {
  const double sDen = n1 * cosI + n2 * cosT;
  const double pDen = n1 * cosT + n2 * cosI;
  if (sDen <= 0.0 || pDen <= 0.0) return 0.0;  // both grazing: nothing passes
  const double rs = (n1 * cosI - n2 * cosT) / sDen;
  const double rp = (n1 * cosT - n2 * cosI) / pDen;
  return std::clamp(1.0 - 0.5 * (rs * rs + rp * rp), 0.0, 1.0);
}

// Henyey-Greenstein or isotropic phase function, normalised over the sphere.
double phase(const Water& water, double cosTheta) {
  if (water.phase == PhaseModel::Isotropic) return 1.0 / (4.0 * std::numbers::pi);
  const double g = water.g;
  const double denom = 1.0 + g * g - 2.0 * g * cosTheta;
  return (1.0 - g * g) / (4.0 * std::numbers::pi * denom * std::sqrt(denom));
}

// Clips [lo, hi] to { l : alpha + beta l <= gamma }. Leaves lo > hi when empty.
void clipLinear(double alpha, double beta, double gamma, double& lo, double& hi) {
  if (beta > 0.0) {
    hi = std::min(hi, (gamma - alpha) / beta);
  } else if (beta < 0.0) {
    lo = std::max(lo, (gamma - alpha) / beta);
  } else if (alpha > gamma) {
    lo = 1.0;
    hi = 0.0;
  }
}

// ---- objects (boxes, spheres) ----------------------------------------------------------------
// Where the ray o + l d (d unit) first meets object `obj` (l > 0) and its outward normal there.
bool objectHit(const SceneObject& obj, const Vec3& o, const Vec3& d, double& l, Vec3& n) {
  if (obj.shape == SceneObject::Shape::Sphere) {
    const Vec3 p{o[0] - obj.center[0], o[1] - obj.center[1], o[2] - obj.center[2]};
    const double b = dot(p, d), c = dot(p, p) - obj.radius * obj.radius, disc = b * b - c;
    if (disc < 0.0 || c <= 0.0) return false;
    l = -b - std::sqrt(disc);
    if (!(l > 0.0)) return false;
    n = normalized({p[0] + l * d[0], p[1] + l * d[1], p[2] + l * d[2]}, "sphere normal");
    return true;
  }
  // Box: the six faces as planes, the entry the last of the entering planes.
  double enter = 0.0, leave = std::numeric_limits<double>::infinity();
  Vec3 normal{0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    for (const double side : {-1.0, 1.0}) {  // face x_a = min (outward -1) or x_a = max (outward +1)
      const double plane = side < 0 ? obj.min[a] : obj.max[a];
      const double dn = side * d[a], gap = side * (plane - o[a]);  // inside: gap >= 0
      if (dn == 0.0) {
        if (gap < 0.0) return false;
        continue;
      }
      const double t = gap / dn;
      if (dn < 0.0 && t > enter) {  // entering through this face
        enter = t;
        normal = {0, 0, 0};
        normal[a] = side;
      } else if (dn > 0.0) {
        leave = std::min(leave, t);
      }
    }
  }
  if (!(enter > 0.0) || enter > leave) return false;
  l = enter;
  n = normal;
  return true;
}

// The part [lo, hi] of the ray e + l v in the shadow of object `obj` for light along unit t: the
// points x for which x - mu t meets the object at some mu >= 0. Sphere: within the radius of the
// line through the centre along t, beyond the centre's plane. Box: the projection on l of the
// polygon {(l, mu) : mu >= 0, min <= e + l v - mu t <= max} (clipped from a large rectangle).
void objectShadow(const SceneObject& obj, const Vec3& e, const Vec3& v, const Vec3& t, double& lo, double& hi) {
  lo = 0.0;
  hi = 1e9;
  if (obj.shape == SceneObject::Shape::Sphere) {
    const Vec3 p{e[0] - obj.center[0], e[1] - obj.center[1], e[2] - obj.center[2]};
    const Vec3 pc = cross(p, t), vc = cross(v, t);  // |(x - c) x t|^2 <= r^2
    const double A = dot(vc, vc), B = 2.0 * dot(pc, vc), C = dot(pc, pc) - obj.radius * obj.radius;
    if (A < 1e-15) {
      if (C > 0.0) hi = -1.0;
    } else {
      const double disc = B * B - 4.0 * A * C;
      if (disc < 0.0) {
        hi = -1.0;
        return;
      }
      lo = std::max(lo, (-B - std::sqrt(disc)) / (2.0 * A));
      hi = std::min(hi, (-B + std::sqrt(disc)) / (2.0 * A));
    }
    const double pt = dot(p, t), vt = dot(v, t);  // (x - c) . t >= 0
    if (vt > 0.0) lo = std::max(lo, -pt / vt);
    else if (vt < 0.0) hi = std::min(hi, -pt / vt);
    else if (pt < 0.0) hi = -1.0;
    return;
  }
  std::vector<std::array<double, 2>> poly = {{0.0, 0.0}, {1e9, 0.0}, {1e9, 1e9}, {0.0, 1e9}};
  auto clip = [&](double a, double b, double c) {  // keep a l + b mu + c >= 0
    std::vector<std::array<double, 2>> out;
    for (size_t k = 0; k < poly.size(); ++k) {
      const auto& p = poly[k];
      const auto& q = poly[(k + 1) % poly.size()];
      const double fp = a * p[0] + b * p[1] + c, fq = a * q[0] + b * q[1] + c;
      if (fp >= 0.0) out.push_back(p);
      if ((fp >= 0.0) != (fq >= 0.0)) {
        const double w = fp / (fp - fq);
        out.push_back({p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1])});
      }
    }
    poly = std::move(out);
  };
  for (int a = 0; a < 3 && !poly.empty(); ++a) {
    clip(v[a], -t[a], e[a] - obj.min[a]);   // e + l v - mu t >= min
    clip(-v[a], t[a], obj.max[a] - e[a]);   // e + l v - mu t <= max
  }
  if (poly.empty()) {
    hi = -1.0;
    return;
  }
  lo = 1e300;
  hi = -1e300;
  for (const auto& p : poly) {
    lo = std::min(lo, p[0]);
    hi = std::max(hi, p[0]);
  }
}

bool inAnyShadow(const Scene& scene, const Vec3& e, const Vec3& v, double l, const Vec3& t, int skip) {
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (int(i) == skip) continue;
    double lo, hi;
    objectShadow(scene.objects[i], e, v, t, lo, hi);
    if (l >= lo && l <= hi) return true;
  }
  return false;
}

void checkScene(const Scene& scene) {
  if (!scene.surface.waves.empty()) {
    throw std::invalid_argument("flatWaterPixel: the closed form needs flat water (no waves)");
  }
  if (!(scene.camera.position[2] < 0.0)) {
    throw std::invalid_argument("flatWaterPixel: the eye must be under water (position z < 0)");
  }
  if (scene.camera.width == 0 || scene.camera.height == 0) {
    throw std::invalid_argument("flatWaterPixel: empty image");
  }
}

ClosedFormTerms pixel(const Scene& scene, uint32_t i, uint32_t j) {
  const Camera& cam = scene.camera;
  const Water& water = scene.water;
  const double nw = water.ior;
  const Vec3 e = cam.position;
  const double de = -e[2];
  const Vec3 v = viewDirection(cam, i, j);
  const double maxDist = scene.render.maxDistance;

  ClosedFormTerms out;

  // Ray end.
  bool reachesSurface = false;
  double len = maxDist;
  if (v[2] > 0.0) {
    const double lSurf = de / v[2];
    reachesSurface = lSurf <= maxDist;
    len = std::min(lSurf, maxDist);
  }
  bool reachesFloor = false;  // a receiver: the floor (receiver < 0) or scene.objects[receiver]
  int receiver = -1;
  Vec3 receiverNormal{0, 0, 1};
  Rgb receiverAlbedo{};
  if (scene.floor && v[2] < 0.0) {
    const double lFloor = (scene.floor->depth - de) / -v[2];
    if (lFloor < len) {
      reachesFloor = true;
      reachesSurface = false;
      len = lFloor;
      receiverAlbedo = scene.floor->albedo;
    }
  }
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    double l;
    Vec3 n;
    if (objectHit(scene.objects[i], e, v, l, n) && l < len) {
      reachesFloor = true;
      reachesSurface = false;
      len = l;
      receiver = int(i);
      receiverNormal = n;
      receiverAlbedo = scene.objects[i].albedo;
    }
  }
  out.rayLength = len;

  Rgb c{};
  for (int k = 0; k < 3; ++k) c[k] = water.absorption[k] + water.scattering[k];

  // Ambient: b A (1 - e^{-cL}) / c = b A L phi(cL).
  for (int k = 0; k < 3; ++k) {
    out.ambient[k] = water.scattering[k] * water.ambient[k] * len * phi(c[k] * len);
  }

  // Surface: Snell's window at the flat surface, normal (0, 0, 1), cos theta = v_z.
  if (reachesSurface) {
    const double cosI = v[2];
    const double sinI = std::sqrt(std::max(0.0, 1.0 - cosI * cosI));
    const double sinT = nw * sinI;
    double tWa = 0.0;  // total internal reflection outside the window
    if (sinT <= 1.0) {
      const double cosT = std::sqrt(std::max(0.0, 1.0 - sinT * sinT));
      tWa = fresnelT(nw, 1.0, cosI, cosT);
    }
    for (int k = 0; k < 3; ++k) {
      const double b = water.scattering[k];
      const double deep = b == 0.0 ? 0.0 : b * water.ambient[k] / c[k];
      const double iq = tWa * nw * nw * scene.sky.radiance[k] + (1.0 - tWa) * deep;
      out.surface[k] = iq * std::exp(-c[k] * len);
    }
  }

  // The floor's ambient light: the deep water's radiance b A / c from every direction, Lambertian.
  if (reachesFloor) {
    for (int k = 0; k < 3; ++k) {
      const double b = water.scattering[k];
      out.floor[k] = b == 0.0 ? 0.0 : receiverAlbedo[k] * b * water.ambient[k] / c[k] * std::exp(-c[k] * len);
    }
  }

  // Shafts. Sun direction; cos of the zenith as sin(90 deg - zenith) so that 90 deg gives exactly 0.
  const double cosSun = std::sin(radians(90.0 - scene.sun.zenithDeg));
  const double sinSun = std::cos(radians(90.0 - scene.sun.zenithDeg));
  if (!(cosSun > 0.0)) return out;  // sun at or below the horizon: no light enters
  const double az = radians(scene.sun.azimuthDeg);
  const Vec3 omega{sinSun * std::cos(az), sinSun * std::sin(az), cosSun};
  const double eta = 1.0 / nw;
  const double sinT = eta * sinSun;
  const double cosT = std::sqrt(std::max(0.0, 1.0 - sinT * sinT));
  const Vec3 t{-eta * omega[0], -eta * omega[1], -cosT};  // refracted sun, travelling down
  const double trans = fresnelT(1.0, nw, cosSun, cosT);

  const double cMin = std::min({c[0], c[1], c[2]});
  const double sCut = cMin > 0.0 ? std::max(0.0, de) / cosT + std::log(1.0 / scene.render.tolerance) / cMin : 1e300;
  // The floor's sunlight at y = e + L v: lit where its beam, l_s = D / cos_t long, comes through the
  // patch within the cut-off; E_perp = E T cos(zenith) / cos_t on the beam, times cos_t on the floor.
  if (reachesFloor) {
    const double ls = -(e[2] + len * v[2]) / cosT;  // from the surface down to the receiver along t
    const double facing = std::max(0.0, -dot(receiverNormal, t));
    bool lit = ls <= sCut && facing > 0.0 && !inAnyShadow(scene, e, v, len, t, receiver);
    for (int axis = 0; axis < 2; ++axis) {
      const double p = e[axis] + len * v[axis] - ls * t[axis];
      lit = lit && std::abs(p - scene.surface.center[axis]) <= 0.5 * scene.surface.size;
    }
    for (int k = 0; lit && k < 3; ++k)
      out.floor[k] += receiverAlbedo[k] / std::numbers::pi * scene.sun.irradiance[k] * trans * cosSun / cosT * facing *
                      std::exp(-c[k] * (ls + len));
  }

  // Lit interval: the back-projection p(l) = x(l) - l_s(l) t onto z = 0 must lie in the patch.
  // With l_s(l) = (d_e - l v_z) / cos_t, p(l) = p0 + l q is affine in l.
  double lo = 0.0;
  double hi = len;
  const double half = 0.5 * scene.surface.size;
  for (int axis = 0; axis < 2; ++axis) {
    const double p0 = e[axis] - de * t[axis] / cosT;
    const double q = v[axis] + v[2] * t[axis] / cosT;
    const double centre = scene.surface.center[axis];
    clipLinear(p0, q, centre + half, lo, hi);    // p <= centre + size/2
    clipLinear(-p0, -q, half - centre, lo, hi);  // p >= centre - size/2
  }
  // Attenuation cut-off on the sun path: l_s(l) = (d_e - l v_z) / cos_t <= s_cut.
  if (cMin > 0.0) clipLinear(de, -v[2], sCut * cosT, lo, hi);
  if (!(hi > lo)) return out;
  out.litBegin = lo;
  out.litEnd = hi;

  // The lit interval less the objects' shadows: its lit parts, in order.
  std::vector<std::array<double, 2>> shadows;
  for (const SceneObject& obj : scene.objects) {
    double a, b;
    objectShadow(obj, e, v, t, a, b);
    a = std::max(a, lo);
    b = std::min(b, hi);
    if (a < b) shadows.push_back({a, b});
  }
  std::sort(shadows.begin(), shadows.end());
  std::vector<std::array<double, 2>> parts;
  double cursor = lo;
  for (const auto& sh : shadows) {
    if (sh[0] > cursor) parts.push_back({cursor, sh[0]});
    cursor = std::max(cursor, sh[1]);
  }
  if (cursor < hi) parts.push_back({cursor, hi});

  // a(l) = c (l_s(l) + l); a(l1) - a(l0) = c (l1 - l0) (1 - v_z / cos_t), formed directly.
  const double slope = 1.0 - v[2] / cosT;
  const double cosScatter = -dot(t, v);
  const double p = phase(water, cosScatter);
  const double geometry = p * trans * cosSun / cosT;
  for (int k = 0; k < 3; ++k) {
    const double k0 = water.scattering[k] * scene.sun.irradiance[k] * geometry;
    if (k0 == 0.0) continue;
    for (const auto& part : parts) {
      const double span = part[1] - part[0];
      const double a0 = c[k] * ((de - part[0] * v[2]) / cosT + part[0]);
      const double a1 = c[k] * ((de - part[1] * v[2]) / cosT + part[1]);
      const double delta = c[k] * span * slope;
      // Factor out the smaller exponent so that phi only sees x >= 0 and nothing overflows.
      const double integral = delta >= 0.0 ? std::exp(-a0) * span * phi(delta) : std::exp(-a1) * span * phi(-delta);
      out.shafts[k] += k0 * integral;
    }
  }
  return out;
}

}  // namespace

// View direction through the centre of pixel (i, j), conventions.md "Camera".
Vec3 viewDirection(const Camera& cam, uint32_t i, uint32_t j) {
  const Vec3 f = normalized({cam.lookAt[0] - cam.position[0], cam.lookAt[1] - cam.position[1],
                             cam.lookAt[2] - cam.position[2]},
                            "look_at == position");
  const Vec3 r = normalized(cross(f, cam.up), "up parallel to the view direction");
  const Vec3 u = cross(r, f);
  const double w = cam.width;
  const double h = cam.height;
  const double tanHalf = std::tan(radians(cam.fovYDeg) * 0.5);
  const double sx = (2.0 * (i + 0.5) / w - 1.0) * tanHalf * w / h;
  const double sy = (1.0 - 2.0 * (j + 0.5) / h) * tanHalf;
  return normalized({f[0] + sx * r[0] + sy * u[0], f[1] + sx * r[1] + sy * u[1],
                     f[2] + sx * r[2] + sy * u[2]},
                    "pixel ray");
}

Rgb ClosedFormTerms::total() const {
  return {shafts[0] + ambient[0] + surface[0] + floor[0], shafts[1] + ambient[1] + surface[1] + floor[1],
          shafts[2] + ambient[2] + surface[2] + floor[2]};
}

double phi(double x) {
  if (std::isnan(x)) return x;
  if (std::abs(x) < kPhiSeriesLimit) {
    // 1 - x/2 + x^2/6 - x^3/24, Horner form.
    return 1.0 + x * (-0.5 + x * (1.0 / 6.0 + x * (-1.0 / 24.0)));
  }
  if (std::isinf(x)) return x > 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return -std::expm1(-x) / x;
}

ClosedFormTerms flatWaterPixel(const Scene& scene, uint32_t i, uint32_t j) {
  checkScene(scene);
  if (i >= scene.camera.width || j >= scene.camera.height) {
    throw std::out_of_range("flatWaterPixel: pixel outside the image");
  }
  return pixel(scene, i, j);
}

ImageRgb flatWaterImage(const Scene& scene) {
  checkScene(scene);
  ImageRgb image(scene.camera.width, scene.camera.height);
  for (uint32_t j = 0; j < image.height; ++j) {
    for (uint32_t i = 0; i < image.width; ++i) {
      const Rgb total = pixel(scene, i, j).total();
      float* px = image.at(i, j);
      for (int k = 0; k < 3; ++k) px[k] = static_cast<float>(total[k]);
    }
  }
  return image;
}

double rayLengthPerViewDepth(const Scene& s, uint32_t i, uint32_t j) {
  const double tanY = std::tan(0.5 * s.camera.fovYDeg * 3.14159265358979323846 / 180.0);
  const double tanX = tanY * s.camera.width / s.camera.height;
  const double qx = (2.0 * (i + 0.5) / s.camera.width - 1.0) * tanX;
  const double qy = (1.0 - 2.0 * (j + 0.5) / s.camera.height) * tanY;
  return std::sqrt(1.0 + qx * qx + qy * qy);
}

}  // namespace lightshafts::testing
