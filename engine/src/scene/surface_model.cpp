#include <algorithm>
#include <cmath>

#include "lightshafts/surface.h"

namespace lightshafts {

namespace {
constexpr double kDeg = kPi / 180.0;
}

Vec3 sunDirection(const Sun& sun) {
  // cos(zenith) as sin(90 deg - zenith): exactly 0 for a sun on the horizon (std::cos(pi/2) is
  // 6e-17, which would let a sliver of light into flat water), exactly 1 at the zenith.
  const double st = std::sin(sun.zenithDeg * kDeg), ct = std::sin((90.0 - sun.zenithDeg) * kDeg);
  const double p = sun.azimuthDeg * kDeg;
  return {st * std::cos(p), st * std::sin(p), ct};
}

double fresnelTransmittance(double cosI, double cosT, double n1, double n2) {
  const double rsN = n1 * cosI - n2 * cosT, rsD = n1 * cosI + n2 * cosT;
  const double rpN = n1 * cosT - n2 * cosI, rpD = n1 * cosT + n2 * cosI;
  if (rsD <= 0.0 || rpD <= 0.0) return 0.0;
  const double rs = (rsN / rsD) * (rsN / rsD), rp = (rpN / rpD) * (rpN / rpD);
  return std::max(0.0, 1.0 - 0.5 * (rs + rp));
}

Refraction refractSunlight(const Vec3& n, const Vec3& toSun, double ior) {
  Refraction r;
  double cosI = n[0] * toSun[0] + n[1] * toSun[1] + n[2] * toSun[2];
  Vec3 l = toSun;
  if (!(cosI > 0.0)) {
    // Facet faces away from the sun: no flux, but the volume's geometry must stay continuous for
    // its neighbours, so refract the grazing (tangent-projected) sun direction, the limit cos_i -> 0.
    l = {toSun[0] - cosI * n[0], toSun[1] - cosI * n[1], toSun[2] - cosI * n[2]};
    double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    if (len < 1e-12) {  // sun exactly opposite the normal: any tangent will do
      l = std::abs(n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
      const double d = l[0] * n[0] + l[1] * n[1] + l[2] * n[2];
      l = {l[0] - d * n[0], l[1] - d * n[1], l[2] - d * n[2]};
      len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    }
    for (auto& c : l) c /= len;
    cosI = 0.0;
  }
  const double eta = 1.0 / ior;
  const double cosT = std::sqrt(std::max(0.0, 1.0 - eta * eta * (1.0 - cosI * cosI)));
  const double a = eta * cosI - cosT;
  Vec3 t{-eta * l[0] + a * n[0], -eta * l[1] + a * n[1], -eta * l[2] + a * n[2]};
  const double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  for (auto& c : t) c /= len;
  r.transmitted = cosI > 0.0;
  r.direction = t;
  r.cosIncidence = cosI;
  r.cosRefraction = cosT;
  r.transmittance = r.transmitted ? fresnelTransmittance(cosI, cosT, 1.0, ior) : 0.0;
  return r;
}

SurfaceModel::SurfaceModel(const Scene& scene)
    : n_(scene.surface.resolution),
      size_(scene.surface.size),
      cx_(scene.surface.center[0]),
      cy_(scene.surface.center[1]),
      ior_(scene.water.ior),
      toSun_(sunDirection(scene.sun)),
      sunRadiusWater_(0.5 * scene.sun.angularDiameterDeg * kDeg / scene.water.ior) {
  for (const Wave& w : scene.surface.waves) {
    const double k = 2.0 * kPi / w.wavelength;
    const double omega = std::sqrt(kGravity * k);
    waves_.push_back({w.amplitude, k, std::cos(w.directionDeg * kDeg), std::sin(w.directionDeg * kDeg),
                      w.phaseDeg * kDeg + omega * scene.surface.time});
    amplitudeSum_ += w.amplitude;
  }
}

double SurfaceModel::height(double x, double y) const {
  double h = 0.0;
  for (const WaveTerm& w : waves_) h += w.amplitude * std::cos(w.k * (x * w.cosA + y * w.sinA) - w.phase);
  return h;
}

Vec2 SurfaceModel::gradient(double x, double y) const {
  double gx = 0.0, gy = 0.0;
  for (const WaveTerm& w : waves_) {
    const double s = -w.amplitude * w.k * std::sin(w.k * (x * w.cosA + y * w.sinA) - w.phase);
    gx += s * w.cosA;
    gy += s * w.sinA;
  }
  return {gx, gy};
}

Vec3 SurfaceModel::normal(double x, double y) const {
  const Vec2 g = gradient(x, y);
  const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + 1.0);
  return {-g[0] / len, -g[1] / len, 1.0 / len};
}

Vec2 SurfaceModel::gridPoint(uint32_t i, uint32_t j) const {
  const double step = size_ / double(n_ - 1);
  return {cx_ - 0.5 * size_ + i * step, cy_ - 0.5 * size_ + j * step};
}

SurfaceVertex SurfaceModel::vertex(uint32_t i, uint32_t j) const {
  const Vec2 p = gridPoint(i, j);
  SurfaceVertex v;
  v.position = {p[0], p[1], height(p[0], p[1])};
  v.normal = normal(p[0], p[1]);
  const Refraction r = refractSunlight(v.normal, toSun_, ior_);
  v.refracted = r.direction;
  v.transmittance = r.transmittance;
  v.cosIncidence = r.cosIncidence;
  v.flux = r.transmittance * r.cosIncidence;
  return v;
}

std::array<uint32_t, 3> SurfaceModel::volumeVertices(uint32_t volume) const {
  const uint32_t cell = volume / 2, k = volume % 2;
  const uint32_t i = cell % (n_ - 1), j = cell / (n_ - 1);
  const uint32_t a = j * n_ + i;
  return k == 0 ? std::array<uint32_t, 3>{a, a + 1, a + n_ + 1} : std::array<uint32_t, 3>{a, a + n_, a + n_ + 1};
}

}  // namespace lightshafts
